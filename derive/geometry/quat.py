"""Euler parameters: quaternions q = (w, x, y, z) = (c0, c1, c2, c3), the
Hamilton product, the rotation matrix R(q) and back, exp, log and slerp.

Conventions (shared/conventions.md): R(q) is eq. 1.53 for any q ≠ 0, so that
R(q) = R(q/|q|) = R(−q); a unit q = (cos φ/2, sin φ/2 s) rotates by φ about s
(001 eq. 1.52).  Vectors are 4×1 matrices; results are flat tuples.
References: 000 = 000_1a595a0a984e1869.txt, 001 = 001_691713b1cb1197fb.txt.
"""
from __future__ import annotations

from functools import lru_cache

import sympy as sp

from . import so3
from .functions import copysign, zero_if_finite
from .cache import derived
from .piecewise import Block, Choose, Let, flat, leaf, select
from .series import Precision, small_series

I3 = sp.eye(3)
SCALE = sp.Symbol("s", real=True)      # 2/|q|² in to_rot (rounded up from 0)
NORM2 = sp.Symbol("n2", real=True)     # |q|² in to_rot


def vector_part(q) -> sp.Matrix:
    return sp.Matrix([q[1], q[2], q[3]])


def mul(p, q) -> sp.Matrix:
    """pq, the Hamilton product (i² = j² = k² = ijk = −1).

    (p0 q0 − p·q, p0 q + q0 p + p × q) for p = (p0, p), q = (q0, q)."""
    pv, qv = vector_part(p), vector_part(q)
    return sp.Matrix([p[0] * q[0] - pv.dot(qv)] + list(p[0] * qv + q[0] * pv + pv.cross(qv)))


def conj(q) -> sp.Matrix:
    """q* = (w, −x, −y, −z), the inverse of a unit quaternion."""
    return sp.Matrix([q[0], -q[1], -q[2], -q[3]])


def rotated(q, p) -> sp.Matrix:
    """The vector part of q (0, p) q*: |q|² times the rotation of p by q."""
    return vector_part(mul(mul(q, sp.Matrix([0, *p])), conj(q)))


def sandwich(q, p) -> sp.Matrix:
    """The vector part of q (0, p) q* / |q|²: the rotation of p by q, from the
    definition (001 §1.6.1)."""
    return rotated(q, p) / sum(c**2 for c in q)


def to_rot(q, precision: Precision) -> Block:
    """R(q), the rotation matrix of any quaternion q ≠ 0 (001 eq. 1.53).

    With u = (x, y, z) and s = 2/|q|²: R = I + s (w [u]× + [u]×²), Rodrigues'
    form with a = s w, b = s (so3.rodrigues), equal to eq. 1.53, whose matrix
    is divided by |q|² (verified).  No square root, one division, no branch:
    s reads max(|q|², smallest normal number), so that q = 0 gives R = I.
    """
    uu, n2, s = sp.Symbol("uu", real=True), NORM2, SCALE
    u = vector_part(q)
    return so3.rodrigues(u, s * q[0], s, uu).after(
        [Let(uu, (u.T * u)[0]), Let(n2, q[0]**2 + uu), Let(s, 2 / sp.Max(n2, precision.tiny))])


@lru_cache(maxsize=None)
def products() -> tuple[tuple[tuple[sp.Expr, ...], ...], sp.Matrix]:
    """(P, R): P[i][j] = 4 q_i q_j for a unit q as a linear form in the entries
    of the symbols R = R(q).  R(q) (column j: the vector part of q e_j q*) is
    linear in the ten products q_i q_j; with |q|² = 1 the ten equations in
    (1, R00 … R22) are solved for them."""
    c = sp.Matrix(sp.symbols("c0:4", real=True))
    R = sp.Matrix(3, 3, sp.symbols("R0:9", real=True))
    Rq = sp.Matrix.hstack(*[rotated(c, I3[:, j]) for j in range(3)])
    pairs = [(i, j) for i in range(4) for j in range(i, 4)]
    m = sp.symbols("m0:10", real=True)
    index = {tuple(int(k in (i, j)) + int(i == j == k) for k in range(4)): m[n]
             for n, (i, j) in enumerate(pairs)}            # exponents of q_i q_j -> m
    equations = [sum(m[n] for n, (i, j) in enumerate(pairs) if i == j) - 1]
    for e, r in zip(Rq, R):
        terms = sp.Poly(sp.expand(e), *c).terms()
        equations.append(sum(coeff * index[powers] for powers, coeff in terms) - r)
    solution = sp.solve(equations, m, dict=True)[0]
    P = [[sp.Integer(0)] * 4 for _ in range(4)]
    for n, (i, j) in enumerate(pairs):
        P[i][j] = P[j][i] = sp.expand(4 * solution[m[n]])
    return tuple(tuple(row) for row in P), R


