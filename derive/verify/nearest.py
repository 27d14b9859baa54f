"""Identities of the nearest rotation to a matrix, checked on the expressions
that are emitted: derive/geometry/nearest.py."""
from __future__ import annotations

import sympy as sp

from ..geometry import nearest
from ..geometry.series import TARGETS
from . import identity, max_error, taken, unreached
from .quat import Q_IN, eq_1_53, n2, unit_quaternion

M_SYM = sp.Matrix(3, 3, sp.symbols("M0:9", real=True))
lam = sp.Symbol("lambda", real=True)
x = sp.Symbol("x", real=True)


def _quadratic_form_residual():
    """qᵀ K(M) q = |q|² tr(R(q)ᵀ M) for every q and M, R(q) of eq. 1.53
    divided by |q|² (a polynomial identity)."""
    K = nearest.davenport(M_SYM)
    R = eq_1_53(Q_IN) * n2(Q_IN)        # |q|² R(q), a polynomial
    return [sp.expand((Q_IN.T * K * Q_IN)[0] - sum(sp.cancel(R[i]) * M_SYM[i]
                                                    for i in range(9)))]


def _characteristic_residual():
    """det(λI − K) = λ⁴ − 2‖M‖²λ² − 8 det(M) λ + ‖M‖⁴ − 4‖cof M‖² for every M;
    for M = diag(s1, s2, s3), K = diag(s1 + s2 + s3, s1 − s2 − s3, s2 − s1 − s3,
    s3 − s1 − s2): the roots ±s1 ± s2 ± s3 with an even number of minus signs.
    tr(R(q)ᵀ U M Vᵀ) = tr(R(q')ᵀ M) with q' = u* q v (u, v the quaternions of
    U, V ∈ SO(3)), an orthogonal change of q: K(U M Vᵀ) is similar to K(M), and
    its largest eigenvalue is s1 + s2 + d s3 for M's SVD with U diag(1, 1, d) Vᵀ."""
    K = nearest.davenport(M_SYM)
    F = sum(e**2 for e in M_SYM)
    G = sum(e**2 for e in M_SYM.adjugate())
    P = lam**4 - 2 * F * lam**2 - 8 * M_SYM.det() * lam + F**2 - 4 * G
    s = sp.symbols("s1:4", real=True)
    Kd = nearest.davenport(sp.diag(*s))
    return [sp.expand((lam * sp.eye(4) - K).det(method="berkowitz") - P),
            Kd - sp.diag(s[0] + s[1] + s[2], s[0] - s[1] - s[2], s[1] - s[0] - s[2],
                         s[2] - s[0] - s[1])]


def _drift_series_residual():
    """½x − ⅜x² + 5/16 x³ is 1 − (1 + x)^(−1/2) to O(x⁴), whose next term is
    −35/128 x⁴ and whose later terms alternate and fall (so the remainder is
    below 35/128 |x|⁴ for |x| ≤ DRIFT); with ‖E‖ ≤ DRIFT that bound times ‖M‖
    is below the unit roundoff of each precision."""
    f = 1 - (1 + x) ** sp.Rational(-1, 2)
    series = sp.series(f, x, 0, 6).removeO()
    poly = x / 2 - sp.Rational(3, 8) * x**2 + sp.Rational(5, 16) * x**3
    out = [sp.expand(series - poly + sp.Rational(35, 128) * x**4 - sp.Rational(63, 256) * x**5)]
    for p in TARGETS:
        tau = nearest.DRIFT[p.bits]
        out.append(sp.Integer(0) if sp.Rational(35, 128) * tau**4 * (1 + tau)
                   < p.unit_roundoff / 2 else sp.Integer(1))
    return out


# Symmetric H with h2 + h3 > 0 (diagonal in a rational rotated frame or not):
# the nearest rotation to R H is R, at the distance ‖H − I‖.
H_AT = [sp.diag(sp.Rational(3, 2), 1, sp.Rational(1, 2)),
        sp.Matrix([[2, sp.Rational(1, 3), 0], [sp.Rational(1, 3), 1, sp.Rational(1, 4)],
                   [0, sp.Rational(1, 4), sp.Rational(-1, 2)]]),     # det < 0, h2 + h3 > 0
        sp.diag(2, 1, 0),                                              # rank 2
        sp.eye(3) + sp.Rational(1, 10**6) * sp.Matrix([[1, 2, 0], [2, -1, 1], [0, 1, 3]])]
# rotations whose quaternion is largest in each entry in turn (each column of
# adj(λ1 I − K)), and a rotation by π
V_AT = [(sp.Rational(1, 5), sp.Rational(-1, 7), sp.Rational(1, 9)),
        (1, sp.Rational(1, 5), sp.Rational(-1, 10)), (sp.Rational(1, 10), 1, sp.Rational(1, 5)),
        (sp.Rational(-1, 5), sp.Rational(1, 10), 1), (1, 0, 0)]


def _nearest_error():
    """rot_nearest(R H) = (R, ‖H − I‖, 0) for rational rotations R (each
    column branch, a half turn) and symmetric H with h2 + h3 > 0: definite,
    indefinite with det < 0, of rank 2, and within 1e-6 of I (the drift
    series); status 1 and R = I for rank 1, −I (every half turn is nearest)
    and 0.  Within u, every branch reached, each precision."""
    worst = 0
    for precision in TARGETS:
        block, reached, pairs = nearest.nearest(M_SYM, precision), [], []
        for n, v in enumerate(V_AT):
            R = eq_1_53(unit_quaternion(v))
            for H in (H_AT[n % len(H_AT)], H_AT[(n + 1) % len(H_AT)]):
                got, labels = taken(block, dict(zip(M_SYM, R * H)))
                reached.append(labels)
                dist = sp.sqrt(sum(e**2 for e in H - sp.eye(3)))
                pairs.append((got, list(R) + [dist, 0]))
        for M in (sp.diag(1, 0, 0), -sp.eye(3), sp.zeros(3, 3)):
            got, labels = taken(block, dict(zip(M_SYM, M)))
            reached.append(labels)
            pairs.append((got, list(sp.eye(3)) + [sp.sqrt(sum(e**2 for e in M - sp.eye(3))), 1]))
        if unreached(block, reached):
            raise AssertionError(f"branches not reached: {unreached(block, reached)}")
        worst = max(worst, max_error(pairs) / precision.unit_roundoff)
    return worst


IDENTITIES = (
    identity("davenport_quadratic_form", "q^T K(M) q = |q|^2 tr(R(q)^T M)",
             "Davenport's q-method; 001 eq. 1.53", "exact", _quadratic_form_residual),
    identity("davenport_characteristic_polynomial",
             "det(λI − K) = λ⁴ − 2|M|²λ² − 8 det(M) λ + |M|⁴ − 4|cof M|², roots ±s1 ± s2 ± s3",
             "Horn 1987", "exact", _characteristic_residual),
    identity("nearest_drift_series", "1 − (1 + x)^(−1/2) = x/2 − 3x²/8 + 5x³/16 − 35x⁴/128 …, "
             "remainder below u at the drift threshold", "binomial series", "exact",
             _drift_series_residual),
    identity("rot_nearest_of_rotated_symmetric", "rot_nearest(R H) = (R, |H − I|) for "
             "symmetric H with h2 + h3 > 0; status 1 where not unique", "polar decomposition",
             "numeric", _nearest_error, tol=4),
)
