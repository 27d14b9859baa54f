"""Identities of unit dual quaternions, checked on the emitted blocks of
derive/geometry/dq.py against SE(3), lines and screws."""
from __future__ import annotations

import sympy as sp

from ..geometry import dq, lines, screw, se3
from ..geometry.series import DOUBLE, TARGETS
from . import h, identity, max_error, resolve, taken, unreached
from .lines import L1_SYM
from .quat import normal, unit_quaternion
from .screw import _motions, _to_se3
from .se3 import T_SYM, XI, exp_at
from .so3 import closed_form
from .quat import AXES_AT

Q_SYM = sp.Matrix(sp.symbols("Q0:8", real=True))
P_SYM = sp.Matrix(sp.symbols("P0:8", real=True))
X = sp.Matrix(sp.symbols("x0:3", real=True))
S_ = sp.Symbol("s", real=True)
U = [sp.Matrix([2, -1, 3]), sp.Matrix([sp.Rational(-1, 2), 5, 1])]


def rational_dq(v, t, k=1) -> sp.Matrix:
    """k (q_r + ε ½ (0, t) q_r) with the rational unit q_r of v (stereographic)."""
    qr = unit_quaternion(v)
    return k * sp.Matrix([*qr, *dq.dual_part(qr, t)])


DQ_AT = [rational_dq([sp.Rational(1, 3), -sp.Rational(1, 2), sp.Rational(1, 5)], [3, -1, 2]),
         rational_dq([2, 1, -1], [sp.Rational(1, 2), 0, -4], -1),
         rational_dq([0, 0, 0], [1, 2, 3], 3)]


def nonzero(label: str) -> bool:
    """Pick the branches for q_r ≠ 0."""
    return not label.startswith("q_r = 0")


def at(block, Q, pick=nonzero) -> sp.Matrix:
    return sp.Matrix([normal(e) for e in resolve(block, dict(zip(Q_SYM, Q)), pick)])


def to_se3(Q) -> sp.Matrix:
    return sp.Matrix(4, 4, list(at(dq.to_se3(Q_SYM, DOUBLE), Q)))


def _homomorphism_residual():
    """T(A B) = T(A) T(B): σ ↦ T turns the product into se3_compose, at
    rational dual quaternions (one not unit), both orders; T(σ*) = T(σ)⁻¹."""
    out = []
    for A in DQ_AT:
        for B in DQ_AT:
            out.append(to_se3(dq.mul(A, B)) - se3.compose(to_se3(A), to_se3(B)))
        if A[:4, 0].norm() == 1:                     # σ* is σ⁻¹ for a unit σ
            out.append(to_se3(dq.conj(A)) * to_se3(A) - sp.eye(4))
    return out


def _action_residual():
    """σ (1 + ε p) conj_both(σ) = 1 + ε dq_act(σ, p) and σ (s + ε s0) σ* =
    dq_act_line(σ, L) = line_transform(T(σ), L) (001 eq. 1.36), for unit
    rational σ, symbolic p and L."""
    out = []
    for A in DQ_AT[:2]:
        moved = dq.mul(dq.mul(A, [1, 0, 0, 0, 0, *X]), dq.conj_both(A))
        out.append(sp.Matrix(moved) - sp.Matrix([1, 0, 0, 0, 0, *at(dq.act(Q_SYM, X, DOUBLE), A)]))
        s, s0 = L1_SYM[:3, 0], L1_SYM[3:, 0]
        line = dq.mul(dq.mul(A, [0, *s, 0, *s0]), dq.conj(A))
        got = at(dq.act_line(Q_SYM, L1_SYM, DOUBLE), A)
        want = resolve(lines.transform(to_se3(A), L1_SYM), {})
        out += [sp.Matrix(line) - sp.Matrix([0, *got[:3], 0, *got[3:]]), got - want]
    return out


