"""SO(3): rotation matrices, their Lie algebra and the maps between them.

Conventions (shared/conventions.md): active rotations X = R x; vectors are
3×1 matrices; results are row-major tuples, the storage order of the C ABI.
References: 000 = 000_1a595a0a984e1869.txt, 001 = 001_691713b1cb1197fb.txt.
"""
from __future__ import annotations


import sympy as sp

from .functions import copysign, zero_if_finite
from .cache import derived
from .piecewise import Block, Choose, Let, flat, leaf, select
from .series import (Precision, domain_series, minimax_even, round_to_digits, small_series,
                     taylor_branch)

theta = sp.Symbol("theta", positive=True)     # rotation angle
y = sp.Symbol("y", positive=True)             # small quantity of a Taylor branch
I3 = sp.eye(3)


def hat(w) -> sp.Matrix:
    """[ω]×, the skew matrix with [ω]× u = ω × u (000 eq. 4)."""
    return sp.Matrix([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def vee(W) -> sp.Matrix:
    """The vector of a skew matrix, inverse of hat: (W21, W02, W10) (000 §1.3)."""
    return sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])


@derived
def rodrigues_coefficients() -> tuple[sp.Expr, sp.Expr]:
    """a(θ), b(θ) with exp([ω]×) = I + a [ω]× + b [ω]×², θ = |ω| (000 §1.2).

    Cayley–Hamilton gives W³ = −θ² W for W = [ω]×, so in Σ Wⁱ/i! the odd
    powers W^(2k+1) = (−θ²)^k W and the even W^(2k+2) = (−θ²)^k W² collect into
    a = Σ (−θ²)^k/(2k+1)! and b = Σ (−θ²)^k/(2k+2)!, summed here by SymPy.
    """
    k = sp.Symbol("k", integer=True, nonnegative=True)
    a = sp.summation((-theta**2)**k / sp.factorial(2*k + 1), (k, 0, sp.oo))
    b = sp.summation((-theta**2)**k / sp.factorial(2*k + 2), (k, 0, sp.oo))
    return sp.simplify(a), sp.simplify(b)


def rodrigues(w, a, b, theta2, name="ww") -> Block:
    """I + a W + b W² = (1 − b θ²) I + b ω ωᵀ + a W, as W² = ω ωᵀ − θ² I.

    b ω ωᵀ is formed as b (ω_i ω_j) on and above the diagonal and mirrored:
    the products (lets named name00 … name22) are those of θ² on the
    diagonal, and this form lets compilers keep float code scalar where
    (b ω_i) ω_j tempted them into slow SIMD shuffles (so3_exp_f: 120 → 104
    instructions a call with GCC 12 on x86-64, make bench).
    """
    w = sp.Matrix(w)
    ww = {(i, j): sp.Symbol(f"{name}{i}{j}", real=True) for i in range(3) for j in range(i, 3)}
    S = sp.Matrix(3, 3, lambda i, j: b * ww[min(i, j), max(i, j)])
    return leaf(flat((1 - b * theta2) * I3 + S + a * hat(w)),
                lets=[Let(ww[i, j], w[i] * w[j]) for (i, j) in ww])


@derived
def exp_series(precision: Precision):
    """q(h) = sin h / h and cos h as polynomials in h² (series.py): in C on
    all of |h| ≤ π/2 (rounded up), i.e. |θ| ≤ π, the range of log, without
    libm calls (near-minimax, series.minimax_even); in CasADi, where sin is
    one node, Taylor polynomials near 0 only."""
    closed = (sp.sin(y) / y, sp.cos(y))
    if precision.polynomial_trig:
        return minimax_even(closed, y, round_to_digits(sp.pi / 2, up=True), precision)
    return small_series(closed, y, precision)


SMALL_TERMS = 3      # the C branch near θ = 0: three Taylor terms (θ < 0.0116 in double)


@derived
def exp_small_series(precision: Precision):
    """sin h / h and cos h near 0, SMALL_TERMS Taylor terms (C)."""
    return taylor_branch((sp.sin(y) / y, sp.cos(y)), y, SMALL_TERMS, precision)


def near_zero(precision: Precision) -> sp.Rational:
    """θ² below which exp's and the Jacobians' coefficients all take their
    SMALL_TERMS Taylor terms: one threshold, so that the compiler tests it once."""
    return min([4 * exp_small_series(precision).x_switch]
               + [jacobian_small_series(s, precision).x_switch for s in ((C,), (B1, C1))])


