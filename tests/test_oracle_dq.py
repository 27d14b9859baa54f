"""Checks of tests/oracle_dq.py against independent routes: every dual-quaternion
function against its SE(3) / line counterpart (oracle_se3, oracle_lines), the
homomorphism dq -> SE(3), dq_exp against the power series of the dual-quaternion
exponential summed with dq_mul, and the documented signs and degenerate cases.
Special motions: the identity, pure translations, pure rotations, rotations by pi
(R = diag(1, -1, -1) exactly, and q_r = (0, u) exactly), near pi (pi - 1e-8) and tiny
angles (1e-9).  Few points: mpmath is slow."""
import numpy as np
import pytest
from mpmath import mp, mpf

import oracle_dq as D
import oracle_lines as L
import oracle_se3 as S
from oracle import max_abs_diff, quat_conj, quat_mul, quat_to_rot, so3_exp, to_mp
from oracle_dq import dq_equal_mod_sign

TIGHT = mpf("1e-40")
PI = +mp.pi
I16 = [int(i == j) for i in range(4) for j in range(4)]
ONE = [1, 0, 0, 0, 0, 0, 0, 0]
F_EPS, F_TINY = 2.0 ** -23, 1.1754943508222875e-38


# ------------------------------------------------------------------ helpers
def rvec(rng, scale=1.0):
    return to_mp(rng.standard_normal(3) * scale)


def norm(v):
    return mp.sqrt(sum(x * x for x in to_mp(v)))


def dot(a, b):
    return sum(x * y for x, y in zip(to_mp(a), to_mp(b)))


def cross(a, b):
    a, b = to_mp(a), to_mp(b)
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def mul(k, a):
    return [k * x for x in to_mp(a)]


def unit(v):
    return mul(1 / norm(v), v)


def neg(v):
    return [-x for x in to_mp(v)]


def T_of(angle, axis, t):
    return S.se3_from_rt(so3_exp(mul(mpf(angle), unit(axis))), t)


def is_unit(Q, tol=TIGHT):
    Q = to_mp(Q)
    return abs(dot(Q[0:4], Q[0:4]) - 1) < tol and abs(dot(Q[0:4], Q[4:8])) < tol


RNG = np.random.default_rng(7)
_AX, _T1, _T2 = rvec(RNG), rvec(RNG, 2.0), rvec(RNG, 0.5)
# name: a motion T (flat 16); the special cases of the brief plus generic ones
MOTIONS = {
    "identity": I16,
    "translation": S.se3_from_rt([1, 0, 0, 0, 1, 0, 0, 0, 1], [0.5, -1.25, 3.0]),
    "rotation": T_of("1.1", _AX, [0, 0, 0]),
    "pi_diag": S.se3_from_rt([1, 0, 0, 0, -1, 0, 0, 0, -1], [0.3, -0.7, 1.9]),
    "pi_diag_pure": S.se3_from_rt([1, 0, 0, 0, -1, 0, 0, 0, -1], [0, 0, 0]),
    "near_pi": T_of(PI - mpf("1e-8"), _AX, _T1),
    "tiny": T_of("1e-9", _AX, _T1),
    "generic": T_of("2.3", [0.2, -0.9, 0.4], _T1),
    "generic2": T_of("0.4", [-1, 0.3, 0.8], _T2),
}
# a unit dual quaternion with w = 0 exactly (rotation by pi about a generic axis)
_U = unit([0.36, -0.48, 0.8])
Q_PI_GENERIC = [mpf(0)] + _U + mul(mpf(1) / 2, quat_mul([0] + to_mp([0.4, 1.0, -0.3]),
                                                         [0] + _U))


def dq_of(name):
    return D.se3_to_dq(MOTIONS[name])


