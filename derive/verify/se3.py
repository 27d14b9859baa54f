"""Identities of SE(3) (000 §2–5, 001 eq. 1.19–1.22) and of the Jacobians of
SO(3) and SE(3), checked on the expressions that are emitted: the branches
of derive/geometry/se3.py and the Jacobians of derive/geometry/so3.py."""
from __future__ import annotations

import random

import sympy as sp

from ..geometry import se3, so3
from ..geometry.series import CASADI, DOUBLE, TARGETS
from . import h, identity, max_error, resolve, taken, unit_vector, unreached
from .so3 import closed_form, rotation_vectors

XI = sp.Matrix(sp.symbols("xi0:6", real=True))
W3 = sp.Matrix(sp.symbols("w0:3", real=True))
T_SYM = sp.Matrix(4, 4, sp.symbols("T0:16", real=True))
T2_SYM = sp.Matrix(4, 4, sp.symbols("U0:16", real=True))
P3 = sp.Matrix(sp.symbols("p0:3", real=True))
EPS = sp.Matrix(sp.symbols("eps0:6", real=True))
I3, I4 = sp.eye(3), sp.eye(4)
AXES = [unit_vector(sp.Rational(3, 7), sp.Rational(-2, 5)),
        unit_vector(sp.Rational(-5, 11), sp.Rational(1, 3))]
U = [sp.Matrix([2, -1, 3]), sp.Matrix([sp.Rational(-1, 2), 5, 1])]


def rational_rotation(q) -> sp.Matrix:
    """R(q) of eq. 1.53 at a rational q: a rotation with rational entries."""
    w, x, y, z = q
    n = w**2 + x**2 + y**2 + z**2
    return sp.Matrix([[w*w + x*x - y*y - z*z, 2*(x*y - w*z), 2*(x*z + w*y)],
                      [2*(x*y + w*z), w*w - x*x + y*y - z*z, 2*(y*z - w*x)],
                      [2*(x*z - w*y), 2*(y*z + w*x), w*w - x*x - y*y + z*z]]) / n


T_AT = se3.homogeneous(rational_rotation((1, 2, -3, 4)), sp.Matrix([3, -7, sp.Rational(1, 2)]))


def exp_at(xi, pick=closed_form) -> sp.Matrix:
    """The emitted se3_exp (double) at ξ, through the branches `pick` accepts, 4×4."""
    return sp.Matrix(4, 4, list(resolve(se3.exp(XI, DOUBLE), dict(zip(XI, xi)), pick)))


def _pure_translation_residual():
    """ω = 0: exp(v, 0) = [[I, v], [0, 1]] through the Taylor branches (000 §3)."""
    v = XI[:3, 0]
    return exp_at(list(v) + [0, 0, 0], pick=lambda label: True) - se3.homogeneous(I3, v)


def _ode_residual():
    """H(h) = exp(2h ξ0): dH/dh = H (2 ξ0)^ (000 eq. 5), ξ0 = (u, n) with n a
    unit axis, through the closed-form branches."""
    out = []
    for n, u in zip(AXES, U):
        xi0 = sp.Matrix.vstack(u, n)
        H = exp_at(list(2 * h * xi0))
        out.append(sp.diff(H, h) - H * se3.se3_hat(2 * xi0))
    return out


def _inverse_residual():
    """T T⁻¹ = T⁻¹ T = I, and T2 T1⁻¹ = relative(T2, T1) (001 eq. 1.20–1.22),
    for T = exp(2h (u, n)) and a rational T."""
    out = []
    for n, u in zip(AXES, U):
        T = exp_at(list(2 * h * sp.Matrix.vstack(u, n)))
        out += [se3.compose(T, se3.inverse(T)) - I4, se3.compose(se3.inverse(T), T) - I4,
                se3.relative(T, T_AT) - T * T_AT.inv()]
    return out


def _adjoint_residual():
    """exp(Ad_T ξ) = T exp(ξ) T⁻¹ at a rational T, ξ = 2h (u, n): Ad_T ξ has the
    rotation vector 2h R n, of the same angle."""
    out = []
    for n, u in zip(AXES, U):
        xi = 2 * h * sp.Matrix.vstack(u, n)
        out.append(exp_at(list(se3.adjoint(T_AT) * xi))
                   - T_AT * exp_at(list(xi)) * se3.inverse(T_AT))
    return out


