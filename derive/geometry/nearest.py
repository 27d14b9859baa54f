"""The rotation nearest to a 3×3 matrix in the Frobenius norm: the
re-orthonormalisation of a rotation matrix that has drifted off SO(3).

With the singular value decomposition M = U diag(s1, s2, s3) Vᵀ and
d = det(U Vᵀ) = ±1, the nearest rotation is R = U diag(1, 1, d) Vᵀ, at the
distance ‖M − R‖² = (s1 − 1)² + (s2 − 1)² + (s3 − d)²; it is unique exactly
where s2 + d s3 > 0 (for det M > 0 it is the polar factor M (MᵀM)^(−1/2)).
Two ways to it, no SVD:

- near SO(3) (drift): R = M (I + E)^(−1/2), E = MᵀM − I, by its series;
- anywhere: ‖M − R‖² = ‖M‖² + 3 − 2 tr(RᵀM), and tr(R(q)ᵀM) = qᵀKq/|q|² for
  the quaternion q of R, K the symmetric 4×4 matrix of M below (Davenport's
  q-method; Horn 1987; Bar-Itzhack 2000): q is K's eigenvector of its largest
  eigenvalue λ1, a root of det(λI − K) = λ⁴ − 2‖M‖²λ² − 8 det(M) λ +
  ‖M‖⁴ − 4‖cof M‖², whose roots are ±s1 ± s2 ± d s3 with an even number of
  minus signs (verified), so that λ1 − λ2 = 2 (s2 + d s3).
"""
from __future__ import annotations

import sympy as sp

from . import quat
from .functions import zero_if_finite
from .piecewise import Block, Choose, Let, flat, leaf, select
from .series import Precision

I3 = sp.eye(3)
I4 = sp.eye(4)
# drift below which the series of degree 3 is exact to the unit roundoff: its
# remainder is (35/128) ‖E‖⁴ ‖M‖ (verified); in double 2e-5, not the 1e-4 that
# the value allows, so that its derivative (CasADi's) is exact to 1e-13 too
DRIFT = {24: sp.Rational(1, 100), 53: sp.Rational(2, 10**5)}
# Laguerre's denominator f' + sqrt(max(disc, 0)) is positive from above the
# largest root, but 0 where the steps have met a multiple root exactly (f = 0
# there too) or the input is degenerate: it is taken as at least FLOOR (a
# normal float), so the step is then 0 (or large, and the status says so)
# rather than a division by zero.
FLOOR = sp.Rational(1, 10**30)

# Laguerre steps from λ = √3 ‖B‖: enough to converge wherever the status is 0
# (near a double root they gain a decade per two steps; tests/cases.py)
STEPS = {24: 7, 53: 12}
# the largest principal minor of λ1 I − K, over ‖B‖² √(3‖B‖²) (0.4 to 9 times
# (s2 + d s3)/s1), below which the nearest rotation is taken as not unique
# (status 1): where it is smaller, the Laguerre steps may not have converged
UNIQUE = {24: sp.Rational(3, 10**3), 53: sp.Rational(3, 10**5)}


def symmetric(entries) -> sp.Matrix:
    """The symmetric 3×3 matrix of its entries (00, 01, 02, 11, 12, 22)."""
    a, b, c, d, e, f = entries
    return sp.Matrix([[a, b, c], [b, d, e], [c, e, f]])


UPPER = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


def davenport(M) -> sp.Matrix:
    """K with qᵀKq = |q|² tr(R(q)ᵀM) for every quaternion q = (w, v) (001 eq. 1.53):
    K = [[tr M, zᵀ], [z, M + Mᵀ − tr M I]], z = vee(M − Mᵀ) (verified)."""
    M = sp.Matrix(M)
    t = M.trace()
    z = sp.Matrix([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])
    K = sp.zeros(4, 4)
    K[0, 0] = t
    K[0, 1:], K[1:, 0] = z.T, z
    K[1:, 1:] = M + M.T - t * I3
    return K


