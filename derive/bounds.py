"""Proved rounding-error bounds of the emitted C.

The analysis reads a function's emitted body as an operation tree
(codegen/program.py: the C the compiler sees, in its order of evaluation)
and runs it in ball arithmetic (python-flint's arb) over a box of inputs:
each value is a pair (X, E), X an enclosure of its exact real value, E an
upper bound of |computed − exact|.  For an operation z = f(x, y) computed as
ẑ = fl(f(x̂, ŷ)), with x̂ ∈ X + [−Ex, Ex] (the enlarged enclosure Xc):

    |ẑ − z| ≤ |f(x̂, ŷ) − f(x, y)| + |fl(w) − w|,  w = f(x̂, ŷ),

the first term bounded by the mean value theorem (sup |∂f/∂x| over Xc times
Ex, and so on: for a product |x̂| Ey + |y| Ex), the second by u |w| for the
correctly rounded + − × / and sqrt (IEEE 754, round to nearest, no
contraction: the documented builds), by 2k u |w| for a libm function within k
ulps (LIBM), plus η, half the smallest subnormal, for an underflow.  Every
step is an enclosure, so E bounds the error for every input in the box: not
a first-order estimate.  The box is split (branch and bound on the largest
bound) until the bound of the worst box stops falling.

"Exact" is the real value of the same operation tree on the same
floating-point input, the literals at their binary values: for the
closed-form code of this module, the closed form itself.  Inputs off the
manifold (a matrix orthogonal only to rounding, a quaternion of norm 1 to
rounding) are in the domain: the box encloses them.

So far the analysis follows code without branches on the input (a max or
min, and a branch whose side is certain over the box, are followed); where
it cannot, it raises Unproved, saying what it could not follow.  Each box's
bound is tight (within a factor 2 to 4 of the worst error measured in small
boxes: tests/test_bounds.py); over a whole domain the boxes must be small
for that, which is the work still to do (issue #20).  Needs python-flint
(the `test` extra).
"""
from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
from flint import arb, ctx

from .codegen.program import Node, Stmt

ctx.prec = 80
UNIT = {"double": 2.0 ** -53, "float": 2.0 ** -24}           # unit roundoff u
ETA = {"double": 2.0 ** -1075, "float": 2.0 ** -150}         # half the smallest subnormal
# libm accuracy in ulps, the largest of glibc's documented maxima (x86_64, aarch64)
# and newlib's: sqrt is correctly rounded (IEEE 754)
LIBM = {"sin": 1, "cos": 1, "atan": 1, "atan2": 2, "acos": 1, "asin": 1}
LIBM_TEXT = ("sqrt correctly rounded; sin, cos, atan within 1 ulp, atan2 within 2 ulps "
             "(glibc's documented maxima)")


class Unproved(Exception):
    """The analysis cannot bound this function on this box (a branch it
    cannot follow, a division by an enclosure of 0)."""


