"""Checks of tests/oracle_params.py against independent facts: other oracle routes
(quat_to_rot, cayley_to_rot, so3_exp, rot_to_quat, quat_log), closed forms,
numerical derivatives, the polar factor via mpmath sqrtm, round trips and the
metric axioms.  Only a handful of points: mpmath is slow."""
import random

import pytest
from mpmath import mp, mpf

import oracle as O
import oracle_params as P
import oracle_se3 as S3
from oracle import jacobian, max_abs_diff, so3_exp, so3_hat, to_float, to_mp

TIGHT = mpf("1e-40")
DERIV = mpf("1e-30")
I9 = [1, 0, 0, 0, 1, 0, 0, 0, 1]


def M(a):
    a = to_mp(a)
    return mp.matrix([a[0:3], a[3:6], a[6:9]])


def flat(A):
    return [A[i, j] for i in range(A.rows) for j in range(A.cols)]


def norm(v):
    return mp.sqrt(sum(x * x for x in v))


def rnd_axis(rng):
    v = [mpf(rng.gauss(0, 1)) for _ in range(3)]
    n = norm(v)
    return [x / n for x in v]


def rnd_rot(rng, angle=None):
    ang = mpf(rng.uniform(0.1, 3.0)) if angle is None else mpf(angle)
    return so3_exp([ang * x for x in rnd_axis(rng)])


def frob(A):
    return mp.sqrt(sum(x * x for x in to_mp(A)))


def assert_rotation(R):
    assert max_abs_diff(flat(M(R).T * M(R)), I9) < TIGHT
    assert abs(mp.det(M(R)) - 1) < TIGHT


# Angles phi for the parametrisation tests (MRP tan(phi/4) is finite for all of them;
# 4.0 and 6.0 give shadow-set MRPs |sigma| > 1).
ANGLES = [mpf(0), mpf("1e-30"), mpf("1e-8"), mpf("0.7"), mpf("2.5"),
          mp.pi - mpf("1e-10"), mp.pi, mpf("4.0"), mpf("6.0")]


# ------------------------------------------------------------------- Cayley
@pytest.mark.parametrize("b", [[0, 0, 0], [1e-20, -2e-20, 3e-20], [0.3, -0.2, 0.5],
                               [2.0, 1.0, -3.0], [1e8, -2e7, 3e7]])
def test_cayley_to_quat(b):
    q = P.cayley_to_quat(b)
    assert abs(norm(q) - 1) < TIGHT and q[0] > 0
    assert max_abs_diff(O.quat_to_rot(q), O.cayley_to_rot(b)) < TIGHT
    # (cos(phi/2), sin(phi/2) s) with phi = 2 atan |b|: quat_exp of phi s
    bb = to_mp(b)
    nb = norm(bb)
    w = [2 * mp.atan(nb) * x / nb for x in bb] if nb else [0, 0, 0]
    assert max_abs_diff(q, O.quat_exp(w)) < TIGHT
    # round trip (relative: b may be large)
    assert max_abs_diff(P.quat_to_cayley(q), bb) < TIGHT * (1 + nb)


def test_quat_to_cayley_scale_invariance_and_routes():
    rng = random.Random(11)
    for _ in range(3):
        R = rnd_rot(rng)
        q = O.rot_to_quat(R)
        b = P.quat_to_cayley(q)
        assert max_abs_diff(b, O.rot_to_cayley(R)) < TIGHT
        for k in (mpf(3), mpf(-0.25), mpf("1e-30")):
            assert max_abs_diff(P.quat_to_cayley([k * x for x in q]), b) < TIGHT
    assert P.quat_to_cayley([2, 1, -4, 6]) == [mpf(1) / 2, -2, 3]


@pytest.mark.parametrize("q", [[0, 1, 0, 0], [0.0, 0.6, 0.0, -0.8], [0, 0, 0, 0], [-0.0, 1, 2, 3]])
def test_quat_to_cayley_w_zero_raises(q):
    with pytest.raises(ValueError):
        P.quat_to_cayley(q)


