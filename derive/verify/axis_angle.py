"""Identities of the axis-angle representation and of the eigenstructure of a
rotation (001 §1.3.2, Proposition 1.3.2, eq. 1.10-1.11), checked on the
expressions that are emitted: the branches of derive/geometry/axis_angle.py
and so3.exp."""
from __future__ import annotations

import sympy as sp

from ..geometry import axis_angle
from ..geometry.series import PRECISIONS, TARGETS
from . import h, identity, max_error, resolve, taken, unit_vector, unreached
from .so3 import R_SYM, W_SYM, closed_form, exp_closed
from .so3 import R as R_EXP
from .so3 import n as AXIS

ANGLE = sp.Symbol("angle", real=True)
lam = sp.Symbol("lambda")
kappa = sp.Symbol("kappa", positive=True)
AXES_AT = [unit_vector(sp.Rational(3, 7), sp.Rational(-2, 5)),
           unit_vector(sp.Rational(-5, 11), sp.Rational(1, 3))]


def _to_rot_residual():
    """axis_angle_to_rot(κ s, 2h) = so3_exp(2h s), status 0, for any length
    κ > 0 of the axis (closed branches), at rational axes s."""
    out = []
    for s in AXES_AT:
        got = resolve(axis_angle.to_rot(W_SYM, ANGLE, PRECISIONS[0]),
                      dict(zip(W_SYM, kappa * s)) | {ANGLE: 2 * h},
                      pick=lambda label: closed_form(label) and not label.startswith("zero"))
        out += [sp.Matrix(3, 3, list(got[:9])) - exp_closed(s), got[9]]
    return out


def _eigen_residual():
    """det(λI − R) = (λ − 1)(λ − e^{iθ})(λ − e^{−iθ}) for R = exp(θ n), θ = 2h,
    n the symbolic unit axis (Prop. 1.3.2), and R n = n (eq. 1.10-1.11)."""
    theta = 2 * h
    roots = (lam - 1) * (lam - sp.exp(sp.I * theta)) * (lam - sp.exp(-sp.I * theta))
    return [(lam * sp.eye(3) - R_EXP).det() - sp.expand(roots.rewrite(sp.cos)),
            (R_EXP - sp.eye(3)) * AXIS]


def _round_trip_error():
    """rot_to_axis_angle(axis_angle_to_rot(κ s, φ)) = (s, φ) for φ in (0, π)
    (κ > 0 the length of the axis), and −s, −φ give the same; φ = 4 gives
    (−s, 2π − 4); the identity gives ((1, 0, 0), 0); a zero axis gives I,
    status 1.  Every branch of the
    composition, within 4u."""
    axes = [unit_vector(sp.Rational(1, 10), 0), unit_vector(1, sp.Rational(1, 5)),   # x, y, z
            unit_vector(sp.Rational(1, 5), -1)]      # the largest: each branch of log near π
    angles = [sp.Rational(1, 10**5), sp.Rational(1, 1000), sp.Rational(1, 2), sp.Rational(3, 2),
              sp.Rational(5, 2), sp.pi - sp.Rational(1, 100)]
    worst = 0
    for precision in TARGETS:
        to_rot = axis_angle.to_rot(W_SYM, ANGLE, precision)
        from_rot = axis_angle.from_rot(R_SYM, precision)
        reached, pairs = [], []
        for i, s in enumerate(axes):
            for j, phi in enumerate(angles):
                kk = sp.Rational(3 + i + j, 4)
                axis, angle = (kk * s, phi) if (i + j) % 2 else (-kk * s, -phi)
                R, labels = taken(to_rot, dict(zip(W_SYM, axis)) | {ANGLE: angle})
                reached.append(labels)
                got, labels = taken(from_rot, dict(zip(R_SYM, R[:9])))
                reached.append(labels)
                pairs += [(got, list(s) + [phi]), (R[9:], [0])]
        # beyond π (the libm branch of exp in C): by 2π − φ about −s
        R, labels = taken(to_rot, dict(zip(W_SYM, axes[0])) | {ANGLE: 4})
        got, more = taken(from_rot, dict(zip(R_SYM, R[:9])))
        reached += [labels, more]
        pairs.append((got, list(-axes[0]) + [2 * sp.pi - 4]))
        R, labels = taken(to_rot, dict(zip(W_SYM, [0, 0, 0])) | {ANGLE: 1})
        got, more = taken(from_rot, dict(zip(R_SYM, R[:9])))
        reached += [labels, more]
        pairs += [(R, list(sp.eye(3)) + [1]), (got, [1, 0, 0, 0])]
        missing = unreached(to_rot, reached) | unreached(from_rot, reached)
        if missing:
            raise AssertionError(f"branches not reached: {missing}")
        worst = max(worst, max_error(pairs) / precision.unit_roundoff)
    return worst


IDENTITIES = (
    identity("rotation_eigenstructure",
             "det(λI − R) = (λ − 1)(λ − e^{iθ})(λ − e^{−iθ}), (R − I) n = 0",
             "001 Prop. 1.3.2, eq. 1.10-1.11", "exact", _eigen_residual),
    identity("axis_angle_to_rot_is_exp", "axis_angle_to_rot(κ s, φ) = exp(φ s), status 0",
             "001 §1.6.1", "exact", _to_rot_residual),
    identity("axis_angle_round_trip", "rot_to_axis_angle(axis_angle_to_rot(κ s, φ)) = (s, φ), "
             "φ in (0, π), every branch, within 4u", "001 §1.3.2", "numeric",
             _round_trip_error, tol=4),
)