def _near_zero_branch(x, precision: Precision, polynomials, terms: int) -> list:
    """[(condition, block, label)] of the C branch below near_zero (none in
    CasADi): `polynomials`, the SMALL_TERMS Taylor polynomials in θ² = x."""
    if not precision.polynomial_trig:
        return []
    return [(x < near_zero(precision), leaf(polynomials),
             f"theta < {float(sp.sqrt(near_zero(precision))):.6g}: Taylor polynomials in "
             f"theta^2, {terms} terms")]


def half_angle(x, precision: Precision) -> Block:
    """(sin h / h, cos h) for h = θ/2, from x = θ² (the coefficients of exp
    and of the quaternion of a rotation vector).

    In C, for θ < 3.2 (all of the range of log) polynomials in h² whose
    error is below the unit roundoff: smooth at θ = 0 and cheaper
    than sin and cos, and near 0 shorter ones (exp_small_series); beyond,
    sin and cos.  In CasADi, where sin is one node, the polynomials serve
    near 0 only.
    """
    xp, h = sp.symbols("theta2_pos half_theta", real=True)
    series = exp_series(precision)
    x_max = 4 * series.x_switch                       # θ² = 4 h²
    near = exp_small_series(precision)
    return select(
        *_near_zero_branch(x, precision, [near.polynomial(i, x, sp.Rational(1, 4))
                                          for i in range(2)], near.terms),
        (x < x_max, leaf((series.polynomial(0, x, sp.Rational(1, 4)),
                            series.polynomial(1, x, sp.Rational(1, 4)))),
         f"theta < {float(2 * series.y_switch):.6g}: polynomials in theta^2, "
         f"{max(len(c) for c in series.coefficients)} terms"),
        (sp.true, leaf((sp.sin(h) / h, sp.cos(h)),
                       lets=[Let(xp, x, safe=x_max), Let(h, sp.sqrt(xp) / 2)]),
         "sin and cos of theta/2"))


def exp(w, precision: Precision) -> Block:
    """R = exp([ω]×), Rodrigues' formula (000 §1.2), row-major.

    R = I + a [ω]× + b [ω]×² with a = sin θ/θ and b = (1 − cos θ)/θ², written
    with the half angle h = θ/2: a = q cos h and b = q²/2 with q = sin h / h,
    which has no cancellation for small θ.  In C, for |θ| < 3.2 (all of the
    range of log), q and cos h are polynomials in h² (exp_series) within the
    unit roundoff: smooth at θ = 0 and cheaper than sin and cos;
    beyond, sin and cos.  In CasADi, where sin is one node, the polynomials
    serve near 0 only.
    """
    return rodrigues(w, A, B, THETA2).after(coefficients(w, precision))


# The coefficients of exp and of the Jacobians, as functions of θ² = |ω|²,
# shared by every function that needs them (names fixed, so that the
# formulas that use them read the same everywhere).
THETA2, Q, COS_HALF, A, B, C, B1, C1, E, K = sp.symbols(
    "theta2 q cos_half a b c b1 c1 e cot_half", real=True)
JACOBIAN_RANGE = sp.Rational(32, 10)      # θ up to which c, b1, c1 are polynomials


def coefficients(w, precision: Precision, jacobian=False, derivatives=False,
                 inverse=False) -> list:
    """Lets for θ² = |ω|², a, b (exp) and, as asked, c (the left Jacobian),
    b1, c1 (its derivative, se3's Q) and e (the inverse Jacobians)."""
    lets = [Let(THETA2, (sp.Matrix(w).T * sp.Matrix(w))[0]),
            Choose((Q, COS_HALF), half_angle(THETA2, precision)),
            Let(A, Q * COS_HALF), Let(B, Q**2 / 2)]
    if jacobian or derivatives:
        lets.append(Choose((C,), left_coefficient(THETA2, precision) if not derivatives
                           else jacobian_coefficients(THETA2, precision, (C,))))
    if derivatives:
        lets.append(Choose((B1, C1), jacobian_coefficients(THETA2, precision, (B1, C1))))
    if inverse:
        lets += [Let(K, COS_HALF / Q), Choose((E,), inverse_coefficient(THETA2, K, precision))]
    return lets


