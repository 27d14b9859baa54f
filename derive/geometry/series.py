"""Taylor branches for closed forms that are 0/0 at the origin.

sin θ/θ, (1 − cos θ)/θ², θ/sin θ … are even, analytic functions f(y) of a
small quantity y (θ, or sin θ) whose closed form cannot be evaluated at y = 0.
Near 0 they are replaced by their Taylor polynomial in x = y², derived here by
SymPy, on |y| < y*.  Nothing is typed in: the coefficients come from
`sympy.series`, the switch point y* and the number of terms from the rules
below, for the unit roundoff u of each target.

Remainder.  With N terms the remainder is Σ_{k≥N} c_k y^(2k).  If every ratio
|c_{k+1}/c_k| y² (k ≥ N, checked over the next terms; they are monotone for
these series) is at most 1/2, the remainder is at most twice its first term.
A target that is differentiated (CasADi, twice) also needs the derivatives of
the remainder small, so we ask
    2 |c_N| (2N)!/(2N−j)! y^(2N−j) ≤ u   for j = 0 … d,
d = 2 for CasADi and 0 for C.

Switch point.  y* is the smallest root of these bounds over all functions of
the branch, rounded down to two significant digits.

Number of terms.  Above y* the closed form is used; its rounding error in a
second derivative grows like u/y³ as y → 0 (the derivatives of sin y / y are
differences of terms of size 1/y³).  N is the smallest count whose switch
point keeps that error below √u:  u / y*³ ≤ √u.  (Only a differentiated
target needs this; in C, where the closed forms are accurate in value for
every y > 0, it merely keeps the branch short and rarely taken.)

A polynomial can also replace the closed form on a whole domain |y| ≤ Y
(`domain_series`), where it is cheaper than the libm calls: then N is the
smallest count that meets the remainder bound at y = Y.
"""
from __future__ import annotations

import math

from dataclasses import dataclass

import sympy as sp

from .cache import derived

MAX_TERMS = 16
TAIL_TERMS = 4           # ratios checked beyond the last kept term


@dataclass(frozen=True)
class Precision:
    """A target of the emitted code: its floating-point type (bits of
    significand) and what it finds cheap.  In C a libm sin or cos costs as
    much as some 40 multiply-adds, so the C targets replace them by
    polynomials where they can; in a CasADi graph each is one node."""
    name: str
    ctype: str
    bits: int
    suffix: str                  # appended to C function names: rbm_so3_exp_f
    polynomial_trig: bool        # prefer polynomials to sin/cos over a whole domain
    derivatives: int             # how many times the code is differentiated
    largest: float               # the largest finite value (DBL_MAX, FLT_MAX)
    min_exponent: int            # the smallest normal value is 2**min_exponent

    @property
    def tiny(self) -> sp.Rational:
        """The smallest normal value (DBL_MIN, FLT_MIN): a squared norm below
        it has lost its digits to underflow, and 1/tiny is finite."""
        return sp.Rational(1, 2 ** -self.min_exponent)

    @property
    def unit_roundoff(self) -> sp.Rational:
        return sp.Rational(1, 2 ** self.bits)

    def entry_bound(self, degree: int) -> float:
        """(largest finite / 1e4) ** (1 / degree), rounded down to a power of
        ten: entries up to it keep products of `degree` of them finite."""
        return 10.0 ** math.floor((math.log10(self.largest) - 4) / degree)


DBL_MAX, FLT_MAX = 1.7976931348623157e308, 3.4028234663852886e38
DOUBLE = Precision("double", "double", 53, "", polynomial_trig=True, derivatives=0,
                   largest=DBL_MAX, min_exponent=-1022)
FLOAT = Precision("float", "float", 24, "_f", polynomial_trig=True, derivatives=0,
                  largest=FLT_MAX, min_exponent=-126)
CASADI = Precision("casadi", "double", 53, "", polynomial_trig=False, derivatives=2,
                   largest=DBL_MAX, min_exponent=-1022)
# The reference of `rbm-derive --check`: evaluated at 50 digits (Block.evaluate),
# closed forms wherever they can be evaluated, Taylor series (to 2^-180) only
# within about 1e-7 of their 0/0 points.
REFERENCE = Precision("reference", "double", 180, "", polynomial_trig=False, derivatives=0,
                      largest=DBL_MAX, min_exponent=-1022)
PRECISIONS = (DOUBLE, FLOAT)             # the C variants
TARGETS = PRECISIONS + (CASADI,)


