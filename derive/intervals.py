"""Interval arithmetic over many boxes at once, for the rounding-error
analysis (bounds.py).

An `I` holds one interval per box, [lo, hi], as two float64 arrays.  Every
result is rounded outward by one or two ulps (numpy's + − × / and sqrt are
correctly rounded, so the true result is inside); sin, cos, atan and atan2
by four ulps plus the smallest subnormal, beyond the error of any libm
numpy uses.  So every enclosure is rigorous.  A `D` adds what plain intervals lose, the
dependencies: the value at the box's centre and the gradient in the box's
parameters, from which the centred form c + g (p − centre) encloses the
value too, and the intersection of both is kept.
"""
from __future__ import annotations

import numpy as np

INF = np.inf
TINY = np.nextafter(0.0, 1.0)
PI_HI = np.nextafter(np.pi, 4)                 # above pi


_EPS = 2.0 ** -52
MAX = np.finfo(float).max


def _outward(x, floor):
    """x + |x| 2^-52 + floor: at least one ulp above x (a quarter of numpy's
    nextafter's time); -inf (an end that overflowed) goes to -MAX.  Callers
    ignore numpy's floating-point warnings (bounds.evaluate)."""
    return np.maximum(np.fmax(x, x + (np.abs(x) * _EPS + floor)), -MAX)


def up(x):
    """A float above x (the smallest subnormal above 0)."""
    return _outward(x, TINY)


def down(x):
    return -up(-np.asarray(x, float))


def _above(x):
    """As up, but 0 stays 0: for the ends of a sum or product of floats,
    which is 0 only where it is exactly 0 (a factor is 0; a product that
    underflows to 0 is left aside, as the analysis's values, far from
    1e-300, allow)."""
    return _outward(x, np.minimum(np.abs(x), TINY))


def _below(x):
    return -_above(-x)


def up_total(total, n: int):
    """Above the exact sum of n products of non-negative floats, `total`
    being their float sum: the products and additions err by 2n u relative
    at most, n subnormals cover underflow; exactly 0 where `total` is."""
    return np.where(total == 0, 0.0, up(total * (1 + (n + 2) * _EPS) + n * TINY))


def _widen(lo, hi, ulps: int):
    for _ in range(ulps):
        lo, hi = down(lo), up(hi)
    return lo - TINY, hi + TINY