@derived
def log_series(precision: Precision):
    """Taylor branch of θ/sin θ = asin(s)/s as a series in s² = sin²θ."""
    return small_series((sp.asin(y) / y,), y, precision)


# Near π the axis comes from the symmetric part of R (below π − δ0 from v):
# cos θ < −NEAR_PI_COS, i.e. π − θ < δ0 = acos(NEAR_PI_COS) ≈ 0.318.
NEAR_PI_COS = sp.Rational(95, 100)
MIDDLE_SIN2 = sp.Rational(1, 20)        # sin²θ ≥ 1 − 0.95² = 0.0975 there, for a rotation


def half_tangent(theta_max, halvings: int) -> sp.Rational:
    """tan(θ/2^(halvings+1)) for θ ≤ theta_max, rounded up: the domain of
    atan_series after `halvings` half-angle steps."""
    return round_to_digits(sp.tan(theta_max / 2**(halvings + 1)), up=True)


@derived
def atan_series(precision: Precision, theta_max=sp.pi / 2, halvings: int = 2):
    """atan(y)/y as a polynomial in y² on |y| ≤ half_tangent(theta_max,
    halvings), within u/8 (series.minimax_even; for θ ≤ π/2 and two halvings:
    9 terms in double, 5 in float, where Taylor needs 11 and 5)."""
    return minimax_even(sp.atan(y) / y, y, half_tangent(theta_max, halvings), precision)


def angle_over_sine(c, x, precision: Precision, theta_max=sp.pi / 2, halvings: int = 2) -> Block:
    """θ/sin θ for θ ∈ [0, theta_max] (theta_max ≤ π/2), from c = cos θ ≥ 0
    and x = sin²θ, without atan and without a branch at θ = 0 (for C).

    Halving twice: cos(θ/2) = √((1 + c)/2), cos(θ/4) = √((1 + cos(θ/2))/2)
    and tan(θ/8) = sin θ / (4 p), p = cos(θ/2) cos(θ/4) (1 + cos(θ/4)) (from
    tan(α/2) = sin α/(1 + cos α) and sin α = 2 sin(α/2) cos(α/2)); then
    θ = 8 atan(tan(θ/8)), with atan(z)/z a polynomial in z² ≤ tan²(theta_max/8)
    (atan_series),
    gives θ/sin θ = 2 A(x/(16 p²)) / p, A(z²) = atan(z)/z.  Halving once
    (for a small theta_max): tan(θ/4) = sin θ / (2 p), p = cos(θ/2) (1 +
    cos(θ/2)), and θ/sin θ = 2 A(x/(4 p²)) / p, one square root fewer.  The
    argument is clamped to the polynomial's domain, so that a matrix far from
    SO(3) gives a finite result (a NaN passes the clamp).
    """
    m2, c2 = sp.symbols("cos2_half cos_half_theta", real=True)
    lets = [Let(m2, half(1 + c)), Let(c2, sp.sqrt(m2))]
    if halvings == 2:
        m4, c4, p, t2, z2 = sp.symbols(
            "cos2_quarter cos_quarter_theta p_eighth t2_eighth tan2_eighth", real=True)
        lets += [Let(m4, half(1 + c2)), Let(c4, sp.sqrt(m4)), Let(p, c2 * c4 * (1 + c4)),
                 Let(t2, x / (16 * p**2))]
    else:
        p, t2, z2 = sp.symbols("p_quarter t2_quarter tan2_quarter", real=True)
        lets += [Let(p, c2 * (1 + c2)), Let(t2, x / (4 * p**2))]
    series = atan_series(precision, theta_max, halvings)
    return leaf((2 * series.polynomial(0, z2) / p,),
                lets=lets + [Let(z2, sp.Min(t2, half_tangent(theta_max, halvings)**2))])


def log(R: sp.Matrix, precision: Precision) -> Block:
    """ω = log(R), the rotation vector of least norm (log_parts)."""
    return log_parts(R, precision)


def log_with_cot(R: sp.Matrix, precision: Precision) -> Block:
    """(ω, k): ω = log(R) and k = (θ/2) cot(θ/2), which the inverse Jacobians
    need (inverse_coefficient): in the branch cos θ ≥ 0, k = (θ/sin θ)(1 +
    cos θ)/2; near π, k = θ sin θ / (2 (1 − cos θ)), where θ sin θ is f (v·n)."""
    return log_parts(R, precision, cot=True)


