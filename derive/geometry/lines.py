"""Plücker lines and dual vectors (001 §1.4): a line L = s + ε s0 with a unit
direction s and the moment s0 = c × s of any of its points c (001 eq. 1.25), six
numbers (s, s0); a dual vector or screw S = v + ε w is any six numbers (v, w).

Two lines are parallel, for the functions of two lines, when |s1 × s2|² ≤ ε
for their unit directions (ε the machine epsilon: sin α below 1.5e-8 in
double, 3.5e-4 in float): the common normal's feet would be more than
|c2 − c1|/√ε away and the distance along it would have lost half its digits,
so the functions switch to the parallel case there.
"""
from __future__ import annotations

import math
from typing import Callable

import sympy as sp

from . import se3
from .se3 import named
from .functions import zero_if_finite
from .piecewise import Block, Let, flat, leaf, select
from .series import Precision
from .so3 import hat, norm

ONE = sp.Integer(1)


def parts(L) -> tuple[sp.Matrix, sp.Matrix]:
    """(v, w): the real part (direction) and the dual part (moment) of L."""
    return sp.Matrix(L[:3]), sp.Matrix(L[3:])


def epsilon(precision: Precision) -> sp.Rational:
    """The machine epsilon 2u: the tolerance of the parallel test."""
    return 2 * precision.unit_roundoff


def zeros(n: int, nan_of=()) -> tuple:
    """n zeros; the first is NaN when an entry of `nan_of` is not (so that a
    documented zero result does not hide a non-finite input)."""
    return (sum((zero_if_finite(x) for x in nan_of), sp.Integer(0)),) + (0,) * (n - 1)


def unit_or_status(d, body, zero_result, precision: Precision, name: str = "n2",
                   labels=("zero direction: status 1", "regular")) -> Block:
    """`body(r, n2)` with r = 1/|d| and n2 = |d|², then status 0; or, where
    |d|² is below the smallest normal number (d = 0 or underflowing),
    `zero_result` and status 1."""
    n2, n2p, r = sp.symbols(f"{name} {name}_pos inv_{name}", real=True)
    regular = body(r, n2p).after([Let(n2p, n2, safe=ONE), Let(r, 1 / sp.sqrt(n2p))])
    return select(
        (n2 < precision.tiny, leaf(tuple(zero_result) + (1,)), labels[0]),
        (sp.true, regular.map(lambda res: tuple(res) + (0,)), labels[1]),
        lets=[Let(n2, (d.T * d)[0])])


def through(p, d, moment, precision: Precision) -> Block:
    """L = (s, moment/|d|), s = d/|d| (001 eq. 1.25); L = 0 and status 1 where d = 0."""
    return unit_or_status(d, lambda r, n2: leaf(flat(r * d) + flat(r * moment)),
                          zeros(6, list(p) + list(d)), precision)


def from_point_dir(p, d, precision: Precision) -> Block:
    """The line through p along d (001 eq. 1.25): s = d/|d|, s0 = p × s."""
    p, d = sp.Matrix(p), sp.Matrix(d)
    return through(p, d, p.cross(d), precision)


def from_points(p, q, precision: Precision) -> Block:
    """The line through p and q, directed from p to q (001 eq. 1.25).

    s = (q − p)/|q − p|, s0 = a × s with a the one of p, q nearer the origin
    (p × s = q × s): the moment's error is then about u min(|p|, |q|).
    Formed as p × q/|q − p| it would be u |p| |q|/|q − p|, which for close
    points far out loses all digits (points 5e3 out and 1e-4 apart: 9e-9
    relative); q − p is exact for such points."""
    p, q, e = sp.Matrix(p), sp.Matrix(q), named("e")
    pp, qq = sp.symbols("pp qq", real=True)

    def base(a):
        return through(a, e, a.cross(e), precision)
    return select((pp <= qq, base(p), "|p| <= |q|: s0 = p x s"),
                  (sp.true, base(q), "|q| < |p|: s0 = q x s"),
                  lets=[Let(e[i], q[i] - p[i]) for i in range(3)]
                  + [Let(pp, p.dot(p)), Let(qq, q.dot(q))])


def closest_point(L, precision: Precision) -> Block:
    """The point of the axis of L = v + ε w closest to the origin (001 eq. 1.32).

    c = v × w/(v·v); for a line, the foot of the perpendicular from the origin."""
    v, w = parts(L)
    return unit_or_status(v, lambda r, n2: leaf(flat(v.cross(w) / n2)), zeros(3, w), precision)


def axis(v, w, body) -> Callable:
    """body(s, s0, m, k) for the screw v + ε w = m s + ε (m s0 + m k s) (001 eq. 1.31),
    given r = 1/|v| and n2 = |v|²: m = |v|, k = v·w/|v|², s = r v,
    s0 = r (w − k v)."""
    k = sp.Symbol("pitch", real=True)
    def of(r, n2):
        return leaf(tuple(body(r * v, r * (w - k * v), n2 * r, k)), lets=[Let(k, v.dot(w) / n2)])
    return of


