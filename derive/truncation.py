"""Rigorous bounds of a polynomial approximation's error against its closed form.

The C code replaces even functions g(y) (sin y/y, cos y, atan(y)/y, (1 − sin y/y)/y², …)
by polynomials p(X) in X = y²/scale (series.py: Taylor or near-minimax
coefficients, printed as binary literals).  `Approximation.error(lo, hi)`
bounds |p(X) − λ g(√(scale X))| for every real X in [lo, hi], in ball
arithmetic (python-flint's arb, 200 bits, outward rounded):

g = N/D (SymPy's together), D vanishing to order m at 0 and N too (g is
analytic there).  By Taylor's theorem with Lagrange's remainder, for real y
in [−Y, Y]

    N(y) = Σ_{j<M} n_j y^j + n_M(ξ) y^M,   n_j = N⁽ʲ⁾(0)/j!,  ξ ∈ [−Y, Y],

with n_M(ξ) enclosed by the Taylor coefficients of N at the ball [−Y, Y]
(arb_series), and the same for D.  So N = y^m Ñ and D = y^m D̃ with Ñ = PÑ +
y^L RÑ (L = M − m, PÑ a polynomial of degree < L, RÑ a ball), and with G the
first L Taylor terms of g,

    g − G = (Ñ − D̃ G)/D̃ = (PÑ − PD̃ G + y^L (RÑ − RD̃ G)) / D̃,

whose numerator is a polynomial with ball coefficients plus a term bounded
by |y|^L (|RÑ| + |RD̃| |G|), and whose denominator is at least
|PD̃| − |y|^L |RD̃| (> 0 on the range, or the bound is infinite).  Then
p − λ g = (p − λ G) − λ (g − G), the first a polynomial in X, bounded on
each of many short pieces by its mean-value form.
"""
from __future__ import annotations

import functools

import numpy as np
import sympy as sp


class NotExpanded(ValueError):
    """A closed form that this module cannot expand in ball arithmetic."""

PREC = 200           # bits of the ball arithmetic
TERMS = 100          # Taylor terms of g kept in y (its remainder after them is bounded)
PIECES = 1024        # pieces of the range of X
REACH = 1.25         # the range covered: [0, REACH top] (a box across a switch point reaches past it)


def _arb():
    import flint
    flint.ctx.prec = PREC
    flint.ctx.cap = 2 * TERMS + 40         # the longest series kept
    return flint


def _ball(lo: float, hi: float):
    """The ball enclosing [lo, hi] (exact binary ends)."""
    fl = _arb()
    lo_, hi_ = fl.arb(sp.Rational(lo).p) / sp.Rational(lo).q, fl.arb(sp.Rational(hi).p) / \
        sp.Rational(hi).q
    return lo_.union(hi_)


def _series(e: sp.Expr, y: sp.Symbol, at, length: int):
    """The Taylor coefficients of e(y) at y = at (a ball: enclosures over it), as an arb_series."""
    fl = _arb()
    t = fl.arb_series([at, 1], prec=length)

    def go(e):
        if e == y:
            return t
        if e.is_Rational:
            return fl.arb_series([fl.arb(e.p) / e.q], prec=length)
        if e is sp.pi:
            return fl.arb_series([fl.arb.pi()], prec=length)
        args = [go(a) for a in e.args]
        if isinstance(e, sp.Add):
            return functools.reduce(lambda a, b: a + b, args)
        if isinstance(e, sp.Mul):
            return functools.reduce(lambda a, b: a * b, args)
        if isinstance(e, sp.Pow):
            base, n = args[0], e.exp
            if n == sp.Rational(1, 2):
                return base.sqrt()
            if n == -sp.Rational(1, 2):
                return base.rsqrt()
            if n.is_Integer:
                out = fl.arb_series([1], prec=length)
                for _ in range(abs(int(n))):
                    out = out * base
                return out if n > 0 else 1 / out
        if isinstance(e, sp.cot):
            return args[0].cos() / args[0].sin()
        for kind, name in ((sp.sin, "sin"), (sp.cos, "cos"), (sp.tan, "tan"), (sp.atan, "atan"),
                           (sp.asin, "asin"), (sp.acos, "acos"), (sp.exp, "exp"),
                           (sp.log, "log")):
            if isinstance(e, kind):
                return getattr(args[0], name)()
        raise NotExpanded(f"no ball series for {e.func} in {e}")
    return go(e)


def _order(e: sp.Expr, y: sp.Symbol) -> int:
    """The order to which e vanishes at y = 0 (SymPy's series, exact)."""
    for n in range(1, 16):
        s = sp.series(e, y, 0, n).removeO()
        if s != 0:
            return min(sp.Poly(s, y).monoms())[0]
    raise NotExpanded(f"{e} vanishes to order 15 or more at 0")