class I:
    """[lo, hi] per box."""
    __slots__ = ("lo", "hi")

    def __init__(self, lo, hi):
        self.lo, self.hi = np.asarray(lo, float), np.asarray(hi, float)

    @staticmethod
    def point(v, n: int) -> "I":
        v = np.broadcast_to(np.asarray(v, float), (n,))
        return I(v, v)

    def __add__(self, o: "I") -> "I":
        return I(_below(self.lo + o.lo), _above(self.hi + o.hi))

    def __neg__(self) -> "I":
        return I(-self.hi, -self.lo)

    def __sub__(self, o: "I") -> "I":
        return self + (-o)

    def __mul__(self, o: "I") -> "I":
        """The corners' products, one ulp out (0 × inf is 0: the factor 0 is exact)."""
        ends = [(a, b) for a in (self.lo, self.hi) for b in (o.lo, o.hi)]
        p = [a * b for a, b in ends]
        if any(np.isnan(x).any() for x in p):
            p = [np.where((a == 0) | (b == 0), 0.0, x) for (a, b), x in zip(ends, p)]
        lo = np.minimum(np.minimum(p[0], p[1]), np.minimum(p[2], p[3]))
        hi = np.maximum(np.maximum(p[0], p[1]), np.maximum(p[2], p[3]))
        return I(_below(lo), _above(hi))

    def holds_zero(self) -> np.ndarray:
        return (self.lo <= 0) & (self.hi >= 0)

    def __truediv__(self, o: "I") -> "I":
        """Boxes where o holds 0 get (-inf, inf): callers check holds_zero."""
        with np.errstate(divide="ignore", invalid="ignore"):
            q = np.stack([self.lo / o.lo, self.lo / o.hi, self.hi / o.lo, self.hi / o.hi])
        zero = o.holds_zero()
        return I(np.where(zero, -INF, down(q.min(0))), np.where(zero, INF, up(q.max(0))))

    def mag(self) -> np.ndarray:
        """max |x| (rounded up)."""
        return np.maximum(np.abs(self.lo), np.abs(self.hi))

    def low(self) -> np.ndarray:
        """min |x|: 0 where the interval holds 0."""
        return np.where(self.holds_zero(), 0.0, np.minimum(np.abs(self.lo), np.abs(self.hi)))

    def nonneg(self) -> "I":
        return I(np.maximum(self.lo, 0.0), np.maximum(self.hi, 0.0))

    def sqrt(self) -> "I":
        s = self.nonneg()
        return I(down(np.sqrt(s.lo)), up(np.sqrt(s.hi)))

    def widen(self, r) -> "I":
        """Plus [-r, r] (r >= 0)."""
        return I(np.where(r == 0, self.lo, down(self.lo - r)),
                 np.where(r == 0, self.hi, up(self.hi + r)))

    def intersect(self, o: "I") -> "I":
        lo, hi = np.maximum(self.lo, o.lo), np.minimum(self.hi, o.hi)
        bad = lo > hi                                # only through NaN: keep the first
        return I(np.where(bad, self.lo, lo), np.where(bad, self.hi, hi))

    def union(self, o: "I") -> "I":
        return I(np.minimum(self.lo, o.lo), np.maximum(self.hi, o.hi))

    def abs(self) -> "I":
        return I(self.low(), self.mag())

    def sin(self) -> "I":
        return self._periodic(np.sin, np.pi / 2)

    def cos(self) -> "I":
        return self._periodic(np.cos, 0.0)

    def _periodic(self, f, peak: float) -> "I":
        """f = sin or cos: the endpoints' values, and ±1 where the interval
        holds a maximum (peak + 2kπ) or a minimum (peak + π + 2kπ)."""
        a, b = self.lo, self.hi
        fa, fb = f(a), f(b)
        lo, hi = _widen(np.minimum(fa, fb), np.maximum(fa, fb), 4)
        two_pi = 2 * np.pi
        for extreme, value in ((peak, 1.0), (peak + np.pi, -1.0)):
            # is there k with a <= extreme + 2 k pi <= b (with a margin: rigorous)
            k = np.ceil((a - extreme) / two_pi - 1e-9)
            holds = (extreme + k * two_pi <= b + 1e-9 * (1 + np.abs(b))) | (b - a >= two_pi)
            if value > 0:
                hi = np.where(holds, 1.0, hi)
            else:
                lo = np.where(holds, -1.0, lo)
        return I(np.maximum(lo, -1.0), np.minimum(hi, 1.0))

    def atan(self) -> "I":
        """Increasing: the ends' values, four ulps out."""
        return I(*_widen(np.arctan(self.lo), np.arctan(self.hi), 4))

    @staticmethod
    def atan2(y: "I", x: "I") -> "I":
        """The angles of the box y × x: at its corners where the box misses
        the origin and the cut along the negative x axis; [−π, π] elsewhere."""
        corners = np.stack([np.arctan2(yy, xx) for yy in (y.lo, y.hi) for xx in (x.lo, x.hi)])
        lo, hi = _widen(corners.min(0), corners.max(0), 4)
        cut = (x.lo <= 0) & y.holds_zero()
        return I(np.where(cut, -PI_HI, lo), np.where(cut, PI_HI, hi))


