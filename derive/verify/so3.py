"""Identities of SO(3) (000 §1, 001 §1.3), checked on the expressions that are
emitted: the branches of derive/geometry/so3.py."""
from __future__ import annotations

import random

import sympy as sp

from ..geometry import so3
from ..geometry.series import PRECISIONS, TARGETS
from . import h, identity, max_error, resolve, taken, unit_vector, unreached

p, q, t = sp.symbols("p q t", real=True)
n = unit_vector(p, q)                         # rotation axis
u = sp.Matrix(sp.symbols("u0:3", real=True))  # any vector
W_SYM = sp.Matrix(sp.symbols("w0:3", real=True))
R_SYM = sp.Matrix(3, 3, sp.symbols("R0:9", real=True))


def closed_form(label: str) -> bool:
    """Pick the closed-form branches, not the polynomial ones."""
    return "Taylor" not in label and "polynomials" not in label


def exp_closed(axis=n, angle=2 * h, precision=PRECISIONS[0]) -> sp.Matrix:
    """The emitted closed-form branch of exp at ω = angle · axis, as a 3×3 matrix."""
    R = resolve(so3.exp(W_SYM, precision), dict(zip(W_SYM, angle * axis)),
                pick=closed_form)
    return sp.Matrix(3, 3, list(R))


def _partial_sum_residual(order=7):
    """Σ_{i≤order} (t[n]×)ⁱ/i! minus the series of the closed form in t: its
    sin and cos replaced by their Taylor polynomials of degree 2·order + 3
    (exact through t^order), the coefficients of t^0 … t^order (sp.series took 1.4 s)."""
    axis = sp.Matrix([2, 1, 2]) / 3
    W = so3.hat(axis * t)
    partial = sp.zeros(3, 3)
    power = sp.eye(3)
    for i in range(order + 1):
        partial += power / sp.factorial(i)
        power = power * W
    closed = resolve(so3.exp(W_SYM, PRECISIONS[0]), dict(zip(W_SYM, t * axis)),
                     pick=closed_form)
    K = order + 2

    def taylor(e):
        e = e.replace(sp.sin, lambda a: sum((-1)**k * a**(2 * k + 1) / sp.factorial(2 * k + 1)
                                            for k in range(K)))
        return e.replace(sp.cos, lambda a: sum((-1)**k * a**(2 * k) / sp.factorial(2 * k)
                                               for k in range(K)))
    out = []
    for c, s in zip(closed, partial):
        poly = sp.Poly(sp.expand(taylor(c) - s), t)      # fails unless a polynomial in t
        out += [poly.coeff_monomial(t**k) for k in range(order + 1)]
    return out


def _all_series():
    """The Taylor branches (the C variants' polynomials of exp are near-minimax:
    series_within_u checks them)."""
    for precision in TARGETS:
        if not precision.polynomial_trig:
            yield precision, so3.exp_series(precision)
        else:
            yield precision, so3.exp_small_series(precision)
            for symbols in ((so3.C,), (so3.B1, so3.C1)):
                yield precision, so3.jacobian_small_series(symbols, precision)
        yield precision, so3.log_series(precision)
        yield precision, so3.inverse_series(precision)


def _jacobian_series_residual():
    """The Taylor coefficients of c, b1, c1 (from SymPy's series of their closed
    forms) are those of the sums that define them: with b = Σ (−1)^k θ^(2k)/(2k+2)!
    and c = Σ (−1)^k θ^(2k)/(2k+3)! (left_jacobian_coefficients), b1 = b′/θ and
    c1 = c′/θ termwise: coefficient k of f′/θ is 2(k+1) times coefficient k+1 of f."""
    def b_k(k):
        return sp.Integer(-1)**k / sp.factorial(2 * k + 2)

    def c_k(k):
        return sp.Integer(-1)**k / sp.factorial(2 * k + 3)
    want = {so3.C: c_k, so3.B1: lambda k: 2 * (k + 1) * b_k(k + 1),
            so3.C1: lambda k: 2 * (k + 1) * c_k(k + 1)}
    out = []
    for precision in TARGETS:
        for symbols in ((so3.C,), (so3.B1, so3.C1)):
            series = so3.jacobian_series(symbols, precision)
            out += [c - want[s](k) for s, cs in zip(symbols, series.coefficients)
                    for k, c in enumerate(cs)]
    return out


def _series_order_residuals():
    """lim (f − polynomial)/y^(2N−1) at 0, by SymPy's limit (not its series)."""
    return [sp.limit((f - series.polynomial(i, series.y**2)) / series.y**(2 * series.terms - 1),
                     series.y, 0)
            for _, series in _all_series() for i, f in enumerate(series.closed)]


