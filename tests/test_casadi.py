"""The generated CasADi functions: values on the same inputs as the C tests,
first and second derivatives against the oracle's (central differences at
60 digits) where the textbook formulas fail — θ = 0, tiny θ, near π — and
use with SX, MX and Opti."""
import math
import sys

import casadi as ca
import numpy as np
import pytest

import harness
import oracle
import oracle_se3
import rbm_casadi
from cases import CASES, error, samples
from harness import BOUND, ROOT, functions, record

SPECS = {f.name: f for f in functions()}
# 0, tiny, around the Taylor switch points (θ ≈ 8.5e-3 for log, 1.16e-2 for
# exp, 1.8e-2 for c, the left Jacobian's W² coefficient), regular, near π;
# near π each axis makes another diagonal entry the largest.
ANGLES = [0.0, 1e-8, 1e-6, 1e-4, 8.4e-3, 8.6e-3, 1.15e-2, 1.17e-2, 1.79e-2, 1.81e-2, 1.0]
NEAR_PI = [math.pi - 1e-4, math.pi - 1e-6]
AXES = [np.array([6.0, -3.0, 2.0]) / 7.0, np.array([2.0, 6.0, -3.0]) / 7.0,
        np.array([2.0, -3.0, 6.0]) / 7.0]
POINTS = [(t, AXES[2]) for t in ANGLES] + [(t, a) for t in NEAR_PI for a in AXES]
DERIVATIVE_TOL = 1e-10


def dm(spec_args, values):
    return [ca.DM(np.reshape(np.asarray(v, float), (a.rows, a.cols))) for a, v in zip(spec_args, values)]


def flat(m):
    return np.array(ca.DM(m)).ravel()


def test_every_function_is_exported_with_c_names():
    for name, spec in SPECS.items():
        f = getattr(rbm_casadi, name)
        assert f.name() == f"rbm_{name}"
        assert f.name_in() == [a.name for a in spec.inputs]
        assert f.name_out() == [a.name for a in spec.outputs]
        for i, a in enumerate(spec.inputs):
            assert f.size_in(i) == (a.rows, a.cols)


@pytest.mark.parametrize("name, band", [(n, b) for n in sorted(CASES) for b in CASES[n].bands])
def test_values_against_oracle(name, band):
    f, spec = getattr(rbm_casadi, name), SPECS[name]
    worst = 0.0
    for inputs in samples(name, band, "double"):
        out = f(*dm(spec.inputs, inputs))
        got = np.concatenate([flat(o) for o in (out if isinstance(out, tuple) else (out,))])
        worst = max(worst, error(name, "double", inputs, got))
    record(name, "casadi", band, worst)
    assert worst <= BOUND["double"]


def _derivatives(expr_of, n):
    """Value, Jacobian and Hessians of expr_of(x) (a column) w.r.t. x ∈ R^n, as a Function."""
    x = ca.SX.sym("x", n)
    y = ca.vec(expr_of(x).T)                 # row-major entries
    hess = [ca.hessian(y[k], x)[0] for k in range(y.shape[0])]
    return ca.Function("d", [x], [y, ca.jacobian(y, x)] + hess)


def _compare(what, theta, fun, oracle_f, x0, tol):
    out = fun(ca.DM(x0))
    value, jac, hess = flat(out[0]), np.array(out[1]), [np.array(h) for h in out[2:]]
    for a in [value, jac] + hess:
        assert np.all(np.isfinite(a)), "NaN or Inf in a derivative"
    x_mp = oracle.to_mp(x0)
    want_v = [float(v) for v in oracle.to_mp(oracle_f(x_mp))]
    want_j = np.array([[float(v) for v in row] for row in oracle.jacobian(oracle_f, x_mp)])
    want_h = [np.array([[float(v) for v in row] for row in H])
              for H in oracle.hessian(oracle_f, x_mp)]
    errs = (np.max(np.abs(value - want_v)), np.max(np.abs(jac - want_j)),
            max(np.max(np.abs(h - w)) for h, w in zip(hess, want_h)))
    harness.record_derivatives((what, theta), errs)
    assert max(errs) <= tol, f"value / Jacobian / Hessian errors {errs}"