class D:
    """A quantity over the box of parameters being analysed: `x` encloses its
    values, `c` its value at the box's centre (a narrow ball), `g` its
    gradient in the parameters over the box (None: not known).  x is
    intersected with the centred form c + g (p - centre), which follows the
    dependencies that plain interval arithmetic loses (|q|^2 of a unit
    quaternion stays within O(h^2) of 1 on a box of width h)."""
    __slots__ = ("x", "c", "g")
    H: tuple = ()                       # the half-widths of the box, set by `bound`

    def __init__(self, x: arb, c: arb, g):
        if g is not None:
            centred = c + sum((gi * arb(0, h) for gi, h in zip(g, D.H)), arb(0))
            if x.overlaps(centred):
                x = x.intersection(centred)
        self.x, self.c, self.g = x, c, g

    @staticmethod
    def const(v) -> "D":
        v = arb(v)
        return D(v, v, tuple(arb(0) for _ in D.H))

    @staticmethod
    def of(v) -> "D":
        return v if isinstance(v, D) else D.const(v)

    def _grad(self, other, f):
        return None if self.g is None or other.g is None else \
            tuple(f(a, b) for a, b in zip(self.g, other.g))

    def __add__(self, o):
        o = D.of(o)
        return D(self.x + o.x, self.c + o.c, self._grad(o, lambda a, b: a + b))

    __radd__ = __add__

    def __neg__(self):
        return D(-self.x, -self.c, None if self.g is None else tuple(-a for a in self.g))

    def __sub__(self, o):
        return self + (-D.of(o))

    def __rsub__(self, o):
        return D.of(o) + (-self)

    def __mul__(self, o):
        o = D.of(o)
        return D(self.x * o.x, self.c * o.c,
                 self._grad(o, lambda a, b: self.x * b + o.x * a))

    __rmul__ = __mul__

    def __truediv__(self, o):
        o = D.of(o)
        q = self.x / o.x
        return D(q, self.c / o.c, self._grad(o, lambda a, b: (a - q * b) / o.x))

    def chain(self, x: arb, c: arb, d: arb | None) -> "D":
        """f(self), with f's values x over the box, c at the centre and its
        derivative d over the box."""
        g = None if self.g is None or d is None else tuple(d * a for a in self.g)
        return D(x, c, g)

    def sin(self):
        return self.chain(self.x.sin(), self.c.sin(), self.x.cos())

    def cos(self):
        return self.chain(self.x.cos(), self.c.cos(), -self.x.sin())

    def widen(self, r) -> "D":
        """Plus an independent error of at most r (the rounding of an input)."""
        r = arb(0, float(arb(r).upper()))
        return D(self.x + r, self.c + r, self.g)


def _mag(a) -> arb:
    a = a.x if isinstance(a, D) else a
    return arb(abs(a).upper())


def _low(a) -> arb:
    """The least |value| in a (0 if it holds 0)."""
    a = a.x if isinstance(a, D) else a
    lo, hi = a.lower(), a.upper()
    return arb(0) if lo <= 0 <= hi else arb(min(abs(lo), abs(hi)).lower())


@dataclass(frozen=True)
class Value:
    x: D            # the exact value over the box
    e: arb          # bounds |computed - exact| (a non-negative ball)

    @property
    def wide(self) -> D:
        """Encloses the computed value."""
        return self.x.widen(self.e)