def _summed_series_residual():
    """The emitted closed branch minus I + a W + b W², a and b the summed series."""
    a, b = so3.rodrigues_coefficients()
    w = 2 * h * n
    summed = resolve(so3.rodrigues(w, a.subs(so3.theta, 2 * h), b.subs(so3.theta, 2 * h),
                                   4 * h**2), {})
    return sp.Matrix(3, 3, list(summed)) - R


def rotation_vectors(rng):
    """Rotation vectors, |ω| < π, that reach every branch of exp and log:
    generic, small, θ = 2.5 (cos θ = −0.80: u = v beyond π/2), and near π with
    each diagonal entry the largest."""
    def vec(scale):
        v = sp.Matrix([sp.Rational(rng.randint(-999, 999), 1000) for _ in range(3)])
        return v * scale
    pts = [vec(1) for _ in range(3)] + [vec(sp.Rational(1, 1000)), vec(sp.Rational(1, 10**5))]
    for k, angle in ((0, sp.Rational(5, 2)),) + tuple((k, sp.pi - sp.Rational(1, 100))
                                                     for k in range(3)):
        axis = sp.Matrix([sp.Rational(1, 10)] * 3)
        axis[k] = 1
        pts.append(axis / sp.sqrt((axis.T * axis)[0]) * angle)
    return pts


# The numeric identities evaluate the emitted branches, Taylor polynomials
# included, exactly (50 digits): their error is the truncation of those
# polynomials, so it is measured in units of roundoff u of each precision.

def _log_exp_error():
    """log(exp ω) = ω in units of u, every branch of log reached."""
    rng = random.Random(1)
    worst = 0
    for precision in TARGETS:
        pairs, reached, block = [], [], so3.log(R_SYM, precision)
        for w in rotation_vectors(rng):
            R = so3.exp(W_SYM, precision).evaluate(dict(zip(W_SYM, w)))
            got, labels = taken(block, dict(zip(R_SYM, R)))
            reached.append(labels)
            pairs.append((got, list(w)))
        if unreached(block, reached):
            raise AssertionError(f"branches not reached: {unreached(block, reached)}")
        worst = max(worst, max_error(pairs) / precision.unit_roundoff)
    return worst


def _minus_plus_error():
    rng = random.Random(2)
    worst = 0
    R1 = sp.Matrix(3, 3, sp.symbols("A0:9", real=True))
    for precision in TARGETS:
        pairs = []
        for w, d in zip(rotation_vectors(rng), rotation_vectors(rng)):
            R = so3.exp(W_SYM, precision).evaluate(dict(zip(W_SYM, w)))
            env = dict(zip(R_SYM, R)) | dict(zip(W_SYM, d / 2))
            Rn = so3.plus(R_SYM, W_SYM, precision).evaluate(env)
            back = so3.minus(R_SYM, R1, precision).evaluate(dict(zip(R_SYM, Rn)) | dict(zip(R1, R)))
            dist = so3.dist(R1, R_SYM, precision).evaluate(dict(zip(R_SYM, Rn)) | dict(zip(R1, R)))
            pairs += [(back, list(d / 2)), (dist, [sp.sqrt((d.T * d)[0]) / 2])]
        worst = max(worst, max_error(pairs) / precision.unit_roundoff)
    return worst


def _series_error():
    """max |polynomial − closed form| on [0, y_switch], in units of u, at 33
    points, to 50 digits (mpmath: SymPy's evaluation took a second)."""
    import mpmath
    worst = 0
    jacobians = [(p, so3.jacobian_series(symbols, p)) for p in TARGETS
                 for symbols in ((so3.C,), (so3.B1, so3.C1))]
    jacobians += [(p, f(p)) for p in PRECISIONS for f in (so3.atan_series, so3.exp_series)]
    jacobians += [(p, so3.atan_series(p, sp.acos(so3.NEAR_PI_COS), 1)) for p in PRECISIONS]
    x = sp.Symbol("x")
    with mpmath.workdps(50):
        for precision, series in list(_all_series()) + jacobians:
            u = mpmath.mpf(precision.unit_roundoff.p) / precision.unit_roundoff.q
            for i, f in enumerate(series.closed):
                closed = sp.lambdify(series.y, f, "mpmath")
                polynomial = sp.lambdify(x, series.polynomial(i, x), "mpmath")
                for k in range(1, 33):
                    y = mpmath.mpf(series.y_switch.p) / series.y_switch.q * k / 32
                    worst = max(worst, abs(polynomial(y**2) - closed(y)) / u)
    return sp.Float(worst, 30)