# ------------------------------------------------------------------ algebra
def test_mul_conj_layout():
    A = [1, 2, 3, 4, 5, 6, 7, 8]
    assert D.dq_conj(A) == [1, -2, -3, -4, 5, -6, -7, -8]
    assert D.dq_conj_dual(A) == [1, 2, 3, 4, -5, -6, -7, -8]
    assert D.dq_conj_both(A) == [1, -2, -3, -4, -5, 6, 7, 8]
    B = [mpf(x) for x in [0.5, -1, 2, 0.25, 3, -2, 0.5, 1]]
    AB = D.dq_mul(A, B)
    assert AB[0:4] == quat_mul(A[0:4], B[0:4])
    assert max_abs_diff(AB[4:8], [x + y for x, y in zip(quat_mul(A[0:4], B[4:8]),
                                                         quat_mul(A[4:8], B[0:4]))]) == 0
    assert D.dq_mul(ONE, A) == A and D.dq_mul(A, ONE) == A
    # order reversal of dq_conj and dq_conj_both, homomorphism of dq_conj_dual
    assert max_abs_diff(D.dq_conj(AB), D.dq_mul(D.dq_conj(B), D.dq_conj(A))) == 0
    assert max_abs_diff(D.dq_conj_both(AB), D.dq_mul(D.dq_conj_both(B), D.dq_conj_both(A))) == 0
    assert max_abs_diff(D.dq_conj_dual(AB), D.dq_mul(D.dq_conj_dual(A), D.dq_conj_dual(B))) == 0
    assert dq_equal_mod_sign(A, neg(A)) == 0 and dq_equal_mod_sign(A, A) == 0
    assert dq_equal_mod_sign(A, [2, 2, 3, 4, 5, 6, 7, 8]) == 1


@pytest.mark.parametrize("name", sorted(MOTIONS))
def test_se3_roundtrip_and_unit(name):
    T = MOTIONS[name]
    Q = D.se3_to_dq(T)
    assert is_unit(Q)
    assert Q[0] >= 0
    assert max_abs_diff(D.dq_to_se3(Q), S.se3_project(T)) < TIGHT
    assert D.dq_to_se3(Q)[12:16] == [0, 0, 0, 1]
    assert dq_equal_mod_sign(D.se3_to_dq(D.dq_to_se3(Q)), Q) < TIGHT
    assert dq_equal_mod_sign(D.se3_to_dq(D.dq_to_se3(neg(Q))), Q) < TIGHT
    # the inverse: dq_conj <-> se3_inverse; Q Q* = 1
    assert max_abs_diff(D.dq_to_se3(D.dq_conj(Q)), S.se3_inverse(D.dq_to_se3(Q))) < TIGHT
    assert max_abs_diff(D.dq_mul(Q, D.dq_conj(Q)), ONE) < TIGHT


def test_se3_to_dq_values():
    assert D.se3_to_dq(I16) == ONE
    Q = D.se3_to_dq(MOTIONS["translation"])
    assert max_abs_diff(Q, [1, 0, 0, 0, 0, 0.25, -0.625, 1.5]) == 0
    # R = diag(1, -1, -1): q_r = (0, 1, 0, 0) (w = 0: largest component positive)
    Q = D.se3_to_dq(MOTIONS["pi_diag"])
    assert max_abs_diff(Q[0:4], [0, 1, 0, 0]) < TIGHT and Q[0] == 0
    t = to_mp([0.3, -0.7, 1.9])
    assert max_abs_diff(Q[4:8], mul(mpf(1) / 2, quat_mul([0] + t, [0, 1, 0, 0]))) < TIGHT


def test_homomorphism():
    names = ["identity", "translation", "pi_diag", "near_pi", "tiny", "generic", "generic2"]
    for na in names:
        for nb in ["translation", "rotation", "pi_diag", "tiny", "generic"]:
            A, B = dq_of(na), dq_of(nb)
            AB = D.dq_mul(A, B)
            assert is_unit(AB)
            ref = S.se3_compose(D.dq_to_se3(A), D.dq_to_se3(B))
            assert max_abs_diff(D.dq_to_se3(AB), ref) < TIGHT, (na, nb)