class Analysis:
    def __init__(self, precision: str):
        self.u, self.eta = arb(UNIT[precision]), arb(ETA[precision])
        self.single = precision == "float"

    def rounded(self, x: D, prop: arb, w: D, ulps: float | None = None) -> Value:
        """The value x (exact), its error propagated from the arguments
        `prop`, the operation's result on the computed arguments lying in w,
        rounded correctly (or by a libm function within `ulps`)."""
        k = self.u if ulps is None else 2 * ulps * self.u
        return Value(x, prop + k * _mag(w) + self.eta)

    def node(self, n: Node, env: dict) -> Value:
        op, a = n.op, n.args
        if op == "num":
            v = np.float32(n.text[:-1]) if n.text.endswith("F") else float(n.text)
            return Value(D.const(float(v)), arb(0))
        if op == "var":
            return env[n.text]
        if op == "neg":
            v = self.node(a[0], env)
            return Value(-v.x, v.e)
        if op in ("+", "-", "*", "/"):
            return self.binary(n, self.node(a[0], env), self.node(a[1], env))
        if op == "call":
            return self.call(n.text[:-1] if self.single else n.text,
                             [self.node(x, env) for x in a], n)
        if op == "?:":
            return self.select(n, env)
        raise Unproved(f"an operation the analysis does not follow: {n}")

    def binary(self, n: Node, p: Value, q: Value) -> Value:
        op, (left, right) = n.op, n.args
        if op in ("+", "-"):
            x, w = (p.x + q.x, p.wide + q.wide) if op == "+" else (p.x - q.x, p.wide - q.wide)
            if _zero(left) or _zero(right):                  # x + 0.0 is x
                return Value(x, p.e + q.e)
            return self.rounded(x, p.e + q.e, w)
        if op == "*":
            prop = _mag(p.wide) * q.e + _mag(q.x) * p.e
            if _power_of_two(left) or _power_of_two(right):  # exact, but for underflow
                return Value(p.x * q.x, prop + self.eta)
            return self.rounded(p.x * q.x, prop, p.wide * q.wide)
        if _low(q.wide) <= 0:
            raise Unproved(f"a division by an enclosure of 0: {n}")
        prop = p.e / _low(q.wide) + _mag(p.x) * q.e / (_low(q.wide) * _low(q.x))
        if _power_of_two(right):
            return Value(p.x / q.x, prop + self.eta)
        return self.rounded(p.x / q.x, prop, p.wide / q.wide)

    def call(self, name: str, args: list[Value], n: Node) -> Value:
        v = args[0]
        if name == "sqrt":
            x, w = _sqrt(v.x), _sqrt(v.wide)
            low = _low(w) + _low(x)          # |sqrt a - sqrt b| = |a - b| / (sqrt a + sqrt b)
            prop = v.e.sqrt() if low <= 0 else min(v.e.sqrt(), v.e / low,
                                                   key=lambda b: b.upper())
            return self.rounded(x, arb(prop.upper()), w)
        if name in ("sin", "cos"):
            slope = (v.wide.cos() if name == "sin" else v.wide.sin())
            f = getattr(D, name)
            return self.rounded(f(v.x), _mag(slope) * v.e, f(v.wide), LIBM[name])
        if name == "atan2":
            y, x = args
            r2 = _low(y.wide) ** 2 + _low(x.wide) ** 2
            if r2 <= 0:
                raise Unproved(f"atan2 of an enclosure of (0, 0): {n}")
            prop = (_mag(x.wide) * y.e + _mag(y.wide) * x.e) / r2
            return self.rounded(_atan2(y.x, x.x), prop, _atan2(y.wide, x.wide), LIBM[name])
        if name == "fabs":
            return Value(_abs(v.x), v.e)
        raise Unproved(f"a call the analysis does not follow: {n}")

    def select(self, n: Node, env: dict) -> Value:
        """c ? a : b: the side c takes where it is certain over the enlarged
        enclosures; else, for (a > b ? a : b) and the like, max or min, whose
        error is at most the larger of a's and b's."""
        cond, then, other = n.args
        try:
            return self.node(then if self.certain(cond, env) else other, env)
        except Unproved:
            sides = {str(_bare(x)) for x in cond.args} if cond.op in ("<", ">", "<=", ">=") \
                else set()
            if sides != {str(_bare(then)), str(_bare(other))}:
                raise
        p, q = self.node(then, env), self.node(other, env)
        larger = (str(_bare(then)) == str(_bare(cond.args[0]))) == (cond.op in (">", ">="))
        return Value(_pick(p.x, q.x, max if larger else min), arb(max(p.e.upper(), q.e.upper())))

    def certain(self, cond: Node, env: dict) -> bool:
        if cond.op in (">", "<", ">=", "<="):
            p, q = (self.node(x, env).wide.x for x in cond.args)
            d = p - q if cond.op in (">", ">=") else q - p
            if d.lower() > 0:
                return True
            if d.upper() < 0 or (d.upper() <= 0 and cond.op in (">", "<")):
                return False
        if cond.op == "var" and cond.text not in env:      # a Jacobian's pointer
            return True
        if cond.op == "||" and all(x.op == "var" and x.text not in env for x in cond.args):
            return True
        raise Unproved(f"a condition whose side the box does not decide: {cond}")


def _zero(node: Node) -> bool:
    return node.op == "num" and float(node.text.rstrip("F")) == 0


def _power_of_two(node: Node) -> bool:
    """2 x, 0.5 x: exact but for underflow."""
    if node.op != "num":
        return False
    v = float(node.text.rstrip("F"))
    return v > 0 and math.frexp(v)[0] == 0.5