@pytest.mark.parametrize("theta, axis", POINTS)
def test_exp_derivatives(theta, axis):
    fun = _derivatives(lambda w: rbm_casadi.so3_exp(w), 3)
    _compare("so3_exp", theta, fun, oracle.so3_exp, theta * axis, DERIVATIVE_TOL)


def test_exp_derivatives_exactly_at_the_switch():
    """θ² equal to the switch value: a guard that ties (max(x, x*) at x = x*)
    would halve a derivative there."""
    sys.path.insert(0, str(ROOT))
    from derive.geometry.so3 import exp_series
    from derive.geometry.series import CASADI
    x_switch = float(4 * exp_series(CASADI).x_switch)
    w0 = math.sqrt(x_switch)
    candidates = [w0, math.nextafter(w0, 0), math.nextafter(w0, 1)]
    w0 = next(c for c in candidates if c * c == x_switch)
    fun = _derivatives(lambda w: rbm_casadi.so3_exp(w), 3)
    _compare("so3_exp", w0, fun, oracle.so3_exp, np.array([w0, 0.0, 0.0]), DERIVATIVE_TOL)


@pytest.mark.parametrize("theta, axis", POINTS)
def test_log_derivatives_on_the_group(theta, axis):
    """u ↦ log(R0 exp(u)) at u = 0: evaluates exp at exactly zero; R0 exact in
    the oracle, rounded to double in CasADi."""
    R0_mp = oracle.so3_exp(oracle.to_mp(theta * axis))
    R0 = ca.DM(np.reshape([float(v) for v in R0_mp], (3, 3)))
    fun = _derivatives(lambda u: rbm_casadi.so3_log(R0 @ rbm_casadi.so3_exp(u)), 3)
    _compare("log(R0 exp(u))", theta, fun, lambda u: oracle.so3_log(oracle.so3_plus(R0_mp, u)), np.zeros(3),
             DERIVATIVE_TOL)


@pytest.mark.parametrize("theta, axis", POINTS)
def test_minus_plus_derivatives(theta, axis):
    """u ↦ (R0 ⊕ u) ⊖ R0 through the generated plus and minus."""
    R0_mp = oracle.so3_exp(oracle.to_mp(theta * axis))
    R0 = ca.DM(np.reshape([float(v) for v in R0_mp], (3, 3)))
    fun = _derivatives(lambda u: rbm_casadi.so3_minus(rbm_casadi.so3_plus(R0, u), R0), 3)
    _compare("(R0 + u) - R0", theta, fun, lambda u: oracle.so3_minus(oracle.so3_plus(R0_mp, u), R0_mp),
             np.full(3, 0.0), DERIVATIVE_TOL)


# Bands where each function is smooth at its samples, less its ill-conditioned
# ones: near π the Cayley vector may take its status branch, and next to
# gimbal lock the rounding of R off SO(3) (1e-16) times the second derivative
# (1/cos² a1) exceeds 1e-12.
SMOOTH = ("random", "small", "near_pi", "zero", "large", "non_unit")