def test_normalize():
    rng = np.random.default_rng(3)
    for name in ["generic", "tiny", "pi_diag", "translation"]:
        Q = dq_of(name)
        assert max_abs_diff(D.dq_normalize(Q), Q) < TIGHT
        for _ in range(2):
            # a positive dual-number factor (a + eps b) is removed exactly
            a, b = mpf(abs(rng.standard_normal())) + mpf("0.1"), mpf(rng.standard_normal())
            P = mul(a, Q[0:4]) + [a * y + b * x for x, y in zip(Q[0:4], Q[4:8])]
            assert max_abs_diff(D.dq_normalize(P), Q) < TIGHT
    for _ in range(4):
        P = to_mp(rng.standard_normal(8) * 2)
        N = D.dq_normalize(P)
        assert is_unit(N)
        n2 = dot(P[0:4], P[0:4])
        # the dual-number division sigma / |sigma|, |sigma| = n + eps (q_r.q_d)/n
        n, m = mp.sqrt(n2), dot(P[0:4], P[4:8]) / mp.sqrt(n2)
        assert max_abs_diff(N, mul(1 / n, P[0:4]) + [y / n - m * x / n2
                                                      for x, y in zip(P[0:4], P[4:8])]) < TIGHT
        # same motion; dq_to_se3 of a non-unit input = R(q_r), vec(2 q_d q_r*)/|q_r|^2
        T = D.dq_to_se3(P)
        assert max_abs_diff(T, D.dq_to_se3(N)) < TIGHT
        t = mul(2 / n2, quat_mul(P[4:8], quat_conj(P[0:4]))[1:4])
        assert max_abs_diff(T, S.se3_from_rt(quat_to_rot(P[0:4]), t)) < TIGHT
        p = rvec(rng)
        assert max_abs_diff(D.dq_act(P, p), D.dq_act(N, p)) < TIGHT
    for f in [D.dq_normalize, D.dq_to_se3, D.dq_log, D.dq_to_screw]:
        with pytest.raises(ValueError):
            f([0, 0, 0, 0, 1, 2, 3, 4])
    with pytest.raises(ValueError):
        D.dq_act([0] * 8, [1, 2, 3])
    with pytest.raises(ValueError):
        D.dq_sclerp(ONE, [0] * 8, 0.5)


# ----------------------------------------------------------- points, lines
@pytest.mark.parametrize("name", sorted(MOTIONS))
def test_act_point_and_line(name):
    rng = np.random.default_rng(11)
    Q = dq_of(name)
    T = D.dq_to_se3(Q)
    for _ in range(2):
        p = rvec(rng, 3)
        assert max_abs_diff(D.dq_act(Q, p), S.se3_act(T, p)) < TIGHT
        assert max_abs_diff(D.dq_act(neg(Q), p), S.se3_act(T, p)) < TIGHT
        # the full product is 1 + eps (0, p')
        P = D.dq_mul(D.dq_mul(Q, [1, 0, 0, 0, 0] + p), D.dq_conj_both(Q))
        assert max_abs_diff([P[i] for i in (0, 1, 2, 3, 4)], [1, 0, 0, 0, 0]) < TIGHT
        Ln = L.line_from_point_dir(p, rvec(rng))[:6]
        assert max_abs_diff(D.dq_act_line(Q, Ln), L.line_transform(T, Ln)) < TIGHT
        assert max_abs_diff(D.dq_act_line(neg(Q), Ln), L.line_transform(T, Ln)) < TIGHT
    G = to_mp(rng.standard_normal(6))                  # a general dual vector (screw)
    assert max_abs_diff(D.dq_act_line(Q, G), L.line_transform(T, G)) < TIGHT


# ------------------------------------------------------------------- exp
def dq_series_exp(xi):
    """sum_k X^k / k!, X = 1/2 (omega + eps v), with dq_mul, at 30 extra digits, to
    convergence (|X^k| <= (|omega|/2)^(k-1) (|omega| + k |v|)/2)."""
    xi = to_mp(xi)
    with mp.workdps(mp.dps + 30):
        X = [0] + mul(mpf(1) / 2, xi[3:6]) + [0] + mul(mpf(1) / 2, xi[0:3])
        S_, P, k = [mpf(x) for x in ONE], [mpf(x) for x in ONE], 0
        while True:
            k += 1
            P = [x / k for x in D.dq_mul(P, X)]
            S_ = [a + b for a, b in zip(S_, P)]
            if k > 12 and max(abs(x) for x in P) < mp.eps:
                break
        out = [+x for x in S_]
    assert k >= 13
    return [+x for x in out]