def _jacobian_closed_branch_residual():
    """The closed branch of the Jacobians' coefficients (in exp's a, b, q, cos h
    and k = cos h/q) equals their definitions at θ = 2h: c = (θ − sin θ)/θ³,
    b1 = b′/θ, c1 = c′/θ, e = (1 − (θ/2) cot(θ/2))/θ²; and Jl of the summed
    series has exp's b."""
    q, ch = sp.sin(h) / h, sp.cos(h)
    env = {so3.Q: q, so3.COS_HALF: ch, so3.A: q * ch, so3.B: q**2 / 2, so3.THETA2: 4 * h**2,
           so3.K: ch / q}
    forms, closed = so3.jacobian_closed_forms(), so3.jacobian_closed_branch()
    env[so3.C] = closed[so3.C].xreplace(env)
    b, _ = so3.left_jacobian_coefficients()
    a_exp, b_exp = so3.rodrigues_coefficients()
    return [closed[s].xreplace(env) - forms[s].subs(so3.theta, 2 * h) for s in closed] + \
        [b - b_exp]


R = exp_closed()
# The products of two rotations are slow to cancel with a symbolic axis; those
# identities use the axis at two rational points of the sphere instead (a
# nonzero rational function rarely vanishes at random rational points).
R_AT = [exp_closed(unit_vector(sp.Rational(3, 7), sp.Rational(-2, 5))),
        exp_closed(unit_vector(sp.Rational(-5, 11), sp.Rational(1, 3)))]
IDENTITIES = (
    identity("hat_is_cross_product", "[ω]× u = ω × u", "000 eq. 4", "exact",
             lambda: so3.hat(W_SYM) * u - W_SYM.cross(u)),
    identity("vee_inverts_hat", "vee([ω]×) = ω", "000 §1.3", "exact",
             lambda: so3.vee(so3.hat(W_SYM)) - W_SYM),
    identity("cayley_hamilton", "[ω]×³ = −θ² [ω]×, θ² = ωᵀω", "000 §1.2", "exact",
             lambda: so3.hat(W_SYM)**3 + (W_SYM.T * W_SYM)[0] * so3.hat(W_SYM)),
    identity("exp_is_the_series", "Σ tⁱ[n]×ⁱ/i! = exp(t[n]×) to order t⁷", "000 §1.2", "exact",
             _partial_sum_residual),
    identity("exp_orthogonal", "exp(ω) exp(ω)ᵀ = I", "000 eq. 1", "exact",
             lambda: [Ri * Ri.T - sp.eye(3) for Ri in R_AT]),
    identity("exp_det_one", "det exp(ω) = 1", "000 eq. 1", "exact", lambda: R.det() - 1),
    identity("exp_solves_ode", "d/dt exp(t[ω]×) = [ω]× exp(t[ω]×)", "000 §1.2", "exact",
             lambda: sp.diff(R, h) - 2 * so3.hat(n) * R),
    identity("hat_equivariance", "[Rᵀω]× = Rᵀ [ω]× R, R = exp(θ n)", "000 §3", "exact",
             lambda: [so3.hat(Ri.T * u) - Ri.T * so3.hat(u) * Ri for Ri in R_AT]),
    identity("inverse_is_inverse", "R inverse(R) = I", "001 eq. 1.20", "exact",
             lambda: [so3.compose(Ri, so3.inverse(Ri)) - sp.eye(3) for Ri in R_AT]),
    identity("exp_is_the_summed_series", "exp(ω) = I + aW + bW², a, b = Σ (−θ²)^k/(2k+1)!, …",
             "000 §1.2", "exact", _summed_series_residual),
    identity("jacobian_coefficients", "c, b1, c1, e: closed branch = definition; Jl's b = "
             "exp's b", "000 §1.2, §5", "exact", _jacobian_closed_branch_residual),
    identity("jacobian_series", "Taylor coefficients of c, b1, c1 = those of their defining "
             "sums", "000 §5", "exact", _jacobian_series_residual),
    identity("series_order", "closed form − Taylor polynomial = O(y^(2N))", "series.py",
             "exact", _series_order_residuals),
    identity("series_within_u", "|Taylor − closed form| ≤ u up to the switch point",
             "series.py", "numeric", _series_error, tol=1),
    identity("log_inverts_exp", "log(exp ω) = ω within 4u, |ω| < π, every branch", "000 §1.3",
             "numeric", _log_exp_error, tol=4),
    identity("minus_inverts_plus", "(R ⊕ ω) ⊖ R = ω, d(R, R ⊕ ω) = |ω|, within 4u",
             "000 §4-5", "numeric", _minus_plus_error, tol=4),
)
