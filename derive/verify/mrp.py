"""Identities of the modified Rodrigues parameters σ = tan(φ/4) s, checked on
the expressions that are emitted: derive/geometry/mrp.py."""
from __future__ import annotations

import sympy as sp

from ..geometry import mrp, so3
from ..geometry.series import PRECISIONS, TARGETS
from . import h, identity, max_error, resolve, taken, unreached
from .quat import AXES_AT, Q_IN, eq_1_53, n2, normal, unit_quaternion
from .so3 import R_SYM

S = mrp.SIGMA
I3 = sp.eye(3)
# rational σ inside, on and outside the unit sphere
SIGMA_AT = [sp.Matrix([sp.Rational(1, 3), sp.Rational(-1, 2), sp.Rational(1, 5)]),
            sp.Matrix([sp.Rational(3, 5), 0, sp.Rational(4, 5)]),
            sp.Matrix([sp.Rational(3, 2), sp.Rational(1, 2), -1]),
            sp.Matrix([0, 0, 0])]


def to_quat(s) -> sp.Matrix:
    return resolve(mrp.to_quat(S), dict(zip(S, s)))


def to_rot(s) -> sp.Matrix:
    return sp.Matrix(3, 3, list(resolve(mrp.to_rot(S), dict(zip(S, s)))))


def from_quat(q) -> sp.Matrix:
    return sp.Matrix([normal(e) for e in resolve(mrp.from_quat(Q_IN, PRECISIONS[0]),
                                                 dict(zip(Q_IN, q)))])


def _stereographic_residual():
    """mrp_to_quat(σ) is the inverse stereographic projection of σ from
    (−1, 0, 0, 0): a unit quaternion q = (w, v) with v/(1 + w) = σ."""
    q = to_quat(S)
    return [q - unit_quaternion(S), n2(q) - 1, q[1:, 0] / (1 + q[0]) - S]


def _rot_residual():
    """mrp_to_rot(σ) = R(q(σ)) of eq. 1.53 = I + 4 (1 − σ²)/(1 + σ²)² [σ]× +
    8/(1 + σ²)² [σ]×², and the shadow −σ/|σ|² gives the same matrix (at
    rational σ: the symbolic rational functions take 30 s to cancel)."""
    out = []
    for s in SIGMA_AT[:3]:
        ss = (s.T * s)[0]
        R = to_rot(s)
        closed = I3 + 4 * (1 - ss) / (1 + ss)**2 * so3.hat(s) + 8 / (1 + ss)**2 * so3.hat(s)**2
        out += [R - eq_1_53(to_quat(s)), R - closed, R - to_rot(-s / ss)]
    return out


def _quarter_angle_residual():
    """σ = tan(φ/4) s is q = (cos φ/2, sin φ/2 s) (eq. 1.52), the quaternion of
    exp(φ s): with φ = 4h, at rational axes."""
    return [to_quat(sp.tan(h) * s) - sp.Matrix([sp.cos(2 * h), *(sp.sin(2 * h) * s)])
            for s in AXES_AT]


def _from_quat_residual():
    """quat_to_mrp(k q(σ)) = σ for |σ| ≤ 1 and the shadow −σ/|σ|² for |σ| > 1,
    for k = 1, 3 and −1/2 (any non-zero multiple: |σ| ≤ 1 always), exactly at
    rational points; q = 0 gives 0.  At |σ| = 1 (w = 0) either sign: the
    sign of the zero w, which SymPy does not have."""
    out = [resolve(mrp.from_quat(Q_IN, PRECISIONS[0]), dict.fromkeys(Q_IN, 0))]
    for s in SIGMA_AT:
        ss = (s.T * s)[0]
        want = s if ss <= 1 else -s / ss
        for k in (1, 3, sp.Rational(-1, 2)):
            got = from_quat(k * to_quat(s))
            out.append(got - want if ss != 1 or got == want else got + want)
    return out


def _from_rot_error():
    """rot_to_mrp(R(q)) = σ(±q) with |σ| ≤ 1, q(σ) at rational σ near each
    Shepperd pivot, every branch; at π (|σ| = 1) either sign.  Within u."""
    points = SIGMA_AT[:3] + [sp.Matrix(v) for v in (
        [sp.Rational(9, 10), sp.Rational(1, 10), 0], [0, sp.Rational(-9, 10), sp.Rational(1, 5)],
        [sp.Rational(1, 10), sp.Rational(1, 5), sp.Rational(19, 20)], [1, 0, 0])]
    worst = 0
    for precision in TARGETS:
        block, reached, pairs = mrp.from_rot(R_SYM, precision), [], []
        for s in points:
            got, labels = taken(block, dict(zip(R_SYM, eq_1_53(to_quat(s)))))
            reached.append(labels)
            ss = (s.T * s)[0]
            want = s if ss < 1 else -s / ss
            if ss == 1:
                want = min(want, -want, key=lambda v: max_error([(got, v)]))
            pairs.append((got, list(want)))
        if unreached(block, reached):
            raise AssertionError(f"branches not reached: {unreached(block, reached)}")
        worst = max(worst, max_error(pairs) / precision.unit_roundoff)
    return worst


IDENTITIES = (
    identity("mrp_to_quat_is_stereographic", "q(σ) = (1 − σ², 2σ)/(1 + σ²), |q| = 1, "
             "σ = v/(1 + w)", "MRP (001 eq. 1.52)", "exact", _stereographic_residual),
    identity("mrp_to_rot_is_eq_1_53", "R(σ) = R(q(σ)) (eq. 1.53) = I + 4(1 − σ²)/(1 + σ²)² "
             "[σ]× + 8/(1 + σ²)² [σ]×² = R(−σ/σ²)", "001 eq. 1.53", "exact", _rot_residual),
    identity("mrp_is_tan_quarter_angle", "q(tan(φ/4) s) = (cos φ/2, sin φ/2 s)", "001 eq. 1.52",
             "exact", _quarter_angle_residual),
    identity("quat_to_mrp_shadow_set", "σ(k q(σ)) = σ if |σ| ≤ 1, −σ/σ² otherwise, k ≠ 0",
             "MRP", "exact", _from_quat_residual),
    identity("rot_to_mrp_round_trip", "rot_to_mrp(R(q)) = σ(±q), |σ| ≤ 1, every branch, "
             "within u", "001 eq. 1.52-1.53", "numeric", _from_rot_error, tol=4),
)