def normalize(L, precision: Precision) -> Block:
    """The line of the axis of L = v + ε w, the pitch dropped (001 eq. 1.31–1.32).

    s = v/|v|, s0 = c × s with c = v × w/|v|², i.e. (w − (w·s) s)/|v|: the moment's
    part along v (the pitch) is dropped."""
    v, w = parts(L)
    return unit_or_status(v, axis(v, w, lambda s, s0, m, k: flat(s) + flat(s0)),
                          zeros(6, w), precision)


PAIR_DEGREE = 5      # the catalogue degree of the functions of two lines, and of point_distance


def unit(L, name: str, precision: Precision) -> tuple[list, sp.Matrix, sp.Matrix]:
    """(lets, s, w): L scaled to a unit direction, s = v/|v| and w = w/|v|,
    with |v| taken as at least 1/B, B the entry bound of PAIR_DEGREE (1e60 in
    double, 1e6 in float): then every entry the functions of lines form stays
    below B^4, finite."""
    v, w = parts(L)
    s, m = named(f"s{name}_"), named(f"w{name}_")
    r = sp.Symbol(f"inv_{name}", real=True)
    floor = sp.Integer(10) ** (-2 * round(math.log10(precision.entry_bound(PAIR_DEGREE))))
    return ([Let(r, 1 / sp.sqrt(sp.Max(v.dot(v), floor)))]
            + [Let(s[i], r * v[i]) for i in range(3)] + [Let(m[i], r * w[i]) for i in range(3)],
            s, m)


def point_distance(L, p, precision: Precision) -> Block:
    """The distance from p to the axis of L = v + ε w (001 eq. 1.32).

    |s × (w − p × s)| for L scaled to a unit direction s (unit), as
    v × (w − p × v) = |v|² (c − p) across v."""
    lets, s, w = unit(L, "", precision)
    p = sp.Matrix(p)
    x = named("x")
    return norm(precision)(flat(x)).after(
        lets + [Let(x[i], e) for i, e in enumerate(s.cross(w - p.cross(s)))])


# ------------------------------------------------------------- two lines
def pair(L1, L2, precision: Precision, parallel: Block, skew: Block, switch) -> Block:
    """`skew` where |s1 × s2|² > switch, else `parallel`, with the lines
    scaled to unit directions s1, s2 (unit) and x = s1 × s2, n2 = |x|², c1, c2
    (001 eq. 1.32) and r = c2 − c1 in scope."""
    lets1, s1, w1 = unit(L1, "1", precision)
    lets2, s2, w2 = unit(L2, "2", precision)
    x, c1, c2, r = named("x"), named("c1_"), named("c2_"), named("r")
    n2 = sp.Symbol("n2", real=True)
    return select(
        (n2 > switch, skew, "not parallel"),
        (sp.true, parallel, "parallel"),
        lets=lets1 + lets2
        + [Let(x[i], e) for i, e in enumerate(s1.cross(s2))] + [Let(n2, x.dot(x))]
        + [Let(c1[i], e) for i, e in enumerate(s1.cross(w1))]
        + [Let(c2[i], e) for i, e in enumerate(s2.cross(w2))]
        + [Let(r[i], c2[i] - c1[i]) for i in range(3)])


def distance(L1, L2, precision: Precision) -> Block:
    """The distance between two lines, along their common normal (001 eq. 1.29).

    |(c2 − c1)·(s1 × s2)|/|s1 × s2| with c1, c2 of eq. 1.32: for lines, the dual
    part −a sin α of L1·L2 over sin α.  Its error grows like u |c2 − c1|/sin α
    but never beyond |c2 − c1|, so it serves down to sin α = 4u; below, the
    lines are parallel to working precision: |s1 × (c2 − c1)|.  Dual vectors
    that are not lines are read through their axes."""
    s1 = named("s1_")
    x, r, y = named("x"), named("r"), named("y")
    n2, n2p = sp.symbols("n2 n2_pos", real=True)
    skew = leaf((sp.Abs(r.dot(x)) / sp.sqrt(n2p),), lets=[Let(n2p, n2, safe=ONE)])
    parallel = norm(precision)(flat(y)).after(
        [Let(y[i], e) for i, e in enumerate(s1.cross(r))])
    return pair(L1, L2, precision, parallel, skew, (4 * precision.unit_roundoff) ** 2)


PARALLEL_SIN = "sin(alpha) <= 4 u"     # line_distance's parallel case, u the unit roundoff


def angle(L1, L2, precision: Precision) -> Block:
    """The angle α ∈ [0, π] between the directions of two lines (001 eq. 1.29).

    α = atan2(|s1 × s2|, s1·s2), as L1·L2 = cos α − ε a sin α."""
    s1, _ = parts(L1)
    s2, _ = parts(L2)
    sin_a = sp.Symbol("sin_alpha", real=True)
    cos_a = sp.Symbol("cos_alpha", real=True)
    return norm(precision)(flat(s1.cross(s2))).map(lambda n: leaf(
        (sp.atan2(sin_a, cos_a) + zero_if_finite(sin_a) + zero_if_finite(cos_a),),
        lets=[Let(sin_a, n[0]), Let(cos_a, s1.dot(s2))]))


