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

A branch is followed in the boxes where its condition, on the computed
values, may hold; where two may (a switch point inside the box), the error
is the larger of theirs plus the difference of the two branches' exact
values there (in the centred form), and a sign choice left open (copysign
near 0) is bounded up to that sign.  A max or min whose side is not decided
takes the larger of the two errors.  (No claimed bound needs these yet: the
comparison with the math below is done for unbranched math only.)

"Exact" is the declaration's math on the same floating-point input: the
tree's real value (its literals at their binary values) is compared with the
math symbolically, and what differs (a literal that is not the math's
constant) is bounded over the box and added.  Inputs off the
manifold (a matrix orthogonal only to rounding, a quaternion of norm 1 to
rounding) are in the domain: the box encloses them.

Not yet bounded: the truncation of the polynomial branches (their
difference from the closed form), so a bound is claimed only for functions
without them.  Where an operation cannot be bounded in a box (a division by
an enclosure of 0), that box's bound is infinite and it is split; what is
left unbounded at the end is reported (Unproved).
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
from .intervals import D, I, down, parameters, up, up_sum, upm

UNIT = {"double": 2.0 ** -53, "float": 2.0 ** -24}           # unit roundoff u
ETA = {"double": 2.0 ** -1075, "float": 2.0 ** -150}         # half the smallest subnormal
# libm accuracy in ulps, the largest of glibc's documented maxima (x86_64, aarch64)
# and newlib's; sqrt is correctly rounded (IEEE 754)
LIBM = {"sin": 1, "cos": 1, "atan2": 2}
LIBM_TEXT = ("sqrt correctly rounded; sin and cos within 1 ulp, atan2 within 2 ulps "
             "(glibc's documented maxima)")


SIGN_OPEN = "a sign left open"          # a reason that is not a failure: see Analysis.signs


class Unproved(Exception):
    """The analysis cannot bound the function on its domain."""