@dataclass(frozen=True)
class SmallSeries:
    """Even functions f_i(y) ≈ Σ_{k<N} c_ik x^k, x = y², on |y| < y_switch."""
    closed: tuple[sp.Expr, ...]
    y: sp.Symbol
    coefficients: tuple[tuple[sp.Rational, ...], ...]
    y_switch: sp.Rational

    @property
    def terms(self) -> int:
        return len(self.coefficients[0])

    @property
    def x_switch(self) -> sp.Rational:
        return self.y_switch ** 2

    def label(self, x_name: str) -> str:
        """Branch label for the C comment: the condition and the term count."""
        return f"{x_name} < {float(self.x_switch):.6g}: Taylor series, {self.terms} terms"

    def polynomial(self, i: int, x: sp.Expr, scale=sp.Integer(1)) -> sp.Expr:
        """Horner form of the i-th truncated series, in y² = scale·x; the
        scale goes into the coefficients, c_k scaleᵏ (exact for a power of 2).
        Recorded in APPROXIMATIONS, for the error bounds (bounds.py)."""
        p = sp.Integer(0)
        for k, c in reversed(list(enumerate(self.coefficients[i]))):
            p = c * scale**k + x * p if p != 0 else c * scale**k
        key = tuple(c * scale**k for k, c in enumerate(self.coefficients[i]))
        top = max(self.x_switch / scale, APPROXIMATIONS.get(key, (0, 0, 0, 0))[3])
        APPROXIMATIONS[key] = (self.closed[i], self.y, scale, top)
        return p


# The polynomials made (SmallSeries.polynomial), by their coefficients in x:
# (the closed form g(y) they stand for, y, the scale of y² = scale·x, the
# largest x any of them is meant for).
APPROXIMATIONS: dict[tuple, tuple] = {}


@derived
def _even_coefficients(f: sp.Expr, y: sp.Symbol, count: int) -> tuple[sp.Rational, ...]:
    """c_0 … c_{count-1} with f(y) = Σ c_k y^(2k); the odd terms must vanish."""
    poly = sp.Poly(_maclaurin(f, y, 2 * count), y)
    for (power,), coeff in poly.terms():
        if power % 2:
            raise ValueError(f"{f} is not even in {y}: term {coeff}*{y}**{power}")
    return tuple(sp.Rational(poly.coeff_monomial(y ** (2 * k))) for k in range(count))


def _maclaurin(f: sp.Expr, y: sp.Symbol, order: int) -> sp.Expr:
    """The Maclaurin polynomial of f below y^order.  For f = g(y)/y^k (the
    closed forms of the Jacobians' coefficients) the series of g in SymPy's
    ring arithmetic (ring_series), shifted: ten times faster than sp.series,
    which does the rest."""
    from sympy.polys.ring_series import rs_series
    num, den = sp.fraction(sp.together(f))
    k = sp.degree(den, y) if den.is_polynomial(y) and den.free_symbols == {y} else None
    if k is not None and den == y**k:
        try:
            s = sp.expand(rs_series(num, y, order + k).as_expr() / den)
        except (ValueError, TypeError, KeyError, NotImplementedError):   # not in ring_series
            pass
        else:
            if all(p.as_base_exp()[0] != y or p.as_base_exp()[1] >= 0
                   for p in s.atoms(sp.Pow)):
                return sum(s.coeff(y, j) * y**j for j in range(order))
    return sp.series(f, y, 0, order).removeO()


def round_to_digits(value: sp.Expr, up: bool, digits: int = 2) -> sp.Rational:
    """The nearest decimal of `digits` significant digits above (or below) value."""
    v = sp.N(value, 30)
    e = int(sp.floor(sp.log(v, 10))) - digits + 1
    step = sp.ceiling if up else sp.floor
    return sp.Rational(int(step(v / sp.Float(10, 30) ** e)), 1) * sp.Rational(10) ** e


def _coefficients(closed, y):
    return [_even_coefficients(f, y, MAX_TERMS + TAIL_TERMS + 1) for f in closed]


def _bound(c, N: int, y, j: int):
    """2 |c_N| (2N)!/(2N−j)! y^(2N−j): the j-th derivative of twice the first omitted term."""
    return 2 * abs(c[N]) * sp.ff(2 * N, j) * y ** (2 * N - j)


def _tail_ok(c, N: int, y) -> bool:
    """|c_{k+1}/c_k| y² ≤ 1/2 beyond the last kept term."""
    return all(abs(c[k + 1] / c[k]) * y**2 <= sp.Rational(1, 2)
               for k in range(N, N + TAIL_TERMS) if c[k] != 0 and c[k + 1] != 0)


def domain_series(closed: tuple[sp.Expr, ...], y: sp.Symbol, y_max: sp.Rational,
                  precision: Precision) -> SmallSeries:
    """Taylor polynomials that meet the remainder bound on all of |y| ≤ y_max."""
    u = precision.unit_roundoff
    coeffs = _coefficients(closed, y)
    for N in range(2, MAX_TERMS + 1):
        if all(c[N] != 0 and _tail_ok(c, N, y_max) and
               all(_bound(c, N, y_max, j) <= u for j in range(precision.derivatives + 1))
               for c in coeffs):
            return SmallSeries(tuple(closed), y, tuple(c[:N] for c in coeffs), y_max)
    raise ValueError(f"no Taylor polynomial of at most {MAX_TERMS} terms for {closed} "
                     f"on |{y}| <= {y_max} in {precision.name}")