def _hat_vee_residual():
    """vee(ξ^) = ξ, and T p through the 4×4 product (000 §2.1), T d with a 0 (001 eq. 1.56)."""
    p1 = sp.Matrix.vstack(P3, sp.Matrix([1]))
    p0 = sp.Matrix.vstack(P3, sp.Matrix([0]))
    A, B = (sp.Matrix.vstack(M[:3, :], se3.BOTTOM) for M in (T_SYM, T2_SYM))
    return [se3.se3_vee(se3.se3_hat(XI)) - XI, (A * p1)[:3, 0] - se3.act(A, P3),
            (A * p0)[:3, 0] - se3.act_dir(A, P3), se3.compose(A, B) - A * B]


def _points(rng):
    """Twists that reach every branch of log (|ω| < π): the rotation vectors
    of so3.rotation_vectors and zero, with |v| up to 100."""
    def vec(scale):
        return sp.Matrix([sp.Rational(rng.randint(-999, 999), 1000) for _ in range(3)]) * scale
    return [sp.Matrix.vstack(vec(10 ** rng.randint(0, 2)), w)
            for w in rotation_vectors(rng) + [sp.zeros(3, 1)]]


def _log_exp_error():
    """log(exp ξ) = ξ, (T ⊕ ξ) ⊖ T = ξ, d(T, T ⊕ ξ) = |ξ| = d(T ⊕ ξ, T), d(T, T) = 0,
    for |ω| < π, every branch, in units of u times max(1, |v|)."""
    rng = random.Random(7)
    worst = 0
    for precision in TARGETS:
        log_block, exp_block = se3.log(T_SYM, precision), se3.exp(XI, precision)
        plus, minus = se3.plus(T_SYM, XI, precision), se3.minus(T2_SYM, T_SYM, precision)
        dists = [se3.dist(*pair, precision)
                 for pair in ((T_SYM, T2_SYM), (T2_SYM, T_SYM), (T_SYM, T_SYM))]
        reached, pairs = [], []
        for xi in _points(rng):
            T = exp_block.evaluate(dict(zip(XI, xi)))
            env = dict(zip(T_SYM, T))
            got, labels = taken(log_block, env)
            reached.append(labels)
            Tn = plus.evaluate(dict(zip(T_SYM, T_AT)) | dict(zip(XI, xi)))
            ends = dict(zip(T2_SYM, Tn)) | dict(zip(T_SYM, T_AT))
            back = minus.evaluate(ends)
            d = [dist.evaluate(ends)[0] for dist in dists]
            scale = max(1, max(abs(x) for x in xi))
            norm = sp.sqrt((xi.T * xi)[0])
            pairs += [([x / scale for x in got], [x / scale for x in xi]),
                      ([x / scale for x in back], [x / scale for x in xi]),
                      ([x / scale for x in d], [norm / scale, norm / scale, 0])]
        if unreached(log_block, reached):
            raise AssertionError(f"branches not reached: {unreached(log_block, reached)}")
        worst = max(worst, max_error(pairs) / precision.unit_roundoff)
    return worst


def _least_norm_error():
    """000 §3: log T is the twist of least norm with exp ξ = T.  For ξ = log T
    (the emitted log, |ω| = θ ≤ π, ω = θ n) every other solution with ω ≠ 0
    is ξ_k = (v_k, (θ + 2πk) n), k ≠ 0, with v_k from t = V(ω_k) v_k (V read
    off exp: its columns are the translations of exp(e_i, ω_k)).  |ξ| ≤ |ξ_k|
    for k = ±1, ±2 at the branches of log, near π and at π (a tie there),
    in units of u (the emitted log is exact to u); exp(ξ_k) = T within 64 u
    |ξ_k| is checked."""
    import mpmath
    rng = random.Random(11)
    log_block, exp_block = se3.log(T_SYM, DOUBLE), se3.exp(XI, CASADI)

    def exp(xi):
        T = exp_block.evaluate_mp(dict(zip(XI, xi)))
        return mpmath.matrix([T[4 * i:4 * i + 4] for i in range(4)])
    worst = 0
    u = float(DOUBLE.unit_roundoff)
    with mpmath.workdps(50):
        # generic, small, tiny, 2.5 and near π (one axis: the others are alike), π
        points = [exp([mpmath.mpf(str(sp.N(e, 60))) for e in xi]) for xi in _points(rng)[2:7]]
        points.append(mpmath.matrix([[1, 0, 0, 1], [0, -1, 0, 2], [0, 0, -1, -3], [0, 0, 0, 1]]))
        for T in points:
            xi = log_block.evaluate_mp(dict(zip(T_SYM, T)))    # T row-major
            t, w = T[:3, 3], mpmath.matrix(xi[3:])
            theta = mpmath.norm(w)
            for k in (-2, -1, 1, 2):
                wk = w * (theta + 2 * mpmath.pi * k) / theta
                columns = [exp([int(i == j) for j in range(3)] + list(wk)) for i in range(3)]
                V = mpmath.matrix([[c[r, 3] for c in columns] for r in range(3)])
                xk = list(mpmath.lu_solve(V, t)) + list(wk)
                off = mpmath.mnorm(exp(xk) - T, 1)
                if off > 64 * u * max(1, *(abs(e) for e in xk)):
                    raise AssertionError(f"exp(xi_k) != T at k = {k}: {float(off):.3g}")
                worst = max(worst, mpmath.norm(mpmath.matrix(xi)) - mpmath.norm(mpmath.matrix(xk)))
    return sp.Float(worst / u, 30)