def log_parts(R: sp.Matrix, precision: Precision, cot: bool = False) -> Block:
    """ω = log(R), the rotation vector of least norm, |ω| ≤ π (000 §1.3).

    With R = exp(θ n): cos θ = (tr R − 1)/2, and v = vee(R − Rᵀ)/2 = sin θ n.
    ω = f u, where by branch:
    - θ ≤ π/2 (cos θ ≥ 0): u = v and f = θ/sin θ, with the half-angle
      tangent θ = 2 atan(sin θ/(1 + cos θ)), sin θ = |v| (one atan, and a
      denominator ≥ 1); for small |v| the Taylor series of asin(s)/s in s².
    - θ > π/2: u = n from the symmetric part, (R + Rᵀ)/2 = cos θ I +
      (1 − cos θ) n nᵀ: row k of R + Rᵀ − 2 cos θ I, k the largest diagonal
      entry, normalised (symmetric_axis).  f is the signed angle of sin = v·n, cos θ:
      f = ±π − 2 atan(v·n/(1 − cos θ)) (as tan(θ/2) = (1 − cos θ)/sin θ), which
      fixes the sign of ω smoothly, also at θ = π (ω or −ω, both valid).
    In C both atans are replaced by angle_over_sine (for θ, and for π − θ
    near π): no libm call, no branch at θ = 0; and the symmetric part is
    needed only near π (cos θ < −NEAR_PI_COS): below, u = v still and
    f = θ/sin θ = π/sin θ − (π − θ)/sin(π − θ), whose error is a few units
    of roundoff times θ/sin θ ≤ 10 (the axis of a rounded R is as accurate).
    """
    c, x, f, omc = sp.symbols("cos_theta s2 f one_minus_cos", real=True)
    v = sp.Matrix(sp.symbols("v0:3", real=True))
    u = sp.Matrix(sp.symbols("u0:3", real=True))
    k = sp.Symbol("k_half", real=True)
    along_v = (_along_v_c if precision.polynomial_trig else _along_v_casadi)(c, x, v, precision,
                                                                              cot)
    factor_and_direction = select(
        along_v, (sp.true, _near_pi(R, c, v, omc, precision, cot),
                  ("cos theta < -0.95 (or not a rotation)" if precision.polynomial_trig
                   else "cos theta < 0") + ": axis from the symmetric part"))
    chosen = (f,) + tuple(u) + ((k,) if cot else ())
    return leaf(flat(f * u) + ((k,) if cot else ()), lets=[Let(c, half(R.trace() - 1))]
                + [Let(v[i], half(vee(R - R.T)[i])) for i in range(3)]
                + [Let(x, (v.T * v)[0]), Choose(chosen, factor_and_direction)])


def _along_v_c(c, x, v, precision: Precision, cot: bool):
    """(condition, block, label) of log's branch u = v in C: cos θ ≥ 0, and
    cos θ ≥ −0.95 as well, where one θ/sin θ of |cos θ| (angle_over_sine)
    serves θ and π − θ: θ/sin θ = π/sin θ − (π − θ)/sin(π − θ).  The block
    gives (f, u, [k])."""
    g, ca, fv, kv = sp.symbols("g cos_abs f_v k_v", real=True)
    f_mid = sp.pi / sp.sqrt(x) - g
    sides = select(
        (c >= 0, leaf((g + zero_if_finite(c),) + ((half(g * (1 + c)),) if cot else ())),
         "cos theta >= 0: theta/sin theta"),
        (sp.true, leaf((f_mid,) + ((half(f_mid * x / (1 - c)),) if cot else ())),
         "cos theta < 0: pi/sin theta - (pi - theta)/sin(pi - theta)"))
    return (sp.Or(c >= 0, sp.And(c >= -NEAR_PI_COS, x >= MIDDLE_SIN2)),
            leaf((fv,) + flat(v) + ((kv,) if cot else ()), lets=[
                Let(ca, sp.Abs(c)), Choose((g,), angle_over_sine(ca, x, precision)),
                Choose((fv,) + ((kv,) if cot else ()), sides)]),
            "cos theta >= 0, or >= -0.95 with sin^2 theta >= 0.05: u = v")