class Value:
    """A value over the boxes: exact x; computed x + Σ_k L[k] ε_k + ρ, where ε_k
    is the rounding error of operation k (|ε_k| <= size[k], per box), the
    coefficient L[k] an enclosure over the box, and |ρ| <= r (what is of
    second order in the ε's, and underflow)."""
    __slots__ = ("x", "L", "r", "size", "hat")

    def __init__(self, x: D, L: dict, r, size: dict, hat: I | None = None):
        self.x, self.L, self.r, self.size = x, L, r, size
        self.hat = hat          # where known: encloses the computed value itself

    @property
    def linear(self) -> np.ndarray:
        """Bound of |Σ L[k] ε_k|."""
        return up_sum(0.0, *(upm(c.mag(), self.size[k]) for k, c in self.L.items()))

    @property
    def e(self) -> np.ndarray:
        """Bound of |computed - exact|."""
        return up_sum(self.linear, self.r)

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
        self.facts: dict = {}                # let name -> (lo, hi) its exact value is in
        self.signs = False                   # a sign choice (copysign) left open somewhere

    def fail(self, mask, why: str, live):
        hit = mask & live
        if hit.any():
            self.bad |= hit
            self.reasons.append(why)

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
        op, a = n.op, n.args
        if op == "num":
            return self.exact(self.template.const(n.value))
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
        self.fail(qw.x.holds_zero() | q.x.x.holds_zero(), f"a division by an enclosure of 0: {n}",
                  live)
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
        if name == "atan2":
            y, x = args
            yw, xw = y.wide, x.wide
            r2 = y.x.x * y.x.x + x.x.x * x.x.x
            r2w = yw.x.low() ** 2 + xw.x.low() ** 2
            self.fail((r2w <= 0) | (r2.lo <= 0), f"atan2 of an enclosure of (0, 0): {n}", live)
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
        for item in items:
            if isinstance(item, list):
                self.chain(item, env, live)
                continue
            st = item
            if st.kind == "let":
                v = self.node(st.expr, env, live)
                if st.target in self.facts:           # an invariant of the domain
                    lo, hi = self.facts[st.target]
                    fact = I.point(lo, len(live)).union(I.point(hi, len(live)))
                    v = Value(D(v.x.x.intersect(fact), v.x.c.intersect(fact), v.x.g, v.x.h),
                              v.L, v.r, v.size)
                env[st.target] = v
            elif st.kind == "set":
                env[st.target] = self.node(st.expr, env, live)
            elif st.kind == "return" and st.expr.op != "cast":
                env["return"] = self.node(st.expr, env, live)

    def chain(self, branches, env: dict, live):
        """if / else if / else: each body in the boxes where it may be taken;
        what they set, merged."""
        reach, merged, have = live.copy(), {}, {}
        for cond, body in branches:
            if cond is None:
                t, f = reach.copy(), np.zeros_like(reach)
            else:
                t, f = self.certain(cond, env, reach)
            maybe = reach & ~f
            inner = dict(env)
            self.block(body, inner, maybe)
            for k, v in inner.items():
                if env.get(k) is v:
                    continue
                if k not in merged:
                    merged[k], have[k] = v, maybe.copy()
                    continue
                both = have[k] & maybe
                # at a switch point the computed path may differ from the exact
                # one: |ŷ_i - y_j| <= e_i + |y_i - y_j|, the difference of the two
                # branches' exact values in the centred form (small where both
                # are forms of one function)
                apart = (v.x - merged[k].x).x.mag()
                if self.signs:                    # up to the sign left open
                    apart = np.minimum(apart, (v.x + merged[k].x).x.mag())
                e = up_sum(np.maximum(v.e, merged[k].e), apart)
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
    ((polynomial, (lo, hi)) pairs: |q|² of a unit quaternion input), so that
    its enclosure can be narrowed to them.  Once per program and domain."""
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


def run(program: tuple[Stmt, ...], inputs: dict, precision: str, known: dict | None = None):
    """({output target: Value}, bad boxes, reasons) of the body over the
    input enclosures ({array name: [D entries]}, over the same boxes);
    `known`: facts() of the program."""
    template = next(iter(inputs.values()))[0]
    a = Analysis(precision, template)
    a.facts = known or {}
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
    return out, a.bad, a.reasons + ([SIGN_OPEN] if a.signs else [])


# ------------------------------------------------- the code against the math
def _rational(v, template: D) -> D:
    """A SymPy number as a D: its float's ends, outward where it is not one."""
    f = float(v)
    exact = sp.Rational(f) == v
    lo, hi = (f, f) if exact else (float(down(f)), float(up(f)))
    n = len(template.x.lo)
    x = I.point(lo, n).union(I.point(hi, n))
    return D(x, x, [I.point(0.0, n) for _ in template.h], template.h)


def _math(e, env: dict, template: D) -> D:
    """A SymPy expression of the declaration's math, exactly, over the boxes."""
    if e.is_Symbol:
        return env[e.name]
    if e.is_Number:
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
    if isinstance(e, (sp.Max, sp.Min)) and len(args) == 2:
        return args[0].pick(args[1], isinstance(e, sp.Max))
    raise Unproved(f"the math holds what the comparison with it does not follow: {e.func}")


def _sympy(node: Node, known: dict):
    """The tree as a SymPy expression of the loaded entries, its literals at
    their binary values (exact rationals)."""
    op, a = node.op, node.args
    if op == "num":
        return sp.Rational(node.value)
    if op == "var":
        return known[node.text]
    if op == "neg":
        return -_sympy(a[0], known)
    if op in ("+", "-", "*", "/"):
        x, y = _sympy(a[0], known), _sympy(a[1], known)
        return {"+": x + y, "-": x - y, "*": x * y, "/": x / y}[op]
    if op == "call":
        name = node.text[:-1] if node.text.endswith("f") and node.text[:-1] in (
            "sqrt", "sin", "cos", "atan2", "fabs") else node.text
        args = [_sympy(x, known) for x in a]
        return {"sqrt": sp.sqrt, "sin": sp.sin, "cos": sp.cos, "atan2": sp.atan2,
                "fabs": sp.Abs}[name](*args)
    if op == "?:":
        cond, then, other = a
        if cond.op in ("<", ">", "<=", ">=") and \
                {_bare(x) for x in cond.args} == {_bare(then), _bare(other)}:
            larger = (_bare(then) == _bare(cond.args[0])) == (cond.op in (">", ">="))
            x, y = _sympy(then, known), _sympy(other, known)
            return sp.Max(x, y) if larger else sp.Min(x, y)
    raise Unproved(f"no SymPy form for {node}")