class D:
    """A quantity over the boxes: `x` encloses its values in each box, `c` its
    value at the box's centre, `g` (one I per parameter, or None: not known)
    its gradient over the box.  `h` is the boxes' half-widths, (P, N)."""
    __slots__ = ("x", "c", "g", "h")

    def __init__(self, x: I, c: I, g, h):
        if g is not None:                    # the centred form: c + [-1, 1] Σ |g_i| h_i
            spread = up_total(sum(gi.mag() * hi for gi, hi in zip(g, h)), len(h))
            x = x.intersect(I(down(c.lo - spread), up(c.hi + spread)))
        self.x, self.c, self.g, self.h = x, c, g, h

    def const(self, v) -> "D":
        """A constant over the same boxes."""
        n = self.x.lo.shape[0]
        p = I.point(v, n)
        return D(p, p, [I.point(0.0, n) for _ in self.h], self.h)

    def _of(self, o) -> "D":
        return o if isinstance(o, D) else self.const(o)

    def _grad(self, o: "D", f):
        return None if self.g is None or o.g is None else [f(a, b) for a, b in zip(self.g, o.g)]

    def __add__(self, o) -> "D":
        o = self._of(o)
        return D(self.x + o.x, self.c + o.c, self._grad(o, lambda a, b: a + b), self.h)

    __radd__ = __add__

    def __neg__(self) -> "D":
        return D(-self.x, -self.c, None if self.g is None else [-a for a in self.g], self.h)

    def __sub__(self, o) -> "D":
        return self + (-self._of(o))

    def __rsub__(self, o) -> "D":
        return self._of(o) + (-self)

    def __mul__(self, o) -> "D":
        o = self._of(o)
        return D(self.x * o.x, self.c * o.c,
                 self._grad(o, lambda a, b: self.x * b + o.x * a), self.h)

    __rmul__ = __mul__

    def __truediv__(self, o) -> "D":
        o = self._of(o)
        q = self.x / o.x
        return D(q, self.c / o.c, self._grad(o, lambda a, b: (a - q * b) / o.x), self.h)

    def chain(self, x: I, c: I, slope: I | None) -> "D":
        """f(self): f's values x over the boxes, c at the centres, its
        derivative `slope` over the boxes (None: unbounded)."""
        g = None if self.g is None or slope is None else [slope * a for a in self.g]
        return D(x, c, g, self.h)

    def sin(self) -> "D":
        return self.chain(self.x.sin(), self.c.sin(), self.x.cos())

    def cos(self) -> "D":
        return self.chain(self.x.cos(), self.c.cos(), -self.x.sin())

    def sqrt(self) -> "D":
        x = self.x.sqrt()
        slope = None if np.any(x.lo <= 0) else I.point(0.5, len(x.lo)) / x
        return self.chain(x, self.c.sqrt(), slope)

    def abs(self) -> "D":
        x = self.x
        sign = np.where(x.lo >= 0, 1.0, np.where(x.hi <= 0, -1.0, np.nan))
        g = None
        if self.g is not None:
            g = [I(np.where(np.isnan(sign), -a.mag(), np.minimum(a.lo * sign, a.hi * sign)),
                   np.where(np.isnan(sign), a.mag(), np.maximum(a.lo * sign, a.hi * sign)))
                 for a in self.g]
        return D(x.abs(), self.c.abs(), g, self.h)

    def atan(self) -> "D":
        one = I.point(1.0, len(self.x.lo))
        return self.chain(self.x.atan(), self.c.atan(), one / (one + self.x * self.x))

    @staticmethod
    def atan2(y: "D", x: "D") -> "D":
        r2 = y.x * y.x + x.x * x.x
        g = None
        if y.g is not None and x.g is not None and not np.any(r2.lo <= 0):
            g = [(x.x * gy - y.x * gx) / r2 for gy, gx in zip(y.g, x.g)]
        return D(I.atan2(y.x, x.x), I.atan2(y.c, x.c), g, y.h)

    def widen(self, r) -> "D":
        """Plus an independent error of at most r per box (an input's rounding)."""
        return D(self.x.widen(r), self.c.widen(r), self.g, self.h)

    def pick(self, o: "D", larger: bool) -> "D":
        """max (or min) of the two: its gradient is one of theirs."""
        f = np.maximum if larger else np.minimum
        x = I(f(self.x.lo, o.x.lo), f(self.x.hi, o.x.hi))
        c = I(f(self.c.lo, o.c.lo), f(self.c.hi, o.c.hi))
        return D(x, c, self._grad(o, lambda a, b: a.union(b)), self.h)

    def where(self, mask, o: "D") -> "D":
        """self in the boxes of mask, o in the others."""
        def sel(a: I, b: I) -> I:
            return I(np.where(mask, a.lo, b.lo), np.where(mask, a.hi, b.hi))
        return D(sel(self.x, o.x), sel(self.c, o.c), self._grad(o, sel), self.h)

    def join(self, o: "D") -> "D":
        """Either one (a value from one of two branches that may both be taken)."""
        return D(self.x.union(o.x), self.c.union(o.c),
                 self._grad(o, lambda a, b: a.union(b)), self.h)


def upm(a, b):
    """a b rounded up, a, b >= 0; exactly 0 where a factor is 0."""
    return np.where((a == 0) | (b == 0), 0.0, up(a * b))


def up_sum(*terms):
    """A sum of non-negative terms, rounded up (a margin of 2^-50 relative
    covers the roundings of up to 64 additions); exactly 0 where all are 0."""
    total = sum(terms)
    return np.where(total == 0, 0.0, up(total * (1 + 2.0 ** -50)))


def parameters(lo: np.ndarray, hi: np.ndarray) -> list[D]:
    """The boxes' parameters (lo, hi: (N, P)) as D's: parameter k has
    gradient e_k; the centre is the float midpoint, and h the larger
    distance from it to an end, rounded up."""
    n, p = lo.shape
    mid = (lo + hi) / 2
    h = [up(np.maximum(mid[:, k] - lo[:, k], hi[:, k] - mid[:, k])) for k in range(p)]
    out = []
    for k in range(p):
        g = [I.point(float(i == k), n) for i in range(p)]
        out.append(D(I(lo[:, k], hi[:, k]), I(mid[:, k], mid[:, k]), g, h))
    return out