# ---------------------------------------------------------------------- MRP
@pytest.mark.parametrize("phi", ANGLES)
def test_mrp_to_rot_vs_exp_and_quat(phi):
    s = rnd_axis(random.Random(str(phi)))
    sigma = [mp.tan(phi / 4) * x for x in s]
    R = P.mrp_to_rot(sigma)
    assert_rotation(R)
    assert max_abs_diff(R, so3_exp([phi * x for x in s])) < TIGHT
    q = P.mrp_to_quat(sigma)
    assert abs(norm(q) - 1) < TIGHT
    assert max_abs_diff(O.quat_to_rot(q), R) < TIGHT
    # q = (cos(phi/2), sin(phi/2) s), not re-signed (w < 0 for phi > pi)
    assert max_abs_diff(q, [mp.cos(phi / 2)] + [mp.sin(phi / 2) * x for x in s]) < TIGHT
    n2 = sum(x * x for x in sigma)
    if n2 > 0:                                            # shadow set: same rotation
        shadow = [-x / n2 for x in sigma]
        assert max_abs_diff(P.mrp_to_rot(shadow), R) < TIGHT
        assert max_abs_diff(P.mrp_to_quat(shadow), [-x for x in q]) < TIGHT


def test_mrp_to_rot_active_sign():
    # quarter turn about z: active R maps x to y (passive form would give the transpose)
    R = P.mrp_to_rot([0, 0, mp.tan(mp.pi / 8)])
    assert max_abs_diff(R, [0, -1, 0, 1, 0, 0, 0, 0, 1]) < TIGHT
    # tiny sigma: R = I + 4 S + 8 S^2 + O(|sigma|^3), S = [sigma]x
    sg = [mpf("1e-25"), mpf("-2e-25"), mpf("3e-25")]
    Sm = M(so3_hat(sg))
    assert max_abs_diff(P.mrp_to_rot(sg), flat(mp.eye(3) + 4 * Sm + 8 * Sm * Sm)) < mpf("1e-49")
    assert P.mrp_to_rot([0, 0, 0]) == I9


@pytest.mark.parametrize("q", [[0.9, 0.1, -0.3, 0.2], [-2.0, 0.5, 1.5, -1.0], [3e-20, 1.0, 2.0, -2.0],
                               [7.0, 1e-25, 0.0, -1e-25], [0.0, 1.0, -2.0, 2.0], [-1.0, 0, 0, 0]])
def test_quat_to_mrp(q):
    sigma = P.quat_to_mrp(q)
    qq = to_mp(q)
    assert norm(sigma) <= 1 + TIGHT
    assert max_abs_diff(P.mrp_to_rot(sigma), O.quat_to_rot(q)) < TIGHT
    # sigma = tan(phi/4) s from the rotation vector of q (|v| <= pi)
    v = O.quat_log(q)
    phi = norm(v)
    ref = [mp.tan(phi / 4) * x / phi for x in v] if phi else [0, 0, 0]
    if qq[0] != 0:                       # at w = 0 quat_log and quat_to_mrp both use +u
        assert max_abs_diff(sigma, ref) < TIGHT
    else:
        assert max_abs_diff(sigma, ref) < TIGHT and abs(norm(sigma) - 1) < TIGHT
    # scale invariance: k > 0 always, k < 0 unless w = 0 (then -sigma)
    for k in (mpf(5), mpf("1e-10"), mpf(-3)):
        sk = P.quat_to_mrp([k * x for x in qq])
        exp = [-x for x in sigma] if (qq[0] == 0 and k < 0) else sigma
        assert max_abs_diff(sk, exp) < TIGHT
    # round trip through mrp_to_quat: the unit quaternion with w >= 0 (or +-q at w = 0)
    n = norm(qq)
    qs = [x / n for x in qq] if qq[0] >= 0 else [-x / n for x in qq]
    assert max_abs_diff(P.mrp_to_quat(sigma), qs) < TIGHT


def test_quat_to_mrp_zero_raises():
    with pytest.raises(ValueError):
        P.quat_to_mrp([0, 0, 0, 0])


@pytest.mark.parametrize("sigma", [[0.1, -0.2, 0.3], [1e-20, 0, -3e-20], [0.5, 0.5, -0.6],
                                   [0.0, 0.999999, 0.0], [2.0, -1.0, 0.5]])
def test_rot_to_mrp_roundtrip(sigma):
    s = to_mp(sigma)
    n2 = sum(x * x for x in s)
    got = P.rot_to_mrp(P.mrp_to_rot(s))
    exp = s if n2 <= 1 else [-x / n2 for x in s]        # |s| > 1 comes back as its shadow
    assert max_abs_diff(got, exp) < TIGHT
    assert norm(got) <= 1 + TIGHT


