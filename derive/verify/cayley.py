"""Identities of the Rodrigues (Cayley) vector b = tan(φ/2) s (001 §1.3.2,
eq. 1.14-1.17, and eq. 1.51), checked on the expressions that are emitted:
the branches of derive/geometry/cayley.py."""
from __future__ import annotations

import random

import sympy as sp

from ..geometry import cayley, so3
from ..geometry.functions import zero_if_finite
from ..geometry.series import PRECISIONS, TARGETS
from . import h, identity, max_error, resolve, taken, unit_vector, unreached
from .quat import eq_1_53
from .so3 import R_SYM, exp_closed

Q = sp.Matrix(sp.symbols("q0:4", real=True))  # a quaternion (w, x, y, z)
B = cayley.B_SYM                  # b = (b1, b2, b3) of eq. 1.15, named b0, b1, b2 here
I3 = sp.eye(3)
AXES_AT = [unit_vector(sp.Rational(3, 7), sp.Rational(-2, 5)),
           unit_vector(sp.Rational(-5, 11), sp.Rational(1, 3))]


def eq_1_51(b) -> sp.Matrix:
    """Cayley's formula in the components of b, typed from 001 eq. 1.51."""
    b1, b2, b3 = b
    return sp.Matrix([
        [1 + b1**2 - b2**2 - b3**2, 2 * (b1 * b2 - b3), 2 * (b1 * b3 + b2)],
        [2 * (b1 * b2 + b3), 1 - b1**2 + b2**2 - b3**2, 2 * (b2 * b3 - b1)],
        [2 * (b1 * b3 - b2), 2 * (b2 * b3 + b1), 1 - b1**2 - b2**2 + b3**2],
    ]) / (1 + b1**2 + b2**2 + b3**2)


def finite(e):
    """e with zero_if_finite(x) = 0: the exact checks have finite inputs."""
    return e.replace(zero_if_finite, lambda x: sp.Integer(0))


def regular(label: str) -> bool:
    """Pick the branch for φ ≤ π/2, b = vee(R − Rᵀ)/(1 + tr R)."""
    return label.startswith("phi <= 2pi/3")


def tangent(k: int):
    """Pick the branch for φ > π/2, b = 2 (1 − cos φ) s/(vee(R − Rᵀ)·s), with
    the axis s from row k of the symmetric part."""
    return lambda label: (not regular(label) and "status 1" not in label
                          and (not label.endswith("largest") or label == f"R{k}{k} largest"))


def to_rot(b) -> sp.Matrix:
    """The emitted cayley_to_rot at b, as a 3×3 matrix."""
    return sp.Matrix(3, 3, list(resolve(cayley.to_rot(B), dict(zip(B, b)))))


def from_rot(R, pick=regular) -> sp.Matrix:
    """A branch of the emitted rot_to_cayley at R (the regular one unless
    `pick` says otherwise): (b, status)."""
    return finite(resolve(cayley.from_rot(R_SYM, PRECISIONS[0]), dict(zip(R_SYM, R)),
                          pick=pick))


def _eq_1_51_residual():
    """(I − B)⁻¹(I + B) by matrix algebra, I + α B + β B² with the α, β of
    coefficients() (both 2/(1 + b·b)) and the emitted cayley_to_rot are eq. 1.51."""
    alpha, beta = cayley.coefficients()
    Bx = so3.hat(B)
    k = 2 / (1 + (B.T * B)[0])
    return [cayley.cayley(B) - eq_1_51(B), alpha - k, beta - k,
            I3 + alpha * Bx + beta * Bx * Bx - eq_1_51(B), to_rot(B) - eq_1_51(B)]


