"""Generates SymForce's C++ of the two examples of rbm-derive, for bench/own.py:
the between factor r = log(Z^-1 Ti^-1 Tj) of examples/between_factor.py and the
pinhole reprojection residual of examples/reprojection.py, each without and
with its Jacobians (sym::BetweenFactor, sym::BetweenFactorWithJacobians, ...).

The poses are SymForce's Pose3_SE3 (symforce.geo.unsupported.pose3_se3): SE(3),
tangent (w, v) (rotation first, then the translation in the rotated frame),
retraction T exp(d).  That is the group and the right perturbation of rbm-derive,
with the tangent halves swapped, so that the residual and the Jacobians are the
same numbers up to that permutation.  (sf.Pose3, SymForce's usual pose, has the
tangent SO(3) x R3: the same rotation columns, the translation perturbed in the
world frame, t + dt, and its local_coordinates is not the SE(3) log: a different
function.  The *_pose3 functions, generated too, are that counterpart, for the
instruction counts only.)

Pose3_SE3 has no sym:: runtime class (and the wheel ships none of the sym::
runtime headers), so, as in gen_symforce.py, the poses are passed as their
storage vectors (quaternion x, y, z, w, then the position) and wrapped in the
group inside the function; the Jacobians are those Codegen.with_jacobians
computes, jacobian_helpers.tangent_jacobians (first order: storage_D_tangent
on the input side), taken with respect to the Pose3_SE3 built from the
storage.  A Jacobian output is an optional pointer (nullptr: not written).
epsilon is an argument (symforce.set_epsilon_to_symbol()).

Writes OUT/*.h and OUT/codegen_seconds.json, the seconds each function took
(Codegen.function, the Jacobians, generate_function), imports not included.

usage: python gen_symforce_own.py OUT"""
import json
import sys
import time
from pathlib import Path

import symforce

symforce.set_epsilon_to_symbol()
import symforce.symbolic as sf  # noqa: E402
from symforce import jacobian_helpers  # noqa: E402
from symforce.codegen import Codegen, CppConfig  # noqa: E402
from symforce.geo.unsupported.pose3_se3 import Pose3_SE3  # noqa: E402


def _between(Z, Ti, Tj, epsilon):
    return sf.V6((Z.inverse() * (Ti.inverse() * Tj)).to_tangent(epsilon=epsilon))


def _se3(*storages):
    return [Pose3_SE3.from_storage(s.to_storage()) for s in storages]


def between_factor(Z: sf.V7, Ti: sf.V7, Tj: sf.V7, epsilon: sf.Scalar) -> sf.V6:
    """r = log(Z^-1 Ti^-1 Tj) in SE(3), (w, v)."""
    return _between(*_se3(Z, Ti, Tj), epsilon)


def between_factor_with_jacobians(Z: sf.V7, Ti: sf.V7, Tj: sf.V7, epsilon: sf.Scalar):
    """r and its Jacobians with respect to Ti and Tj in Pose3_SE3's tangent."""
    z, ti, tj = _se3(Z, Ti, Tj)
    r = _between(z, ti, tj, epsilon)
    r_D_Ti, r_D_Tj = jacobian_helpers.tangent_jacobians(r, [ti, tj], epsilon)
    return r, r_D_Ti, r_D_Tj


def _project(T, p, K, uv):
    x = T.inverse() * p
    return sf.V2(K[0] * x[0] / x[2] + K[2] - uv[0], K[1] * x[1] / x[2] + K[3] - uv[1])


def reprojection(T: sf.V7, p: sf.V3, K: sf.V4, uv: sf.V2) -> sf.V2:
    """e = pi(K, T^-1 p) - uv."""
    return _project(_se3(T)[0], p, K, uv)


def reprojection_with_jacobians(T: sf.V7, p: sf.V3, K: sf.V4, uv: sf.V2):
    (t,) = _se3(T)
    e = _project(t, p, K, uv)
    e_D_T, e_D_p = jacobian_helpers.tangent_jacobians(e, [t, p])
    return e, e_D_T, e_D_p


# SymForce's usual pose, sf.Pose3 (tangent SO(3) x R3), with Codegen.with_jacobians:
# its between factor (local_coordinates, not the SE(3) log) and the reprojection.
def between_factor_pose3(Z: sf.Pose3, Ti: sf.Pose3, Tj: sf.Pose3, epsilon: sf.Scalar) -> sf.V6:
    return sf.V6(Z.local_coordinates(Ti.inverse() * Tj, epsilon=epsilon))


def reprojection_pose3(T: sf.Pose3, p: sf.V3, K: sf.V4, uv: sf.V2) -> sf.V2:
    return _project(T, p, K, uv)


def storage_inputs(cg):
    """The Pose3 inputs of cg as storage vectors (no sym:: runtime here): the
    same symbols, so the expressions (and the Jacobians, already taken in
    Pose3's tangent) are unchanged."""
    for key, value in list(cg.inputs.items()):
        if isinstance(value, sf.Pose3):
            cg.inputs[key] = sf.V7(value.to_storage())
    return cg


def generate(out: Path) -> dict:
    seconds = {}
    jobs = [
        (between_factor, None, ("r",)),
        (between_factor_with_jacobians, None, ("r", "r_D_Ti", "r_D_Tj")),
        (reprojection, None, ("e",)),
        (reprojection_with_jacobians, None, ("e", "e_D_T", "e_D_p")),
        (between_factor_pose3, ["Ti", "Tj"], ("r",)),
        (reprojection_pose3, ["T", "p"], ("e",)),
    ]
    for func, jacobians, names in jobs:
        t = time.perf_counter()
        cg = Codegen.function(func, config=CppConfig(), output_names=list(names))
        if jacobians:
            cg = storage_inputs(cg.with_jacobians(jacobians, name=func.__name__ + "_with_jacobians"))
        cg.generate_function(output_dir=out, skip_directory_nesting=True)
        seconds[cg.name] = time.perf_counter() - t
        if jacobians:      # the value alone, for the count without Jacobians
            t = time.perf_counter()
            storage_inputs(Codegen.function(func, config=CppConfig(), output_names=list(names))
                           ).generate_function(output_dir=out, skip_directory_nesting=True)
            seconds[func.__name__] = time.perf_counter() - t
    return seconds


if __name__ == "__main__":
    out = Path(sys.argv[1])
    seconds = generate(out)
    (out / "codegen_seconds.json").write_text(json.dumps(seconds, indent=1) + "\n")