def _exp_residual():
    """dq_exp(ξ) at ξ = 2h (u, n): T(dq_exp ξ) = se3_exp(ξ), and dq_exp ξ =
    cos Φ + (sin Φ/Φ) X with X = ½ (ω + ε v) and the dual angle Φ = h + ε a·b/h
    (a = ω/2, b = v/2): q_r = (cos h, (sin h/h) a), q_d = (−(a·b) sin h/h,
    (sin h/h) b − (a·b) (sin h − h cos h)/h³ a).  Closed-form branches."""
    out = []
    for n, u in zip(AXES_AT, U):
        xi = 2 * h * sp.Matrix.vstack(u, n)
        Q = resolve(dq.exp(XI, DOUBLE), dict(zip(XI, xi)), pick=closed_form)
        a, b = h * n, h * u
        ab, sinc = a.dot(b), sp.sin(h) / h
        c3 = (sp.sin(h) - h * sp.cos(h)) / h**3
        want = [sp.cos(h), *(sinc * a), -ab * sinc, *(sinc * b - ab * c3 * a)]
        out += [Q - sp.Matrix(want), to_se3(Q) - exp_at(list(xi))]
    return out


def _normalize_residual():
    """dq_normalize(k σ) for the rational non-unit multiples: |q_r| = 1,
    q_r·q_d = 0, the same motion, status 0; q_r = 0: the identity, status 1."""
    out = [at(dq.normalize(Q_SYM, DOUBLE), [0] * 8, lambda label: True)
           - sp.Matrix([*dq.IDENTITY, 1])]
    for A in DQ_AT:
        n = at(dq.normalize(Q_SYM, DOUBLE), A)
        qr, qd = n[:4, 0], n[4:8, 0]
        out += [sp.Matrix([qr.dot(qr) - 1, qr.dot(qd), n[8]]), to_se3(n[:8, 0]) - to_se3(A)]
    return out


# no motion (q_r = 0): the C tests reach these (tests/test_c_values.py, the fuzz target)
ZERO_BRANCHES = {"q = 0 or NaN: w = 0 (or NaN)", "q_r = 0: t = 0"}


def _se3_error():
    """se3_to_dq(T) = ±σ with w ≥ 0 and dq_to_se3 of it = T; dq_log(σ) =
    se3_log(T(σ)) and dq_exp(dq_log σ) = ±σ; dq_to_screw(σ) = se3_to_screw(T(σ)),
    screw_to_dq(screw) = ±σ: every branch, both precisions, in units of u
    times max(1, |c|, |t|)."""
    worst = 0
    for precision in TARGETS:
        from_se3, log_ = dq.from_se3(T_SYM, precision), dq.log(Q_SYM, precision)
        exp_, to_screw = dq.exp(XI, precision), dq.to_screw(Q_SYM, precision)
        motion = dq.to_se3(Q_SYM, precision)

        def T_of(Q):
            return motion.evaluate(dict(zip(Q_SYM, Q)))
        se3_log, se3_screw = se3.log(T_SYM, precision), screw.from_se3(T_SYM, precision)
        reached = {k: [] for k in ("from", "log", "screw")}
        pairs = []
        motions = _motions() + [(sp.Matrix([3, -4, 12]) / 13, sp.zeros(3, 1), 0, 13),
                                (sp.Matrix([0, 0, 1]), sp.zeros(3, 1), 0, 0)]
        for s, c, angle, slide in motions:
            T = list(_to_se3(s, c, angle, slide).evalf(60))
            scale = max(1, max(abs(x) for x in list(c) + [slide]))
            Q, labels = taken(from_se3, dict(zip(T_SYM, T)))
            reached["from"].append(labels)
            if Q[0] < 0:
                raise AssertionError("se3_to_dq returned w < 0")
            pairs.append((T_of(Q), T))
            xi, labels = taken(log_, dict(zip(Q_SYM, Q)))
            reached["log"].append(labels)
            pairs.append((xi, se3_log.evaluate(dict(zip(T_SYM, T)))))
            back = exp_.evaluate(dict(zip(XI, xi)))
            pairs.append(min(((back, Q), ([-e for e in back], Q)), key=lambda p: max_error([p])))
            got, labels = taken(to_screw, dict(zip(Q_SYM, Q)))
            reached["screw"].append(labels)
            pairs.append(([e / scale for e in got],
                          [e / scale for e in se3_screw.evaluate(dict(zip(T_SYM, T)))]))
            sd = resolve(dq.from_screw(s, c, angle, slide), {}).evalf(60)
            pairs.append(min(((list(sd), Q), ([-e for e in sd], Q)), key=lambda p: max_error([p])))
        for key, block in (("from", from_se3), ("log", log_), ("screw", to_screw)):
            if unreached(block, reached[key]) - ZERO_BRANCHES:
                raise AssertionError(f"branches not reached: {unreached(block, reached[key])}")
        worst = max(worst, max_error(pairs) / precision.unit_roundoff)
    return worst