def _skew_fixed_axis_residual():
    """R = exp(2h n) at rational axes: [B] = (R − I)(R + I)⁻¹ (eq. 1.14, with the
    adjugate; det(R + I) = 8 cos² h ≠ 0 for φ < π) is skew (eq. 1.15), its vee
    is the emitted b, R b = b (eq. 1.17 ⇔ 1.10), |b|² = tan² h."""
    out = []
    for n in AXES_AT:
        R = exp_closed(n)
        M = R + I3
        Bm = (R - I3) * M.adjugate() / M.det()
        b = from_rot(R)
        out += [M.det() - 8 * sp.cos(h)**2, Bm + Bm.T, so3.vee(Bm) - b[:3, 0], R * b[:3, 0]
                - b[:3, 0], (b[:3, 0].T * b[:3, 0])[0] - sp.sin(h)**2 / sp.cos(h)**2, b[3]]
    return out


def _tan_half_residual():
    """With R = exp(φ n), φ = 2h: vee(R − Rᵀ) = 2 sin φ n and 1 + tr R =
    2 (1 + cos φ) for the symbolic axis n; at rational axes (1.4 s to cancel
    with the symbolic one), both emitted formulas give b = tan(φ/2) n, the
    regular one and, for each row k of the symmetric part that gives the
    axis, 2 (1 − cos φ) s/(vee(R − Rᵀ)·s) (as identities in h: valid wherever
    their denominators are not zero)."""
    from .so3 import R as Rs, n
    out = [so3.vee(Rs - Rs.T) - 2 * sp.sin(2 * h) * n, 1 + Rs.trace() - 2 * (1 + sp.cos(2 * h))]
    for axis in AXES_AT:
        R = exp_closed(axis)
        for pick in (regular, tangent(0), tangent(1), tangent(2)):
            b = from_rot(R, pick)
            out += [b[:3, 0] - sp.sin(h) / sp.cos(h) * axis, b[3]]
    return out


def _round_trip_error():
    """For R = R(q) (eq. 1.53, exact), q = (w, v): rot_to_cayley(R) = v/w (eq.
    1.52: c = cos(φ/2) b), status 0, and cayley_to_rot of it is R, up to
    |b| < 1/u (u the unit roundoff); beyond, |w| ≤ u |v|, status 1 and b the
    unit axis v/|v| (either sign at w = 0).  Near π about axes with each
    component the largest, for each row of the symmetric part."""
    rng = random.Random(5)
    qs = [sp.Matrix([sp.Rational(rng.randint(-999, 999), 1000) for _ in range(4)])
          for _ in range(4)]
    axes = [unit_vector(sp.Rational(1, 10), sp.Rational(-1, 10)),
            unit_vector(1, sp.Rational(1, 5)), unit_vector(sp.Rational(-1, 5), 1)]
    for s in axes:
        for w in (sp.Rational(1, 2), sp.Rational(1, 1000), sp.Rational(1, 10**9),
                  sp.Rational(-1, 10**18), 0):
            qs.append(sp.Matrix([w, *s]))
    worst = 0
    for precision in TARGETS:
        u = precision.unit_roundoff
        block, reached, pairs = cayley.from_rot(R_SYM, precision), [], []
        for q in qs:
            R = eq_1_53(q)
            got, labels = taken(block, dict(zip(R_SYM, R)))
            reached.append(labels)
            w, v = q[0], q[1:, 0]
            if abs(w) > u * sp.sqrt((v.T * v)[0]):
                back = cayley.to_rot(B).evaluate(dict(zip(B, got[:3])))
                pairs += [(back, list(R)), (got, list(v / w) + [0])]
            else:
                s = v / sp.sqrt((v.T * v)[0]) * (-1 if w < 0 else 1)
                if w == 0:
                    s = min(s, -s, key=lambda a: max_error([(got[:3], a)]))
                pairs += [(got, list(s) + [1])]
        if unreached(block, reached):
            raise AssertionError(f"branches not reached: {unreached(block, reached)}")
        worst = max(worst, max_error(pairs) / u)
    return worst