def _between(lo: arb, hi: arb) -> arb:
    """A ball that holds [lo, hi] (arb's lower and upper are exact balls)."""
    return arb(0) if hi < lo else arb((lo + hi) / 2, arb((hi - lo) / 2).upper())


def _nonneg(a: arb) -> arb:
    """a ∩ [0, ∞): the argument of a square root, exactly non-negative."""
    return arb(0) if a.upper() <= 0 else _between(max(a.lower(), arb(0)), a.upper())


def _sqrt(v: D) -> D:
    x = _nonneg(v.x).sqrt()
    d = None if _low(x) <= 0 else 1 / (2 * x)
    return v.chain(x, _nonneg(v.c).sqrt(), d)


def _atan2(y: D, x: D) -> D:
    r2 = y.x * y.x + x.x * x.x
    g = None if y.g is None or x.g is None or _low(r2) <= 0 else \
        tuple((x.x * gy - y.x * gx) / r2 for gy, gx in zip(y.g, x.g))
    return D(arb.atan2(y.x, x.x), arb.atan2(y.c, x.c), g)


def _abs(v: D) -> D:
    if v.x.lower() >= 0:
        return v
    if v.x.upper() <= 0:
        return -v
    g = None if v.g is None else tuple(arb(0, _mag(a).upper()) for a in v.g)
    return D(abs(v.x), abs(v.c), g)


def _pick(p: D, q: D, pick) -> D:
    """max or min of p and q: its gradient is one of theirs (their union)."""
    x = _between(pick(p.x.lower(), q.x.lower()), pick(p.x.upper(), q.x.upper()))
    c = _between(pick(p.c.lower(), q.c.lower()), pick(p.c.upper(), q.c.upper()))
    g = None if p.g is None or q.g is None else tuple(a.union(b) for a, b in zip(p.g, q.g))
    return D(x, c, g)


def _bare(n: Node) -> Node:
    return Node(n.op, n.args, n.text)


def run(program: tuple[Stmt, ...], inputs: dict, precision: str) -> dict:
    """{output target: Value} of the body over the input enclosures
    (`inputs`: {array name: [arb entries]})."""
    a = Analysis(precision)
    env: dict = {}
    out: dict = {}
    skip: list[bool] = []                 # per open `if`: are we in a branch not taken
    taken: list[bool] = []
    for st in program:
        if st.kind in ("if", "elif", "else"):
            if st.kind == "if":
                skip.append(False)
                taken.append(False)
                live = not any(skip[:-1])
            else:
                live = not any(skip[:-1])
            if not live or taken[-1]:
                skip[-1] = True
                continue
            ok = True if st.kind == "else" else a.certain(st.expr, env)
            skip[-1], taken[-1] = not ok, taken[-1] or ok
            continue
        if st.kind == "close":
            if skip:
                skip.pop()
                taken.pop()
            continue
        if any(skip) or st.kind in ("declare", "comment", "void", "open"):
            continue
        if st.kind == "load":
            name, index = st.source[:-1].split("[")
            env[st.target] = Value(D.of(inputs[name][int(index)]), arb(0))
        elif st.kind == "let":
            env[st.target] = a.node(st.expr, env)
        elif st.kind == "set":
            value = a.node(st.expr, env)
            (out if ("[" in st.target or st.target.startswith("*")) else env)[st.target] = value
        elif st.kind == "return" and st.expr.op != "cast":
            out["return"] = a.node(st.expr, env)
    return out


# ------------------------------------------------------------- input domains
def ball(lo: float, hi: float) -> arb:
    return arb((lo + hi) / 2, (hi - lo) / 2)


@dataclass(frozen=True)
class Domain:
    """The inputs as functions of a box of parameters: `make(params)` gives
    {array name: [arb entries]}, `box` the parameters' ranges, `keep(params)`
    False where a box holds no input of the domain; `text` says it in words."""
    text: str
    box: tuple[tuple[float, float], ...]
    make: object
    keep: object = None