def _sclerp_error():
    """dq_sclerp(A, B, s) = se3_interp(T(A), T(B), s) (double) at s = 0.3 and
    1.5, for consecutive pairs of the motions above (small, near π and large
    relative motions), in units of u times max(1, |t|)."""
    U16 = sp.symbols("U0:16", real=True)
    interp = se3.interp(T_SYM, sp.Matrix(4, 4, U16), S_, DOUBLE)
    sclerp, motion = dq.sclerp(Q_SYM, P_SYM, S_, DOUBLE), dq.to_se3(Q_SYM, DOUBLE)
    from_se3 = dq.from_se3(T_SYM, DOUBLE)
    Ts = [list(_to_se3(*m).evalf(60)) for m in _motions()]
    pairs = []
    for TA, TB in zip(Ts, Ts[1:]):
        A, B = (from_se3.evaluate(dict(zip(T_SYM, T))) for T in (TA, TB))
        scale = max(1, *(abs(e) for e in TA + TB))
        for tau in (sp.Rational(3, 10), sp.Rational(3, 2)):
            got = sclerp.evaluate(dict(zip(Q_SYM, A)) | dict(zip(P_SYM, B)) | {S_: tau})
            want = interp.evaluate(dict(zip(T_SYM, TA)) | dict(zip(U16, TB)) | {S_: tau})
            pairs.append(([e / scale for e in motion.evaluate(dict(zip(Q_SYM, got)))],
                          [e / scale for e in want]))
    return max_error(pairs) / DOUBLE.unit_roundoff


IDENTITIES = (
    identity("dq_is_a_homomorphism", "T(A B) = T(A) T(B), T(σ*) = T(σ)⁻¹", "001 §1.6",
             "exact", _homomorphism_residual),
    identity("dq_action_is_the_sandwich", "σ (1 + ε p) conj_both(σ) = 1 + ε act(σ, p); "
             "σ (s + ε s0) σ* = act_line(σ, L) = line_transform(T(σ), L)",
             "001 eq. 1.36-1.38", "exact", _action_residual),
    identity("dq_exp_is_se3_exp", "T(exp ξ) = se3_exp(ξ), exp ξ = cos Φ + (sin Φ/Φ) X",
             "000 §3", "exact", _exp_residual),
    identity("dq_normalize", "normalize(σ): |q_r| = 1, q_r·q_d = 0, the same motion; "
             "q_r = 0: identity, status 1", "dual numbers", "exact", _normalize_residual),
    identity("dq_agrees_with_se3", "se3_to_dq, dq_log, dq_exp, dq_to_screw, screw_to_dq, "
             "dq_sclerp = their SE(3) routes, every branch, within 64u", "001 §1.5",
             "numeric", _se3_error, tol=64),
    identity("dq_sclerp_is_se3_interp", "T(A (A* B)^s) = se3_interp(T(A), T(B), s), within "
             "64u", "000 §5", "numeric", _sclerp_error, tol=64),
)