def nearest(M, precision: Precision) -> Block:
    """R, the rotation nearest to M in the Frobenius norm; ‖M − R‖_F; a status.

    Drift (‖MᵀM − I‖_F ≤ DRIFT and det M > 0: near SO(3), not near a
    reflection, whose MᵀM is I too): D = M (½E − ⅜E² + 5/16 E³), R = M − D, the
    series of M (I − (I + E)^(−1/2)), and the distance ‖D‖.  Otherwise M is
    scaled by its largest entry to B (R does not change), the largest root λ1
    of det(λI − K) is found by Laguerre's method from √3 ‖B‖ ≥ λ1, which
    falls monotonically to it, and q is a column of adj(λ1 I − K) =
    ∏(λ1 − λj) q qᵀ: the one of its largest diagonal entry, then again at the
    Rayleigh quotient of that column, which removes the error of λ1.  Status 1
    where that entry is below UNIQUE (s2 + d s3 small against ‖M‖: the nearest
    rotation is not unique, or nearly so) or M = 0: R = I.
    """
    M = sp.Matrix(3, 3, list(M))
    finite = zero_if_finite(sum(M))
    return select(
        (sp.And(sp.Symbol("ee", real=True) <= DRIFT[precision.bits] ** 2,
                sp.Symbol("det_M", real=True) > 0), _drift(M),
         "drift: R = M (I + E)^(-1/2) by its series"),
        (sp.Symbol("m", real=True) > precision.tiny, _general(M, precision, finite),
         "the eigenvector of K of its largest eigenvalue"),
        (sp.true, _identity(M, finite), "M = 0: R = I, status 1"),
        lets=_drift_lets(M) + largest([sp.Abs(e) for e in M], "m"))


def largest(values, name: str) -> list:
    """Lets that name the largest of `values` `name`, two at a time (a tree of
    maxima: the printers take two arguments)."""
    values, lets, n = list(values), [], 0
    while len(values) > 1:
        pairs = []
        for i in range(0, len(values) - 1, 2):
            s = sp.Symbol(name if len(values) == 2 else f"{name}_{n}", real=True)
            lets.append(Let(s, sp.Max(values[i], values[i + 1], evaluate=False)))
            pairs.append(s)
            n += 1
        values = pairs + values[len(pairs) * 2:]
    return lets


def _drift_lets(M) -> list:
    e = [sp.Symbol(f"e{i}{j}", real=True) for i, j in UPPER]
    MtM = M.T * M
    ee = sp.Symbol("ee", real=True)
    return [Let(s, MtM[i, j] - I3[i, j]) for s, (i, j) in zip(e, UPPER)] + [
        Let(ee, sum((1 if i == j else 2) * s**2 for s, (i, j) in zip(e, UPPER))),
        Let(sp.Symbol("det_M", real=True), M.det(method="berkowitz"))]


def _drift(M) -> Block:
    E = symmetric([sp.Symbol(f"e{i}{j}", real=True) for i, j in UPPER])
    h = symmetric(sp.symbols("h0:6", real=True))
    p = symmetric(sp.symbols("p0:6", real=True))
    D = sp.Matrix(3, 3, sp.symbols("d0:9", real=True))
    H = I3 / 2 - E * (sp.Rational(3, 8) * I3 - sp.Rational(5, 16) * E)   # ½ − ⅜E + 5/16 E²
    P = E * h
    lets = [Let(h[i, j], H[i, j]) for i, j in UPPER] + [Let(p[i, j], P[i, j]) for i, j in UPPER]
    lets += [Let(D[i, j], (M * p)[i, j]) for i in range(3) for j in range(3)]
    dist = sp.sqrt(sum(x**2 for x in D))
    return leaf(flat(M - D) + (dist, 0), lets=lets)


def _identity(M, finite) -> Block:
    return leaf(tuple(e + finite for e in flat(I3))
                + (sp.sqrt(sum(x**2 for x in (M - I3))), 1))


def _symmetric4(name: str) -> sp.Matrix:
    """A symmetric 4×4 matrix of symbols name00 … name33 (upper triangle)."""
    return sp.Matrix(4, 4, lambda i, j: sp.Symbol(f"{name}{min(i, j)}{max(i, j)}", real=True))


def _cofactor(A, i, j):
    return (-1) ** (i + j) * A.minor_submatrix(i, j).det(method="berkowitz")