def _probe(name, inputs):
    """(x, y, reference): the outputs y of the function as an SX expression of x
    at x = 0, and the oracle's outputs as a function of x; x perturbs each
    input: a rotation (3×3) by exp(u), u ∈ R³, a transform (4×4) by exp(ξ),
    ξ ∈ R⁶ (on the group: the inputs the declaration types so), other inputs
    additively."""
    f, spec = getattr(rbm_casadi, name), SPECS[name]
    rotations = {i for i, a in enumerate(spec.inputs) if a.manifold in ("so3", "se3")}
    sizes = [(6 if a.size == 16 else 3) if i in rotations else a.size
             for i, a in enumerate(spec.inputs)]
    x = ca.SX.sym("x", sum(sizes))
    parts = ca.vertsplit(x, list(np.cumsum([0] + sizes)))
    args = []
    for i, (a, value, part) in enumerate(zip(spec.inputs, inputs, parts)):
        base = ca.DM(np.reshape(value, (a.rows, a.cols)))
        if i in rotations:
            args.append(base @ (rbm_casadi.se3_exp(part) if a.size == 16
                                else rbm_casadi.so3_exp(part)))
        else:
            args.append(base + ca.reshape(part, a.cols, a.rows).T)
    out = f(*args)
    y = ca.vertcat(*[ca.vec(o.T) for o in (out if isinstance(out, tuple) else (out,))])

    def reference(z):
        pieces, k = [], 0
        for i, (a, value) in enumerate(zip(spec.inputs, inputs)):
            n = sizes[i]
            dz = z[k:k + n]
            k += n
            v = oracle.to_mp(value)
            if i in rotations:
                pieces.append(oracle_se3.se3_plus(v, dz) if a.size == 16
                              else oracle.so3_plus(v, dz))
            else:
                pieces.append([p + q for p, q in zip(v, dz)])
        r = CASES[name].reference(*pieces)
        return r if isinstance(r, list) else [r]
    return x, y, reference


@pytest.mark.parametrize("name, band", [(n, b) for n in sorted(CASES) for b in CASES[n].bands
                                        if b in SMOOTH and b not in CASES[n].ill_conditioned])
def test_jacobians_on_the_band_inputs(name, band):
    """The Jacobian of every function at the inputs of the C tests, against
    central differences of the oracle; rotations are perturbed on the group."""
    count = 1 if CASES[name].count else 2        # the Jacobians' oracle is slow
    for inputs in list(samples(name, band, "double"))[:count]:
        x, y, reference = _probe(name, inputs)
        got = np.array(ca.Function("J", [x], [ca.jacobian(y, x)])(np.zeros(x.shape[0])))
        want = np.array([[float(v) for v in row] for row in
                         oracle.jacobian(reference, [0.0] * x.shape[0])])
        tol = 1e-12 * max(1.0, np.max(np.abs(want)))
        if SPECS[name].kink:                   # d dist = ω/|ω|·dω: the rounding of the inputs (off
            # SO(3) by ~1e-16, which the oracle projects away) turns ω/|ω| by 1e-16/|ω|
            ref = CASES[name].reference(*[oracle.to_mp(v) for v in inputs])
            entry = CASES[name].kink_entry
            tol += 4e-16 / float(ref if entry is None else ref[entry])
        assert np.max(np.abs(got - want)) <= tol, band


@pytest.mark.parametrize("name", sorted(CASES))
def test_derivatives_finite_everywhere(name):
    """Jacobian and Hessian of every output entry, NaN nowhere, in every band."""
    f, spec = getattr(rbm_casadi, name), SPECS[name]
    xs = [ca.SX.sym(a.name, a.rows, a.cols) for a in spec.inputs]
    out = f(*xs)
    y = ca.vertcat(*[ca.vec(o) for o in (out if isinstance(out, tuple) else (out,))])
    x = ca.vertcat(*[ca.vec(v) for v in xs])
    d = ca.Function("d", xs, [ca.jacobian(y, x), ca.hessian(ca.sum1(y), x)[0]])
    for band in CASES[name].bands:
        for inputs in samples(name, band, "double"):
            for m in d(*dm(spec.inputs, inputs)):
                assert np.all(np.isfinite(np.array(m))), (band, inputs)