def _along_v_casadi(c, x, v, precision: Precision, cot: bool):
    """(condition, block, label) of log's branch u = v in CasADi, cos θ ≥ 0:
    θ/sin θ = 2 atan(sin θ/(1 + cos θ))/sin θ, its Taylor series near 0."""
    g, cp, xp = sp.symbols("g cos_theta_pos s2_pos", real=True)
    series = log_series(precision)
    s = sp.sqrt(xp)
    theta_over_sin = select(
        (x < series.x_switch, leaf((series.polynomial(0, x),)), series.label("sin^2 theta")),
        (sp.true, leaf((2 * sp.atan(s / (1 + cp)) / s,),
                       lets=[Let(xp, x, safe=series.x_switch), Let(cp, c, safe=sp.Integer(1))]),
         "2 atan(sin theta / (1 + cos theta)) / sin theta"))
    return (c >= 0, leaf((g + zero_if_finite(c),) + flat(v) + ((half(g * (1 + c)),) if cot else ()),
                         lets=[Choose((g,), theta_over_sin)]),
            "cos theta >= 0: u = v")


def _near_pi(R, c, v, omc, precision: Precision, cot: bool) -> Block:
    """log's branch near π, (f, u, [k]): u = n from the symmetric part
    (symmetric_axis), f the signed angle of v·n = ±sin θ and cos θ, ±π −
    2 atan(v·n/(1 − cos θ)); in C through angle_over_sine of π − θ ≤ δ0."""
    gp, sin_signed = sp.symbols("g_pi sin_signed", real=True)    # v·n = ± sin θ
    n_lets, r, rho = symmetric_axis(R, c, omc)
    lets = [Let(omc, 1 - c, safe=sp.Integer(2))] + n_lets + [
        Let(sin_signed, sp.Mul(rho, (v.T * r)[0], evaluate=False))]
    if precision.polynomial_trig:
        sc = sp.Symbol("sin_clamped", real=True)   # |v·n| ≤ 1 but for rounding; bounds
        lets += [Let(sc, sp.Max(sp.Min(sin_signed, 1), -1)),          # f for any matrix
                 Choose((gp,), angle_over_sine(-c, sc**2, precision, sp.acos(NEAR_PI_COS),
                                               halvings=1))]
        angle = copysign(sp.pi, sin_signed) - gp * sc
    else:
        angle = copysign(sp.pi, sin_signed) - 2 * sp.atan(sin_signed / omc)
    f_pi = angle + zero_if_finite(sin_signed)
    return leaf((f_pi * rho,) + flat(r) + ((f_pi * sin_signed / twice(omc),) if cot else ()),
                lets=lets)       # f u = (f ρ) r


def symmetric_axis(R, c, omc) -> tuple[list, sp.Matrix, sp.Symbol]:
    """(lets, r, ρ): the unit axis n = ρ r, up to sign, of a rotation R by θ > π/2 from
    its symmetric part (R + Rᵀ)/2 = cos θ I + (1 − cos θ) n nᵀ (000 §1.3),
    given c = cos θ and omc = 1 − cos θ.

    Row k of R + Rᵀ − 2 cos θ I is 2 √m_k n (up to sign) with m_k = (1 − cos θ)
    (R_kk − cos θ); k is the largest diagonal entry, so m_k ≥ (1 − cos θ)²/3,
    and for any matrix with cos θ < 0, R_kk − cos θ ≥ (3 − tr R)/6 > 1/3.
    """
    r = sp.Matrix(sp.symbols("r0:3", real=True))
    rk, m, rho = sp.symbols("r_k m rho", real=True)

    def row(k):       # row k of R + Rᵀ − 2 cos θ I, and its diagonal entry
        entries = [R[j, k] + R[k, j] if j != k else twice(R[k, k] - c) for j in range(3)]
        return leaf(entries + [entries[k]])

    rows = select(
        (sp.And(R[0, 0] >= R[1, 1], R[0, 0] >= R[2, 2]), row(0), "R00 largest"),
        (R[1, 1] >= R[2, 2], row(1), "R11 largest"),
        (sp.true, row(2), "R22 largest"))
    # r = 2 √m_k n, and 4 m_k = 2 (1 − cos θ) r_k = m: n = r/√m
    return [Choose(tuple(r) + (rk,), rows), Let(m, 2 * omc * rk, safe=sp.Integer(1)),
            Let(rho, 1 / sp.sqrt(m))], r, rho