def test_rot_to_mrp_edges():
    assert P.rot_to_mrp(I9) == [0, 0, 0]                  # phi = 0: exactly zero
    # tiny angle: sigma ~ w/4
    w = [mpf("1e-30"), mpf("2e-30"), mpf("-2e-30")]
    assert max_abs_diff(P.rot_to_mrp(so3_exp(w)), [x / 4 for x in w]) < mpf("1e-70")
    # near pi and double-rounded inputs: agrees with quat_to_mrp(rot_to_quat(R))
    rng = random.Random(5)
    for phi in [mp.pi - mpf("1e-12"), mpf("1.0"), mpf("1e-9")]:
        R = to_mp(to_float(rnd_rot(rng, phi)))
        assert max_abs_diff(P.rot_to_mrp(R), P.quat_to_mrp(O.rot_to_quat(R))) < TIGHT
    # exactly pi about x: sigma = (1, 0, 0) (rot_to_axis_angle's sign)
    assert max_abs_diff(P.rot_to_mrp([1, 0, 0, 0, -1, 0, 0, 0, -1]), [1, 0, 0]) < TIGHT
    # exactly pi about (-1, 2, -3)/|.|: the largest-magnitude component comes out positive
    u = [mpf(-1), mpf(2), mpf(-3)]
    n2 = sum(x * x for x in u)
    R = [2 * u[i] * u[j] / n2 - int(i == j) for i in range(3) for j in range(3)]
    sg = P.rot_to_mrp(R)
    assert max_abs_diff(sg, [-x / mp.sqrt(n2) for x in u]) < TIGHT
    # and both sigma and -sigma represent it
    assert max_abs_diff(P.mrp_to_rot(sg), R) < TIGHT
    assert max_abs_diff(P.mrp_to_rot([-x for x in sg]), R) < TIGHT


# -------------------------------------------------------------- Euler rates
def _euler_point(seq):
    rng = random.Random(seq)
    return [mpf(rng.uniform(-3, 3)), mpf(rng.uniform(0.2, 1.3)), mpf(rng.uniform(-3, 3))]


@pytest.mark.parametrize("seq", O.EULER_SEQUENCES)
def test_euler_rates_vs_numerical_derivative(seq):
    a = _euler_point(seq)
    E = M(P.euler_rates(seq, a))
    R = M(O._euler_to_rot(seq, a))
    J = jacobian(lambda x: O._euler_to_rot(seq, x), a)     # 9 x 3: dR/da_k
    for k in range(3):
        dR = mp.matrix([[J[3 * r + c][k] for c in range(3)] for r in range(3)])
        W = R.T * dR                                        # body: R^T dR = [E e_k]x
        assert max_abs_diff(flat(W + W.T), [0] * 9) < DERIV
        assert max_abs_diff(O.so3_vee(flat(W)), [E[r, k] for r in range(3)]) < DERIV
    # det E in closed form
    i, j, k3 = (O._AXIS[c] for c in seq)
    closed = O._levi(i, j, k3) * mp.cos(a[1]) if k3 != i else -mp.sin(a[1])
    assert abs(mp.det(E) - closed) < TIGHT
    assert abs(P.euler_rates_det(seq, a) - closed) < TIGHT
    # inverse
    Ei = M(P.euler_rates_inv(seq, a))
    assert max_abs_diff(flat(Ei * E), I9) < TIGHT


@pytest.mark.parametrize("seq", ["xyz", "zyx", "zxz", "yxy"])
def test_euler_rates_along_trajectory(seq):
    # a(t) = a + t adot: omega(0) = vee(R^T dR/dt) = E(a) adot, adot = E^-1 omega
    rng = random.Random("traj" + seq)
    a = _euler_point(seq)
    adot = [mpf(rng.uniform(-2, 2)) for _ in range(3)]
    J = jacobian(lambda t: O._euler_to_rot(seq, [x + t[0] * y for x, y in zip(a, adot)]), [0])
    dR = mp.matrix([[J[3 * r + c][0] for c in range(3)] for r in range(3)])
    R = M(O._euler_to_rot(seq, a))
    omega = O.so3_vee(flat(R.T * dR))
    assert max_abs_diff(omega, flat(M(P.euler_rates(seq, a)) * mp.matrix(adot))) < DERIV
    assert max_abs_diff(flat(M(P.euler_rates_inv(seq, a)) * mp.matrix(omega)), adot) < DERIV