def _switch_point(cN: sp.Rational, N: int, u: sp.Rational, derivatives: int) -> sp.Expr:
    """Smallest y with 2|c_N| (2N)!/(2N−j)! y^(2N−j) = u, j = 0 … derivatives."""
    roots = [(u / (2 * abs(cN) * sp.ff(2 * N, j))) ** sp.Rational(1, 2 * N - j)
             for j in range(derivatives + 1)]
    return min(roots, key=lambda r: sp.N(r, 30))


def taylor_branch(closed: tuple[sp.Expr, ...], y: sp.Symbol, terms: int,
                  precision: Precision) -> SmallSeries:
    """Taylor polynomials of `terms` terms for the closed forms (even in y),
    below the switch where twice the first omitted term is u: the cheap
    first branch of C code near 0."""
    u = precision.unit_roundoff
    coeffs = _coefficients(closed, y)
    y_star = min((_switch_point(c[terms], terms, u, 0) for c in coeffs),
                 key=lambda r: sp.N(r, 30))
    y_switch = round_to_digits(y_star, up=False)
    if not all(_tail_ok(c, terms, y_switch) for c in coeffs):
        raise ValueError(f"series of {closed} shrinks too slowly at y = {y_switch}")
    return SmallSeries(tuple(closed), y, tuple(c[:terms] for c in coeffs), y_switch)


def small_series(closed: tuple[sp.Expr, ...], y: sp.Symbol, precision: Precision) -> SmallSeries:
    """The Taylor branch for the closed forms `closed` (even in y), per the rules above."""
    u = precision.unit_roundoff
    coeffs = _coefficients(closed, y)
    for N in range(2, MAX_TERMS + 1):   # N = 1 leaves a constant second derivative
        if any(c[N] == 0 for c in coeffs):
            continue
        y_star = min((_switch_point(c[N], N, u, precision.derivatives) for c in coeffs),
                     key=lambda r: sp.N(r, 30))
        if sp.N(u / y_star ** 3, 30) <= sp.N(sp.sqrt(u), 30):
            y_switch = round_to_digits(y_star, up=False)
            if not all(_tail_ok(c, N, y_switch) for c in coeffs):
                raise ValueError(f"series of {closed} shrinks too slowly at y = {y_switch}")
            return SmallSeries(tuple(closed), y, tuple(c[:N] for c in coeffs), y_switch)
    raise ValueError(f"no Taylor branch of at most {MAX_TERMS} terms for {closed} "
                     f"in {precision.name}")


def minimax_even(closed, y: sp.Symbol, y_max: sp.Rational, precision: Precision) -> SmallSeries:
    """Polynomials in x = y² for the even functions `closed` (one or a tuple)
    on |y| ≤ y_max, each within u/8 of its function there: Chebyshev
    interpolation in x on [0, y_max²] (mpmath.chebyfit, near-minimax) of
    (f − f(0))/x, so that the constant term is f(0) exactly; the fewest
    terms that reach the bound.  Cheaper than Taylor polynomials,
    whose error is all at y_max; for C only (the derivatives are not bounded)."""
    import mpmath
    closed = closed if isinstance(closed, tuple) else (closed,)
    coefficients = []
    with mpmath.workdps(40):
        X = mpmath.mpf(y_max.p) / y_max.q
        bound = mpmath.mpf(precision.unit_roundoff.p) / precision.unit_roundoff.q / 8
        for f in closed:
            c0, c1 = _even_coefficients(f, y, 2)
            fn = sp.lambdify(y, f, "mpmath")

            def g(x, fn=fn, c0=c0, c1=c1):    # (f − f(0))/x: the constant term stays exact
                if x == 0:
                    return mpmath.mpf(c1.p) / c1.q
                return (fn(mpmath.sqrt(x)) - mpmath.mpf(c0.p) / c0.q) / x
            for N in range(2, MAX_TERMS + 1):
                cs, err = mpmath.chebyfit(g, [0, X**2], N - 1, error=True)
                if err * X**2 <= bound:
                    coefficients.append((c0,) + tuple(sp.Rational(sp.Float(c, 40))
                                                      for c in reversed(cs)))
                    break
            else:
                raise ValueError(f"no polynomial of at most {MAX_TERMS} terms for {f} on "
                                 f"|{y}| <= {y_max} in {precision.name}")
    return SmallSeries(closed, y, tuple(coefficients), y_max)
