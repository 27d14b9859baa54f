"""Unit dual quaternions σ = q_r + ε q_d (ε² = 0): the screw motion as one
algebraic object, the even Clifford algebra that 001's dual vectors and
quaternions lead to.

Storage: 8 numbers, q_r then q_d, each (w, x, y, z) as quat.py.  The motion
T = [[R, t], [0, 1]] is σ with R = R(q_r) (001 eq. 1.53) and
q_d = ½ (0, t) q_r, so t = 2 vec(q_d q_r*)/|q_r|²; σ and −σ are one motion.
A unit σ has |q_r| = 1 and q_r · q_d = 0.  Products are Hamilton products of
the parts; σ ↦ T is a homomorphism (verified).
"""
from __future__ import annotations

import sympy as sp

from . import lines, quat, screw, se3, so3
from .functions import zero_if_finite
from .piecewise import Block, Choose, Let, flat, leaf, select
from .series import Precision

IDENTITY = (1, 0, 0, 0, 0, 0, 0, 0)


def parts(Q) -> tuple[sp.Matrix, sp.Matrix]:
    """(q_r, q_d) of σ = q_r + ε q_d."""
    return sp.Matrix(Q[:4]), sp.Matrix(Q[4:])


def mul(A, B) -> tuple:
    """A B = a_r b_r + ε (a_r b_d + a_d b_r), Hamilton products of the parts."""
    ar, ad = parts(A)
    br, bd = parts(B)
    return flat(quat.mul(ar, br)) + flat(quat.mul(ar, bd) + quat.mul(ad, br))


def conj(Q) -> tuple:
    """σ* = q_r* + ε q_d*, the quaternion conjugate: the inverse of a unit σ."""
    qr, qd = parts(Q)
    return flat(quat.conj(qr)) + flat(quat.conj(qd))


def conj_dual(Q) -> tuple:
    """q_r − ε q_d, the dual-number conjugate (keeps the order of products)."""
    qr, qd = parts(Q)
    return flat(qr) + flat(-qd)


def conj_both(Q) -> tuple:
    """q_r* − ε q_d*, both conjugates: σ (1 + ε p) conj_both(σ) moves the point p."""
    qr, qd = parts(Q)
    return flat(quat.conj(qr)) + flat(-quat.conj(qd))


def dual_part(q, t) -> sp.Matrix:
    """q_d = ½ (0, t) q_r: the dual part of the motion (q_r, t)."""
    return quat.mul(sp.Matrix([0, *t]), sp.Matrix(q)) / 2


def from_se3(T, precision: Precision) -> Block:
    """σ(T): q_r = rot_to_quat(R) (w ≥ 0), q_d = ½ (0, t) q_r."""
    t = se3.translation(T)
    return quat.from_rot(se3.rotation(T), precision).map(
        lambda q: tuple(q) + flat(dual_part(q, t)))


def _motion(Q, precision: Precision, of) -> Block:
    """of(R, t) with R = R(q_r) (quat_to_rot: any q_r ≠ 0) and t = 2 vec(q_d q_r*)/|q_r|²,
    t from quat_to_rot's |q_r|²."""
    t = se3.named("tq")

    def body(R):
        out, lets = of(sp.Matrix(3, 3, R), t), _translation_lets(Q, t, precision, quat.NORM2)
        return out.after(lets) if isinstance(out, Block) else leaf(out, lets)
    return quat.to_rot(parts(Q)[0], precision).map(body)


def to_se3(Q, precision: Precision) -> Block:
    """T(σ) = [[R(q_r), t], [0, 1]], t = 2 vec(q_d q_r*)/|q_r|², the motion of σ/|σ|."""
    return _motion(Q, precision, lambda R, t: flat(se3.homogeneous(R, t)))


def act(Q, p, precision: Precision) -> Block:
    """The point p moved by σ: σ (1 + ε p) conj_both(σ) = 1 + ε (R p + t)."""
    return _motion(Q, precision, lambda R, t: flat(R * sp.Matrix(p) + t))


def act_line(Q, L, precision: Precision) -> Block:
    """The line L = (s, s0) moved by σ, σ (s + ε s0) σ* (001 eq. 1.36–1.38).

    R s + ε (R s0 + t × R s): line_transform's dual orthogonal matrix."""
    return _motion(Q, precision, lambda R, t: lines.transform(se3.homogeneous(R, t), L))


def normalize(Q, precision: Precision) -> Block:
    """σ/|σ| with the dual-number norm |σ| = |q_r| + ε (q_r·q_d)/|q_r|: the unit
    dual quaternion of the same motion, q_r/|q_r| + ε (q_d − (q_r·q_d/|q_r|²) q_r)/|q_r|.

    A q_r with |q_r|² below the smallest normal number has no motion: the
    identity and status 1."""
    qr, qd = parts(Q)
    n2, n2p, r, k = sp.symbols("n2 n2_pos r k", real=True)
    unit = leaf(flat(r * qr) + flat(r * (qd - k * qr)) + (0,), lets=[
        Let(n2p, n2, safe=sp.Integer(1)), Let(r, 1 / sp.sqrt(n2p)), Let(k, qr.dot(qd) / n2p)])
    # the identity passes a non-finite q_d on (q_r's is in n2)
    spoilt = zero_if_finite(sum(qd))
    return select((n2 < precision.tiny, leaf(tuple(e + spoilt for e in IDENTITY) + (1,)),
                   "q_r = 0: the identity, status 1"),
                  (sp.true, unit, "sigma/|sigma|"), lets=[Let(n2, qr.dot(qr))])