def test_euler_rates_known_values():
    # xyz at a = 0: E = I; zyx at a = 0: columns e_z, e_y, e_x; zxz at a1 = pi/2, a2 = 0
    assert P.euler_rates("xyz", [0, 0, 0]) == I9
    assert P.euler_rates("zyx", [0, 0, 0]) == [0, 0, 1, 0, 1, 0, 1, 0, 0]
    # zxz: columns C^T B^T e_z = X(pi/2)^T e_z = (0, 1, 0), e_x, e_z
    E = P.euler_rates("zxz", [mpf("0.3"), mp.pi / 2, 0])
    assert max_abs_diff(E, [0, 1, 0, 1, 0, 0, 0, 0, 1]) < TIGHT


@pytest.mark.parametrize("seq,a1", [("xyz", mp.pi / 2), ("zyx", -mp.pi / 2), ("yzx", 3 * mp.pi / 2),
                                    ("zxz", 0), ("xzx", mp.pi), ("yxy", 0.0)])
def test_euler_rates_inv_gimbal_lock(seq, a1):
    a = [mpf("0.4"), a1, mpf("-1.1")]
    assert abs(mp.det(M(P.euler_rates(seq, a)))) < mpf("1e-45")   # E itself is defined
    with pytest.raises(ValueError):
        P.euler_rates_inv(seq, a)


@pytest.mark.parametrize("seq,a1", [("xyz", mp.pi / 2 - mpf("1e-12")), ("zxz", mpf("1e-15")),
                                    ("xyz", float(mp.pi / 2))])
def test_euler_rates_inv_near_lock(seq, a1):
    # E^-1 ~ 1/det E is large: check it relative to its size, against the inverse of E
    # formed at 100 digits, and Ei E = I up to |Ei| times the rounding of E
    a = [mpf("0.4"), mpf(a1), mpf("-1.1")]
    Ei = P.euler_rates_inv(seq, a)
    big = max(abs(x) for x in Ei)
    assert big > 1e11
    with mp.workdps(100):
        ref = flat(mp.inverse(M(P.euler_rates(seq, a))))
    assert max_abs_diff(Ei, ref) < TIGHT * big
    E = M(P.euler_rates(seq, a))
    assert max_abs_diff(flat(M(Ei) * E), I9) < TIGHT * big
    assert max_abs_diff(flat(E * M(Ei)), I9) < TIGHT * big
    assert abs(P.euler_rates_det(seq, a) * big) < 10         # det E ~ 1/|E^-1|


def test_euler_rates_bad_sequence():
    with pytest.raises(ValueError):
        P.euler_rates("xxy", [0, 0, 0])


# --------------------------------------------------------- nearest rotation
def _polar(A):
    A = M(A)
    return flat(A * mp.inverse(mp.sqrtm(A.T * A)))


def test_rot_nearest_positive_det_is_polar_factor():
    rng = random.Random(21)
    done = 0
    while done < 3:
        A = [mpf(rng.gauss(0, 1)) for _ in range(9)]
        if mp.det(M(A)) <= 0:
            continue
        R, d = P.rot_nearest(A)
        assert_rotation(R)
        assert max_abs_diff(R, _polar(A)) < TIGHT
        assert abs(d - frob([x - y for x, y in zip(A, R)])) < TIGHT
        done += 1


def test_rot_nearest_of_rotated_symmetric():
    rng = random.Random(22)
    R0 = rnd_rot(rng)
    for eps in (mpf("1e-3"), mpf("1e-20")):
        Sy = [mpf(rng.gauss(0, 1)) for _ in range(9)]
        Sy = [eps * (Sy[3 * i + j] + Sy[3 * j + i]) for i in range(3) for j in range(3)]
        A = flat(M(R0) * (mp.eye(3) + M(Sy)))
        R, d = P.rot_nearest(A)
        assert max_abs_diff(R, R0) < TIGHT
        assert abs(d - frob(Sy)) < TIGHT                  # |R0 S| = |S|
    # double-rounded rotation: the same as oracle.so3_project
    Rd = to_mp(to_float(R0))
    assert max_abs_diff(P.rot_nearest(Rd)[0], O.so3_project(Rd)) < TIGHT


def test_rot_nearest_negative_det_closed_form():
    rng = random.Random(23)
    R0, R1 = rnd_rot(rng), rnd_rot(rng)
    # M = R0 diag(1, 2, -3) R1: nearest is R0 diag(-1, 1, -1) R1 (flip the smallest
    # singular direction), dist = |diag(2, 1, -2)| = 3
    A = flat(M(R0) * mp.diag([1, 2, -3]) * M(R1))
    R, d = P.rot_nearest(A)
    assert max_abs_diff(R, flat(M(R0) * mp.diag([-1, 1, -1]) * M(R1))) < TIGHT
    assert abs(d - 3) < TIGHT