def _xi(rng, angle, vnorm=1.0):
    return mul(mpf(vnorm), unit(rvec(rng))) + mul(mpf(angle), unit(rvec(rng)))


EXP_ANGLES = [mpf(0), mpf("1e-9"), mpf("1e-3"), mpf("0.7"), PI - mpf("1e-8"), PI,
              mpf(4), 2 * PI, mpf(9)]


@pytest.mark.parametrize("angle", EXP_ANGLES)
def test_exp(angle):
    rng = np.random.default_rng(5)
    xi = _xi(rng, angle, 1.5)
    Q = D.dq_exp(xi)
    assert is_unit(Q)
    assert max_abs_diff(D.dq_to_se3(Q), S.se3_exp(xi)) < TIGHT
    assert max_abs_diff(Q, dq_series_exp(xi)) < TIGHT
    # the parallel-axis special case: v along omega, omega = 0
    if angle > 0:
        xi2 = mul(mpf("-0.8") / angle, xi[3:6]) + xi[3:6]
        assert max_abs_diff(D.dq_to_se3(D.dq_exp(xi2)), S.se3_exp(xi2)) < TIGHT


def test_exp_exact_cases():
    assert D.dq_exp([0] * 6) == ONE
    assert D.dq_exp([0.5, -2, 3, 0, 0, 0]) == [1, 0, 0, 0, 0, 0.25, -1, 1.5]
    Q = D.dq_exp([0, 0, 0, PI, 0, 0])                  # pi about x: (0, 1, 0, 0)
    assert max_abs_diff(Q, [0, 1, 0, 0, 0, 0, 0, 0]) < TIGHT
    Q = D.dq_exp([0, 0, 0, 0, 0, 2 * PI])               # 2 pi: -1 (the same motion as 1)
    assert max_abs_diff(Q, neg(ONE)) < TIGHT
    # the closed form's c3 on both sides of its switch |h| = 1 (|omega| = 2)
    rng = np.random.default_rng(9)
    for angle in ["1.9999999", "2", "2.0000001"]:
        xi = _xi(rng, angle, 2.0)
        assert max_abs_diff(D.dq_exp(xi), dq_series_exp(xi)) < TIGHT


# ------------------------------------------------------------------- log
@pytest.mark.parametrize("name", sorted(MOTIONS))
def test_log(name):
    T = MOTIONS[name]
    Q = D.se3_to_dq(T)
    xi = D.dq_log(Q)
    assert norm(xi[3:6]) <= PI
    assert max_abs_diff(xi, S.se3_log(T)) < TIGHT
    assert max_abs_diff(D.dq_log(neg(Q)), xi) < TIGHT
    assert dq_equal_mod_sign(D.dq_exp(xi), Q) < TIGHT


def test_log_inverts_exp_and_wraps():
    rng = np.random.default_rng(13)
    for angle in [0, "1e-9", "0.5", "3.0", PI - mpf("1e-8")]:
        xi = _xi(rng, angle, 2.0)
        assert max_abs_diff(D.dq_log(D.dq_exp(xi)), xi) < TIGHT
    for angle in [4, 2 * PI - mpf("1e-6"), 9]:            # |omega| > pi: se3_log's xi
        xi = _xi(rng, angle, 2.0)
        ref = S.se3_log(S.se3_exp(xi))
        assert max_abs_diff(D.dq_log(D.dq_exp(xi)), ref) < TIGHT
    assert D.dq_log(ONE) == [0] * 6
    assert D.dq_log([1, 0, 0, 0, 0, 1, 2, 3]) == [2, 4, 6, 0, 0, 0]