def exp(xi, precision: Precision) -> Block:
    """σ = exp(½ (ω + ε v)), the dual quaternion of se3_exp(ξ), ξ = (v, ω).

    q_r = quat_exp(ω) = (cos θ/2, (q/2) ω), q = sin(θ/2)/(θ/2), and
    q_d = ½ (0, t) q_r with t = Jl(ω) v, se3_exp's translation (the
    coefficients of so3: polynomials up to θ = 3.2 in C, sin and cos
    beyond): equal to cos Φ + (sin Φ/Φ) X of the dual angle Φ of
    X = ½ (ω + ε v) (verified), and to se3_exp through to_se3."""
    v, w = se3.twist(xi)
    qr, t = se3.named("qr", 4), se3.named("tr")
    return leaf(flat(qr) + flat(dual_part(qr, t)),
                lets=so3.coefficients(w, precision, jacobian=True)
                + [Let(qr[0], so3.COS_HALF)] + [Let(qr[i + 1], so3.Q / 2 * w[i]) for i in range(3)]
                + [Let(t[i], e) for i, e in enumerate(se3.exp_translation(v, w))])


SCALE_T = sp.Symbol("two_over_n2", real=True)


def scale(n2, precision: Precision) -> Block:
    """2/|q_r|² from n2 = |q_r|², and 0 where n2 is below the smallest normal
    number: such a q_r has no motion (t = 0), as t = 2 vec(q_d q_r*)/|q_r|²
    would grow like |q_d|/|q_r|."""
    n2p = sp.Symbol("n2_pos", real=True)
    return select((n2 < precision.tiny, leaf((0,)), "q_r = 0: t = 0"),
                  (sp.true, leaf((2 / n2p,), lets=[Let(n2p, n2, safe=sp.Integer(1))]),
                   "2/|q_r|^2"))


QDQR = se3.named("qdqr")              # vec(q_d q_r*), formed before it is scaled


def _translation_lets(Q, t, precision: Precision, n2=None) -> list:
    """Lets for t = 2 vec(q_d q_r*)/|q_r|², the translation of σ (of σ/|σ| too,
    whose normalisation changes only the scalar part of q_d q_r*), 0 for a
    q_r below normal size; n2 = |q_r|² where it is in scope already.  t is
    named, and the product formed before it is scaled: 2/|q_r|² alone may be
    near the largest number, and no product may be reassociated through it."""
    qr, qd = parts(Q)
    lets = [] if n2 is not None else [Let(sp.Symbol("n2_r", real=True), qr.dot(qr))]
    n2 = lets[0].symbol if lets else n2
    v = quat.vector_part(quat.mul(qd, quat.conj(qr)))
    return (lets + [Choose((SCALE_T,), scale(n2, precision))]
            + [Let(QDQR[i], e) for i, e in enumerate(v)]
            + [Let(t[i], SCALE_T * QDQR[i]) for i in range(3)])


def log(Q, precision: Precision) -> Block:
    """ξ = (v, ω), |ω| ≤ π, the twist of σ (and of −σ): se3_log(to_se3(σ)).

    ω = quat_log(q_r) and k = (θ/2) cot(θ/2) from it (quat.log_with_cot),
    t = 2 vec(q_d q_r*)/|q_r|² (the same for −σ), and v = Jl(ω)⁻¹ t as in
    se3_log: no matrix, and any σ with q_r ≠ 0 (that of σ/|σ|)."""
    w, t = se3.named("om"), se3.named("tr")
    return leaf(flat(se3.log_translation(t, w)) + flat(w), lets=[
        Choose(tuple(w) + (so3.K,), quat.log_with_cot(parts(Q)[0], precision))]
        + _translation_lets(Q, t, precision)
        + [Let(so3.THETA2, w.dot(w)),
           Choose((so3.E,), so3.inverse_coefficient(so3.THETA2, so3.K, precision))])


def sclerp(A, B, s, precision: Precision) -> Block:
    """Screw linear interpolation A (A* B)^s = A exp(s log(A* B)): s = 0 gives A,
    s = 1 gives B or −B, along the screw motion between them (se3_interp)."""
    d, xi = se3.named("d", 8), se3.named("xi", 6)
    lets = ([Let(d[i], e) for i, e in enumerate(mul(conj(A), B))]
            + [Choose(tuple(xi), log(d, precision))])
    return exp(s * xi, precision).after(lets).map(lambda E: mul(A, E))


def from_screw(s, c, phi, t) -> Block:
    """σ of the screw motion (s, c, φ, t): cos(Φ/2) + sin(Φ/2) S with the dual
    angle Φ = φ + ε t and the axis S = s + ε c × s (001 §1.4):
    q_r = (cos φ/2, sin φ/2 s), q_d = (−(t/2) sin φ/2, sin φ/2 c × s + (t/2) cos φ/2 s),
    s taken as unit (screw_to_se3's motion)."""
    s, c = sp.Matrix(s), sp.Matrix(c)
    sh, ch = sp.symbols("sin_half cos_half", real=True)
    m = c.cross(s)
    return leaf((ch,) + flat(sh * s) + (-t / 2 * sh,) + flat(sh * m + t / 2 * ch * s),
                lets=[Let(sh, sp.sin(phi / 2)), Let(ch, sp.cos(phi / 2))])


def to_screw(Q, precision: Precision) -> Block:
    """The screw motion (s, c, φ, t) of σ, as se3_to_screw(T(σ)) (001 §1.5).

    Its formulas, with (ω, k) from q_r (quat.log_with_cot) and d = t."""
    t = se3.named("tr")
    return screw.from_log(quat.log_with_cot(parts(Q)[0], precision), t, precision).after(
        _translation_lets(Q, t, precision))
