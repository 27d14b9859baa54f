"""Identities of the Euler angles of the 12 sequences (001 §1.6.1, eq.
1.49-1.50), checked on the expressions that are emitted: the blocks of
derive/geometry/euler.py, for every sequence of euler.SEQUENCES."""
from __future__ import annotations

import sympy as sp

from ..geometry import euler, so3
from ..geometry.series import CASADI, PRECISIONS, TARGETS
from . import h, identity, max_error, resolve, taken, unreached
from .quat import rot as quat_rot
from .so3 import R_SYM, exp_closed

A = sp.Matrix(sp.symbols("a0:3", real=True))     # the three angles
Z = sp.symbols("z0:3")                            # z_n = e^{i a_n / 2}
I3 = sp.eye(3)


def eq_1_49(axis: int, t) -> sp.Matrix:
    """X(t), Y(t), Z(t), typed from 001 eq. 1.49."""
    c, s = sp.cos(t), sp.sin(t)
    return [sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]]),
            sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])][axis]


def to_z(e):
    """e with sin and cos of Σ k_n a_n (2 k_n integer) as Laurent polynomials
    in z_n = e^{i a_n/2}: a trigonometric polynomial in three angles vanishes
    identically iff this rational function cancels to 0."""
    def zk(arg):
        k = [sp.diff(arg, a) for a in A]
        if sp.expand(arg - sum(c * a for c, a in zip(k, A))) != 0 or \
                not all((2 * c).is_Integer for c in k):
            raise ValueError(f"{arg} is not a combination of the angles with half-integers")
        return sp.Mul(*[z ** (2 * c) for z, c in zip(Z, k)])
    e = sp.sympify(e).replace(sp.sin, lambda a: (zk(a) - 1 / zk(a)) / (2 * sp.I))
    return sp.expand(e.replace(sp.cos, lambda a: (zk(a) + 1 / zk(a)) / 2))


def _elementary_residual():
    """elementary(e, t) = X(t), Y(t), Z(t) of eq. 1.49 = exp(t [e]×) (the
    emitted so3 exp at t e), t = 2h."""
    return [[euler.elementary(axis, 2 * h) - eq_1_49(axis, 2 * h),
             euler.elementary(axis, 2 * h) - exp_closed(I3[:, axis])] for axis in range(3)]


def _product_residual():
    """The emitted euler_SEQ_to_rot is E_i(a0) E_j(a1) E_k(a2) with the
    matrices of eq. 1.49 (eq. 1.50 for xyz), every sequence."""
    out = []
    for seq in euler.SEQUENCES:
        i, j, k = euler.axes(seq)
        R = sp.Matrix(3, 3, list(resolve(euler.to_rot(seq, A, CASADI), {})))
        out.append(to_z(R - eq_1_49(i, A[0]) * eq_1_49(j, A[1]) * eq_1_49(k, A[2])))
    return out


# Angles 2 atan(p) with p = sin/cos of a Pythagorean triple: their halves have
# rational sine and cosine, so that the residuals are exact rationals.
HALF_TAN = [(sp.Rational(4, 3), sp.Rational(-5, 12), sp.Rational(8, 15)),
            (sp.Rational(-24, 7), sp.Rational(3, 4), sp.Rational(-20, 21)),
            (sp.Rational(12, 5), sp.Rational(-15, 8), sp.Rational(7, 24))]


def _to_quat_residual():
    """R(euler_SEQ_to_quat(a)) = euler_SEQ_to_rot(a) (R the emitted quat_to_rot),
    every sequence, at three triples of angles with rational half-angle sines
    and cosines (exact; symbolic angles take 1 s a sequence to cancel)."""
    out = []
    for seq in euler.SEQUENCES:
        for p in HALF_TAN:
            env = {a: 2 * sp.atan(t) for a, t in zip(A, p)}
            q = resolve(euler.to_quat(seq, A, CASADI), env)
            R = sp.Matrix(3, 3, list(resolve(euler.to_rot(seq, A, CASADI), env)))
            out.append(sp.expand_trig(quat_rot(q) - R))
    return out