def half(e) -> sp.Expr:
    """e/2, kept as one product (SymPy would distribute it over a sum)."""
    return sp.Mul(sp.Rational(1, 2), e, evaluate=False)


def twice(e) -> sp.Expr:
    """2e, kept as one product."""
    return sp.Mul(2, e, evaluate=False)


def compose(A, B) -> sp.Matrix:
    """A B: first B, then A (001 eq. 1.19)."""
    return A * B


def inverse(R) -> sp.Matrix:
    """R⁻¹ = Rᵀ (001 eq. 1.20)."""
    return R.T


def act(R, p) -> sp.Matrix:
    """R p, the rotated point (001 eq. 1.5)."""
    return R * p


def plus(R, w, precision: Precision) -> Block:
    """R ⊕ ω = R exp(ω) (000 §5)."""
    return exp(w, precision).map(lambda E: flat(R * sp.Matrix(3, 3, E)))


def minus(R2, R1, precision: Precision) -> Block:
    """R2 ⊖ R1 = log(R1ᵀ R2) (000 §5)."""
    M = sp.Matrix(3, 3, sp.symbols("M0:9", real=True))
    return log(M, precision).after(
        Let(M[i], e) for i, e in enumerate(flat(R1.T * R2)))


def dist(R1, R2, precision: Precision) -> Block:
    """d(R1, R2) = |log(R1ᵀ R2)| (000 §4).

    At R1 = R2 the norm is not differentiable.  In CasADi, where the code is
    differentiated, a branch returns 0 there, so that automatic differentiation
    gives 0 (a subgradient), not NaN.
    """
    return minus(R2, R1, precision).map(norm(precision))


def norm(precision: Precision):
    """The Euclidean norm of a result, as a function of the result; where the
    code is differentiated, 0 by its own branch at the origin (see dist)."""
    d2, d2p = sp.symbols("d2 d2_pos", real=True)

    def of(w):
        if not precision.derivatives:
            return leaf((sp.sqrt(d2),), lets=[Let(d2, sum(e**2 for e in w))])
        return select(
            (d2 <= 0, leaf((sp.Integer(0),)), "d = 0"),
            (sp.true, leaf((sp.sqrt(d2p),), lets=[Let(d2p, d2, safe=sp.Integer(1))]), "norm"),
            lets=[Let(d2, sum(e**2 for e in w))])
    return of


# ------------------------------------------------------------------ Jacobians
@derived
def left_jacobian_coefficients() -> tuple[sp.Expr, sp.Expr]:
    """b(θ), c(θ) with Jl(ω) = Σ Wⁿ/(n+1)! = I + b W + c W², W = [ω]×.

    As for exp (rodrigues_coefficients), W³ = −θ² W collects the odd powers
    into b = Σ (−θ²)^k/(2k+2)! (exp's b) and the even ones into
    c = Σ (−θ²)^k/(2k+3)!, summed by SymPy.  Jl is the left Jacobian:
    exp(ω + δ) = exp(Jl(ω) δ) exp(ω) + O(δ²); Jr(ω) = Jl(−ω) = Jlᵀ.
    """
    k = sp.Symbol("k", integer=True, nonnegative=True)
    b = sp.summation((-theta**2)**k / sp.factorial(2*k + 2), (k, 0, sp.oo))
    c = sp.summation((-theta**2)**k / sp.factorial(2*k + 3), (k, 0, sp.oo))
    return sp.simplify(b), sp.simplify(c)


@derived
def jacobian_closed_forms() -> dict:
    """The even functions of θ the Jacobians use, by symbol: c, and b1 = b′(θ)/θ,
    c1 = c′(θ)/θ (derivatives of b and c along ω: ∂b/∂ω = b1 ωᵀ), and
    e = (1 − (θ/2) cot(θ/2))/θ², the W² coefficient of Jl⁻¹ = I − W/2 + e W²."""
    b, c = left_jacobian_coefficients()
    return {C: c, B1: sp.simplify(sp.diff(b, theta) / theta),
            C1: sp.simplify(sp.diff(c, theta) / theta),
            E: (1 - theta / 2 * sp.cot(theta / 2)) / theta**2}


