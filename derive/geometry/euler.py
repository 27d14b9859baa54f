"""Euler angles: the 12 intrinsic sequences, to and from rotation matrices and
quaternions (001 §1.6.1, eq. 1.49–1.50).

euler_xyz is R = X(a0) Y(a1) Z(a2): the first rotation about x, the second
about the rotated y, the third about the twice-rotated z (conventions.md).
Tait–Bryan sequences use three different axes, proper Euler sequences repeat
the first.  The extraction is derived per sequence from the symbolic product
(`extraction`), not typed in.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import quat, so3
from .functions import copysign, plus_zero, zero_if_finite
from .piecewise import Block, Choose, Let, flat, leaf, select
from .series import Precision

SEQUENCES = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
AXIS = {"x": 0, "y": 1, "z": 2}
E = sp.eye(3)


def rotation(axis: int, c, s) -> sp.Matrix:
    """The rotation by t about coordinate axis `axis` with cos t = c, sin t = s:
    X(t), Y(t), Z(t) of eq. 1.49, exp(t [e]×) = I + s [e]× + (1 − c) [e]×²
    (verified)."""
    W = so3.hat(E[:, axis])
    return sp.expand(E + s * W + (1 - c) * W * W)


def elementary(axis: int, t) -> sp.Matrix:
    return rotation(axis, sp.cos(t), sp.sin(t))


def axes(seq: str) -> tuple[int, int, int]:
    return tuple(AXIS[c] for c in seq)


def product(seq: str, a) -> sp.Matrix:
    """E_i(a0) E_j(a1) E_k(a2) (eq. 1.50 for xyz)."""
    i, j, k = axes(seq)
    return elementary(i, a[0]) * elementary(j, a[1]) * elementary(k, a[2])


def half_angle(t, n: int, precision: Precision) -> Choose:
    """(sin h, cos h) of h = t/2 as the symbols s_half{n}, c_half{n}: in C,
    for |h| < π/2 (|t| < 3.2), h times the polynomial of sin h / h and the
    polynomial of cos h that so3.exp uses (so3.exp_series), cheaper than a
    libm sin and cos; beyond, sin and cos."""
    sh, ch, h = sp.symbols(f"s_half{n} c_half{n} h{n}", real=True)
    series = so3.exp_series(precision)
    x = h**2
    polynomial = leaf((h * series.polynomial(0, x), series.polynomial(1, x)))
    return Choose((sh, ch), select(
        (x < series.x_switch, polynomial, f"|a{n}| < {float(2 * series.y_switch):.6g}: "
                                          f"polynomials, {series.terms} terms"),
        (sp.true, leaf((sp.sin(h), sp.cos(h))), f"sin and cos of a{n}/2"),
        lets=[Let(h, t / 2)]))


def _cos_sin(angles, precision: Precision, half: bool = False, numbers=(0, 1, 2)):
    """Symbols c_n, s_n and the lets c_n = cos(t_n), s_n = sin(t_n) of the
    angles t_n (n in `numbers`, the others unused), or of their halves.
    Where polynomials are cheaper than libm (C), from the half angles:
    sin t = 2 sin h cos h, cos t = (cos h − sin h) (cos h + sin h), both with
    an absolute error of a few ulp."""
    cs, sn = sp.symbols("c0:3", real=True), sp.symbols("s0:3", real=True)
    angles = {n: t for n, t in enumerate(angles) if n in numbers}
    if not precision.polynomial_trig:
        ts = {n: t / 2 if half else t for n, t in angles.items()}
        return cs, sn, ([Let(cs[n], sp.cos(t)) for n, t in ts.items()]
                        + [Let(sn[n], sp.sin(t)) for n, t in ts.items()])
    chosen = {n: half_angle(t, n, precision) for n, t in angles.items()}
    lets = list(chosen.values())
    for n, (sh, ch) in ((n, c.symbols) for n, c in chosen.items()):
        lets += [Let(cs[n], ch), Let(sn[n], sh)] if half else \
            [Let(cs[n], (ch - sh) * (ch + sh)), Let(sn[n], 2 * sh * ch)]
    return cs, sn, lets


def to_rot(seq: str, a, precision: Precision) -> Block:
    """R = E_i(a0) E_j(a1) E_k(a2), the elementary rotations (001 eq. 1.49–1.50).

    Their product in the order of the sequence."""
    cs, sn, lets = _cos_sin(a, precision)
    M = [rotation(ax, cs[n], sn[n]) for n, ax in enumerate(axes(seq))]
    return leaf(flat(sp.expand(M[0] * M[1] * M[2])), lets=lets)


def _rates_parts(seq: str, cs, sn) -> tuple[sp.Matrix, sp.Matrix]:
    """(M, C): E(a) = Cᵀ M with C = E_k(a2) and M = [E_j(a1)ᵀ e_i, e_j, e_k]
    (C e_k = e_k), from the symbols of cos and sin of a1, a2."""
    i, j, k = axes(seq)
    return (sp.Matrix.hstack(rotation(j, cs[1], sn[1]).T * E[:, i], E[:, j], E[:, k]),
            rotation(k, cs[2], sn[2]))


def rates(seq: str, a, precision: Precision) -> Block:
    """E(a) with ω = E(a) ȧ, ω the body angular velocity (Rᵀ Ṙ = [ω]×).

    For R = E_i(a0) E_j(a1) E_k(a2): Rᵀ ∂R/∂a0 = [E_kᵀ E_jᵀ e_i]×,
    Rᵀ ∂R/∂a1 = [E_kᵀ e_j]×, Rᵀ ∂R/∂a2 = [e_k]× (hat equivariance): the
    columns of E (verified).  a0 is not read."""
    cs, sn, lets = _cos_sin(a, precision, numbers=(1, 2))
    M, C = _rates_parts(seq, cs, sn)
    return leaf(flat(sp.expand(C.T * M)), lets=lets)


def rates_inv(seq: str, a, precision: Precision) -> Block:
    """E(a)⁻¹ with ȧ = E(a)⁻¹ ω, ω the body angular velocity.

    E⁻¹ = adj(M) E_k(a2)/det M for E = E_k(a2)ᵀ M (rates), det E = det M =
    ±cos a1 for three different axes and ±sin a1 where the first is repeated
    (verified).  Gimbal lock, |det E| ≤ u (u the unit roundoff): status 1 and
    adj(M) E_k(a2), det E times the inverse, finite."""
    cs, sn, lets = _cos_sin(a, precision, numbers=(1, 2))
    M, C = _rates_parts(seq, cs, sn)
    d, dp = sp.symbols("det_E det_E_pos", real=True)
    adjugate = sp.expand(M.adjugate() * C)
    return select(
        (sp.Abs(d) > precision.unit_roundoff,
         leaf(flat(adjugate / dp) + (0,), lets=[Let(dp, d, safe=sp.Integer(1))]),
         "E invertible"),
        (sp.true, leaf(flat(adjugate) + (1,)), "gimbal lock: det E times the inverse, status 1"),
        lets=lets + [Let(d, sp.expand(M.det()))])


def to_quat(seq: str, a, precision: Precision) -> Block:
    """q = q_i(a0) q_j(a1) q_k(a2), the quaternion of the angles (001 eq. 1.52).

    The Hamilton product of the elementary quaternions q_e(t) = (cos t/2,
    sin t/2 e), so that R(q) is euler_to_rot (verified); the sign of q is the
    product's (w may be negative)."""
    cs, sn, lets = _cos_sin(a, precision, half=True)
    q = [sp.Matrix([cs[n], *(sn[n] * E[:, ax])]) for n, ax in enumerate(axes(seq))]
    return leaf(tuple(sp.expand(quat.mul(quat.mul(q[0], q[1]), q[2]))), lets=lets)