def _product_metric_error():
    """se3_product_dist (ℓ = 2) is a metric and left-invariant: d(A, B) =
    d(B, A), d(A, A) = 0, d(T A, T B) = d(A, B), d(A, C) ≤ d(A, B) + d(B, C)
    at triples of transforms that include 000 §4's counterexample (X a
    translation by 10 along x, Y a rotation by 3 rad about z), where se3_dist
    breaks the triangle inequality: d(I, XY) = 15.33 > d(I, X) + d(X, XY) = 13
    (checked too).  In units of u."""
    import mpmath
    pd, d6 = se3.product_dist(T_SYM, T2_SYM, 2, DOUBLE), se3.dist(T_SYM, T2_SYM, DOUBLE)
    exp_block = se3.exp(XI, CASADI)

    def exp(*xi):
        T = exp_block.evaluate_mp(dict(zip(XI, map(mpmath.mpf, xi))))
        return mpmath.matrix([T[4 * i:4 * i + 4] for i in range(4)])

    def d(block, A, B):
        return block.evaluate_mp(dict(zip(T_SYM, A)) | dict(zip(T2_SYM, B)))[0]
    worst = 0
    with mpmath.workdps(50):
        I, X, Y = mpmath.eye(4), exp(10, 0, 0, 0, 0, 0), exp(0, 0, 0, 0, 0, 3)
        if not d(d6, I, X * Y) > d(d6, I, X) + d(d6, X, X * Y) + 2:
            raise AssertionError("se3_dist no longer breaks the triangle inequality at "
                                 "000 §4's example")
        A, B = exp(1, -2, 3, 0.5, -1, 2), exp(-3, 1, 0, 3, 0, -0.1)
        C = mpmath.matrix([[mpmath.mpf(e.p) / e.q for e in T_AT.row(i)] for i in range(4)])
        for P, Q, S in ((I, X, X * Y), (A, B, C), (B, C, A), (C, A, B), (A, I, Y)):
            worst = max(worst, d(pd, P, S) - d(pd, P, Q) - d(pd, Q, S),
                        abs(d(pd, P, Q) - d(pd, Q, P)), abs(d(pd, P, P)),
                        abs(d(pd, C * P, C * Q) - d(pd, P, Q)))
    return sp.Float(worst / float(DOUBLE.unit_roundoff), 30)


# ------------------------------------------------------------------ Jacobians
def _tangent_columns(F0, dF, right: bool, n: int) -> sp.Matrix:
    """The Jacobian of a map into the group from F0 and its derivatives dF[i]
    along the inputs: column i is vee(F0⁻¹ dF_i) (right) or vee(dF_i F0⁻¹)."""
    inv = F0.T if n == 3 else se3.inverse(F0)
    vee = so3.vee if n == 3 else se3.se3_vee
    return sp.Matrix.hstack(*[vee(inv * d if right else d * inv) for d in dF])


def _exp_jacobian(x0, n: int, right: bool) -> sp.Matrix:
    """Jr(x0) or Jl(x0) as the derivative of the emitted exp along x0 + ε:
    central differences of step 1e-25 at 70 digits (error about 1e-45), of
    the CasADi variant (its Taylor branches bound their derivatives too)."""
    sym = W3 if n == 3 else XI
    block = so3.exp(W3, CASADI) if n == 3 else se3.exp(XI, CASADI)
    m = 3 if n == 3 else 4
    step = sp.Rational(1, 10**25)

    def F(x):
        return sp.Matrix(m, m, list(block.evaluate(dict(zip(sym, x)), 60)))
    basis = sp.eye(n)
    dF = [(F(x0 + step * basis[:, i]) - F(x0 - step * basis[:, i])) / (2 * step)
          for i in range(n)]
    return _tangent_columns(F(x0), dF, right, n)


JACOBIANS = {(3, False): so3.jac_left, (3, True): so3.jac_right,
             (6, False): se3.jac_left, (6, True): se3.jac_right}