def jacobian_closed_branch() -> dict:
    """The same functions as the emitted code writes them beyond the
    polynomials, from exp's a, b, q = sin h/h and cos h (h = θ/2), without
    cancellation there (verified against jacobian_closed_forms):
    c = (1 − a)/θ², b1 = q (cos h − q)/θ², c1 = (b − 3c)/θ², e = (1 − k)/θ²
    with k = (θ/2) cot(θ/2) = cos h / q."""
    return {C: (1 - A) / THETA2, B1: Q * (COS_HALF - Q) / THETA2,
            C1: (B - 3 * C) / THETA2, E: (1 - K) / THETA2}


@derived
def jacobian_series(symbols: tuple, precision: Precision):
    """Taylor polynomials in θ² of the entire functions `symbols` (c, b1, c1)
    on all of |θ| ≤ 3.2, in C and in CasADi (but not for a c that only
    multiplies W² in CasADi: left_coefficient).  Their closed forms
    cancel to O(θ²) or O(θ⁴) relative to their size, so the polynomials
    serve well beyond the neighbourhood of 0."""
    forms = jacobian_closed_forms()
    if precision.name == "reference":         # the closed forms, but near 0
        return small_series(tuple(forms[s] for s in symbols), theta, precision)
    return domain_series(tuple(forms[s] for s in symbols), theta, JACOBIAN_RANGE, precision)


@derived
def jacobian_small_series(symbols: tuple, precision: Precision):
    """The functions `symbols` (c, b1, c1) near 0, SMALL_TERMS Taylor terms (C)."""
    forms = jacobian_closed_forms()
    return taylor_branch(tuple(forms[s] for s in symbols), theta, SMALL_TERMS, precision)


@derived
def left_series(precision: Precision):
    """The Taylor branch of c(θ) near 0 (series.py), for CasADi."""
    return small_series((jacobian_closed_forms()[C],), theta, precision)


def left_coefficient(x, precision: Precision) -> Block:
    """c of Jl = I + b W + c W² where it only multiplies W² (the SO(3)
    Jacobians, and se3_exp's c (ω·v) ω), from θ² = x.  In CasADi, as e, a
    short series near 0 and (1 − a)/θ² beyond: its cancellation, about u/θ²
    in c, is multiplied by θ², and the graph is 28 nodes smaller than with
    the polynomial up to 3.2, which C keeps (jacobian_coefficients) and se3's
    Q too, where c multiplies ∂(W² v)/∂ω, of size θ."""
    if not precision.derivatives:
        return jacobian_coefficients(x, precision, (C,))
    return _series_or_over_theta2(x, left_series(precision), 1 - A, "(1 - a) / theta^2")


def jacobian_coefficients(x, precision: Precision, symbols: tuple) -> Block:
    """The functions `symbols` of θ² = x: polynomials for θ < 3.2 (in C
    shorter ones near 0), the closed branch beyond (which reads a, b, q,
    cos h and c)."""
    series, closed = jacobian_series(symbols, precision), jacobian_closed_branch()
    near = jacobian_small_series(symbols, precision)
    return select(
        *_near_zero_branch(x, precision, [near.polynomial(i, x) for i in range(len(symbols))],
                           near.terms),
        (x < series.x_switch, leaf([series.polynomial(i, x) for i in range(len(symbols))]),
         f"theta < {float(series.y_switch):.6g}: Taylor polynomials in theta^2, "
         f"{series.terms} terms"),
        (sp.true, leaf([closed[s] for s in symbols]), "closed form"))


@derived
def inverse_series(precision: Precision):
    """The Taylor branch of e(θ) near 0 (series.py): its closed form is 0/0 at 0."""
    return small_series((jacobian_closed_forms()[E],), theta, precision)


def inverse_coefficient(x, k, precision: Precision) -> Block:
    """e = (1 − k)/θ² from θ² = x and k = (θ/2) cot(θ/2); for small θ its
    series.  The cancellation in 1 − k costs an absolute error of about u/θ²
    in e, which the Jacobians multiply by W² (size θ²): u in every entry."""
    return _series_or_over_theta2(x, inverse_series(precision), 1 - k,
                                  "(1 - (theta/2) cot(theta/2)) / theta^2")