def _grid(box, width: float):
    """The box cut into boxes of at most `width` along each parameter."""
    cuts = [max(1, math.ceil((hi - lo) / width)) for lo, hi in box]
    for index in np.ndindex(*cuts):
        yield tuple((lo + (hi - lo) * i / n, lo + (hi - lo) * (i + 1) / n)
                    for (lo, hi), i, n in zip(box, index, cuts))


def bound(program, domain: Domain, precision: str, splits: int = 400,
          grid: float = math.inf) -> dict:
    """{output name: the largest |error| of its entries} over the domain:
    the domain's box cut into boxes of at most `grid`, then branch and bound:
    `splits` times, the box whose bound is largest split in two along its
    widest parameter.  Every box's bound holds for every input in it, so the
    largest over the boxes holds for the domain."""
    def evaluate(box):
        D.H = tuple((hi - lo) / 2 for lo, hi in box)
        params = [D(ball(lo, hi), arb((lo + hi) / 2),
                    tuple(arb(int(i == k)) for i in range(len(box))))
                  for k, (lo, hi) in enumerate(box)]
        if domain.keep is not None and not domain.keep(params):
            return None
        try:
            out = run(program, domain.make(params), precision)
        except Unproved as e:
            reasons.append(str(e))
            return {"": math.inf}
        return {t: float(v.e.upper()) for t, v in out.items()}

    heap, reasons = [], []
    counter = 0

    def push(box):
        nonlocal counter
        got = evaluate(box)
        if got is not None:
            counter += 1
            heapq.heappush(heap, (-max(got.values()), counter, box, got))
    for box in _grid(domain.box, grid):
        push(box)
    for _ in range(splits):
        if not heap:
            break
        box = heapq.heappop(heap)[2]
        i = max(range(len(box)), key=lambda k: box[k][1] - box[k][0])
        lo, hi = box[i]
        mid = (lo + hi) / 2
        for half in ((lo, mid), (mid, hi)):
            push(box[:i] + (half,) + box[i + 1:])
    result: dict = {}
    for _, _, _, got in heap:
        if "" in got:
            raise Unproved(reasons[-1])
        for t, e in got.items():
            name = t.lstrip("*").split("[")[0]
            result[name] = max(result.get(name, 0.0), e)
    return result


def _on_sphere(a: D, b: D, c: D) -> list[D]:
    """A unit quaternion in hyperspherical coordinates: a, b in [0, π], c in [0, 2π]."""
    sa, sb = a.sin(), b.sin()
    return [a.cos(), sa * b.cos(), sa * sb * c.cos(), sa * sb * c.sin()]


def _rounded(entries, slack: float) -> list[D]:
    """The entries, each widened by `slack` relative: the float input that
    rounds them (and any drift of that size)."""
    return [x.widen(_mag(x) * slack) for x in entries]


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
        if a.manifold in ("quat", "so3", "se3"):
            start = len(box)
            box += SPHERE
            parts.append((a, start))
            if a.manifold == "se3":
                box += [(-scale, scale)] * 3
        else:
            parts.append((a, len(box)))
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
                    t = p[k + 3:k + 6]
                    out[a.name] = R[0:3] + [t[0]] + R[3:6] + [t[1]] + R[6:9] + [t[2]] + \
                        [D.const(0), D.const(0), D.const(0), D.const(1)]
            else:
                out[a.name] = list(p[k:k + a.size])
        return out
    words = ", ".join(
        f"{a.name} a unit quaternion (to {slack:.1g} relative)" if a.manifold == "quat" else
        f"{a.name} a rotation (to {slack:.1g} relative)" if a.manifold == "so3" else
        f"{a.name} a rigid transform (rotation to {slack:.1g} relative, |t_i| <= {scale:g})"
        if a.manifold == "se3" else f"|{a.name}_i| <= {scale:g}" for a in f.inputs)
    return Domain(words, tuple(box), make)