@functools.lru_cache(maxsize=None)
def _differences(f, precision: str, program: tuple) -> tuple:
    """Per output target, the code's exact value minus the declaration's
    math, simplified (0 where the code computes the math exactly: its
    literals are the math's constants): (target, difference)."""
    from .codegen.c import _targets
    from .geometry.piecewise import Choose
    from .geometry.series import PRECISIONS
    block = f.block(next(p for p in PRECISIONS if p.ctype == precision))
    if block.branches is not None or any(isinstance(x, Choose) for x in block.lets):
        raise Unproved("the math has branches: its comparison with the code is not done yet")
    plain = {s: sp.Symbol(s.name) for a in f.inputs for s in a.symbols()}
    math = {}
    for let in block.lets:
        math[let.symbol] = let.value.xreplace(math)
    known = {a.name: sp.Symbol(a.symbols()[0].name) for a in f.inputs if a.passing == "value"}
    code = {}
    for st in program:
        if st.kind == "load":
            known[st.target] = sp.Symbol(st.target)
        elif st.kind in ("let", "set"):
            known[st.target] = _sympy(st.expr, known)
            if st.kind == "set":
                code[st.target] = known[st.target]
        elif st.kind == "return" and st.expr.op != "cast":
            code["return"] = _sympy(st.expr, known)
        elif st.kind in ("if", "elif", "else"):
            raise Unproved("the code has branches: its comparison with the math is not done yet")
    out = []
    for target, e in zip(_targets(f), block.result):
        key = "return" if target == "return" else target
        if key in code:
            want = sp.sympify(e).xreplace(math).xreplace(plain)
            out.append((key, sp.simplify(sp.expand(code[key] - want))))
    return tuple(out)


def method_error(f, precision: str, program, inputs: dict) -> dict:
    """{output target: per box, a bound of |the code's exact value - the
    declaration's math|}: exactly 0 where the difference simplifies to 0 (the
    literals are the math's constants), else the difference in interval
    arithmetic over the boxes (a literal off the math's constant)."""
    template = next(iter(inputs.values()))[0]
    env = {s.name: d for a in f.inputs for s, d in zip(a.symbols(), inputs[a.name])}
    n = len(template.x.lo)
    return {key: np.zeros(n) if diff == 0 else _math(diff, env, template).x.mag()
            for key, diff in _differences(f, precision, program)}


# ------------------------------------------------------------- input domains
@dataclass(frozen=True)
class Domain:
    """The inputs as functions of a box of parameters: `make(params)` gives
    {array name: [D entries]}; `text` says it in words."""
    text: str
    box: tuple[tuple[float, float], ...]
    make: object
    invariants: tuple = ()      # (polynomial of the entries, (lo, hi) of its exact value)


def _grid(box, count: int):
    """The box cut into at most `count` boxes, the widest parameter halved
    first: (lo, hi), each (N, P)."""
    cuts = [1] * len(box)
    width = [hi - lo for lo, hi in box]
    while True:
        k = max(range(len(box)), key=lambda i: width[i] / cuts[i])
        if math.prod(cuts) * (cuts[k] + 1) // cuts[k] > count:
            break
        cuts[k] += 1
    index = np.stack(np.meshgrid(*[np.arange(n) for n in cuts], indexing="ij"), -1)
    index = index.reshape(-1, len(box))
    lo0 = np.array([b[0] for b in box])
    step = np.array([(hi - lo) / n for (lo, hi), n in zip(box, cuts)])
    lo = lo0 + index * step
    hi = np.where(index + 1 == np.array(cuts), np.array([b[1] for b in box]), lo + step)
    return lo, hi


def evaluate(program, domain: Domain, precision: str, lo, hi, batch: int = 2048, f=None):
    """{output name: per box, the largest bound of its entries}, inf in the
    boxes left unbounded; and the reasons.  In batches of boxes (memory).
    With `f`, the bound is of the error against f's declared math: the
    rounding error plus the difference of the code's exact value from it."""
    result: dict = {}
    reasons: list[str] = []
    known = facts(program, domain.invariants)
    for start in range(0, len(lo), batch):
        params = parameters(lo[start:start + batch], hi[start:start + batch])
        inputs = domain.make(params)
        out, bad, why = run(program, inputs, precision, known)
        reasons += why
        apart = {} if f is None else method_error(f, precision, program, inputs)
        part: dict = {}
        for target, v in out.items():
            name = target.lstrip("*").split("[")[0]
            e = v.e if f is None else up_sum(v.e, apart[target])
            e = np.where(bad | np.isnan(e), np.inf, e)
            part[name] = np.maximum(part.get(name, 0.0), e)
        for k, v in part.items():
            result.setdefault(k, []).append(v)
    return {k: np.concatenate(v) for k, v in result.items()}, reasons