def test_rot_nearest_is_a_local_minimum():
    rng = random.Random(24)
    for want_neg in (True, False):
        while True:
            A = [mpf(rng.gauss(0, 1)) for _ in range(9)]
            if (mp.det(M(A)) < 0) == want_neg:
                break
        R, d = P.rot_nearest(A)
        assert_rotation(R)
        X = M(R).T * M(A)                                 # stationarity: R^T M symmetric
        assert max_abs_diff(flat(X - X.T), [0] * 9) < TIGHT
        for _ in range(4):
            w = [mpf("1e-3") * mpf(rng.gauss(0, 1)) for _ in range(3)]
            Rp = O.so3_compose(R, so3_exp(w))
            assert frob([x - y for x, y in zip(A, Rp)]) > d
        # and a far rotation is not better
        assert frob([x - y for x, y in zip(A, rnd_rot(rng))]) >= d


def test_rot_nearest_rank_two_is_unique():
    rng = random.Random(25)
    R0, R1 = rnd_rot(rng), rnd_rot(rng)
    A = flat(M(R0) * mp.diag([2, 1, 0]) * M(R1))         # det 0, s2 + d s3 = 1 > 0
    R, d = P.rot_nearest(A)
    assert max_abs_diff(R, flat(M(R0) * M(R1))) < TIGHT
    assert abs(d - mp.sqrt(2)) < TIGHT


