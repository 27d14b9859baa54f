"""Generates SymForce's C++ for the bench peer (symforce.py -> sym::* in
OUT/*.h): Rot3 from_tangent / to_tangent / to_rotation_matrix, Pose3 compose
and inverse, and the SE(3) exponential and logarithm of Pose3_SE3 (SymForce's
Pose3 tangent is SO(3) x R3, not SE(3)).  Arguments and results are the
storage vectors (quaternion x, y, z, w, then position), as in the sym::
runtime classes, which the wheel does not ship; epsilon is an argument.

usage: python gen_symforce.py OUT"""
import sys

import symforce

symforce.set_epsilon_to_symbol()
import symforce.symbolic as sf  # noqa: E402
from symforce.codegen import Codegen, CppConfig  # noqa: E402
from symforce.geo.unsupported.pose3_se3 import Pose3_SE3  # noqa: E402


def rot3_from_tangent(w: sf.V3, epsilon: sf.Scalar) -> sf.V4:
    return sf.V4(sf.Rot3.from_tangent(w, epsilon=epsilon).to_storage())


def rot3_to_tangent(q: sf.V4, epsilon: sf.Scalar) -> sf.V3:
    return sf.V3(sf.Rot3.from_storage(q).to_tangent(epsilon=epsilon))


def rot3_to_rotation_matrix(q: sf.V4) -> sf.M33:
    return sf.Rot3.from_storage(q).to_rotation_matrix()


def pose3_se3_from_tangent(xi: sf.V6, epsilon: sf.Scalar) -> sf.V7:
    """xi = (omega, v), SymForce's order."""
    return sf.V7(Pose3_SE3.from_tangent(xi, epsilon=epsilon).to_storage())


def pose3_se3_to_tangent(p: sf.V7, epsilon: sf.Scalar) -> sf.V6:
    return sf.V6(Pose3_SE3.from_storage(p).to_tangent(epsilon=epsilon))


def pose3_compose(a: sf.V7, b: sf.V7) -> sf.V7:
    return sf.V7((sf.Pose3.from_storage(a) * sf.Pose3.from_storage(b)).to_storage())


def pose3_inverse(a: sf.V7) -> sf.V7:
    return sf.V7(sf.Pose3.from_storage(a).inverse().to_storage())


if __name__ == "__main__":
    for f in (rot3_from_tangent, rot3_to_tangent, rot3_to_rotation_matrix,
              pose3_se3_from_tangent, pose3_se3_to_tangent, pose3_compose, pose3_inverse):
        Codegen.function(f, config=CppConfig()).generate_function(
            output_dir=sys.argv[1], skip_directory_nesting=True)