def bound(program, domain: Domain, precision: str, start: int = 2048,
          budget: int = 50_000, rounds: int = 400, notes: list | None = None,
          f=None) -> dict:
    """{output name: the largest |error| of its entries} over the domain.
    The domain's box is cut into `start` boxes; then, round after
    round, the boxes whose bound is within 10% of the largest (for some
    output) are halved along their widest parameter, until the largest
    bounds have not fallen by 1% in twice as many rounds as there are
    parameters (each halved once), or `budget` boxes have been evaluated.
    Every box's bound holds for every input in it."""
    lo, hi = _grid(domain.box, start)
    got, reasons = evaluate(program, domain, precision, lo, hi, f=f)
    spent, best, stale = len(lo), None, 0
    for _ in range(rounds):
        worst = {k: float(v.max()) for k, v in got.items()}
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
        room = (budget - spent) // 2
        if room <= 0:
            break
        if split.sum() > room:                 # the worst `room` of them
            score = np.max(np.stack([v / worst[k] if worst[k] > 0 else 0 * v
                                     for k, v in got.items()]), axis=0)
            split = np.zeros(len(lo), bool)
            split[np.argsort(-score, kind="stable")[:room]] = True
        slo, shi = lo[split], hi[split]
        axis = np.argmax(shi - slo, axis=1)
        mid = (slo[np.arange(len(slo)), axis] + shi[np.arange(len(slo)), axis]) / 2
        left_hi, right_lo = shi.copy(), slo.copy()
        left_hi[np.arange(len(slo)), axis] = mid
        right_lo[np.arange(len(slo)), axis] = mid
        nlo, nhi = np.concatenate([slo, right_lo]), np.concatenate([left_hi, shi])
        new, why = evaluate(program, domain, precision, nlo, nhi, f=f)
        reasons += why
        spent += len(nlo)
        lo, hi = np.concatenate([lo[~split], nlo]), np.concatenate([hi[~split], nhi])
        got = {k: np.concatenate([v[~split], new[k]]) for k, v in got.items()}
    result = {k: float(v.max()) for k, v in got.items()}
    if not all(math.isfinite(e) for e in result.values()):
        raise Unproved("; ".join(sorted(set(reasons) - {SIGN_OPEN}))[:2000])
    if notes is not None and SIGN_OPEN in reasons:
        notes.append("up to the sign of the result where it is a choice (q or -q at a "
                     "rotation by pi)")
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


SPHERE = ((0.0, math.pi), (0.0, math.pi), (0.0, 2 * math.pi))


def domain(f, precision: str, scale: float = 1.0) -> Domain:
    """The inputs of the accuracy tests' bands, by their declared types: a
    quaternion of norm 1 to rounding (either sign), a rotation matrix
    orthogonal to rounding, a transform with such a rotation and a
    translation of entries up to `scale`; other vectors and matrices with
    entries up to `scale`."""
    slack = 4 * UNIT[precision]
    box, parts = [], []
    for a in f.inputs:
        parts.append((a, len(box)))
        if a.manifold in ("quat", "so3", "se3"):
            box += SPHERE
            if a.manifold == "se3":
                box += [(-scale, scale)] * 3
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
            else:
                out[a.name] = list(p[k:k + a.size])
        return out
    words = ", ".join(
        f"{a.name} a unit quaternion (to {slack:.1g} relative)" if a.manifold == "quat" else
        f"{a.name} a rotation (to {slack:.1g} relative)" if a.manifold == "so3" else
        f"{a.name} a rigid transform (rotation to {slack:.1g} relative, |t_i| <= {scale:g})"
        if a.manifold == "se3" else f"|{a.name}_i| <= {scale:g}" for a in f.inputs)
    invariants = {}
    for a in f.inputs:                                   # |q|² of a unit quaternion
        if a.manifold == "quat":
            norm2 = sum(sp.Symbol(x.name) ** 2 for x in a.symbols())
            invariants[sp.expand(norm2)] = (float(down((1 - slack) ** 2)),
                                            float(up((1 + slack) ** 2)))
    return Domain(words, tuple(box), make, tuple(invariants.items()))