def from_rot(R, precision: Precision) -> Block:
    """q(R), the unit quaternion of a rotation matrix, w ≥ 0 (001 eq. 1.52–1.53).

    Shepperd's method, derived: products() gives 4 q_i q_j as linear forms
    in R.  The pivot k needs 4q_k² ≥ 1, that is |q_k| ≥ ½; the largest of
    4w², 4x², 4y², 4z² is one (they sum to 4), and two comparisons of the
    diagonal find one (Day's branching):
    4x² − 1 = (R00 − R11) − R22 when R22 < 0 and R00 > R11,
    4y² − 1 = (R11 − R00) − R22 when R22 < 0 otherwise,
    4z² − 1 = R22 − a when R22 ≥ 0 and a = R00 + R11 < 0,
    4w² − 1 = a + R22 otherwise, each a sum of terms the conditions make
    non-negative (verified).  Then t = 4 q_k², q_k = t s and
    q_j = 4 q_k q_j · s with s = ±1/(2√t), the sign that of 4 q_k w, so that
    w ≥ 0.

    No clamp is needed: for any finite matrix within the finite bound, the
    rounded t of the branch taken is at least 1, so |s| ≤ 1/2: in the printed
    order t = ((R00 − R11) − R22) + 1, ((R11 − R00) − R22) + 1, (R22 − a) + 1
    and (R22 + a) + 1, each rounded partial sum is non-negative, as rounding
    is monotonic and the conditions make fl(R00 − R11) > 0, fl(R11 − R00) ≥ 0,
    −R22 > 0, −a > 0, R22 ≥ 0 and a ≥ 0.
    """
    P, Rsym = products()
    P = [[e.xreplace(dict(zip(Rsym, R))) for e in row] for row in P]
    a, t, s = sp.symbols("a t s", real=True)

    def branch(k):
        # 4z², 4w² read R00 + R11 as a, the sum the condition compared
        pivot = P[k][k] if k in (1, 2) else P[k][k].subs(R[0, 0], a - R[1, 1])
        signed_half = sp.Rational(1, 2) if k == 0 else copysign(sp.Rational(1, 2), P[k][0])
        lets = [Let(t, sp.expand(pivot), safe=sp.Integer(1)),
                Let(s, signed_half / sp.sqrt(t))]   # the sign of a constant: 2 operations
        return leaf([t * s if j == k else P[k][j] * s for j in range(4)], lets=lets)

    return select(
        (R[2, 2] < 0, select((R[0, 0] > R[1, 1], branch(1), "x: R00 > R11"),
                             (sp.true, branch(2), "y: R11 >= R00")), "R22 < 0"),
        (sp.true, select((a < 0, branch(3), "z: R00 + R11 < 0"),
                         (sp.true, branch(0), "w: R00 + R11 >= 0"),
                         lets=[Let(a, R[0, 0] + R[1, 1])]), "R22 >= 0"))


def normalize(q, precision: Precision) -> Block:
    """q/|q|, the unit quaternion of the same rotation.

    A q with |q|² below the smallest normal number is taken as zero:
    (1, 0, 0, 0) and status 1."""
    n2, n2p = sp.symbols("n2 n2_pos", real=True)
    return select(
        (n2 < precision.tiny, leaf((1, 0, 0, 0, 1)), "q = 0: the identity, status 1"),
        (sp.true, leaf(tuple(c / sp.sqrt(n2p) for c in q) + (0,),
                       lets=[Let(n2p, n2, safe=sp.Integer(1))]), "q/|q|"),
        lets=[Let(n2, sum(c**2 for c in q))])


def exp(w, precision: Precision) -> Block:
    """The unit quaternion of the rotation vector ω (001 eq. 1.52).

    (cos θ/2, sin(θ/2)/θ ω), θ = |ω|, so that R(exp ω) = so3_exp(ω).

    sin(θ/2)/θ = q/2 with q = sin h / h, h = θ/2: the coefficients of
    so3.exp (so3.half_angle), polynomials in θ² in C up to θ = 3.2.
    """
    x, qh, ch = sp.symbols("theta2 sinc_half cos_half", real=True)
    w = sp.Matrix(w)
    return leaf((ch,) + tuple(qh / 2 * e for e in w), lets=[
        Let(x, (w.T * w)[0]), Choose((qh, ch), so3.half_angle(x, precision))])