def _points(proper: bool):
    """Angles inside the ranges: generic, near the ends of (−π, π], and near
    gimbal lock (cos a1 or sin a1 about 1e-6)."""
    e = sp.Rational(1, 10**6)
    if proper:
        middle = [sp.Rational(7, 10), sp.Rational(5, 2), e, sp.pi - e, sp.pi / 2]
    else:
        middle = [sp.Rational(-7, 10), sp.Rational(6, 5), sp.pi / 2 - e, -sp.pi / 2 + e, 0]
    outer = [(sp.Rational(3, 10), sp.Rational(21, 10)), (sp.Rational(-5, 2), sp.Rational(-11, 10)),
             (sp.pi - sp.Rational(1, 1000), -sp.pi + sp.Rational(1, 1000)),
             (sp.Rational(-1, 3), sp.Rational(4, 3)), (sp.Rational(1, 7), sp.Rational(-3, 1))]
    return [sp.Matrix([a0, a1, a2]) for (a0, a2), a1 in zip(outer, middle)]


def _inverts_error():
    """rot_to_euler_SEQ(euler_SEQ_to_rot(a)) = (a, status 0) inside the ranges,
    near gimbal lock too, every sequence, within 4u."""
    worst = 0
    for seq in euler.SEQUENCES:
        to_rot = euler.to_rot(seq, A, CASADI)
        rots = [(a, to_rot.evaluate(dict(zip(A, a)))) for a in _points(seq[0] == seq[2])]
        for precision in TARGETS:
            block = euler.from_rot(seq, R_SYM, precision)
            pairs = [(block.evaluate(dict(zip(R_SYM, R))), list(a) + [0]) for a, R in rots]
            worst = max(worst, max_error(pairs) / precision.unit_roundoff)
    return worst


def _lock_error():
    """At gimbal lock, a1 = ±π/2 (Tait–Bryan) or 0, π (proper), exactly: status 1,
    a2 = 0, a1 that value, and euler_SEQ_to_rot of the result is R; and where
    cos a1 (sin a1) is u/2, within the lock threshold, the same within 4u:
    every branch, every sequence."""
    worst = 0
    for seq in euler.SEQUENCES:
        proper = seq[0] == seq[2]
        locks = [0, sp.pi] if proper else [sp.pi / 2, -sp.pi / 2]
        to_rot = euler.to_rot(seq, A, CASADI)
        for precision in TARGETS:
            u = precision.unit_roundoff
            block, reached, pairs = euler.from_rot(seq, R_SYM, precision), [], []
            near = [u / 2, sp.pi - u / 2] if proper else [sp.pi / 2 - u / 2, -sp.pi / 2 + u / 2]
            for a1, lock in zip(locks + near, locks + locks):
                a = [sp.Rational(1, 3), a1, sp.Rational(-1, 2)]
                R = resolve(to_rot, dict(zip(A, a)))           # exact entries
                got, labels = taken(block, dict(zip(R_SYM, R)))
                reached.append(labels)
                back = to_rot.evaluate(dict(zip(A, got[:3])))
                pairs += [(got[1:], [lock, 0, 1]), (back, list(R))]
            reached.append(taken(block, dict(zip(R_SYM, to_rot.evaluate(
                dict(zip(A, [1, 1, 1]))))))[1])                 # the regular branch
            if unreached(block, reached):
                raise AssertionError(f"{seq}: branches not reached: {unreached(block, reached)}")
            worst = max(worst, max_error(pairs) / u)
    return worst


def _half_angle_error():
    """The C variants (half-angle polynomials, and sin, cos beyond) against the
    closed form, in units of u: angles in each branch, both signs."""
    worst = 0
    points = [(sp.Rational(1, 3), sp.Rational(-3, 2), sp.Rational(31, 10)),
              (sp.Rational(-1, 10**6), sp.Rational(33, 10), sp.Rational(-7, 2)),
              (sp.Rational(-19, 2), sp.Rational(1, 7), sp.Rational(15, 1))]
    for seq in euler.SEQUENCES[::3] + euler.SEQUENCES[6::5]:
        for make in (euler.to_rot, euler.to_quat):
            exact = make(seq, A, CASADI)
            for precision in PRECISIONS:
                block, pairs, reached = make(seq, A, precision), [], []
                for a in points:
                    got, labels = taken(block, dict(zip(A, a)))
                    pairs.append((got, exact.evaluate(dict(zip(A, a)))))
                    reached.append(labels)
                assert not unreached(block, reached), unreached(block, reached)
                worst = max(worst, max_error(pairs) / precision.unit_roundoff)
    return worst