@dataclass(frozen=True)
class Pair:
    """(sine, cosine) of an angle, up to a common factor ≥ 0: each a signed
    entry, (sign, row, column), of a matrix."""
    sine: tuple[int, int, int]
    cosine: tuple[int, int, int]

    def of(self, M):
        return tuple(sign * M[r, c] for sign, r, c in (self.sine, self.cosine))


@dataclass(frozen=True)
class Extraction:
    """Where the angles of a sequence sit in R = E_i(a0) E_j(a1) E_k(a2)."""
    proper: bool                 # i = k: a1 ∈ [0, π]; else a1 ∈ [−π/2, π/2]
    middle: tuple[int, int, int]  # sign, row, column of sin a1 (Tait–Bryan) or cos a1
    first: Pair                  # (sin a0, cos a0) · F, F = cos a1 or sin a1 ≥ 0
    third: Pair                  # (sin a2, cos a2) in row j of E_i(a0)ᵀ R
    locked: Pair                 # (sin a0, cos a0) in column j of R when a2 = 0


def _find(M, targets, where):
    """The signed position of each target expression among the entries `where`."""
    found = []
    for t in targets:
        hits = [(s, r, c) for r, c in where for s in (1, -1)
                if sp.expand(M[r, c] - s * t) == 0]
        if not hits:
            raise ValueError(f"{t} is not an entry of {M}")
        found.append(hits[0])
    return found