def test_log_at_pi_sign_rule():
    """w = 0: omega's largest-magnitude component positive, for Q and for -Q."""
    Q = Q_PI_GENERIC
    assert is_unit(Q)
    for P in [Q, neg(Q)]:
        xi = D.dq_log(P)
        assert abs(norm(xi[3:6]) - PI) < TIGHT
        assert xi[5] > 0                                 # u = (0.36, -0.48, 0.8)
        assert max_abs_diff(D.dq_exp(xi), Q) < TIGHT    # the sign with u_z > 0
        assert max_abs_diff(xi, S.se3_log(D.dq_to_se3(P))) < TIGHT
    # a negative largest component: u = (0, -1, 0): the returned omega is (0, pi, 0)
    P = [0, 0, -1, 0, 0.5, 0, 0, 0]                      # q_r . q_d = 0
    xi = D.dq_log(P)
    assert max_abs_diff(xi[3:6], [0, PI, 0]) < TIGHT
    assert max_abs_diff(xi, S.se3_log(D.dq_to_se3(P))) < TIGHT


# ----------------------------------------------------------------- sclerp
@pytest.mark.parametrize("na,nb", [("identity", "generic"), ("generic", "generic2"),
                                   ("tiny", "translation"), ("rotation", "near_pi"),
                                   ("generic2", "pi_diag")])
def test_sclerp(na, nb):
    A, B = dq_of(na), dq_of(nb)
    TA, TB = D.dq_to_se3(A), D.dq_to_se3(B)
    for s in [mpf(0), mpf("0.3"), mpf(1), mpf("-0.4"), mpf("1.7")]:
        Q = D.dq_sclerp(A, B, s)
        assert is_unit(Q)
        assert max_abs_diff(D.dq_to_se3(Q), S.se3_interp(TA, TB, s)) < TIGHT, s
    assert max_abs_diff(D.dq_sclerp(A, B, 0), A) < TIGHT
    assert dq_equal_mod_sign(D.dq_sclerp(A, B, [1]), B) < TIGHT


def test_sclerp_continuity_and_shortest_path():
    A, B = dq_of("generic"), dq_of("generic2")
    for Aa in [A, neg(A)]:                               # A itself at s = 0, never -A
        for Bb in [B, neg(B)]:
            assert max_abs_diff(D.dq_sclerp(Aa, Bb, 0), Aa) < TIGHT
            Q = D.dq_sclerp(Aa, Bb, mpf("1e-9"))
            assert max_abs_diff(Q, Aa) < mpf("1e-8")
            assert dq_equal_mod_sign(D.dq_sclerp(Aa, Bb, "0.5"), D.dq_sclerp(A, B, "0.5")) < TIGHT
    # the midpoint is the motion halfway along the shorter screw: its rotation angle
    # relative to A is half that of A^-1 B (<= pi/2)
    Dq = D.dq_mul(D.dq_conj(A), B)
    Mq = D.dq_mul(D.dq_conj(A), D.dq_sclerp(A, neg(B), "0.5"))
    assert abs(norm(D.dq_log(Mq)[3:6]) - norm(D.dq_log(Dq)[3:6]) / 2) < TIGHT


# ------------------------------------------------------------------ screws
SCREWS = [
    ([0, 0, 1], [1, 0, 0], PI / 2, 0),
    ([0.6, 0, 0.8], [0.4, 1.5, -0.3], mpf("1.3"), mpf("0.7")),
    ([0, 1, 0], [2, 0, 0], PI - mpf("1e-8"), mpf(-1)),
    ([0.48, 0.6, 0.64], [1, -2, 0.5], mpf("1e-9"), mpf("2.5")),
    ([1, 0, 0], [0, 0, 0], mpf("0.5"), 0),
    ([0, 0, 1], [0, 3, 0], PI, mpf("0.25")),
]