def test_works_with_mx_and_dm():
    w = ca.MX.sym("w", 3)
    R = rbm_casadi.so3_exp(w)
    back = ca.Function("f", [w], [rbm_casadi.so3_log(R)])
    w0 = np.array([0.3, -0.2, 0.1])
    assert np.allclose(flat(back(w0)), w0, atol=1e-15)
    J = ca.Function("J", [w], [ca.jacobian(rbm_casadi.so3_log(R), w)])(np.zeros(3))
    assert np.allclose(np.array(J), np.eye(3), atol=1e-15)


def test_opti_finds_a_rotation():
    """Fit w so that exp(w) matches a target rotation, with IPOPT, starting at 0."""
    target = rbm_casadi.so3_exp(ca.DM([0.4, -1.1, 2.0]))
    opti = ca.Opti()
    w = opti.variable(3)
    opti.minimize(ca.sumsqr(rbm_casadi.so3_minus(rbm_casadi.so3_exp(w), target)))
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes"})
    sol = opti.solve()
    assert np.allclose(sol.value(w), [0.4, -1.1, 2.0], atol=1e-7)


def _on_the_group(name, R0_mp):
    """u ↦ NAME(R0 exp(u)) at u = 0, R0 exact in the oracle, rounded in CasADi."""
    R0 = ca.DM(np.reshape([float(v) for v in R0_mp], (3, 3)))
    fun = _derivatives(lambda u: getattr(rbm_casadi, name)(R0 @ rbm_casadi.so3_exp(u)), 3)
    reference = CASES[name].reference
    return fun, lambda u: reference(oracle.so3_plus(R0_mp, u))


# Rotations on the switches between the branches of rot_to_quat, where R22 = 0
# (w² + z² = x² + y²), R00 = R11 with R22 < 0 (x² = y²) or R00 + R11 = 0 with
# R22 > 0 (w² = z²), and the pivots on either side.
SWITCHES = {"R22 = 0, x or w": [1.0, 1.0, 0.3, 0.3], "R22 = 0, y or z": [0.3, 0.3, 1.0, 1.0],
            "R00 = R11, x or y": [0.2, 1.0, -1.0, 0.4],
            "R00 + R11 = 0, z or w": [1.0, 0.25, -0.5, -1.0]}


@pytest.mark.parametrize("where", sorted(SWITCHES))
def test_rot_to_quat_derivatives_at_the_branch_switches(where):
    q = oracle.quat_normalize(SWITCHES[where])
    fun, reference = _on_the_group("rot_to_quat", oracle.quat_to_rot(q))
    _compare(f"rot_to_quat, {where}", 0.0, fun, reference, np.zeros(3), DERIVATIVE_TOL)


@pytest.mark.parametrize("q", [[1.0, 0, 0, 0], [-2.5, 0, 0, 0], [1.0, 1e-9, -2e-9, 1e-9]])
def test_quat_log_derivatives_at_the_identity(q):
    """In q ∈ R⁴, at the identity (either sign, any norm), and next to it."""
    fun = _derivatives(lambda x: rbm_casadi.quat_log(x), 4)
    _compare(f"quat_log at {q[0]:+g}", float(np.linalg.norm(q[1:])), fun, oracle.quat_log,
             np.array(q), DERIVATIVE_TOL)


@pytest.mark.parametrize("s", [0.0, 0.3, 1.0])
def test_quat_slerp_derivatives_at_equal_endpoints(s):
    """In (p, q) ∈ R⁸ at p = q: the Taylor branches of log and exp, no 0/0."""
    p = np.array([float(v) for v in oracle.quat_exp([0.4, -0.3, 0.8])])
    fun = _derivatives(lambda x: rbm_casadi.quat_slerp(x[:4], x[4:], s), 8)
    _compare(f"quat_slerp, p = q, s = {s}", 0.0, fun,
             lambda x: oracle.quat_slerp(x[:4], x[4:], s), np.concatenate([p, p]),
             DERIVATIVE_TOL)


# SE(3): exp at the angles of the SO(3) tests with a translation part of
# size 3; log, minus and the Jacobians on the group, at u = 0.
XI_V = np.array([1.5, -2.0, 0.5])