@lru_cache(maxsize=None)
def extraction(seq: str) -> Extraction:
    """Read the positions of the angles off the symbolic product.

    - the middle angle: the entry of R that depends on a1 alone, sin a1
      (Tait–Bryan) or cos a1 (proper), at (r, c);
    - a0: the other entries of column c are F (sin a0, cos a0) up to sign,
      F = cos a1 or sin a1 (R e_k = E_i(a0) E_j(a1) e_k);
    - a2: row j of E_i(a0)ᵀ R = E_j(a1) E_k(a2) is row j of E_k(a2), as
      e_jᵀ E_j(a1) = e_jᵀ; it holds (sin a2, cos a2);
    - at gimbal lock, with a2 = 0, column j of R is E_i(a0) e_j.
    """
    a = sp.symbols("alpha beta gamma", real=True)
    i, j, k = axes(seq)
    proper = i == k
    M = sp.expand(product(seq, a))
    F = sp.sin(a[1]) if proper else sp.cos(a[1])
    cells = [(r, c) for r in range(3) for c in range(3)]
    middle, = _find(M, [sp.cos(a[1]) if proper else sp.sin(a[1])],
                    [rc for rc in cells if M[rc].free_symbols == {a[1]}])
    _, r0, c0 = middle
    first = _find(M, [F * sp.sin(a[0]), F * sp.cos(a[0])], [(r, c0) for r in range(3) if r != r0])
    Ek = elementary(k, a[2])
    third = _find(Ek, [sp.sin(a[2]), sp.cos(a[2])], [(j, c) for c in range(3)])
    Ei = elementary(i, a[0])
    locked = _find(Ei, [sp.sin(a[0]), sp.cos(a[0])], [(r, j) for r in range(3)])
    return Extraction(proper, middle, Pair(*first), Pair(*third), Pair(*locked))


def angle(sine, cosine, strict: bool = True) -> sp.Expr:
    """atan2(sine, cosine) in (−π, π] (a sine of −0 counts as +0), and, if
    strict, NaN where either is ±Inf (atan2 would give a finite angle)."""
    a = sp.atan2(plus_zero(sine), cosine)
    return a + zero_if_finite(sine + cosine) if strict else a


def from_rot(seq: str, R, precision: Precision) -> Block:
    """The angles of R = E_i(a0) E_j(a1) E_k(a2); status 1 at gimbal lock (001 eq. 1.50).

    With (S, C) = F (sin a0, cos a0) from column k of R (extraction), F ≥ 0:
    a0 = atan2(S, C); a1 = atan2(sin a1, F) or atan2(F, cos a1), F = √(S² + C²);
    a2 = atan2 of the pair in row j of E_i(a0)ᵀ R, formed with (C, S) in place
    of (cos a0, sin a0) (the common factor F cancels in atan2): a2 is the
    angle that completes a0, so that the angles rebuild R to rounding even
    where a0 and a2 alone are ill-conditioned, near gimbal lock.

    Gimbal lock, F² ≤ u² (u the unit roundoff): only a0 ± a2 is defined;
    a2 = 0, a0 from column j of R (E_i(a0) e_j), a1 = ±π/2 (Tait–Bryan) or
    0, π (proper), status 1.
    """
    x = extraction(seq)
    i, j, _ = axes(seq)
    S, C, Sg, Cg, F2, F2p, Sa2, Ca2, Sl, Cl = sp.symbols(
        "S C S_pos C_pos F2 F2_pos S_a2 C_a2 S_lock C_lock", real=True)
    sm, rm, cm = x.middle
    mid = sm * R[rm, cm]
    # E_i(a0)ᵀ R, its row j times F: column j of E_i is linear in (cos a0, sin a0)
    N = rotation(i, C, S).T * R
    third = x.third.of(N)
    lets_regular = [Let(Sg, S, safe=sp.Integer(0)), Let(Cg, C, safe=sp.Integer(1)),
                    Let(F2p, F2, safe=sp.Integer(1)),
                    Let(Sa2, third[0].xreplace({S: Sg, C: Cg}), safe=sp.Integer(0)),
                    Let(Ca2, third[1].xreplace({S: Sg, C: Cg}), safe=sp.Integer(1))]
    F = sp.sqrt(F2p)
    a1 = angle(F, mid) if x.proper else angle(mid, F)
    regular = leaf((angle(Sg, Cg, strict=False), a1, angle(Sa2, Ca2), 0), lets=lets_regular)
    lock_a1 = (sp.pi / 2 - copysign(sp.pi / 2, mid) if x.proper else copysign(sp.pi / 2, mid))
    locked = leaf((angle(Sl, Cl), lock_a1 + zero_if_finite(mid + F2),
                   zero_if_finite(third[0] + third[1]), 1),
                  lets=[Let(Sl, x.locked.of(R)[0], safe=sp.Integer(0)),
                        Let(Cl, x.locked.of(R)[1], safe=sp.Integer(1))])
    return select(
        (F2 <= precision.unit_roundoff**2, locked, "gimbal lock: a2 = 0, status 1"),
        (sp.true, regular, "a0 from column k, a2 completing it"),
        lets=[Let(S, x.first.of(R)[0]), Let(C, x.first.of(R)[1]), Let(F2, S**2 + C**2)])