def _rates_error():
    """euler_SEQ_rates: Rᵀ ∂R/∂a_n = [column n of E(a)]× for R = E_i(a0)
    E_j(a1) E_k(a2) of eq. 1.49, so Rᵀ Ṙ = [E ȧ]×, every sequence;
    euler_SEQ_rates_inv: E⁻¹ E = I off the lock, and at it status 1 with
    adj(E) E = det E I; det E = ±cos a1 (three axes: + for xyz, yzx, zxy) or
    −sin a1 (the first repeated).  At rational angles, to 50 digits, with
    ∂E_n(t)/∂t = [e_n]× E_n(t) (exp_solves_ode)."""
    import mpmath
    worst = 0
    points = [(sp.Rational(3, 10), sp.Rational(-7, 5), sp.Rational(11, 4)),
              (sp.Rational(-5, 2), sp.Rational(1, 9), sp.Rational(-1, 3))]
    for seq in euler.SEQUENCES:
        i, j, k = euler.axes(seq)
        rates, inverse = euler.rates(seq, A, CASADI), euler.rates_inv(seq, A, CASADI)
        sign = -1 if seq[0] == seq[2] else (1 if seq in ("xyz", "yzx", "zxy") else -1)
        for a in points:
            env = dict(zip(A, a))
            E = sp.Matrix(3, 3, list(rates.evaluate(env)))
            with mpmath.workdps(60):
                F = [mpmath.matrix(eq_1_49(ax, mpmath.mpf(t.p) / t.q).tolist())
                     for ax, t in zip((i, j, k), a)]
                W = [mpmath.matrix(so3.hat(I3[:, ax]).tolist()) for ax in (i, j, k)]
                R = F[0] * F[1] * F[2]
                dR = [W[0] * R, F[0] * W[1] * F[1] * F[2], R * W[2]]
                velocity = [[sp.Float(e, 50) for e in R.T * d] for d in dR]
            regular, labels = taken(inverse, env)
            if labels != ("E invertible",):
                raise AssertionError(f"{seq}: {labels} off the lock")
            lock = resolve(inverse, env, lambda label: "lock" in label)
            det = (sp.sin(a[1]) if seq[0] == seq[2] else sp.cos(a[1])) * sign
            pairs = [(velocity[n], list(so3.hat(E[:, n]))) for n in range(3)]
            pairs += [(list(sp.Matrix(3, 3, regular[:9]) * E), list(sp.eye(3))),
                      (list(sp.Matrix(3, 3, list(lock[:9])) * E), list(det * sp.eye(3))),
                      ([E.det()], [det])]
            worst = max(worst, max_error(pairs))
    return worst


IDENTITIES = (
    identity("elementary_rotations_eq_1_49", "E_x, E_y, E_z = X, Y, Z of eq. 1.49 = exp(t [e]×)",
             "001 eq. 1.49", "exact", _elementary_residual),
    identity("euler_to_rot_is_the_product", "euler_SEQ_to_rot(a) = E_i(a0) E_j(a1) E_k(a2), "
             "12 sequences", "001 eq. 1.49-1.50", "exact", _product_residual),
    identity("euler_to_quat_agrees", "R(euler_SEQ_to_quat(a)) = euler_SEQ_to_rot(a), "
             "12 sequences, exact rational points", "001 eq. 1.50, 1.53", "exact",
             _to_quat_residual),
    identity("euler_half_angles_in_c", "euler_SEQ_to_rot, _to_quat in C (half-angle "
             "polynomials; sin 2h = 2 sin h cos h, cos 2h = (cos h − sin h)(cos h + sin h)) = the closed form, "
             "every branch, within 4u", "001 eq. 1.49-1.52", "numeric", _half_angle_error, tol=4),
    identity("rot_to_euler_inverts", "rot_to_euler_SEQ(euler_SEQ_to_rot(a)) = a, status 0, "
             "in range, near lock, 12 sequences, within 4u", "001 eq. 1.50", "numeric",
             _inverts_error, tol=4),
    identity("rot_to_euler_at_gimbal_lock", "at lock: status 1, a2 = 0, to_rot(result) = R, "
             "12 sequences, within 4u", "001 eq. 1.50", "numeric", _lock_error, tol=4),
    identity("euler_rates_are_the_body_velocity", "Rᵀ ∂R/∂a_n = [E e_n]×, E⁻¹ E = I, "
             "adj(E) E = det E I at the lock, det E = ±cos a1 or −sin a1",
             "001 eq. 1.49-1.50, 000 eq. 3", "numeric", _rates_error),
)