def _to_quat_residual():
    """cayley_to_quat(b) is a unit q = (w, v) with v/w = b (eq. 1.52) and
    R(q) = eq. 1.51."""
    q = resolve(cayley.to_quat(B), {})
    return [(q.T * q)[0] - 1, q[1:, 0] / q[0] - B, eq_1_53(q) - eq_1_51(B)]


def _from_quat_error():
    """quat_to_cayley(q) = v/w, status 0, at rational q of every sign; where
    |w| ≤ u (|x| + |y| + |z|) the unit axis with the sign of w, status 1; q = 0
    gives 0, status 1.  Both precisions, every branch, within u."""
    worst = 0
    for precision in TARGETS:
        u = precision.unit_roundoff
        block, reached, pairs = cayley.from_quat(Q, precision), [], []
        for c in ([sp.Rational(1, 2), 3, -1, 2], [-7, 1, 0, sp.Rational(1, 3)], [3 * u, 1, 1, 1],
                  [-u, 1, -1, -1], [u / 2, 2, 0, 0], [0, 0, -3, 4], [0, 0, 0, 0],
                  [precision.tiny / 2, 0, 0, 0]):
            q = sp.Matrix(c)
            got, labels = taken(block, dict(zip(Q, q)))
            reached.append(labels)
            w, v = q[0], q[1:, 0]
            if abs(w) > max(u * sum(abs(e) for e in v), precision.tiny):
                want = [*(v / w), 0]
            else:
                want = [*(v / (v.norm() or 1) * (-1 if w < 0 else 1)), 1]
            pairs.append((got, want))
        if unreached(block, reached):
            raise AssertionError(f"branches not reached: {unreached(block, reached)}")
        worst = max(worst, max_error(pairs) / u)
    return worst


IDENTITIES = (
    identity("cayley_is_eq_1_51", "(I − B)⁻¹(I + B) = I + α B + β B² = cayley_to_rot(b) "
             "= eq. 1.51", "001 eq. 1.16, 1.51", "exact", _eq_1_51_residual),
    identity("cayley_to_rot_orthogonal", "R(b) R(b)ᵀ = I", "001 Prop. 1.3.1", "exact",
             lambda: to_rot(B) * to_rot(B).T - I3),
    identity("cayley_to_rot_det_one", "det R(b) = 1", "001 Prop. 1.3.1", "exact",
             lambda: to_rot(B).det() - 1),
    identity("cayley_b_is_skew_and_fixed_axis", "[B] = (R − I)(R + I)⁻¹ = [b]×, R b = b, "
             "|b| = tan φ/2", "001 eq. 1.14-1.17", "exact", _skew_fixed_axis_residual),
    identity("rot_to_cayley_is_tan_half_axis", "vee(R − Rᵀ) = 2 sin φ s, 1 + tr R = "
             "2 (1 + cos φ), b = tan(φ/2) s, both branches", "001 §1.3.2", "exact",
             _tan_half_residual),
    identity("cayley_round_trip_exact", "rot_to_cayley(cayley_to_rot(b)) = b, status 0",
             "001 eq. 1.14, 1.16", "exact",
             lambda: from_rot(to_rot(B)) - sp.Matrix([*B, 0])),
    identity("cayley_round_trips", "rot_to_cayley(R(q)) = vec(q)/w, cayley_to_rot of it "
             "is R(q); status 1 and b = s where |b| ≥ 1/u; every branch, within u",
             "001 eq. 1.14, 1.16, 1.52", "numeric",
             _round_trip_error, tol=1),
    identity("cayley_to_quat_is_eq_1_52", "q(b) = (1, b)/√(1 + b·b): |q| = 1, v/w = b, "
             "R(q) = eq. 1.51", "001 eq. 1.51-1.53", "exact", _to_quat_residual),
    identity("quat_to_cayley_is_v_over_w", "quat_to_cayley(q) = v/w, status 0; the unit "
             "axis, status 1, where |w| ≤ u |v|₁; every branch, within u", "001 eq. 1.52",
             "numeric", _from_quat_error, tol=1),
)