INVERSES = {(3, False): so3.jac_left_inv, (3, True): so3.jac_right_inv,
            (6, False): se3.jac_left_inv, (6, True): se3.jac_right_inv}


def _jacobian_points():
    """Tangent vectors through every branch of the Jacobians: generic, small
    (the polynomials), θ = 4 (beyond them) and near π, with |v| up to 10."""
    axis = unit_vector(sp.Rational(2, 9), sp.Rational(-3, 4))
    v = sp.Matrix([sp.Rational(7, 2), -2, sp.Rational(9, 5)])
    return [(v, axis * theta) for theta in
            (sp.Rational(6, 5), sp.Rational(1, 1000), sp.Rational(4), sp.pi - sp.Rational(1, 10**4))]


def _jacobian_error():
    """Jl, Jr of SO(3) and SE(3), emitted (every target) against the derivative
    of the emitted exp; Jl⁻¹, Jr⁻¹ as their inverses (J J⁻¹ = I, 000 §5:
    d log(exp(ξ) exp(ε))/dε = Jr⁻¹); in units of u times max(1, |v|)."""
    worst = 0
    blocks = {(n, right, p): (JACOBIANS[n, right](W3 if n == 3 else XI, p),
                              INVERSES[n, right](W3 if n == 3 else XI, p))
              for n in (3, 6) for right in (False, True) for p in TARGETS}
    for v, w in _jacobian_points():
        for n in (3, 6):
            x0 = w if n == 3 else sp.Matrix.vstack(v, w)
            sym = W3 if n == 3 else XI
            env = dict(zip(sym, x0))
            scale = max(1, max(abs(x) for x in x0))
            for right in (False, True):
                want = _exp_jacobian(x0, n, right)
                for precision in TARGETS:
                    u = precision.unit_roundoff
                    jac, inv = blocks[n, right, precision]
                    J, Ji = sp.Matrix(n, n, jac.evaluate(env)), sp.Matrix(n, n, inv.evaluate(env))
                    worst = max(worst, max_error([(J, want)]) / (u * scale),
                                max_error([(J * Ji, sp.eye(n))]) / (u * scale**2))
    return worst


def _operation_jacobian_error():
    """The Jacobians of ⊕, ⊖ and act against their definitions: for ⊕ the
    derivatives of (R exp(ε)) exp(ω) and R exp(ω + ε) (by SymPy, through the
    emitted exp); for ⊖ that J_2 Jr = I and J_1 = −J_2ᵀ... as Jl⁻¹; for act
    the derivative of R exp(ε) p; in units of u times max(1, |v|)²."""
    worst = 0
    R0 = rational_rotation((3, -1, 2, 5))
    T0 = se3.homogeneous(R0, sp.Matrix([1, sp.Rational(-5, 2), 4]))
    blocks = {p: (so3.plus_jac(T_SYM[:3, :3], W3, p), so3.exp(W3, p), se3.plus_jac(T_SYM, XI, p),
                  se3.minus_jac(T2_SYM, T_SYM, p)) for p in TARGETS}
    minus = se3.minus(T2_SYM, T_SYM, CASADI)
    for v, w in [p for p in _jacobian_points() if (p[1].T * p[1])[0] < sp.pi**2]:   # log: |ω| < π
        xi = sp.Matrix.vstack(v, w)
        scale = max(1, max(abs(x) for x in xi)) ** 2
        Ex = exp_at(list(xi)).evalf(50)
        Jr3, Jr6 = list(_exp_jacobian(w, 3, True)), list(_exp_jacobian(xi, 6, True))
        # minus: J_T2, J_T1 against central differences of the emitted minus
        # at T2 exp(±hε) and T1 exp(±hε), T2 = T0 exp(xi)
        T2 = (T0 * Ex).evalf(50)
        numeric = [_minus_derivative(minus, T2_SYM, T2, T_SYM, T0),
                   _minus_derivative(minus, T_SYM, T0, T2_SYM, T2)]
        for precision in TARGETS:
            so3_plus_jac, so3_exp, se3_plus_jac, se3_minus_jac = blocks[precision]
            u = precision.unit_roundoff
            # so3: J_R = exp(w)^T, J_w = Jr(w)
            got = so3_plus_jac.evaluate(dict(zip(W3, w)))
            E = sp.Matrix(3, 3, list(so3_exp.evaluate(dict(zip(W3, w)))))
            worst = max(worst, max_error([(got, list(E.T) + Jr3)]) / (u * scale))
            # se3: J_T = Ad(exp(xi))^-1, J_xi = Jr(xi)
            got = se3_plus_jac.evaluate(dict(zip(XI, xi)))
            want = list(se3.adjoint(se3.inverse(Ex))) + Jr6
            worst = max(worst, max_error([(got, want)]) / (u * scale))
            got = se3_minus_jac.evaluate(dict(zip(T2_SYM, T2)) | dict(zip(T_SYM, T0)))
            for k, J in enumerate(numeric):
                worst = max(worst, max_error([(got[36 * k:36 * k + 36], list(J))]) / (u * scale))
    return worst