def test_rot_nearest_non_unique_raises():
    rng = random.Random(26)
    R0, R1 = rnd_rot(rng), rnd_rot(rng)
    u, v = rnd_axis(rng), rnd_axis(rng)
    cases = {
        "zero": [0] * 9,
        "minus identity": [-x for x in I9],               # det < 0, s2 = s3
        "rank one": [3 * u[i] * v[j] for i in range(3) for j in range(3)],
        "det<0, s2 = s3": flat(M(R0) * mp.diag([3, -1, 1]) * M(R1)),
    }
    for name, A in cases.items():
        with pytest.raises(ValueError):
            P.rot_nearest(A)
    # why: for diag(3, -1, 1) every R = diag(1, Rot2(t)) is at the same (minimal) distance
    A = [3, 0, 0, 0, -1, 0, 0, 0, 1]
    ds = [frob([x - y for x, y in zip(A, so3_exp([t, 0, 0]))]) for t in (mpf(0), mpf(1), mpf(2.5))]
    assert max(ds) - min(ds) < TIGHT and abs(ds[0] - mp.sqrt(8)) < TIGHT
    # for -I every half-turn is at distance 2 (|I + R|^2 = 6 + 2 tr R, tr R = -1)
    for ax in (rnd_axis(rng), rnd_axis(rng)):
        Rh = so3_exp([mp.pi * x for x in ax])
        assert abs(frob([-x - y for x, y in zip(I9, Rh)]) - 2) < TIGHT
    # just off the degenerate set (s2 - s3 = 1e-30 with det < 0) it is unique: flip
    # the direction of the smallest singular value (the +1 entry); conditioning ~1e30
    # (a) exactly representable: signed permutations P0, P1 and delta = 2^-100
    delta = mpf(2) ** -100
    P0 = mp.matrix([[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    P1 = mp.matrix([[0, 0, 1], [1, 0, 0], [0, 1, 0]])
    A = flat(P0 * mp.diag([3, -1 - delta, 1]) * P1)
    R, d = P.rot_nearest(A)
    assert max_abs_diff(R, flat(P0 * mp.diag([1, -1, -1]) * P1)) < TIGHT
    assert abs(d - mp.sqrt(8 + delta ** 2)) < TIGHT
    # (b) generic rotations (A rounded to 50 digits, so R moves by ~1e-50 / delta from
    # the unrounded answer): R is the nearest rotation of the given A to full precision
    # (the guard digits: a plain 60-digit SVD is off by ~1e-32 here).  Reference at 150
    # digits from the eigen-decomposition A^T A = V diag(s^2) V^T, U = A V diag(1/s).
    A = flat(M(R0) * mp.diag([3, -1 - mpf("1e-30"), 1]) * M(R1))
    R, d = P.rot_nearest(A)
    assert_rotation(R)
    with mp.workdps(150):
        Am = M(A)
        ev, V = mp.eigsy(Am.T * Am)
        order = sorted(range(3), key=lambda n: -ev[n])
        V = mp.matrix([[V[r, n] for n in order] for r in range(3)])
        s = [mp.sqrt(ev[n]) for n in order]
        U = Am * V * mp.diag([1 / x for x in s])
        sg = 1 if mp.det(U * V.T) > 0 else -1
        ref = flat(U * mp.diag([1, 1, sg]) * V.T)
    assert max_abs_diff(R, ref) < TIGHT
    assert max_abs_diff(R, flat(M(R0) * mp.diag([1, -1, -1]) * M(R1))) < mpf("1e-15")


# ------------------------------------------------------ SE(3) product metric
def rnd_T(rng):
    return S3._T(rnd_rot(rng), [mpf(rng.uniform(-5, 5)) for _ in range(3)])


def test_product_dist_axioms():
    rng = random.Random(31)
    for L in (mpf(1), mpf("0.3"), mpf(7)):
        for _ in range(3):
            A, B, C = rnd_T(rng), rnd_T(rng), rnd_T(rng)
            dab = P.se3_product_dist(A, B, L)
            assert dab > 0
            assert abs(dab - P.se3_product_dist(B, A, L)) < TIGHT
            assert P.se3_product_dist(A, A, L) == 0
            assert P.se3_product_dist(A, C, L) <= dab + P.se3_product_dist(B, C, L) + TIGHT
    # closed form: d^2 = (L theta)^2 + |dt|^2
    T1 = S3._T(so3_exp([0, 0, mpf("0.5")]), [1, 2, 3])
    T2 = S3._T(so3_exp([0, 0, mpf("2.0")]), [1, 0, 3])
    assert abs(P.se3_product_dist(T1, T2, 3) - mp.sqrt(mpf("4.5") ** 2 + 4)) < TIGHT


def test_product_dist_seed_counterexample():
    # X: translation by 10 along x; Y: rotation by 3 rad about z
    I16 = S3._T(I9, [0, 0, 0])
    X = S3._T(I9, [10, 0, 0])
    Y = S3._T(so3_exp([0, 0, 3]), [0, 0, 0])
    XY = S3.se3_compose(X, Y)
    # |log(T1^-1 T2)| violates the triangle inequality here ...
    d1, d2, d3 = S3.se3_dist(I16, X), S3.se3_dist(X, XY), S3.se3_dist(I16, XY)
    assert abs(d1 - 10) < TIGHT and abs(d2 - 3) < TIGHT
    assert d3 > d1 + d2 + 1                                # ~15.3 > 13
    # ... the product metric does not
    for L in (mpf(1), mpf(10)):
        e1, e2, e3 = (P.se3_product_dist(I16, X, L), P.se3_product_dist(X, XY, L),
                      P.se3_product_dist(I16, XY, L))
        assert abs(e1 - 10) < TIGHT and abs(e2 - 3 * L) < TIGHT
        assert abs(e3 - mp.sqrt(9 * L * L + 100)) < TIGHT
        assert e3 <= e1 + e2


def test_product_dist_invariances():
    rng = random.Random(32)
    L = mpf("0.8")
    A, B, T0 = rnd_T(rng), rnd_T(rng), rnd_T(rng)
    d = P.se3_product_dist(A, B, L)
    # left invariant under all of SE(3)
    assert abs(P.se3_product_dist(S3.se3_compose(T0, A), S3.se3_compose(T0, B), L) - d) < TIGHT
    # right invariant under pure rotations
    Rr = S3._T(rnd_rot(rng), [0, 0, 0])
    assert abs(P.se3_product_dist(S3.se3_compose(A, Rr), S3.se3_compose(B, Rr), L) - d) < TIGHT
    # not right invariant under translations (nor general T0)
    Tt = S3._T(I9, [1, -2, 0.5])
    assert abs(P.se3_product_dist(S3.se3_compose(A, Tt), S3.se3_compose(B, Tt), L) - d) > 0.01
    assert abs(P.se3_product_dist(S3.se3_compose(A, T0), S3.se3_compose(B, T0), L) - d) > 0.01


@pytest.mark.parametrize("L", [0, -1.0, 0.0])
def test_product_dist_bad_length(L):
    with pytest.raises(ValueError):
        P.se3_product_dist(S3._T(I9, [0, 0, 0]), S3._T(I9, [1, 0, 0]), L)