# ------------------------------------------------------------- the catalogue
ROOT = Path(__file__).resolve().parent.parent
OUT = "generated/report/bounds.json"
CODE = "generated/report/bounds-code.json"
SERIES = re.compile(r"olynomial|Taylor|series")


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
    parts = [f"{'the result' if k == 'return' else k} "
             + (f"{v['bound']:.2g} ({v['bound'] / UNIT[precision]:.1f} u)" if v["bound"]
                else "exact") for k, v in entry.items()]
    domain = next(iter(entry.values()))["domain"]
    return f"{', '.join(parts)}; for {domain}"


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


def approximations(program) -> bool:
    """Does the code hold a polynomial approximation (whose truncation this
    analysis does not bound yet)?  Two or more distinct literals of 10
    significant digits or more, besides π and the smallest normal number,
    are the coefficients of one."""
    known = {repr(math.pi), str(np.float32(math.pi)) + "F", "2.2250738585072014e-308",
             "1.1754944e-38F"}
    long = set()
    for st in program:
        for n in (st.expr.nodes() if st.expr is not None else ()):
            digits = re.sub(r"[eE].*|F$|[.\-]", "", n.text).lstrip("0")
            if n.op == "num" and len(digits) >= 10 and n.text not in known:
                long.add(n.text)
    return len(long) >= 2 or any(st.kind == "comment" and SERIES.search(st.text)
                                 for st in program)


def of_function(f, precision: str, variant) -> dict:
    """bounds.json's entry of one function in one precision: {output:
    {"bound", "domain", "libm"}}, or {"unproved": why}."""
    program = variant.program
    if approximations(program):
        return {"unproved": "a polynomial approximation: its truncation is not bounded yet"}
    d = domain(f, precision)
    notes: list = []
    try:
        got = bound(program, d, precision, start=1024, budget=12_000, notes=notes, f=f)
    except Unproved as e:
        return {"unproved": str(e)[:300]}
    if max(got.values()) > 1e4 * UNIT[precision]:
        worst = max(got.values())
        return {"unproved": f"the bound found, {worst:.2g} ({worst / UNIT[precision]:.2g} u), "
                            f"is too loose to state: switch points or sign choices the "
                            f"analysis does not follow closely yet"}
    text = "; ".join([d.text] + notes)
    return {k: {"bound": float(f"{e:.3g}") if e > 0 else 0.0, "domain": text, "libm": LIBM_TEXT}
            for k, e in got.items()}


def _one(name: str):
    from .catalogue import functions
    from .codegen import c
    f = next(g for g in functions() if g.name == name)
    out, code = {}, {}
    with np.errstate(all="ignore"):
        for v in c.view(f, "rbm_").variants:
            precision = "double" if v.ctype == "double" else "float"
            out[precision] = of_function(f, precision, v)
            code[_key(name, v)] = fingerprint(v)
    return name, out, code


def main() -> None:
    """make bounds: generated/report/bounds.json for the whole catalogue."""
    import multiprocessing
    import time
    from .catalogue import functions
    start = time.time()
    names = [f.name for f in functions()]
    with multiprocessing.Pool(2) as pool:
        results = pool.map(_one, names, chunksize=1)
    bounds_, code = {}, {}
    for name, out, fingerprints in results:
        bounds_[name] = out
        code.update(fingerprints)
    (ROOT / OUT).write_text(json.dumps(bounds_, indent=1, sort_keys=True) + "\n")
    (ROOT / CODE).write_text(json.dumps(code, indent=1, sort_keys=True) + "\n")
    proved = sum(1 for v in bounds_.values() for p in v.values() if "unproved" not in p)
    print(f"bounds of {proved} of {2 * len(names)} functions and precisions proved, "
          f"written {OUT} ({time.time() - start:.0f} s)")


if __name__ == "__main__":
    main()