def _minus_derivative(minus, moved, value, other, other_value) -> sp.Matrix:
    """d/dε minus(..., X exp(ε), ...) at ε = 0 for the argument `moved` (= X),
    by central differences (step 1e-25, 70 digits) of the emitted minus, with
    exp(ε) the emitted CasADi exp."""
    step, cols = sp.Rational(1, 10**25), []
    for i in range(6):
        e = sp.zeros(6, 1)
        e[i] = step
        ends = []
        for sign in (1, -1):
            X = value * sp.Matrix(4, 4, list(se3.exp(XI, CASADI).evaluate(dict(zip(XI, sign * e)), 60)))
            ends.append(sp.Matrix(minus.evaluate(dict(zip(moved, X)) | dict(zip(other, other_value)), 60)))
        cols.append((ends[0] - ends[1]) / (2 * step))
    return sp.Matrix.hstack(*cols)


def _act_jacobian_residual():
    """d/dε of R exp(ε) p and of T exp(ε) p at ε = 0, with exp(ε) = I + ε^ to
    first order (000 §1.2, §3), are the emitted act Jacobians."""
    eps3, eps6 = EPS[:3, 0], EPS
    R = T_SYM[:3, :3]
    moved3 = R * (I3 + so3.hat(eps3)) * P3
    moved6 = (T_SYM * (I4 + se3.se3_hat(eps6)) * sp.Matrix.vstack(P3, sp.Matrix([1])))[:3, 0]
    return [sp.Matrix(3, 3, so3.act_jac(R, P3)[:9]) - moved3.jacobian(eps3),
            sp.Matrix(3, 6, se3.act_jac(T_SYM, P3)[:18]) - moved6.jacobian(eps6)]


IDENTITIES = (
    identity("se3_pure_translation", "exp(v, 0) = [[I, v], [0, 1]]", "000 §3", "exact",
             _pure_translation_residual),
    identity("se3_exp_solves_ode", "d/dt exp(t ξ) = exp(t ξ) ξ^", "000 eq. 5", "exact",
             _ode_residual),
    identity("se3_inverse_is_inverse", "T T⁻¹ = T⁻¹ T = I, relative(T2, T1) = T2 T1⁻¹",
             "001 eq. 1.20-1.22", "exact", _inverse_residual),
    identity("se3_adjoint_conjugates", "exp(Ad_T ξ) = T exp(ξ) T⁻¹", "000 §3", "exact",
             _adjoint_residual),
    identity("se3_hat_vee_act", "vee(ξ^) = ξ; T (p, 1), T (d, 0), compose = 4×4 product",
             "000 §2.1, 001 eq. 1.19, 1.56", "exact", _hat_vee_residual),
    identity("se3_log_inverts_exp", "log(exp ξ) = (T ⊕ ξ) ⊖ T = ξ, d(T, T ⊕ ξ) = d(T ⊕ ξ, T) "
             "= |ξ|, d(T, T) = 0, |ω| < π, within 16u", "000 §3-5", "numeric",
             _log_exp_error, tol=16),
    identity("se3_log_is_least_norm", "|log T| ≤ |ξ| for every ξ with exp ξ = T: ω + 2πk n "
             "with its v, k = ±1, ±2, at the branches, near π and at π", "000 §3", "numeric",
             _least_norm_error, tol=4),
    identity("se3_product_dist_is_a_metric", "d = √((ℓθ)² + |Δt|²): symmetric, d(T, T) = 0, "
             "left-invariant, triangle inequality where se3_dist's fails, within 16u",
             "000 §4 (erratum)", "numeric", _product_metric_error, tol=16),
    identity("jacobians_are_derivatives", "Jl, Jr = derivatives of exp; J J⁻¹ = I (SO(3), "
             "SE(3)), within 16u", "000 §5", "numeric", _jacobian_error, tol=16),
    identity("operation_jacobians", "Jacobians of ⊕ and ⊖ from their definitions, within "
             "16u", "000 §5", "numeric", _operation_jacobian_error, tol=16),
    identity("act_jacobians", "d(R exp(ε) p)/dε, d(T exp(ε) p)/dε at 0", "000 §5", "exact",
             _act_jacobian_residual),
)