@pytest.mark.parametrize("k", range(len(SCREWS)))
def test_screw_to_dq(k):
    s, c, phi, t = SCREWS[k]
    s = unit(s)
    Q = D.screw_to_dq(s, c, phi, t)
    assert is_unit(Q) and Q[0] > -TIGHT               # mp.pi is pi rounded (up, here)
    T = L.screw_to_se3(s, c, phi, t)
    assert max_abs_diff(D.dq_to_se3(Q), T) < TIGHT
    ref = D.se3_to_dq(T)
    if phi < PI:
        assert max_abs_diff(Q, ref) < TIGHT
    else:
        assert dq_equal_mod_sign(Q, ref) < TIGHT
    # = dq_exp of the twist of the screw
    assert max_abs_diff(Q, D.dq_exp(L.screw_to_twist(s, c, phi, t))) < TIGHT
    # phi beyond pi: the continuation, the same motion
    Q2 = D.screw_to_dq(s, c, phi + PI, t)
    assert max_abs_diff(D.dq_to_se3(Q2), L.screw_to_se3(s, c, phi + PI, t)) < TIGHT


@pytest.mark.parametrize("name", sorted(MOTIONS))
def test_dq_to_screw(name):
    Q = dq_of(name)
    out = D.dq_to_screw(Q)
    assert len(out) == 9
    with mp.workdps(2 * mp.dps):                         # the SE(3) route, c ~ 1/phi
        ref = L.se3_to_screw(D.dq_to_se3(Q))
    assert max_abs_diff(out, ref) < TIGHT
    assert max_abs_diff(D.dq_to_screw(neg(Q)), out) < TIGHT
    if out[8] == 0:
        assert max_abs_diff(D.screw_to_dq(out[0:3], out[3:6], out[6], out[7]), Q) < TIGHT


def test_dq_to_screw_pi_and_degenerate():
    out = D.dq_to_screw(Q_PI_GENERIC)
    assert abs(out[6] - PI) < TIGHT and out[2] > 0 and out[8] == 0
    assert max_abs_diff(out, L.se3_to_screw(D.dq_to_se3(Q_PI_GENERIC))) < TIGHT
    assert max_abs_diff(D.screw_to_dq(out[0:3], out[3:6], out[6], out[7]), Q_PI_GENERIC) < TIGHT
    assert D.dq_to_screw(ONE) == [0, 0, 1, 0, 0, 0, 0, 0, 2]
    assert D.dq_to_screw(ONE) == L.se3_to_screw(I16)
    Qt = D.se3_to_dq(S.se3_from_rt([1, 0, 0, 0, 1, 0, 0, 0, 1], [3, -4, 0]))
    assert max_abs_diff(D.dq_to_screw(Qt), [mpf(3) / 5, mpf(-4) / 5, 0, 0, 0, 0, 0, 5, 1]) == 0
    # thresholds: phi = 1e-25 is a rotation in double, a pure translation for float's tiny
    xi = [1, 2, 2, 0, 0, 1e-25]
    Q = D.dq_exp(xi)
    assert D.dq_to_screw(Q)[8] == 0
    out = D.dq_to_screw(Q, eps=F_EPS, tiny=F_TINY)
    assert out[8] == 1
    assert max_abs_diff(out, L.se3_to_screw(D.dq_to_se3(Q), eps=F_EPS, tiny=F_TINY)) < TIGHT
    assert D.dq_to_screw(D.dq_exp([1e-25, 0, 0, 0, 0, 0]), tiny=F_TINY)[8] == 2


def test_float_inputs_exact():
    """Double inputs are read exactly (to_mp): a double-rounded unit dual quaternion
    gives the motion of its normalisation, and the routes agree on it."""
    Qd = [float(x) for x in dq_of("generic")]
    T = D.dq_to_se3(Qd)
    p = [0.1, -0.2, 0.3]
    assert max_abs_diff(D.dq_act(Qd, p), S.se3_act(T, p)) < TIGHT
    assert max_abs_diff(D.dq_log(Qd), S.se3_log(T)) < TIGHT
    assert max_abs_diff(D.dq_to_se3(Qd), D.dq_to_se3(dq_of("generic"))) < 1e-15