@derived
def log_series(precision: Precision):
    """Taylor branch of atan(y)/y as a series in y², y = |u|/|w|."""
    return small_series((sp.atan(so3.y) / so3.y,), so3.y, precision)


def log(q, precision: Precision) -> Block:
    """ω = log(q), the rotation vector of R(q), |ω| ≤ π, any q ≠ 0 (000 §1.3).

    The inverse of exp (the rotation-vector convention, not the log of the
    pure quaternion).

    With u = (x, y, z), r = |u|: θ/2 = atan2(r, |w|), and ω = sign(w) θ u/r,
    by branch:
    - w² ≥ r² (θ ≤ π/2): ω = (2/w) g u with g = atan(y)/y, y² = r²/w² ≤ 1,
      and its Taylor series in y² near 0 (no sign, no division by r);
    - w² < r²: ω = (±π − 2 atan(w/r)) u / r, the sign that of w, as
      atan2(r, |w|) = π/2 − atan(|w|/r); at w = ±0 it gives ±π u/r, both right.
    A q with |q|² below the smallest normal number is taken as zero: ω = 0.
    """
    return log_with_cot(q, precision).map(lambda result: result[:3])


def log_with_cot(q, precision: Precision) -> Block:
    """(ω, k): ω = log(q) (see log) and k = (θ/2) cot(θ/2), θ = |ω|, for the
    inverse Jacobian of the SE(3) log (dq.log).

    With ω = m u in either branch of log, k = (θ/2)|w|/r = m w/2 (m has the
    sign of w): g in the first, and k = 1 for q = 0 (θ = 0).
    """
    uu, n2, w2, x, xp, wp, g, rr, rp = sp.symbols(
        "uu n2 w_sq y2 y2_pos w_pos g r2 r2_pos", real=True)
    w, u = q[0], vector_part(q)
    series = log_series(precision)
    g_block = select(
        (x < series.x_switch, leaf((series.polynomial(0, x),)), series.label("y^2")),
        (sp.true, leaf((sp.atan(sp.sqrt(xp)) / sp.sqrt(xp),),
                       lets=[Let(xp, x, safe=series.x_switch)]), "atan(y)/y"))
    small = leaf(tuple(2 * g / wp * e + zero_if_finite(w) for e in u) + (g,),
                 lets=[Let(wp, w, safe=sp.Integer(1)), Let(x, uu / wp**2),
                       Choose((g,), g_block)])
    r = sp.sqrt(rp)
    m = (copysign(sp.pi, w) - 2 * sp.atan(w / r)) / r
    large = leaf(tuple(m * e for e in u) + (m * w / 2,), lets=[Let(rp, uu, safe=sp.Integer(1))])
    # A NaN |q|² takes the first branch, which passes it on: the others divide
    # by w² or |u|², either of which may then be 0.
    return select(
        (sp.Not(n2 >= precision.tiny, evaluate=False),
         leaf((zero_if_finite(n2),) * 3 + (1,)), "q = 0 or NaN: w = 0 (or NaN)"),
        (w2 < uu, large, "w^2 < |u|^2: theta > pi/2"),
        (sp.true, small, "w^2 >= |u|^2: theta <= pi/2"),
        lets=[Let(uu, (u.T * u)[0]), Let(w2, w**2), Let(n2, w2 + uu)])


def act(q, p, precision: Precision) -> Block:
    """R(q) p, the vector p rotated by any q ≠ 0 (001 eq. 1.53).

    q = 0 gives p."""
    return to_rot(q, precision).map(lambda R: flat(sp.Matrix(3, 3, R) * sp.Matrix(p)))


def slerp(p, q, s, precision: Precision) -> Block:
    """Spherical linear interpolation p (p* q)^s, on the shortest path.

    p exp(s log(p* q)), from p (s = 0) to q or −q (s = 1), whichever is
    nearer: log takes the rotation vector of least norm.  Where p and q are nearly
    equal, log and exp take their Taylor branches: no division by sin of
    the small angle.  For non-unit p and q the result has the norm of p.
    """
    d = sp.Matrix(sp.symbols("d0:4", real=True))
    om = sp.Matrix(sp.symbols("om0:3", real=True))
    sw = sp.Matrix(sp.symbols("sw0:3", real=True))
    lets = ([Let(d[i], e) for i, e in enumerate(mul(conj(p), q))]
            + [Choose(tuple(om), log(d, precision))]
            + [Let(sw[i], s * om[i]) for i in range(3)])
    return exp(sw, precision).after(lets).map(lambda e: tuple(mul(p, sp.Matrix(e))))