@functools.lru_cache(maxsize=None)
def taylor(g: sp.Expr, y: sp.Symbol, Y: float):
    """(G, B): G the first TERMS Taylor coefficients of g at 0 (balls) and B(y)
    a function bounding |g(y) − Σ G_j y^j| for a real ball y within [−Y, Y]."""
    fl = _arb()
    num, den = sp.fraction(sp.together(g.replace(sp.cot, lambda a: sp.cos(a) / sp.sin(a))))
    m = _order(den, y)
    M = TERMS + m
    zero, wide = fl.arb(0), _ball(-Y, Y)
    coeffs = {}
    for name, e in (("N", num), ("D", den)):
        at0 = _series(e, y, zero, M).coeffs()
        rest = _series(e, y, wide, M + 1).coeffs()
        rest = rest[M] if len(rest) > M else fl.arb(0)
        poly = fl.arb_poly([at0[j] if j < len(at0) else 0 for j in range(m, M)])
        coeffs[name] = (poly, rest)
    (PN, RN), (PD, RD) = coeffs["N"], coeffs["D"]
    G = fl.arb_poly((fl.arb_series(PN, prec=TERMS) / fl.arb_series(PD, prec=TERMS)).coeffs())
    Q = PN - PD * G

    def remainder(yb):
        yL = abs(yb) ** TERMS
        top = abs(Q(yb)) + yL * (abs(RN) + abs(RD) * abs(G(yb)))
        bottom = abs(PD(yb)) - yL * abs(RD)
        if not bottom > 0:
            return fl.arb("inf")
        return top / bottom
    return G, remainder


class Approximation:
    """A polynomial of the code, Σ d_k X^k (its literals' binary values), that
    stands for λ g(y), y² = scale X, on X in [0, top] (bounded on REACH times that)."""

    def __init__(self, d: tuple, g: sp.Expr, y: sp.Symbol, scale, lam, top: float):
        self.d, self.g, self.y, self.scale, self.lam, self.top = d, g, y, scale, lam, top
        self._table = None

    def _pieces(self):
        """(ends of the pieces of [0, top], the error bound on each, as a running maximum)."""
        fl = _arb()
        end = REACH * self.top
        G, remainder = taylor(self.g, self.y, float(np.sqrt(float(self.scale) * end) * 1.01))
        lam = fl.arb(sp.Rational(self.lam).p) / sp.Rational(self.lam).q
        scale = fl.arb(sp.Rational(self.scale).p) / sp.Rational(self.scale).q
        g = G.coeffs()
        # p(X) − λ G(y): the even terms of G as a polynomial in X; the odd ones
        # (0, to the balls' radii) bounded apart
        H = fl.arb_poly([(fl.arb(sp.Rational(self.d[k]).p) / sp.Rational(self.d[k]).q
                          if k < len(self.d) else 0) - lam * g[2 * k] * scale ** k
                         if 2 * k < len(g) else 0 for k in range((len(g) + 1) // 2)])
        odd = fl.arb_poly([g[j] if j % 2 else 0 for j in range(len(g))])
        dH = H.derivative()
        ends = self.ends
        bound = np.empty(len(ends) - 1)
        for i in range(len(ends) - 1):
            xb = _ball(ends[i], ends[i + 1])
            mid = fl.arb(xb.mid())
            yb = (xb * scale).sqrt() if ends[i] > 0 else _ball(0.0, float(np.sqrt(
                float(self.scale) * ends[i + 1]) * (1 + 1e-12)))
            value = abs(H(mid)) + abs(dH(xb)) * xb.rad() + abs(lam) * (
                abs(odd(yb)) + remainder(yb))
            bound[i] = float(value.upper()) * (1 + 2.0 ** -50)
        return ends, np.maximum.accumulate(bound)

    @property
    def ends(self) -> np.ndarray:
        """The pieces: PIECES/2 even ones, and below the first, PIECES/2
        shrinking by 2^(1/8) toward 0 (where a Taylor polynomial's error is
        small)."""
        even = np.linspace(0.0, REACH * self.top, PIECES // 2 + 1)[1:]
        small = even[0] * 2.0 ** (-np.arange(PIECES // 2, 0, -1) / 8)
        return np.concatenate([[0.0], small, even])

    def error(self, hi) -> np.ndarray:
        """Per box, a bound of |p(X) − λ g| for every X in [0, hi] (inf beyond the range)."""
        if self._table is None:
            self._table = self._pieces()
        ends, bound = self._table
        i = np.clip(np.searchsorted(ends, hi, side="left") - 1, 0, len(bound) - 1)
        return np.where(hi <= ends[-1], bound[i], np.inf)
