"""Proved rounding-error bounds of the emitted C.

The analysis reads a function's emitted body as an operation tree
(codegen/program.py: the C the compiler sees, in its order of evaluation)
and runs it in interval arithmetic (intervals.py) over boxes of inputs:
each value is a pair (X, E), X an enclosure of its exact real value, E an
upper bound of |computed − exact|.  For an operation z = f(x, y) computed as
ẑ = fl(f(x̂, ŷ)), with x̂ ∈ X + [−Ex, Ex] (the enlarged enclosure Xc):

    |ẑ − z| ≤ |f(x̂, ŷ) − f(x, y)| + |fl(w) − w|,  w = f(x̂, ŷ),

the first term carried as a linear form in the earlier rounding errors
(their coefficients enclosed over the box, so that correlated errors cancel
as in the code) plus a rigorous second-order remainder; the second, for the
correctly rounded + − × / and sqrt (IEEE 754, round to nearest, no
contraction: the documented builds), at most u 2^(ceil(log2 M) − 1) for a
result of magnitude at most M, k ulps for a libm function within k ulps
(LIBM), plus η, half the smallest subnormal, for an underflow.  Every step
is an enclosure, so E bounds the error for every input in the box.  The domain is cut into boxes, and the boxes with
the largest bounds are split again (branch and bound), thousands at a time,
until the largest bound stops falling.

A value whose exact value the domain knows is narrowed to it: |q|² of a unit
quaternion to 1 (to rounding), |w|² of a rotation vector to the square of
the box's length (facts).  A branch is followed in the boxes where its
condition, on the computed values, may hold, and there a variable compared
with a literal is narrowed to its side (to within its error, for the exact
value).  Where two branches may
be taken (a switch point inside the box), the error is the larger of theirs;
after a chain whose branches are different formulas (not a polynomial and
the closed form it stands for), the statements that follow run in each
branch, merged at the end.  A sign choice left open
(copysign near 0) is bounded up to that sign; a max or min whose side is not
decided takes the larger of the two errors.

"Exact" is the declaration's math on the same floating-point input, on the
way through its branches that the code takes: each way through the code is
matched with the math's by the branches' labels and compared symbolically,
the code's tree (its literals at their binary values) against the math, and
must agree (a literal that is a constant's rounding, π, or a short decimal,
0.04, stands for it, its distance from it one more error).  Where the
branches of a branched function are different formulas (so3_log near π and
below it, rot_to_quat's four), they agree on the manifold; for an input off
it (a matrix orthogonal only to rounding: the domain holds such inputs) the
exact value is that of the formula the code takes.  (Where they are a
polynomial and the closed form it stands for, they are one function.)

A polynomial that the derivation made for a closed form g (series.py records
them) is bounded against g rigorously (truncation.py: a Lagrange remainder in
ball arithmetic, and the polynomial's difference from g's Taylor series on
short pieces of its range): its exact value is g's, and |p - g| at the exact
argument is one more error.

Where an operation cannot be bounded in a box (a division by an enclosure of
0), that box's bound is infinite and it is split; what is left unbounded at
the end is reported (Unproved).
"""
from __future__ import annotations

import functools
import hashlib
import json
import math
import re
import textwrap
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import sympy as sp

from .codegen.program import Node, Stmt
from .geometry.functions import copysign
from .intervals import MAX, PI_HI, D, I, down, parameters, up, up_sum, up_total, upm
from .truncation import Approximation, NotExpanded

UNIT = {"double": 2.0 ** -53, "float": 2.0 ** -24}           # unit roundoff u
ETA = {"double": 2.0 ** -1075, "float": 2.0 ** -150}         # half the smallest subnormal
# libm accuracy in ulps, the largest of glibc's documented maxima (x86_64, aarch64)
# and newlib's; sqrt is correctly rounded (IEEE 754)
LIBM = {"sin": 1, "cos": 1, "atan": 2, "atan2": 2}
LIBM_TEXT = ("sqrt correctly rounded; sin and cos within 1 ulp, atan and atan2 within 2 ulps "
             "(glibc's documented maxima)")


SIGN_OPEN = "a sign left open"          # a reason that is not a failure: see Analysis.signs
TURN_OPEN = "an angle left open by 2 pi"  # nor this: see Analysis.turns
NOTES = {SIGN_OPEN: "up to the sign of the result where it is a choice (q or -q, w or -w, "
                    "at a rotation by pi)",
         TURN_OPEN: "angles modulo 2 pi (at +-pi either may be returned)"}


class Unproved(Exception):
    """The analysis cannot bound the function on its domain."""


class Value:
    """A value over the boxes: exact x; computed x + Σ_k L[k] ε_k + ρ, where ε_k
    is the rounding error of operation k (|ε_k| <= size[k], per box), the
    coefficient L[k] an enclosure over the box, and |ρ| <= r (what is of
    second order in the ε's, and underflow)."""
    __slots__ = ("x", "L", "r", "size", "hat", "_e")

    def __init__(self, x: D, L: dict, r, size: dict, hat: I | None = None):
        self.x, self.L, self.r, self.size = x, L, r, size
        self.hat = hat          # where known: encloses the computed value itself
        self._e = None

    @property
    def linear(self) -> np.ndarray:
        """Bound of |Σ L[k] ε_k|: the products and their sum in floats,
        rounded up past their roundings (up_total); 0 where every term is."""
        if not self.L:
            return np.zeros_like(self.r)
        lo = np.stack([c.lo for c in self.L.values()])
        hi = np.stack([c.hi for c in self.L.values()])
        size = np.stack([self.size[k] for k in self.L])
        mag = np.maximum(np.abs(lo), np.abs(hi))
        return up_total(np.where(mag == 0, 0.0, mag * size).sum(0), len(self.L))

    @property
    def e(self) -> np.ndarray:
        """Bound of |computed - exact|."""
        if self._e is None:
            self._e = up_sum(self.linear, self.r)
        return self._e

    @property
    def wide(self) -> D:
        """Encloses the computed value: the exact one's enclosure widened by
        the error, and, where known, within `hat`."""
        w = self.x.widen(self.e)
        return w if self.hat is None else D(w.x.intersect(self.hat), w.c, w.g, w.h)

    def scaled(self, factor: I, x: D, r) -> "Value":
        """The linear part times `factor`, with exact value x and remainder r."""
        return Value(x, {k: c * factor for k, c in self.L.items()}, r, self.size)

    def where(self, mask, o: "Value") -> "Value":
        zero = I.point(0.0, len(mask))
        keys = set(self.L) | set(o.L)
        L = {k: _select(mask, self.L.get(k, zero), o.L.get(k, zero)) for k in keys}
        return Value(self.x.where(mask, o.x), L, np.where(mask, self.r, o.r), self.size)

    def loose(self, x: D, r) -> "Value":
        """x with no linear part, its whole error bound r."""
        return Value(x, {}, r, self.size)


def _select(mask, a: I, b: I) -> I:
    return I(np.where(mask, a.lo, b.lo), np.where(mask, a.hi, b.hi))


def _combine(p: Value, q: Value, sign: float) -> dict:
    L = dict(p.L)
    for k, c in q.L.items():
        c = c if sign > 0 else -c
        L[k] = L[k] + c if k in L else c
    return L


def _zero(node: Node) -> bool:
    return node.op == "num" and node.value == 0


def _power_of_two(node: Node) -> bool:
    """2 x, 0.5 x: exact but for underflow."""
    return node.op == "num" and node.value > 0 and math.frexp(node.value)[0] == 0.5


def _bare(n: Node) -> str:
    return str(Node(n.op, n.args, n.text))