def _series_or_over_theta2(x, series, numerator, label: str) -> Block:
    """series near 0, numerator/θ² beyond, θ² = x (safe where not taken)."""
    xp = sp.Symbol("theta2_inv", real=True)
    return select(
        (x < series.x_switch, leaf((series.polynomial(0, x),)), series.label("theta^2")),
        (sp.true, leaf((numerator / xp,), lets=[Let(xp, x, safe=series.x_switch)]), label))


def jac_left(w, precision: Precision) -> Block:
    """Jl(ω) = I + b W + c W², exp(ω + δ) = exp(Jl δ) exp(ω) + O(δ²)
    (left_jacobian_coefficients)."""
    return rodrigues(w, B, C, THETA2).after(coefficients(w, precision, jacobian=True))


def jac_right(w, precision: Precision) -> Block:
    """Jr(ω) = Jl(−ω) = I − b W + c W², exp(ω + δ) = exp(ω) exp(Jr δ) + O(δ²)."""
    return rodrigues(w, -B, C, THETA2).after(coefficients(w, precision, jacobian=True))


def jac_left_inv(w, precision: Precision) -> Block:
    """Jl(ω)⁻¹ = I − W/2 + e W² (jacobian_closed_forms; (I + bW + cW²)(I − W/2
    + eW²) = I verified), |ω| < 2π."""
    return rodrigues(w, -sp.Rational(1, 2), E, THETA2).after(
        coefficients(w, precision, inverse=True))


def jac_right_inv(w, precision: Precision) -> Block:
    """Jr(ω)⁻¹ = Jl(−ω)⁻¹ = I + W/2 + e W², |ω| < 2π."""
    return rodrigues(w, sp.Rational(1, 2), E, THETA2).after(
        coefficients(w, precision, inverse=True))


TRANSPOSE = (0, 3, 6, 1, 4, 7, 2, 5, 8)      # row-major 3×3 indices of Mᵀ


def transposed(entries) -> tuple:
    return tuple(entries[i] for i in TRANSPOSE)


def plus_jac(R, w, precision: Precision) -> Block:
    """The Jacobians of R ⊕ ω = R exp(ω) in tangent space (right perturbations):
    J_R = exp(ω)ᵀ, as (R exp(ε)) exp(ω) = R exp(ω) exp(exp(ω)ᵀ ε); J_ω = Jr(ω)."""
    E_ = rodrigues(w, A, B, THETA2)
    Jr = rodrigues(w, -B, C, THETA2)
    return leaf(transposed(E_.result) + Jr.result, lets=coefficients(w, precision, jacobian=True)
                + list(E_.lets + Jr.lets))


def minus_jac(R2, R1, precision: Precision) -> Block:
    """The Jacobians of ω = R2 ⊖ R1 = log(R1ᵀ R2): J_R2 = Jr(ω)⁻¹ (from
    log(R1ᵀ R2 exp(ε)) = ω + Jr⁻¹ ε) and J_R1 = −Jl(ω)⁻¹ = −Jr(ω)⁻ᵀ (from
    log(exp(−ε) R1ᵀ R2) = ω − Jl⁻¹ ε), |ω| ≤ π."""
    M = sp.Matrix(3, 3, sp.symbols("M0:9", real=True))
    w = sp.Matrix(sp.symbols("w0:3", real=True))
    Ji = rodrigues(w, sp.Rational(1, 2), E, THETA2)
    return leaf(Ji.result + tuple(-e for e in transposed(Ji.result)), lets=[
        *(Let(M[i], e) for i, e in enumerate(flat(R1.T * R2))),
        Choose(tuple(w) + (K,), log_with_cot(M, precision)),
        Let(THETA2, (w.T * w)[0]), Choose((E,), inverse_coefficient(THETA2, K, precision)),
        *Ji.lets])


def act_jac(R, p) -> tuple:
    """The Jacobians of R p: J_R = −R [p]× (R exp(ε) p = R p + R (ε × p)), J_p = R."""
    return flat(-R * hat(p)) + flat(R)


def interp(R1, R2, s, precision: Precision) -> Block:
    """R1 exp(s log(R1ᵀ R2)): s = 0 gives R1, s = 1 gives R2 (the geodesic)."""
    w = sp.Matrix(sp.symbols("w0:3", real=True))
    return plus(R1, s * w, precision).after([Choose(tuple(w), minus(R2, R1, precision))])