@pytest.mark.parametrize("theta, axis", POINTS)
def test_se3_exp_derivatives(theta, axis):
    fun = _derivatives(lambda xi: rbm_casadi.se3_exp(xi), 6)
    _compare("se3_exp", theta, fun, oracle_se3.se3_exp, np.concatenate([XI_V, theta * axis]),
             DERIVATIVE_TOL * 10)


def _transform(theta, axis):
    xi = oracle.to_mp(np.concatenate([XI_V, theta * axis]))
    T_mp = oracle_se3.se3_exp(xi)
    return T_mp, ca.DM(np.reshape([float(v) for v in T_mp], (4, 4)))


@pytest.mark.parametrize("theta, axis", POINTS)
def test_se3_log_derivatives_on_the_group(theta, axis):
    """u ↦ log(T0 exp(u)) at u = 0 (exp evaluated at exactly zero)."""
    T_mp, T0 = _transform(theta, axis)
    fun = _derivatives(lambda u: rbm_casadi.se3_log(T0 @ rbm_casadi.se3_exp(u)), 6)
    _compare("se3 log(T0 exp(u))", theta, fun,
             lambda u: oracle_se3.se3_log(oracle_se3.se3_plus(T_mp, u)), np.zeros(6),
             DERIVATIVE_TOL * 10)


@pytest.mark.parametrize("theta", [0.0, 1e-6, math.pi - 1e-4])
def test_se3_jacobian_derivatives(theta):
    """The inverse of the right Jacobian (its Q and its coefficient e) at ξ,
    differentiated again: finite and correct (they feed second-order methods)."""
    xi0 = np.concatenate([XI_V, theta * AXES[0]])
    for name in ("se3_jac_right_inv",):
        fun = _derivatives(lambda xi: getattr(rbm_casadi, name)(xi), 6)
        _compare(name, theta, fun, CASES[name].reference, xi0, 1e-8)


@pytest.mark.parametrize("theta", [1.79e-2, 1.81e-2])
def test_se3_jacobians_next_to_the_switch_of_c(theta):
    """se3_exp's c in CasADi is (1 − a)/θ² above θ = 0.018, with an error of
    about u/θ² that W² makes u; Q, in the SE(3) Jacobians, multiplies c by
    ∂(W² v)/∂ω, of size θ, and keeps the polynomial: value, Jacobian and
    Hessian within 1e-11 on both sides of the switch (the closed form there
    misses by 3e-10)."""
    xi0 = np.concatenate([XI_V, theta * AXES[0]])
    for name in ("se3_jac_left", "se3_jac_right_inv"):
        fun = _derivatives(lambda xi: getattr(rbm_casadi, name)(xi), 6)
        _compare(name, theta, fun, CASES[name].reference, xi0, 1e-11)


def test_saved_functions_load_and_agree():
    """generated/casadi/functions/rbm_NAME.casadi (Function.save, for C++ and
    MATLAB) loads as the same function: names, and values on a sample input."""
    folder = ROOT / "generated" / "casadi" / "functions"
    assert sorted(p.stem for p in folder.glob("*.casadi")) == sorted(f"rbm_{n}" for n in SPECS)
    for name, spec in SPECS.items():
        loaded = ca.Function.load(str(folder / f"rbm_{name}.casadi"))
        f = getattr(rbm_casadi, name)
        assert (loaded.name(), loaded.name_in(), loaded.name_out()) == \
            (f.name(), f.name_in(), f.name_out())
        band = CASES[name].bands[0]
        inputs = dm(spec.inputs, next(iter(samples(name, band, "double"))))
        for a, b in zip(*(g(*inputs) if isinstance(g(*inputs), tuple) else (g(*inputs),)
                          for g in (loaded, f))):
            assert np.array_equal(np.array(a), np.array(b)), name