def _div(a, b):
    """a / b rounded up, a >= 0, b >= 0 (inf where b is 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        q = up(a / np.where(b > 0, b, 1.0) * (1 + 2.0 ** -50))
        return np.where(a == 0, 0.0, np.where(b > 0, q, np.inf))


class Analysis:
    """One run of a program over N boxes; `bad` marks the boxes where some
    operation could not be bounded (with the reasons)."""

    def __init__(self, precision: str, template: D):
        self.u, self.eta = UNIT[precision], ETA[precision]
        self.single = precision == "float"
        self.template = template
        n = len(template.x.lo)
        self.none = np.zeros(n)
        self.bad = np.zeros(n, bool)
        self.reasons: list[str] = []
        self.size: dict = {}                 # operation number -> its |δ| bound
        self.facts: dict = {}                # let name -> (lo, hi) its exact value is in,
                                             # or ("square", k): parameter k's square
        self.params: list = []               # the boxes' parameters (D)
        self.signs = False                   # a sign choice (copysign) left open somewhere
        self.turns = False                   # an atan2 that may return π for -π, or -π for π
        self.approx: dict = {}               # id(node) -> (Approximation, variable, squared)
        self.series = frozenset()            # chains of one function (approximating)
        self.literal = False                 # inside a polynomial: literals as written
        self.smear = np.zeros((n, len(template.h)))   # where to cut a box (touch)

    def fail(self, mask, why: str, live):
        hit = mask & live
        if hit.any():
            self.bad |= hit
            self.reasons.append(why)

    def touch(self, x: D, mask):
        """x comes near a singular point (a division by, or a square root
        of, an enclosure of 0) in the boxes of mask: note how far each
        parameter moves it across the box, |∂x/∂p_i| h_i (its smear), so that
        a box left unbounded is cut where that matters (bound)."""
        if x.g is None or not mask.any():
            return
        with np.errstate(invalid="ignore"):
            s = np.nan_to_num(np.stack([g.mag() * h for g, h in zip(x.g, x.h)], 1),
                              nan=0.0, posinf=MAX)
            top = s.max(1, keepdims=True)
            s = np.where(top > 0, s / np.where(top > 0, top, 1.0), 0.0)
        self.smear = np.where(mask[:, None], np.maximum(self.smear, s), self.smear)

    def exact(self, x: D) -> Value:
        return Value(x, {}, self.none, self.size, x.x)

    def rounded(self, v: Value, ulps: float | None = None, pre: D | None = None) -> Value:
        """v (the operation on the computed arguments) rounded: correctly, or
        by a libm function within `ulps`.  A result of magnitude at most M
        lies in a binade [2^e, 2^(e+1)) with 2^e < M (or is M, a power of
        two, exactly), where rounding to nearest errs by at most 2^e u: a new
        error ε_k, |ε_k| <= u 2^(ceil(log2 M) - 1), with coefficient 1 (k ulps
        of a libm result: k 2u 2^floor(log2 M)), and η for underflow."""
        k = len(self.size)
        w = v.wide.x if pre is None else v.wide.x.intersect(pre.x)   # what is rounded
        M = w.mag()
        m, x = np.frexp(M)                       # M = m 2^x, m in [0.5, 1): exact
        if ulps is None:                         # 2^(ceil(log2 M) - 1)
            scale = np.ldexp(1.0, np.where(m == 0.5, x - 2, x - 1))
            self.size[k] = np.where(M > 0, self.u * scale, 0.0)
        else:                                    # 2^floor(log2 M)
            self.size[k] = np.where(M > 0, 2 * ulps * self.u * np.ldexp(1.0, x - 1), 0.0)
        self.size[k] = np.where(np.isfinite(M), self.size[k], np.inf)
        L = dict(v.L)
        L[k] = I.point(1.0, len(M))
        # rounding is monotone: the computed value lies between the roundings
        # of the ends of what it rounds (floats already, in double)
        hat = I(w.lo, w.hi) if not self.single else \
            I(w.lo.astype(np.float32).astype(float), w.hi.astype(np.float32).astype(float))
        return Value(v.x, L, up_sum(v.r, self.eta), self.size, hat)

    def node(self, n: Node, env: dict, live) -> Value:
        if id(n) in self.approx:
            return self.approximation(n, env, live)
        return self._node(n, env, live)

    def _node(self, n: Node, env: dict, live) -> Value:
        op, a = n.op, n.args
        if op == "num":
            meant = None if self.literal else _intended(n, self.single)
            if meant is None:
                return self.exact(self.template.const(n.value))
            # a literal that is a constant's rounding (pi): the constant is
            # the exact value, the literal's distance from it an error
            k = len(self.size)
            self.size[k] = np.full(len(live), _apart(meant, n.value))
            return Value(_rational(meant, self.template), {k: I.point(1.0, len(live))},
                         self.none, self.size, I.point(n.value, len(live)))
        if op == "var":
            return env[n.text]
        if op == "neg":
            v = self.node(a[0], env, live)
            return Value(-v.x, {k: -c for k, c in v.L.items()}, v.r, self.size)
        if op in ("+", "-", "*", "/"):
            return self.binary(n, self.node(a[0], env, live), self.node(a[1], env, live), live)
        if op == "call":
            return self.call(n.text[:-1] if self.single else n.text,
                             [self.node(x, env, live) for x in a], n, live)
        if op == "?:":
            return self.select(n, env, live)
        raise Unproved(f"an operation the analysis does not follow: {n}")

    def approximation(self, n: Node, env: dict, live) -> Value:
        """A polynomial that stands for λ g(y) (truncation.py): computed as
        the code does, but its exact value is g's, and |p - λ g| at the exact
        X (its variable, or the variable's square) is one more error."""
        ap, var, even = self.approx[id(n)]
        self.literal = True                           # its literals as their binary values
        try:
            v = self._node(n, env, live)
        finally:
            self.literal = False
        X = env[var].x.x
        top = upm(X.mag(), X.mag()) if even else np.maximum(X.hi, 0.0)
        k = len(self.size)
        self.size[k] = ap.error(top)
        L = dict(v.L)
        L[k] = I.point(1.0, len(live))
        return Value(v.x.widen(self.size[k]), L, v.r, self.size, v.hat)

    def binary(self, n: Node, p: Value, q: Value, live) -> Value:
        op, (left, right) = n.op, n.args
        if op in ("+", "-"):
            sign = 1.0 if op == "+" else -1.0
            v = Value(p.x + q.x if op == "+" else p.x - q.x, _combine(p, q, sign),
                      up_sum(p.r, q.r), self.size)
            if _zero(left) or _zero(right):                  # x + 0.0 is x
                return v
            return self.rounded(v, pre=p.wide + q.wide if op == "+" else p.wide - q.wide)
        if op == "*":
            # x̂ŷ - xy = x b + y a + a b, a = x̂ - x, b = ŷ - y
            L = {k: c * q.x.x for k, c in p.L.items()}
            for k, c in q.L.items():
                L[k] = L[k] + c * p.x.x if k in L else c * p.x.x
            r = up_sum(upm(q.x.x.mag(), p.r), upm(p.x.x.mag(), q.r), upm(p.e, q.e))
            v = Value(p.x * q.x, L, r, self.size)
            if _power_of_two(left) or _power_of_two(right):  # exact, but for underflow
                return Value(v.x, v.L, up_sum(v.r, self.eta), self.size)
            return self.rounded(v, pre=p.wide * q.wide)
        # x̂/ŷ - x/y = (a/y - x b/y²)(1 - b/ŷ)
        qw = q.wide
        zero = (qw.x.holds_zero() | q.x.x.holds_zero()) & live
        self.touch(q.x, zero)
        self.fail(zero, f"a division by an enclosure of 0: {n}", live)
        x = p.x / q.x
        inv = I.point(1.0, len(live)) / q.x.x
        L = {k: c * inv for k, c in p.L.items()}
        slope = -(x.x * inv)
        for k, c in q.L.items():
            L[k] = L[k] + c * slope if k in L else c * slope
        ylow, wlow = q.x.x.low(), qw.x.low()
        first = up_sum(_div(p.e, ylow), _div(upm(x.x.mag(), q.e), ylow))
        r = up_sum(_div(p.r, ylow), _div(upm(x.x.mag(), q.r), ylow), upm(first, _div(q.e, wlow)))
        v = Value(x, L, r, self.size)
        if _power_of_two(right):
            return Value(v.x, v.L, up_sum(v.r, self.eta), self.size)
        return self.rounded(v, pre=p.wide / qw)

    def call(self, name: str, args: list[Value], n: Node, live) -> Value:
        v = args[0]
        if name == "sqrt":
            x = v.x.sqrt()
            root_low = x.x.low()
            self.touch(v.x, (v.wide.x.lo <= 0) & live)
            if np.all(root_low[live] > 0) if live.any() else True:
                # sqrt(x̂) - sqrt(x) = a/(2 sqrt x) - a²/(2 sqrt x (sqrt x̂ + sqrt x)²)
                half = I.point(0.5, len(live)) / x.x
                wide_low = v.wide.sqrt().x.low()
                r = up_sum(_div(v.r, up(2 * root_low) * (1 - 2.0 ** -50)),
                           _div(upm(v.e, v.e), 2 * root_low * (wide_low + root_low) ** 2
                                * (1 - 2.0 ** -49)))
                return self.rounded(v.scaled(half, x, r), pre=v.wide.sqrt())
            with np.errstate(divide="ignore", invalid="ignore"):   # near 0: |Δ| <= sqrt|a|
                low = v.wide.sqrt().x.low() + root_low
                r = np.minimum(up(np.sqrt(v.e)), _div(v.e, low))
            return self.rounded(v.loose(x, r), pre=v.wide.sqrt())
        if name in ("sin", "cos"):
            # f(x̂) - f(x) = f'(x) a + f''(ξ) a²/2, |f''| <= 1
            slope = v.x.x.cos() if name == "sin" else -v.x.x.sin()
            x = v.x.sin() if name == "sin" else v.x.cos()
            r = up_sum(upm(slope.mag(), v.r), upm(v.e, 0.5 * v.e))
            pre = v.wide.sin() if name == "sin" else v.wide.cos()
            return self.rounded(v.scaled(slope, x, r), LIBM[name], pre)
        if name == "atan":
            # atan(x̂) - atan(x) = a/(1 + x²) + f''(ξ) a²/2, |f''| <= 3√3/8 < 1
            one = I.point(1.0, len(live))
            slope = one / (one + v.x.x * v.x.x)
            r = up_sum(upm(slope.mag(), v.r), upm(v.e, 0.5 * v.e))
            return self.rounded(v.scaled(slope, v.x.atan(), r), LIBM[name], v.wide.atan())
        if name == "atan2":
            y, x = args
            yw, xw = y.wide, x.wide
            r2 = y.x.x * y.x.x + x.x.x * x.x.x
            r2w = yw.x.low() ** 2 + xw.x.low() ** 2
            origin = ((r2w <= 0) | (r2.lo <= 0)) & live
            self.touch(y.x, origin)
            self.touch(x.x, origin)
            self.fail(origin, f"atan2 of an enclosure of (0, 0): {n}", live)
            # across its cut (y = 0, x < 0) atan2 jumps by 2π: where y's sign
            # (or a zero's sign) is open there, the bound is of the angle modulo
            # 2π, which holds for an output (every atan2 of the catalogue is
            # one), not for a value computed further
            if ((xw.x.lo < 0) & (yw.x.lo <= 0) & (yw.x.hi >= 0) & live).any():
                self.turns = True
            # dθ = (x dy - y dx) / (x² + y²); the second derivatives are at most 1/(x² + y²)
            fy, fx = x.x.x / r2, -(y.x.x / r2)
            L = {k: c * fy for k, c in y.L.items()}
            for k, c in x.L.items():
                L[k] = L[k] + c * fx if k in L else c * fx
            low = np.minimum(r2.lo, r2w) * (1 - 2.0 ** -50)
            r = up_sum(upm(fy.mag(), y.r), upm(fx.mag(), x.r), _div(upm(y.e + x.e, y.e + x.e), low))
            return self.rounded(Value(D.atan2(y.x, x.x), L, r, self.size), LIBM[name],
                                D.atan2(yw, xw))
        if name == "copysign":
            # |a| with b's sign: where b's sign is not certain, either sign
            a_, b_ = args
            bw = b_.wide.x
            sign = np.where(bw.lo > 0, 1.0, np.where(bw.hi < 0, -1.0, 0.0))
            aw = a_.wide.x
            asign = np.where(aw.lo >= 0, 1.0, np.where(aw.hi <= 0, -1.0, 0.0))
            fixed = (sign != 0) & (asign != 0)
            x = a_.x.abs()
            x = D(I(np.where(sign < 0, -x.x.hi, x.x.lo), np.where(sign < 0, -x.x.lo, x.x.hi)),
                  I(np.where(sign < 0, -x.c.hi, x.c.lo), np.where(sign < 0, -x.c.lo, x.c.hi)),
                  None, x.h)
            x = D(I(np.where(sign == 0, -a_.x.x.mag(), x.x.lo),
                    np.where(sign == 0, a_.x.x.mag(), x.x.hi)), x.c, None, x.h)
            # where b's sign is not decided, either sign: the result is bounded
            # up to that sign (a rotation by π: q or -q), with the same sign
            # taken for the exact value
            if (~fixed & live).any():
                self.signs = True
            s_ = sign * asign
            lo_, hi_ = np.where(fixed, s_, -1.0), np.where(fixed, s_, 1.0)
            return a_.scaled(I(lo_, hi_), x, a_.r)
        if name == "fabs":
            w = v.wide.x
            sign = np.where(w.lo > 0, 1.0, np.where(w.hi < 0, -1.0, 0.0))
            if np.all(sign[live] != 0):
                return v.scaled(I(sign, sign), v.x.abs(), v.r)
            return v.loose(v.x.abs(), v.e)
        raise Unproved(f"a call the analysis does not follow: {n}")

    def select(self, n: Node, env: dict, live) -> Value:
        """c ? a : b: a where c holds for certain, b where it fails for
        certain; elsewhere, for (a > b ? a : b) and the like, max or min
        (whose error is at most the larger of a's and b's)."""
        cond, then, other = n.args
        t, f = self.certain(cond, env, live)
        p, q = self.node(then, env, live & ~f), self.node(other, env, live & ~t)
        out = p.where(t, q)
        open_ = ~t & ~f
        if open_.any():
            minmax = cond.op in ("<", ">", "<=", ">=") and \
                {_bare(x) for x in cond.args} == {_bare(then), _bare(other)}
            if not minmax:
                self.fail(open_, f"a choice the boxes do not decide: {n}", live)
                return out
            larger = (_bare(then) == _bare(cond.args[0])) == (cond.op in (">", ">="))
            m = p.loose(p.x.pick(q.x, larger), np.maximum(p.e, q.e))
            out = m.where(open_, out)
        return out

    def certain(self, cond: Node, env: dict, live):
        """(holds for certain, fails for certain) per box, on the computed values."""
        if cond.op in (">", "<", ">=", "<="):
            p, q = (self.node(x, env, live).wide.x for x in cond.args)
            if cond.op in ("<", "<="):
                p, q = q, p                               # p > q or p >= q
            strict = cond.op in (">", "<")
            holds = (p.lo > q.hi) if strict else (p.lo >= q.hi)
            fails = (p.hi <= q.lo) if strict else (p.hi < q.lo)
            return holds, fails
        if cond.op == "&&":
            (t1, f1), (t2, f2) = (self.certain(x, env, live) for x in cond.args)
            return t1 & t2, f1 | f2
        if cond.op == "||":
            (t1, f1), (t2, f2) = (self.certain(x, env, live) for x in cond.args)
            return t1 | t2, f1 & f2
        if cond.op == "not":
            t, f = self.certain(cond.args[0], env, live)
            return f, t
        if cond.op == "var" and cond.text not in env:      # a Jacobian's pointer: set
            return np.ones_like(self.bad), np.zeros_like(self.bad)
        raise Unproved(f"a condition the analysis does not follow: {cond}")

    # ---------------------------------------------------------------- statements
    def block(self, items, env: dict, live):
        """The statements in order.  After an if-chain whose branches compute
        different functions, what follows is run in each branch (merged at
        the end): values that differ between the branches (an axis up to
        sign) may agree again in the results."""
        for i, item in enumerate(items):
            if isinstance(item, list):
                rest = items[i + 1:]
                if not rest or id(item[0][0]) in self.series:
                    self.chain(item, env, live)
                    continue
                self.chain([(cond, list(body) + rest) for cond, body in item], env, live)
                return
            st = item
            if st.kind == "let":
                v = self.node(st.expr, env, live)
                if st.target in self.facts:           # an invariant of the domain
                    lo, hi = self.facts[st.target]
                    if lo == "square":                # |w|² of a rotation vector: its length's
                        p = self.params[hi].x
                        fact = I(down(p.lo * p.lo), up(p.hi * p.hi))
                    else:
                        fact = I.point(lo, len(live)).union(I.point(hi, len(live)))
                    v = Value(D(v.x.x.intersect(fact), v.x.c.intersect(fact), v.x.g, v.x.h),
                              v.L, v.r, v.size)
                env[st.target] = v
            elif st.kind == "set":
                env[st.target] = self.node(st.expr, env, live)
            elif st.kind == "return" and st.expr.op != "cast":
                env["return"] = self.node(st.expr, env, live)

    def narrow(self, cond: Node, env: dict, holds: bool):
        """Where the branch is taken: a variable compared with a literal (v < c)
        lies on its side, the computed value by the condition itself and the
        exact one to within the computed one's error (v <= c + e)."""
        if cond.op in ("&&", "||"):
            if (cond.op == "&&") == holds:                 # both hold, or both fail
                for x in cond.args:
                    self.narrow(x, env, holds)
            elif holds:                                    # a || b: b, once a fails
                env["#or"] = env.get("#or", ()) + (cond,)
            return
        if cond.op not in ("<", "<=", ">", ">="):
            return
        left, right = cond.args
        below = cond.op in ("<", "<=")                     # left below right
        if left.op == "num" and right.op == "var":
            left, right, below = right, left, not below
        if left.op != "var" or right.op != "num" or left.text not in env:
            return
        v, c = env[left.text], right.value
        if below != holds:                                 # v >= c, exactly v >= c - e
            hat = I(np.full(len(v.e), c), np.full(len(v.e), np.inf))
            side = I(down(c - v.e), np.full(len(v.e), np.inf))
        else:                                              # v <= c, exactly v <= c + e
            hat = I(np.full(len(v.e), -np.inf), np.full(len(v.e), c))
            side = I(np.full(len(v.e), -np.inf), up(c + v.e))
        x = D(v.x.x.intersect(side), v.x.c, v.x.g, v.x.h)
        computed = hat if v.hat is None else v.hat.intersect(hat)
        env[left.text] = Value(x, v.L, v.r, v.size, computed)
        if not holds:
            for either in env.get("#or", ()):
                a, b = either.args
                if _bare(a) == _bare(cond):
                    self.narrow(b, env, True)
                elif _bare(b) == _bare(cond):
                    self.narrow(a, env, True)

    def chain(self, branches, env: dict, live):
        """if / else if / else: each body in the boxes where it may be taken;
        what they set, merged."""
        reach, merged, have = live.copy(), {}, {}
        failed = []                               # the conditions of the branches before
        for cond, body in branches:
            if cond is None:
                t, f = reach.copy(), np.zeros_like(reach)
            else:
                t, f = self.certain(cond, env, reach)
            maybe = reach & ~f
            inner = dict(env)
            for c in failed:
                self.narrow(c, inner, False)
            if cond is not None:
                self.narrow(cond, inner, True)
                failed.append(cond)
            narrowed = {k: v for k, v in inner.items() if env.get(k) is not v}
            self.block(body, inner, maybe)
            for k, v in narrowed.items():                 # not set by the branch: as before
                if inner[k] is v:
                    if k in env:
                        inner[k] = env[k]
                    else:
                        del inner[k]
            for k, v in inner.items():
                if env.get(k) is v or k.startswith("#"):
                    continue
                if k not in merged:
                    merged[k], have[k] = v, maybe.copy()
                    continue
                both = have[k] & maybe
                # where either branch may be taken, the error of the one the
                # code takes, against its own closed form (the exact value of
                # a branched function: the module's docstring)
                e = np.maximum(v.e, merged[k].e)
                joined = v.loose(v.x.join(merged[k].x), e)
                merged[k] = v.where(maybe & ~have[k], joined.where(both, merged[k]))
                have[k] |= maybe
            reach = reach & ~t
        for k, v in merged.items():
            env[k] = v if k not in env else v.where(have[k], env[k])


def _nest(program: tuple[Stmt, ...]):
    """The flat statements as nested lists: a statement, or an if-chain
    (a list of (condition or None, body))."""
    def items(i):
        out = []
        while i < len(program):
            st = program[i]
            if st.kind == "if":
                chain = []
                cond = st.expr
                while True:
                    body, i = items(i + 1)
                    chain.append((cond, body))
                    st = program[i]
                    if st.kind == "elif":
                        cond = st.expr
                    elif st.kind == "else":
                        cond = None
                    else:                                   # close
                        break
                out.append(chain)
                i += 1
                continue
            if st.kind in ("elif", "else", "close"):
                return out, i
            if st.kind == "open":                            # a scope: its lines are ours
                inner, i = items(i + 1)
                out += inner
                i += 1                                      # its close
                continue
            out.append(st)
            i += 1
        return out, i
    return items(0)[0]


@functools.lru_cache(maxsize=None)
def facts(program: tuple[Stmt, ...], invariants: tuple) -> dict:
    """{let name: (lo, hi)} for the lets whose value is, as a polynomial of
    degree <= 2 in the loaded entries, one of the domain's invariants
    ((polynomial, (lo, hi)) pairs: |q|² of a unit quaternion input; or
    (polynomial, ("square", k)): |w|² of a rotation vector, the square of
    its length, parameter k), so that its enclosure can be narrowed to them.
    Once per program and domain."""
    wanted = dict(invariants)
    if not wanted:
        return {}
    known, loaded, out = {}, [], {}
    for st in program:
        if st.kind == "load":
            known[st.target] = sp.Symbol(st.target)
            loaded.append(known[st.target])
        elif st.kind == "let" and all(
                n.op in ("+", "-", "*", "neg", "num") or n.op == "var" and n.text in known
                for n in st.expr.nodes()):                 # a polynomial of polynomials
            e = sp.expand(_sympy(st.expr, known))
            if not e.free_symbols or sp.Poly(e, *loaded).total_degree() <= 2:
                known[st.target] = e
                if e in wanted:
                    out[st.target] = wanted[e]
    return out


# ------------------------------------- constants and polynomial approximations
def _per_program(fn):
    """Cached per program object (results that hold ids of its nodes)."""
    cache: dict = {}

    @functools.wraps(fn)
    def cached(program, *args):
        key = (id(program),) + args
        if key not in cache or cache[key][0] is not program:
            cache[key] = (program, fn(program, *args))
        return cache[key][1]
    return cached


_CONSTANTS = (sp.pi, sp.pi / 2, 2 * sp.pi, sp.pi / 4)


def _intended(n: Node, single: bool):
    """The constant a literal is the rounding of, or None: π, π/2, ..., or
    the decimal it is written as, where that is short (0.04: 1/25) and not
    its binary value."""
    for c in _CONSTANTS:
        near = float(np.float32(float(c))) if single else float(c)
        if n.value == near and sp.Rational(n.value) != c:
            return c
    text = n.text.rstrip("F")
    digits = re.sub(r"[eE].*|[.\-]", "", text).strip("0")
    if len(digits) <= 6 and sp.Rational(text) != sp.Rational(n.value):
        return sp.Rational(text)
    return None


@functools.lru_cache(maxsize=None)
def _apart(c, literal: float) -> float:
    """A float >= |literal - c|, c a constant."""
    import mpmath
    with mpmath.workdps(60):
        apart = abs(mpmath.mpf(literal) - mpmath.mpmathify(sp.N(c, 60)))
        return float(up(float(apart) * (1 + 2.0 ** -40) + 2.0 ** -1074))


def _polynomial(node: Node):
    """(coefficients d_k, variable, squared) where the tree is a polynomial of
    three or more terms in one variable (Σ d_k v^k, or Σ d_k v^(2k): squared),
    its literals' binary values; else None."""
    names, literals = set(), 0
    for x in node.nodes():
        if x.op == "var":
            names.add(x.text)
        elif x.op == "num":
            literals += 1
        elif x.op not in ("+", "-", "*", "neg"):
            return None
    if len(names) != 1 or literals < 3:
        return None
    var = names.pop()
    found = _coefficients(_sympy(node, {var: sp.Symbol(var)}), sp.Symbol(var))
    return found and (found[0], var, found[1])


def _coefficients(e, v):
    """(d_k, squared) of e = Σ d_k v^k, or Σ d_k v^(2k) (squared), three or
    more terms; else None."""
    d = sp.Poly(e, v).all_coeffs()[::-1]
    squared = len(d) > 2 and all(c == 0 for c in d[1::2])
    d = tuple(d[0::2] if squared else d)
    return (d, squared) if len(d) >= 3 else None


def _meant(d: tuple, exact: bool):
    """(g, y, scale, λ, top) of the recorded polynomial (series.APPROXIMATIONS)
    whose coefficients times λ (a simple fraction) are d (exactly, or to the
    rounding of a literal), or None."""
    from .geometry.series import APPROXIMATIONS
    for key, (g, y, scale, top) in APPROXIMATIONS.items():
        if len(key) != len(d) or key[0] == 0:
            continue
        lam = d[0] / key[0]
        if not exact:                       # a factor of the code (2 A(z)), not a literal's rounding
            lam = lam.limit_denominator(1000)
        if all(c == lam * k if exact else abs(c - lam * k) <= abs(lam * k) * sp.Rational(1, 2**20)
               for c, k in zip(d, key)):
            return g, y, scale, lam, top
    return None


@functools.lru_cache(maxsize=None)
def _approximation(d: tuple, meant: tuple):
    g, y, scale, lam, top = meant
    return Approximation(d, g, y, scale, lam, float(top))


@_per_program
def approximations(program: tuple[Stmt, ...]) -> dict:
    """{id(node): (Approximation, variable, squared)} for the polynomials of
    the code that stand for a closed form (series.py made them), the
    outermost only.  Once per program."""
    out = {}

    def visit(n: Node):
        if n.op in ("+", "-"):
            found = _polynomial(n)
            meant = found and _meant(found[0], exact=False)
            if meant:
                out[id(n)] = (_approximation(found[0], meant), found[1], found[2])
                return
        for a in n.args:
            visit(a)
    for st in program:
        if st.expr is not None:
            visit(st.expr)
    return out


def _roots(e):
    """Square roots with their bases' rational content taken out,
    sqrt(a/2 + b/2) = sqrt(a + b)/sqrt(2), so that equal roots print alike."""
    def split(x):
        base = sp.expand(x.base)
        c, rest = base.primitive() if isinstance(base, (sp.Add, sp.Mul)) else (1, base)
        return c ** x.exp * rest ** x.exp if c > 0 and c != 1 else x.func(base, x.exp)
    return e.replace(lambda x: x.is_Pow and x.exp.is_Rational and x.exp.q == 2, split)


def _rational_zero(d) -> bool:
    """Is d 0 as a rational function of its functions' values (closed forms,
    Max, copysign, ...) and square roots, each taken as an independent
    symbol?  (Then it is 0.)"""
    atoms = {x for x in d.atoms(sp.Function, sp.Max, sp.Min)}
    roots: dict = {}
    for x in d.atoms(sp.Pow):
        if x.exp.is_Rational and x.exp.q == 2:
            roots.setdefault(x.base, sp.Dummy())
    names = {x: sp.Dummy() for x in atoms}
    names.update({x: roots[x.base] ** x.exp.p for x in d.atoms(sp.Pow) if x.base in roots
                  and x.exp.is_Rational and x.exp.q == 2})
    return sp.expand(sp.numer(sp.together(d.xreplace(names)))) == 0


def _reduced(d):
    """d expanded (its square roots alike), and simplified where it vanishes
    at a point (so probably everywhere: a rational normal form, or simplify,
    then proves it 0, or leaves what is not)."""
    d = sp.expand(_roots(sp.expand(d)))
    if d == 0 or _rational_zero(d):
        return sp.Integer(0)
    point = {x: sp.Rational(3 + 2 * i, 7 + 3 * i) for i, x in
             enumerate(sorted(d.free_symbols, key=sp.default_sort_key))}
    value = complex(d.xreplace(point).evalf(30))
    return sp.simplify(d) if abs(value) < 1e-20 else d


@_per_program
def approximating(program: tuple[Stmt, ...]) -> frozenset:
    """The ids of the first conditions of the if-chains with a polynomial for
    a closed form in some branches and not in others: chains of one function
    (Taylor, near-minimax, closed form), merged where they end
    (Analysis.block).  A chain with a polynomial in every branch (so3_log's
    two ways, each with its own series) is of different formulas."""
    approx = approximations(program)
    out = set()

    def visit(items):
        for item in items:
            if isinstance(item, list):
                for _, body in item:
                    visit(body)
                has = [any(id(n) in approx for st in body
                           if not isinstance(st, list) and st.expr is not None
                           for n in st.expr.nodes()) for _, body in item]
                if any(has) and not all(has):
                    out.add(id(item[0][0]))
    visit(_nest(program))
    return frozenset(out)


def _standing(g, y, scale, x):
    """g(y), y = sqrt(scale x), as an undefined function of x named for the
    closed form (so that comparisons need not see into it)."""
    name = hashlib.sha256(sp.srepr((g, y, scale)).encode()).hexdigest()[:8]
    return sp.Function(f"closed_{name}")(x)


def _closed(e):
    """The math with its recorded polynomials replaced by the closed forms
    they stand for (_standing)."""
    if not isinstance(e, sp.Basic) or e.is_Atom:
        return e
    if e.is_Add and len(e.free_symbols) == 1:
        v = next(iter(e.free_symbols))
        try:
            found = _coefficients(e, v)
        except sp.PolynomialError:
            found = None
        meant = found and _meant(found[0], exact=True)
        if meant:
            g, y, scale, lam, _ = meant
            return lam * _standing(g, y, scale, v**2 if found[1] else v)
    return e.func(*[_closed(a) for a in e.args])


def run(program: tuple[Stmt, ...], inputs: dict, precision: str, known: dict | None = None,
        params: list = ()):
    """({output target: Value}, bad boxes, reasons, smear) of the body over
    the input enclosures ({array name: [D entries]}, over the same boxes);
    `known`: facts() of the program; `params`: the boxes' parameters (for
    the facts that are of them); smear: Analysis.touch."""
    template = next(iter(inputs.values()))[0]
    a = Analysis(precision, template)
    a.facts = known or {}
    a.params = list(params)
    a.approx = approximations(program)
    a.series = approximating(program)
    env: dict = {}
    for st in program:
        if st.kind == "load":
            name, index = st.source[:-1].split("[")
            env[st.target] = a.exact(inputs[name][int(index)])
    for name, entries in inputs.items():               # scalars passed by value
        if len(entries) == 1:
            env.setdefault(name, a.exact(entries[0]))
    live = np.ones(len(template.x.lo), bool)
    a.block(_nest(program), env, live)
    out = {k: v for k, v in env.items() if "[" in k or k.startswith("*") or k == "return"}
    return out, a.bad, a.reasons + [SIGN_OPEN] * a.signs + [TURN_OPEN] * a.turns, a.smear


# ------------------------------------------------- the code against the math
def _rational(v, template: D) -> D:
    """A SymPy number (a rational, or a constant such as pi/2) as a D: its
    float's ends, outward where it is not one."""
    f = float(v) if v.is_Rational else float(v.evalf(40))
    exact = sp.Rational(f) == v
    lo, hi = (f, f) if exact else (float(down(f)), float(up(f)))
    n = len(template.x.lo)
    x = I.point(lo, n).union(I.point(hi, n))
    return D(x, x, [I.point(0.0, n) for _ in template.h], template.h)


def _math(e, env: dict, template: D) -> D:
    """A SymPy expression of the declaration's math, exactly, over the boxes."""
    if e.is_Symbol:
        return env[e.name]
    if e.is_number:
        return _rational(e, template)
    args = [_math(a, env, template) for a in e.args]
    if isinstance(e, sp.Add):
        out = args[0]
        for a in args[1:]:
            out = out + a
        return out
    if isinstance(e, sp.Mul):
        out = args[0]
        for a in args[1:]:
            out = out * a
        return out
    if isinstance(e, sp.Pow):
        base, n = args[0], e.exp
        if n == sp.Rational(1, 2):
            return base.sqrt()
        if n == -sp.Rational(1, 2):
            return base.const(1.0) / base.sqrt()
        if n.is_Integer:
            out = base
            for _ in range(abs(int(n)) - 1):
                out = out * base
            return out if n > 0 else base.const(1.0) / out
    if isinstance(e, sp.sin):
        return args[0].sin()
    if isinstance(e, sp.cos):
        return args[0].cos()
    if isinstance(e, sp.atan):
        return args[0].atan()
    if isinstance(e, (sp.Max, sp.Min)) and len(args) == 2:
        return args[0].pick(args[1], isinstance(e, sp.Max))
    raise Unproved(f"the math holds what the comparison with it does not follow: {e.func}")


def _sympy(node: Node, known: dict, approx: dict | None = None, single: bool = False):
    """The tree as a SymPy expression of the loaded entries, its literals at
    their binary values (exact rationals); with `approx` (approximations()),
    the exact value the analysis takes: a polynomial as the closed form it
    stands for (_standing), a constant's rounding as the constant."""
    op, a = node.op, node.args
    if approx is not None and id(node) in approx:
        ap, var, squared = approx[id(node)]
        x = known[var] ** 2 if squared else known[var]
        return ap.lam * _standing(ap.g, ap.y, ap.scale, x)

    def go(x):
        return _sympy(x, known, approx, single)
    if op == "num":
        meant = _intended(node, single) if approx is not None else None
        return sp.Rational(node.value) if meant is None else meant
    if op == "var":
        return known[node.text]
    if op == "neg":
        return -go(a[0])
    if op in ("+", "-", "*", "/"):
        x, y = go(a[0]), go(a[1])
        return {"+": x + y, "-": x - y, "*": x * y, "/": x / y}[op]
    if op == "call":
        name = node.text[:-1] if node.text.endswith("f") and node.text[:-1] in (
            "sqrt", "sin", "cos", "atan", "atan2", "fabs", "copysign") else node.text
        args = [go(x) for x in a]
        return {"sqrt": sp.sqrt, "sin": sp.sin, "cos": sp.cos, "atan": sp.atan, "atan2": sp.atan2,
                "fabs": sp.Abs, "copysign": copysign}[name](*args)
    if op == "?:":
        cond, then, other = a
        if cond.op in ("<", ">", "<=", ">=") and \
                {_bare(x) for x in cond.args} == {_bare(then), _bare(other)}:
            larger = (_bare(then) == _bare(cond.args[0])) == (cond.op in (">", ">="))
            x, y = go(then), go(other)
            return sp.Max(x, y) if larger else sp.Min(x, y)
    raise Unproved(f"no SymPy form for {node}")


MAX_PATHS = 400          # ways through the code compared with the math, at most


def _label(body) -> tuple:
    """The branch's label (its comment's text), as a 1-tuple, or ()."""
    if body and not isinstance(body[0], list) and body[0].kind == "comment":
        return (body[0].text.strip()[2:-2].strip(),)
    return ()


def _code_paths(items, known: dict, labels: tuple, approx: dict, single: bool,
                keep=frozenset(), defs: tuple = ()):
    """(labels of the branches taken, {name: SymPy value}, definitions) for
    every way through the nested statements, the values as the analysis takes
    them exact (approximations and constants as what they stand for).  A name
    in `keep` stays a symbol, its value one of the definitions ((name, value),
    in order).  A chain on a pointer (a Jacobian asked for) is taken."""
    known = dict(known)
    for i, item in enumerate(items):
        if isinstance(item, list):
            for cond, body in item:
                for inner, values, made in _code_paths(body, known, labels + _label(body), approx,
                                                       single, keep, defs):
                    yield from _code_paths(items[i + 1:], values, inner, approx, single, keep,
                                           made)
                if cond is not None and cond.op == "var" and cond.text not in known:
                    break
            return
        st = item
        if st.kind == "load":
            known[st.target] = sp.Symbol(st.target)
        elif st.kind in ("let", "set"):
            value = _sympy(st.expr, known, approx, single)
            if st.target in keep:
                defs += ((st.target, value),)
                value = sp.Symbol(st.target)
            known[st.target] = value
        elif st.kind == "return" and st.expr.op != "cast":
            known["return"] = _sympy(st.expr, known, approx, single)
    yield labels, known, defs


def _plain(e):
    """The math for finite inputs: zero_if_finite(x) is 0, plus_zero(x) is x."""
    from .geometry.functions import plus_zero, zero_if_finite
    return e.replace(zero_if_finite, lambda x: sp.Integer(0)).replace(plus_zero, lambda x: x)


@functools.lru_cache(maxsize=None)
def _differences(f, precision: str, program: tuple) -> tuple:
    """Per output target, the code's exact value minus the declaration's
    math on each way through them (matched by the branches' labels), both
    with their polynomials as the closed forms they stand for, simplified:
    0 where the code computes the math exactly.  ((target, differences), ...)"""
    from .codegen.c import _targets
    from .geometry.series import PRECISIONS
    block = f.block(next(p for p in PRECISIONS if p.ctype == precision))
    approx = approximations(program)
    plain = {s: sp.Symbol(s.name) for a in f.inputs for s in a.symbols()}
    # the names both bind stay symbols: each definition is compared on its own
    keep = frozenset(st.target for st in program if st.kind in ("let", "set")) & \
        frozenset(s.name for s in block.bound())
    leaves = {labels: (lets, result) for labels, lets, result in block.leaves()}
    closed = functools.lru_cache(maxsize=None)(lambda e: _plain(_closed(e)))

    @functools.lru_cache(maxsize=None)
    def leaf(labels):
        """The math of one way through the block: (its results, its definitions)."""
        lets, result = leaves[labels]
        math, defs = {}, ()
        for let in lets:
            value = closed(let.value).xreplace(math).xreplace(plain)
            if let.symbol.name in keep:
                defs += ((let.symbol.name, value),)
                value = sp.Symbol(let.symbol.name)
            math[let.symbol] = value
        return [closed(sp.sympify(e)).xreplace(math).xreplace(plain) for e in result], defs
    known = {a.name: sp.Symbol(a.symbols()[0].name) for a in f.inputs if a.passing == "value"}
    out: dict = {}
    paths = _code_paths(_nest(program), known, (), approx, precision == "float", keep)
    for count, (labels, code, made) in enumerate(paths):
        if count == MAX_PATHS:
            raise Unproved(f"more than {MAX_PATHS} ways through the code")
        if labels not in leaves:
            raise Unproved(f"a way through the code that the math does not have: {labels}")
        want, defs = leaf(labels)
        mine, theirs = dict(made), dict(defs)
        if len(mine) != len(made) or len(theirs) != len(defs) or mine.keys() != theirs.keys():
            raise Unproved(f"the code and the math name other values on {labels}")
        # a value that differs (a literal off the math's constant), and what
        # reads it, is inlined on each side
        apart: set = set()
        for k, v in made:
            if v.free_symbols & apart or _reduced(v - theirs[k]) != 0:
                apart.add(sp.Symbol(k))
        ours, math = {}, {}
        for k, v in made:
            if sp.Symbol(k) in apart:
                ours[sp.Symbol(k)], math[sp.Symbol(k)] = v.xreplace(ours), theirs[k].xreplace(math)
        full: dict = {}                         # the rest, alike on both sides
        for k, v in made:
            full[sp.Symbol(k)] = v.xreplace(full)
        for target, e in zip(_targets(f), want):
            key = "return" if target == "return" else target
            if key in code:
                diff = _reduced(code[key].xreplace(ours) - e.xreplace(math))
                out.setdefault(key, set()).add(diff.xreplace(full) if diff != 0 else diff)
    return tuple((k, tuple(sorted(v, key=sp.default_sort_key))) for k, v in out.items())


def method_error(f, precision: str, program, inputs: dict) -> dict:
    """{output target: per box, a bound of |the code's exact value - the
    declaration's math|}: exactly 0 where the differences simplify to 0,
    else the largest of them in interval arithmetic over the boxes."""
    template = next(iter(inputs.values()))[0]
    env = {s.name: d for a in f.inputs for s, d in zip(a.symbols(), inputs[a.name])}
    n = len(template.x.lo)
    out = {}
    for key, diffs in _differences(f, precision, program):
        e = np.zeros(n)
        for diff in diffs:
            if diff != 0:
                e = np.maximum(e, _math(diff, env, template).x.mag())
        out[key] = e
    return out


# ------------------------------------------------------------- input domains
@dataclass(frozen=True)
class Domain:
    """The inputs as functions of a box of parameters: `make(params)` gives
    {array name: [D entries]}; `text` says it in words."""
    text: str
    box: tuple[tuple[float, float], ...]
    make: object
    invariants: tuple = ()      # (polynomial of the entries, (lo, hi) of its exact value)
    polar: tuple = ()           # hyperspherical coordinates: (index of the length or -1,
                                # index of the first angle, number of angles)

    def widths(self, lo, hi):
        """The boxes' extents in the inputs' units: an angle's width times the
        largest length it turns, r sin φ_1 ... sin φ_(k-1) for the k-th angle
        (at |w| = 20 a rotation vector's direction moves w twenty times as
        far as its length does)."""
        w = hi - lo
        for r, first, count in self.polar:
            arm = np.maximum(np.abs(hi[:, r]), 1.0) if r >= 0 else np.ones(len(lo))
            for i in range(first, first + count):
                w[:, i] = w[:, i] * arm
                a, b = lo[:, i], hi[:, i]
                peak = np.where((a <= math.pi / 2) & (b >= math.pi / 2), 1.0,
                                np.maximum(np.abs(np.sin(a)), np.abs(np.sin(b))))
                arm = arm * peak
        return w


def _grid(domain: Domain, count: int):
    """The domain's box cut into at most `count` boxes, the widest parameter
    (Domain.widths) cut first: (lo, hi), each (N, P)."""
    box = domain.box
    cuts = [1] * len(box)
    width = domain.widths(np.array([[b[0] for b in box]]), np.array([[b[1] for b in box]]))[0]
    while True:
        k = max(range(len(box)), key=lambda i: width[i] / cuts[i])
        if math.prod(cuts) * (cuts[k] + 1) // cuts[k] > count:
            break
        cuts[k] += 1
    index = np.stack(np.meshgrid(*[np.arange(n) for n in cuts], indexing="ij"), -1)
    index = index.reshape(-1, len(box))
    # each cut's edges computed once, so that neighbouring boxes share them
    # (no float between two boxes is left out)
    edges = []
    for (a, b), n in zip(box, cuts):
        e = a + np.arange(n + 1) * ((b - a) / n)
        e[-1] = b
        edges.append(e)
    lo = np.stack([edges[k][index[:, k]] for k in range(len(box))], -1)
    hi = np.stack([edges[k][index[:, k] + 1] for k in range(len(box))], -1)
    return lo, hi


def evaluate(program, domain: Domain, precision: str, lo, hi, batch: int = 2048, f=None):
    """{output name: per box, the largest bound of its entries}, inf in the
    boxes left unbounded; and the reasons.  In batches of boxes (memory).
    With `f`, the bound is of the error against f's declared math: the
    rounding error plus the difference of the code's exact value from it.
    Third, per box, the smear of what came near a singular point
    (Analysis.touch)."""
    known = facts(program, domain.invariants)
    result: dict = {}
    reasons: list[str] = []
    smears = []
    status = f is not None and f.returns is not None and f.returns.ctype == "int"
    with np.errstate(all="ignore"):                  # inf and NaN are checked for
        for start in range(0, len(lo), batch):
            params = parameters(lo[start:start + batch], hi[start:start + batch])
            inputs = domain.make(params)
            out, bad, why, smear = run(program, inputs, precision, known, params)
            reasons += why
            smears.append(smear)
            apart = {} if f is None else method_error(f, precision, program, inputs)
            part: dict = {}
            for target, v in out.items():
                if target == "return" and status:          # a status: an int, no rounding
                    continue
                name = target.lstrip("*").split("[")[0]
                e = v.e if f is None else up_sum(v.e, apart[target])
                e = np.where(bad | np.isnan(e), np.inf, e)
                part[name] = np.maximum(part.get(name, 0.0), e)
            for k, v in part.items():
                result.setdefault(k, []).append(v)
    return {k: np.concatenate(v) for k, v in result.items()}, reasons, np.concatenate(smears)


def bound(program, domain: Domain, precision: str, start: int = 2048,
          budget: int = 50_000, rounds: int = 400, notes: list | None = None,
          f=None, target: float = 0.0, reach: float = 0.0, more: int = 0,
          unbounded: float = 1.5) -> dict:
    """{output name: the largest |error| of its entries} over the domain.
    The domain's box is cut into `start` boxes; then, round after
    round, the boxes whose bound is within 10% of the largest (for some
    output) are halved along their widest parameter (Domain.widths), until
    the largest bounds have not fallen by 1% in twice as many rounds as
    there are parameters (each halved once), or `budget` boxes have been
    evaluated; past `budget`, up to `more` boxes while a bound is above
    `target` but within `reach`, up to `unbounded` `budget` while one is
    unbounded.
    Every box's bound holds for every input in it."""
    lo, hi = _grid(domain, start)
    got, reasons, smear = evaluate(program, domain, precision, lo, hi, f=f)
    spent, best, stale = len(lo), None, 0
    for _ in range(rounds):
        worst = {k: float(v.max()) for k, v in got.items()}
        if all(e == 0 for e in worst.values()):          # exact everywhere
            break
        if best is not None and all(worst[k] >= 0.99 * best[k] and math.isfinite(worst[k])
                                    for k in worst):
            stale += 1
            if stale == 2 * len(domain.box):
                break
        else:
            best, stale = worst, 0
        split = np.zeros(len(lo), bool)
        for k, v in got.items():
            split |= v >= 0.9 * worst[k]
        top = max(worst.values())
        limit = budget if top <= target else more if top <= reach else \
            min(more, int(unbounded * budget)) if top == math.inf else budget
        room = (limit - spent) // 2
        if room <= 0:
            break
        if split.sum() > room:                 # the worst `room` of them
            score = np.max(np.stack([v / worst[k] if worst[k] > 0 else 0 * v
                                     for k, v in got.items()]), axis=0)
            split = np.zeros(len(lo), bool)
            split[np.argsort(-score, kind="stable")[:room]] = True
        slo, shi = lo[split], hi[split]
        rows = np.arange(len(slo))
        # a box left unbounded is cut along the widest of the parameters that
        # move what came near a singular point in it (not a translation that
        # only scales it); the others along the widest
        width = domain.widths(slo, shi)
        lost = np.zeros(len(slo), bool)
        for v in got.values():
            lost |= ~np.isfinite(v[split])
        moves = smear[split] > 1e-3
        lost &= moves.any(1)
        axis = np.argmax(np.where(lost[:, None] & ~moves, -1.0, width), axis=1)
        mid = (slo[rows, axis] + shi[rows, axis]) / 2
        left_hi, right_lo = shi.copy(), slo.copy()
        left_hi[rows, axis] = mid
        right_lo[rows, axis] = mid
        nlo, nhi = np.concatenate([slo, right_lo]), np.concatenate([left_hi, shi])
        new, why, near = evaluate(program, domain, precision, nlo, nhi, f=f)
        reasons += why
        smear = np.concatenate([smear[~split], near])
        spent += len(nlo)
        lo, hi = np.concatenate([lo[~split], nlo]), np.concatenate([hi[~split], nhi])
        got = {k: np.concatenate([v[~split], new[k]]) for k, v in got.items()}
    result = {k: float(v.max()) for k, v in got.items()}
    if not all(math.isfinite(e) for e in result.values()):
        raise Unproved("; ".join(sorted(set(reasons) - set(NOTES)))[:2000])
    if notes is not None:
        notes += [text for reason, text in NOTES.items() if reason in reasons]
    return result


def _on_sphere(a: D, b: D, c: D) -> list[D]:
    """A unit quaternion in hyperspherical coordinates: a, b in [0, π], c in [0, 2π]."""
    sa, sb = a.sin(), b.sin()
    return [a.cos(), sa * b.cos(), sa * sb * c.cos(), sa * sb * c.sin()]


def _rounded(entries, slack: float) -> list[D]:
    """The entries of a unit quaternion or a rotation matrix, each widened by
    `slack` relative (the float input that rounds them, and any drift of that
    size), and within [-1 - slack, 1 + slack], where such entries are."""
    out = []
    for x in entries:
        x = x.widen(up(x.x.mag() * slack))
        limit = I.point(up(1 + slack), len(x.x.lo))
        out.append(D(x.x.intersect(I(-limit.hi, limit.hi)), x.c, x.g, x.h))
    return out


def _rotation(q: list[D]) -> list[D]:
    w, x, y, z = q
    return [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]


# Angles run to just above π and 2π (the floats math.pi and 2 math.pi are
# below them: a box ending there would leave the last sliver out).
PI_UP, TWO_PI_UP = float(PI_HI), float(up(2 * PI_HI))
SPHERE = ((0.0, PI_UP), (0.0, PI_UP), (0.0, TWO_PI_UP))
# The rotation vectors of the accuracy tests' bands (tests/harness.py): angles
# up to 20 (the 'large' band), up to π where the inverse Jacobians' poles at
# 2π keep the tests below it.  w is a rotation vector, and so is the ω of xi.
ANGLE = 20.0
ANGLE_OF = {"so3_jac_left_inv": math.pi, "so3_jac_right_inv": math.pi,
            "se3_jac_left_inv": math.pi, "se3_jac_right_inv": math.pi}


# Rotations of bounded angle, for the functions whose output grows without
# bound toward an end of [0, π] (b = tan(θ/2) n at π) or is undefined there
# (the axis at θ = 0): (θ_min, θ_max) of the first rotation or quaternion
# input, a quaternion then with w > 0.
ROTATION_ANGLE = {"rot_to_cayley": (0.0, 3.0), "quat_to_cayley": (0.0, 3.0),
                  "rot_to_axis_angle": (0.1, PI_UP)}


def _rotation_vector(theta: D, a: D, b: D) -> list[D]:
    """θ n, n = (cos a, sin a cos b, sin a sin b)."""
    sa = a.sin()
    return [theta * a.cos(), theta * sa * b.cos(), theta * sa * b.sin()]


def _axis_rotation(axis: str, angle: D) -> list[D]:
    c, s, zero, one = angle.cos(), angle.sin(), angle.const(0.0), angle.const(1.0)
    return {"x": [one, zero, zero, zero, c, -s, zero, s, c],
            "y": [c, zero, s, zero, one, zero, -s, zero, c],
            "z": [c, -s, zero, s, c, zero, zero, zero, one]}[axis]


def _euler(seq: str, angles: list[D]) -> list[D]:
    """R = R_seq[0](a0) R_seq[1](a1) R_seq[2](a2), row-major."""
    R = _axis_rotation(seq[0], angles[0])
    for axis, a in zip(seq[1:], angles[1:]):
        B = _axis_rotation(axis, a)
        R = [R[3 * i] * B[j] + R[3 * i + 1] * B[3 + j] + R[3 * i + 2] * B[6 + j]
             for i in range(3) for j in range(3)]
    return R


# The conversions to Euler angles: rotations this far from gimbal lock (the
# middle angle), where the angles are continuous in R (at the lock they are not).
LOCK = 0.1


def _euler_domain(f, seq: str, slack: float) -> Domain:
    proper = seq[0] == seq[2]
    middle = (LOCK, math.pi - LOCK) if proper else (-math.pi / 2 + LOCK, math.pi / 2 - LOCK)

    def make(p):
        return {f.inputs[0].name: _rounded(_euler(seq, p), slack)}
    words = (f"R = R_{seq[0]}(a0) R_{seq[1]}(a1) R_{seq[2]}(a2) (to {slack:.1g} relative), "
             f"|a0|, |a2| <= pi, {middle[0]:.4g} <= a1 <= {middle[1]:.4g} "
             f"({LOCK:g} from gimbal lock)")
    return Domain(words, ((-PI_UP, PI_UP), middle, (-PI_UP, PI_UP)), make)


# A line's direction (and a screw's axis) this long at least: lines of
# direction 0 are degenerate, with a documented result (and no bound).
NONZERO = 0.1


DIRECTED = ("line_from_point_dir", "line_closest_point", "line_normalize",
            "line_point_distance", "line_distance", "line_angle", "line_common_normal",
            "screw_pitch", "screw_to_line")


def _directed(f, a) -> bool:
    """A line or screw (d, m), or a line's direction d, of the functions
    that divide by |d|."""
    return f.name in DIRECTED and (a.size, a.name) in (
        (6, "L"), (6, "L1"), (6, "L2"), (6, "S"), (3, "d"))


def _dual_quaternion(f, a) -> bool:
    """A unit dual quaternion input (dq_normalize's is any: it makes them)."""
    return f.module == "dq" and a.size == 8 and f.name != "dq_normalize"


def _dual(q: list[D], t: list[D]) -> list[D]:
    """q_r then q_d = ½ (0, t) ⊗ q_r."""
    w, x, y, z = q
    a, b, c = (ti * 0.5 for ti in t)
    return q + [-(a * x + b * y + c * z), a * w + b * z - c * y, b * w + c * x - a * z,
                c * w + a * y - b * x]


def _tangent(a) -> bool:
    """A rotation vector w, or a twist xi = (v, w)."""
    return (a.name, a.size) in (("w", 3), ("xi", 6)) and not a.manifold


def domain(f, precision: str, scale: float = 1.0, angle: float | None = None) -> Domain:
    """The inputs of the accuracy tests' bands, by their declared types: a
    quaternion of norm 1 to rounding (either sign), a rotation matrix
    orthogonal to rounding, a transform with such a rotation and a
    translation of entries up to `scale`; other vectors and matrices with
    entries up to `scale`."""
    slack = 4 * UNIT[precision]
    euler = re.fullmatch(r"rot_to_euler_([xyz]{3})", f.name)
    if euler:
        return _euler_domain(f, euler[1], slack)
    angle = ANGLE_OF.get(f.name, ANGLE) if angle is None else angle
    turn = ROTATION_ANGLE.get(f.name)
    box, parts, polar = [], [], []
    for a in f.inputs:
        parts.append((a, len(box)))
        if a.manifold in ("quat", "so3", "se3"):
            polar.append((-1, len(box), 3))
            # the first hyperspherical angle is θ/2 (w = cos θ/2)
            box += SPHERE if turn is None or len(parts) > 1 else \
                [(turn[0] / 2, min(turn[1] / 2, PI_UP))] + list(SPHERE[1:])
            if a.manifold == "se3":
                box += [(-scale, scale)] * 3
        elif _dual_quaternion(f, a):
            polar.append((-1, len(box), 3))
            box += list(SPHERE) + [(-scale, scale)] * 3
        elif _tangent(a):
            box += [(-scale, scale)] * (a.size - 3) + [(0.0, angle), (0.0, PI_UP),
                                                     (0.0, TWO_PI_UP)]
            polar.append((len(box) - 3, len(box) - 2, 2))
        elif _directed(f, a):
            polar.append((len(box), len(box) + 1, 2))
            box += [(NONZERO * scale, scale), (0.0, PI_UP), (0.0, TWO_PI_UP)]
            box += [(-scale, scale)] * (a.size - 3)
        else:
            box += [(-scale, scale)] * a.size

    def make(p):
        out = {}
        for a, k in parts:
            if a.manifold == "quat":
                out[a.name] = _rounded(_on_sphere(*p[k:k + 3]), slack)
            elif a.manifold in ("so3", "se3"):
                R = _rounded(_rotation(_on_sphere(*p[k:k + 3])), slack)
                if a.manifold == "so3":
                    out[a.name] = R
                else:
                    t, zero = p[k + 3:k + 6], p[0].const(0.0)
                    out[a.name] = R[0:3] + [t[0]] + R[3:6] + [t[1]] + R[6:9] + [t[2]] + \
                        [zero, zero, zero, p[0].const(1.0)]
            elif _dual_quaternion(f, a):
                out[a.name] = _rounded(_dual(_on_sphere(*p[k:k + 3]), p[k + 3:k + 6]), slack)
            elif _tangent(a):
                out[a.name] = list(p[k:k + a.size - 3]) + \
                    _rotation_vector(*p[k + a.size - 3:k + a.size])
            elif _directed(f, a):
                out[a.name] = _rotation_vector(*p[k:k + 3]) + list(p[k + 3:k + a.size])
            else:
                out[a.name] = list(p[k:k + a.size])
        return out
    angles = "" if turn is None else \
        f" of angle {turn[0]:g} to {turn[1]:g}" if turn[1] < math.pi else f" of angle >= {turn[0]:g}"
    positive = "" if turn is None else ", w > 0"
    words = ", ".join(
        f"{a.name} a unit quaternion{angles}{positive} (to {slack:.1g} relative)"
        if a.manifold == "quat" else
        f"{a.name} a rotation{angles} (to {slack:.1g} relative)" if a.manifold == "so3" else
        f"{a.name} a rigid transform (rotation to {slack:.1g} relative, |t_i| <= {scale:g})"
        if a.manifold == "se3" else
        f"{a.name} a unit dual quaternion (q_r unit and q_d = (0, t) q_r/2 to {slack:.1g} "
        f"relative, |t_i| <= {scale:g})" if _dual_quaternion(f, a) else
        f"|w| <= {angle:.4g}" if _tangent(a) and a.size == 3 else
        f"|v_i| <= {scale:g} and |w| <= {angle:.4g}" if _tangent(a) else
        (f"{a.name} = (d, m), {NONZERO * scale:g} <= |d| <= {scale:g}, |m_i| <= {scale:g}"
         if a.size > 3 else f"{NONZERO * scale:g} <= |{a.name}| <= {scale:g}")
        if _directed(f, a) else
        f"|{a.name}_i| <= {scale:g}" for a in f.inputs)
    invariants = {}
    for (a, k) in parts:                    # |q|² of a unit quaternion (or of q_r)
        if a.manifold == "quat" or _dual_quaternion(f, a):
            norm2 = sum(sp.Symbol(x.name) ** 2 for x in a.symbols()[:4])
            invariants[sp.expand(norm2)] = (float(down((1 - slack) ** 2)),
                                            float(up((1 + slack) ** 2)))
        elif _tangent(a):                   # |w|² of a rotation vector: its length squared
            norm2 = sum(sp.Symbol(x.name) ** 2 for x in a.symbols()[-3:])
            invariants[sp.expand(norm2)] = ("square", k + a.size - 3)
    return Domain(words, tuple(box), make, tuple(invariants.items()), tuple(polar))


# ------------------------------------------------------------- the catalogue
ROOT = Path(__file__).resolve().parent.parent
OUT = "generated/report/bounds.json"
CODE = "generated/report/bounds-code.json"


def fingerprint(variant) -> str:
    """A hash of the variant's code (its body: the same whatever the prefix)."""
    return hashlib.sha256("\n".join(variant.body).encode()).hexdigest()[:16]


def _key(name: str, variant) -> str:
    return name + ("_f" if variant.ctype == "float" else "")


@functools.lru_cache(maxsize=None)
def _committed() -> tuple[dict, dict]:
    return tuple(json.loads((ROOT / p).read_text()) if (ROOT / p).exists() else {}
                 for p in (OUT, CODE))


def summary(name: str, variant) -> str:
    """The proved bound of this code per output, with its domain, if
    bounds.json holds one for it (computed for this very body); "" if not."""
    proved, code = _committed()
    precision = "float" if variant.ctype == "float" else "double"
    entry = proved.get(name, {}).get(precision)
    if not entry or "unproved" in entry or code.get(_key(name, variant)) != fingerprint(variant):
        return ""
    def text(b):                       # two digits and tenths of u, rounded up
        return f"{_stated(b, 2):.2g} ({math.ceil(b / UNIT[precision] * 10) / 10:.1f} u)" \
            if b else "exact"
    parts = [f"{'the result' if k == 'return' else k} {text(v['bound'])}"
             for k, v in entry.items()]
    domain = next(iter(entry.values()))["domain"]
    turn = [f"{k} {text(v['turn']['bound'])}" for k, v in entry.items() if "turn" in v]
    within = f"; within one turn ({next(iter(entry.values()))['turn']['domain']}): " \
        f"{', '.join(turn)}" if turn else ""
    return f"{', '.join(parts)}; for {domain}{within}"


def stated(name: str, variant) -> tuple[str, ...]:
    """summary() as the header's comment lines."""
    text = summary(name, variant)
    return tuple(textwrap.wrap(f"proved error bound (make bounds): {text}", 86,
                               subsequent_indent="  ")) if text else ()


def stale(views) -> list[str]:
    """The C functions (of the functions' C views) whose code differs from
    the code their bounds were computed for (bounds-code.json)."""
    known = _committed()[1]
    return [_key(view.name, v) for view in views for v in view.variants
            if known.get(_key(view.name, v)) != fingerprint(v)]


# Boxes times their cost (_cost), per function and precision (make bounds'
# time): WORK, and up to MORE while a bound is above the accuracy budget (TARGET),
# or MORE_CORE for the core functions, whose bounds the budget is stated for
# (and, while a bound is unbounded, up to their budget, or 1.5 times it).
WORK, MORE, MORE_CORE, BOXES = 16_000_000, 32_000_000, 120_000_000, 20_000
CORE = ("so3_exp", "so3_log", "quat_to_rot", "rot_to_quat", "quat_mul", "se3_exp", "se3_log",
        "se3_compose", "se3_act")
TARGET = {"double": 1e-14, "float": 2e-6}
WITHIN = 1e4         # boxes past the budget for a bound above TARGET, up to this many u
LOOSE = 1e5          # a bound above this many u is not stated (the analysis has lost the thread)


def _cost(program) -> int:
    """The work of one box: every operation carries the rounding errors of
    the operations below it (its cone), and each costs about the same."""
    cones: dict = {}
    total = count = 0

    def visit(n: Node) -> int:
        nonlocal total, count
        if n.op in ("var", "num"):
            return cones.get(n.text, 0) if n.op == "var" else 0
        cone = 0
        for a in n.args:
            cone |= visit(a)
        total += 1 + bin(cone).count("1")
        if n.op in ("+", "-", "*", "/", "call"):
            cone |= 1 << count
            count += 1
        return cone
    for st in program:
        if st.expr is not None:
            cone = visit(st.expr)
            if st.target:
                cones[st.target] = cones.get(st.target, 0) | cone
    return max(total, 1)


def _budget(program, work: int = WORK) -> int:
    """Boxes to evaluate: `work` over the cost of a box, 600 to BOXES."""
    return int(min(BOXES * work // WORK, max(600, work // _cost(program))))


# Functions the analysis does not take on, and why.
NOT_ANALYSED = {
    "rot_nearest": "an iteration (Laguerre's method to the largest eigenvalue, then a Rayleigh "
                   "quotient), whose steps correct the rounding of the ones before: a first-order "
                   "analysis of each step would add them up; its domain (any matrix) also reaches "
                   "the matrices whose nearest rotation is not unique",
}


def of_function(f, precision: str, variant) -> dict:
    """bounds.json's entry of one function in one precision: {output:
    {"bound", "domain", "libm"}}, or {"unproved": why}."""
    if f.name in NOT_ANALYSED:
        return {"unproved": NOT_ANALYSED[f.name]}
    program = variant.program
    d = domain(f, precision)
    notes: list = []
    try:
        _differences(f, precision, program)       # the symbolic part first: it may fail
        budget, core = _budget(program), f.name in CORE
        # exp's error grows with |w| (an angle's error of |w| u, in computing
        # theta alone): the accuracy budget is stated within one turn, where
        # its bound gets the core's boxes
        turns = core and any(_tangent(a) for a in f.inputs)
        knobs = dict(start=min(1024, budget // 4), budget=budget, f=f, target=TARGET[precision],
                     reach=WITHIN * UNIT[precision], unbounded=1.5 if core else 1)
        got = bound(program, d, precision, notes=notes, **knobs,
                    more=_budget(program, MORE_CORE if core and not turns else MORE))
    except Unproved as e:
        return {"unproved": str(e)[:300]}
    except NotExpanded as e:
        return {"unproved": f"a polynomial's truncation not bounded: {e}"[:300]}
    if max(got.values()) > LOOSE * UNIT[precision]:
        worst = max(got.values())
        return {"unproved": f"the bound found, {worst:.2g} ({worst / UNIT[precision]:.2g} u), "
                            f"is too loose to state: switch points or sign choices the "
                            f"analysis does not follow closely yet"}
    text = "; ".join([d.text] + notes)
    out = {k: {"bound": _stated(e), "domain": text, "libm": LIBM_TEXT} for k, e in got.items()}
    if turns:
        turn = domain(f, precision, angle=math.pi)
        try:
            within = bound(program, turn, precision, **knobs, more=_budget(program, MORE_CORE))
        except Unproved:
            return out
        for k, e in within.items():
            out[k]["turn"] = {"bound": _stated(e), "domain": turn.text}
    return out


def _stated(e: float, digits: int = 3) -> float:
    """A bound as stated: `digits` digits, rounded up (never below the proved one)."""
    if e <= 0:
        return 0.0
    step = 10.0 ** (math.floor(math.log10(e)) - digits + 1)
    stated = float(f"{math.ceil(e / step) * step:.{digits}g}")
    while stated < e:
        stated = float(f"{stated + step:.{digits}g}")
    return stated


_VIEWS: dict = {}            # main's C views, which the forked workers inherit


def _one(name: str):
    import time
    from .catalogue import functions
    from .codegen import c
    start = time.time()
    f = next(g for g in functions() if g.name == name)
    out, code = {}, {}
    with np.errstate(all="ignore"):
        for v in (_VIEWS.get(name) or c.view(f, "rbm_")).variants:
            precision = "double" if v.ctype == "double" else "float"
            out[precision] = of_function(f, precision, v)
            code[_key(name, v)] = fingerprint(v)
    return name, out, code, time.time() - start


ANALYSIS = ("derive/bounds.py", "derive/intervals.py", "derive/truncation.py")


def analysis_fingerprint() -> str:
    """A hash of the analysis itself (its sources): bounds computed by another
    analysis are computed again."""
    return hashlib.sha256(b"".join((ROOT / p).read_bytes() for p in ANALYSIS)).hexdigest()[:16]


def main() -> None:
    """make bounds: generated/report/bounds.json for the whole catalogue.

    A function whose code (both precisions) and the analysis are those its
    committed bounds were computed for keeps them; the others are computed
    (`--all`: every function)."""
    import multiprocessing
    import sys
    import time
    from .catalogue import functions
    start = time.time()
    from .codegen import c
    old, old_code = _committed()
    analysis = analysis_fingerprint()
    views = {f.name: c.view(f, "rbm_") for f in functions()}
    _VIEWS.update(views)
    same = old_code.get("(analysis)") == analysis and "--all" not in sys.argv[1:]
    kept = {n for n, view in views.items() if same and n in old
            and all(old_code.get(_key(n, v)) == fingerprint(v) for v in view.variants)}
    # the costliest first, so that the two workers finish together
    cost = {n: _cost(view.variants[0].program) for n, view in views.items() if n not in kept}
    names = sorted(cost, key=lambda n: -cost[n])
    with multiprocessing.Pool(2) as pool:
        results = pool.map(_one, names, chunksize=1)
    bounds_, code = {n: old[n] for n in kept}, {"(analysis)": analysis}
    code.update((_key(n, v), fingerprint(v)) for n in kept for v in views[n].variants)
    for name, out, fingerprints, _ in results:
        bounds_[name] = out
        code.update(fingerprints)
    (ROOT / OUT).write_text(json.dumps(bounds_, indent=1, sort_keys=True) + "\n")
    (ROOT / CODE).write_text(json.dumps(code, indent=1, sort_keys=True) + "\n")
    proved = sum(1 for v in bounds_.values() for p in v.values() if "unproved" not in p)
    print(f"bounds of {proved} of {2 * len(views)} functions and precisions proved "
          f"({len(names)} functions analysed, {len(kept)} unchanged), written {OUT} "
          f"({time.time() - start:.0f} s)")
    slowest = sorted(results, key=lambda r: -r[3])[:8]
    if slowest:
        print("the slowest: " + ", ".join(f"{r[0]} {r[3]:.0f} s" for r in slowest))


if __name__ == "__main__":
    main()