def common_normal(L1, L2, precision: Precision) -> Block:
    """The common normal N of two lines, and its feet p1 on L1, p2 on L2 (001 eq. 1.30).

    N = n + ε p1 × n (001 §1.4.2), with the lines scaled to unit directions.
    Not parallel (|s1 × s2|² > DBL_EPSILON, FLT_EPSILON in float): n = (s1 × s2)/|s1 × s2|; p_i = c_i + t_i s_i with
    t1 = ((r × s2)·x)/|x|², t2 = ((r × s1)·x)/|x|², x = s1 × s2, r = c2 − c1 (the
    normal equations of min |p2 − p1|).  Then a = (p2 − p1)·n is the signed
    distance of eq. 1.29–1.30.  Parallel (status 1): the normal through p1 = c1,
    L1's point closest to the origin; p2 its foot on L2.  Coincident (status 2:
    parallel and |p2 − p1|² ≤ DBL_EPSILON (|c1|² + |c2|²) + DBL_MIN, the
    parallel test's relative tolerance √ε for the distance too): N = 0,
    p1 = c1, p2 its foot.  Two lines built from different points of one line
    (up to 1e6 times |c| from c) are coincident: rounding moves them apart by
    about u times the points' distance from the origin.
    """
    s1, s2 = named("s1_"), named("s2_")
    x, c1, c2, r = named("x"), named("c1_"), named("c2_"), named("r")
    p1, p2, e, n = named("p1_"), named("p2_"), named("e"), named("m")
    n2, n2p, t1, t2, ee, eep, cc, inv, k = sp.symbols(
        "n2 n2_pos u1 u2 ee ee_pos cc inv_n f2", real=True)

    def normal(m, m2):
        """(n, p1 × n) + feet with n = m/|m|, |m|² = m2 (safe 1)."""
        return leaf(flat(n) + flat(p1.cross(n)) + flat(p1) + flat(p2), lets=[
            Let(inv, 1 / sp.sqrt(m2))] + [Let(n[i], m[i] * inv) for i in range(3)])
    skew = normal(x, n2p).after(
        [Let(n2p, n2, safe=ONE), Let(t1, r.cross(s2).dot(x) / n2p),
         Let(t2, r.cross(s1).dot(x) / n2p)]
        + [Let(p1[i], c1[i] + t1 * s1[i]) for i in range(3)]
        + [Let(p2[i], c2[i] + t2 * s2[i]) for i in range(3)]).map(lambda res: res + (0,))
    eps = epsilon(precision)
    parallel = select(
        (ee <= eps * cc + precision.tiny,
         leaf(zeros(6, list(p2)) + flat(p1) + flat(p2) + (2,)), "coincident: N = 0, status 2"),
        (sp.true, normal(e, eep).after([Let(eep, ee, safe=ONE)]).map(lambda res: res + (1,)),
         "parallel: status 1"),
        lets=[Let(k, -r.dot(s2))] + [Let(p1[i], c1[i]) for i in range(3)]
        + [Let(p2[i], c2[i] + k * s2[i]) for i in range(3)]
        + [Let(e[i], p2[i] - p1[i]) for i in range(3)]
        + [Let(ee, e.dot(e)), Let(cc, c1.dot(c1) + c2.dot(c2))])
    return pair(L1, L2, precision, parallel, skew, epsilon(precision))


def transform(T, L) -> tuple:
    """The line L moved by T, by the dual orthogonal matrix [R] + ε [D][R] (001 eq. 1.36–1.38).

    (R s, R s0 + d × R s) for T = [[R, d], [0, 1]] and L = (s, s0)."""
    s, s0 = parts(L)
    R, d = se3.rotation(T), se3.translation(T)
    Rs = named("Rs")
    return leaf(flat(Rs) + flat(R * s0 + d.cross(Rs)),
                lets=[Let(Rs[i], e) for i, e in enumerate(R * s)])


def dual_matrix(T) -> tuple[sp.Matrix, sp.Matrix]:
    """([R], [D][R]), the real and dual parts of the dual orthogonal matrix of T
    (001 eq. 1.36–1.37)."""
    R, d = se3.rotation(T), se3.translation(T)
    return R, hat(d) * R


def dual_dot(A, B) -> tuple:
    """A·B = a·b + ε (a·b0 + a0·b) (001 eq. 1.27)."""
    a, a0 = parts(A)
    b, b0 = parts(B)
    return (a.dot(b), a.dot(b0) + a0.dot(b))


def dual_cross(A, B) -> tuple:
    """A × B = a × b + ε (a × b0 + a0 × b) (001 eq. 1.28)."""
    a, a0 = parts(A)
    b, b0 = parts(B)
    return flat(a.cross(b)) + flat(a.cross(b0) + a0.cross(b))