def _general(M, precision: Precision, finite) -> Block:
    k, F, G, det, lam = sp.symbols("k F G det lambda0", real=True)
    b = sp.Matrix(3, 3, sp.symbols("b0:9", real=True))
    c = sp.Matrix(3, 3, sp.symbols("c0:9", real=True))
    cof = b.adjugate().T
    lets = [Let(k, 1 / sp.Symbol("m", real=True), safe=sp.Integer(1))]
    lets += [Let(b[i], k * M[i], safe=flat(I3)[i]) for i in range(9)]
    lets += [Let(c[i], cof[i]) for i in range(9)]
    lets += [Let(F, sum(x**2 for x in b)), Let(G, sum(x**2 for x in c)),
             Let(det, b[0] * c[0] + b[1] * c[1] + b[2] * c[2]),
             Let(lam, sp.sqrt(3 * F))]
    p2, p1, p0 = sp.symbols("poly2 poly1 poly0", real=True)
    lets += [Let(p2, -2 * F), Let(p1, -8 * det), Let(p0, F**2 - 4 * G)]
    for n in range(STEPS[precision.bits]):
        P, dP, ddP, disc = (sp.Symbol(f"{x}{n}", real=True) for x in ("f", "df", "ddf", "disc"))
        nxt = sp.Symbol(f"lambda{n + 1}", real=True)
        lets += [Let(P, ((lam**2 + p2) * lam + p1) * lam + p0),
                 Let(dP, (4 * lam**2 + 2 * p2) * lam + p1), Let(ddP, 12 * lam**2 + 2 * p2),
                 Let(disc, 9 * dP**2 - 12 * P * ddP),
                 Let(nxt, lam - 4 * P / sp.Max(dP + sp.sqrt(sp.Max(disc, 0, evaluate=False)),
                                               FLOOR, evaluate=False))]
        lam = nxt
    Kv = davenport(b)
    K, A = _symmetric4("K"), _symmetric4("A")
    lets += [Let(K[i, j], Kv[i, j]) for i in range(4) for j in range(i, 4)]
    lets += [Let(A[i, j], lam * I4[i, j] - K[i, j]) for i in range(4) for j in range(i, 4)]
    a = sp.symbols("a0:4", real=True)
    amax = sp.Symbol("amax", real=True)
    lets += [Let(a[j], _cofactor(A, j, j)) for j in range(4)] + largest(a, "amax")

    # the column j of adj(λ I − K) with the largest diagonal entry a_j, as column 0
    # of the same matrix with rows and columns 0 and j swapped (K' = P K P), so
    # that the refinement is written once; q = P w at the end
    which = [sp.And(*[a[j] >= a[i] for i in range(4) if i != j]) for j in range(3)] + [sp.true]
    Kp, Ap, Bp = _symmetric4("Kp"), _symmetric4("Ap"), _symmetric4("Bp")
    v, w, q = (sp.Matrix(sp.symbols(f"{x}0:4", real=True)) for x in ("v", "w", "q"))
    rho = sp.Symbol("rho", real=True)
    upper = [(i, j) for i in range(4) for j in range(i, 4)]

    def swap(j):
        return [j if i == 0 else 0 if i == j else i for i in range(4)]

    def permuted(block_of, symbols, label):
        return Choose(tuple(symbols), select(*[(c, leaf(block_of(swap(j))), f"{label} {j}")
                                               for j, c in enumerate(which)]))

    tail = [permuted(lambda p: [K[p[i], p[j]] for i, j in upper], [Kp[i, j] for i, j in upper],
                     "the largest diagonal entry of adj(lambda I - K) is")]
    tail += [Let(Ap[i, j], lam * I4[i, j] - Kp[i, j]) for i, j in upper]
    tail += [Let(v[i], _cofactor(Ap, i, 0)) for i in range(4)]
    tail += [Let(rho, (v.T * Kp * v)[0] / (v.T * v)[0], safe=sp.Integer(0))]
    tail += [Let(Bp[i, j], rho * I4[i, j] - Kp[i, j]) for i, j in upper]
    tail += [Let(w[i], _cofactor(Bp, i, 0)) for i in range(4)]
    tail += [permuted(lambda p: [w[p[i]] for i in range(4)], q, "q from column")]
    # (taken only for finite M: an Inf or NaN makes amax NaN)
    unique = quat.to_rot(q, precision).map(
        lambda R: tuple(R) + (sp.sqrt(sum((x - r)**2 for x, r in zip(M, R))), 0)).after(tail)
    return select((amax > UNIQUE[precision.bits] * F * sp.Symbol("lambda0", real=True), unique,
                   "s2 + d s3 > 0: unique"),
                  (sp.true, _identity(M, finite), "not unique: R = I, status 1"), lets=lets)
