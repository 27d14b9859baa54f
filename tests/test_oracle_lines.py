"""Checks of tests/oracle_lines.py against independent constructions: lines built
from points contain them, the moment does not depend on the point (eq. 1.35), the
dual dot and cross products of two lines are eq. 1.29-1.30 with the angle and the
signed distance along the common normal, line motion agrees with moving two points
(eq. 1.36-1.38), the screw axis of a displacement is invariant (eq. 1.39) and
reproduces the displacement (Chasles), and the documented degenerate outputs.
Random inputs from numpy with fixed seeds; few points, mpmath is slow."""
import numpy as np
import pytest
from mpmath import mp, mpf

import oracle_lines as L
import oracle_se3 as S
from oracle import max_abs_diff, so3_exp, to_float, to_mp

TIGHT = mpf("1e-40")
PI = +mp.pi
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


def add(a, b):
    return [x + y for x, y in zip(a, b)]


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def mul(k, a):
    return [k * x for x in a]


def unit(v):
    return mul(1 / norm(v), v)


def perp_unit(rng, s):
    """A random unit vector perpendicular to s."""
    return unit(cross(s, rvec(rng)))


def rnd_T(rng, angle, tnorm=2.0):
    w = mul(mpf(angle), unit(rvec(rng)))
    return S.se3_from_rt(so3_exp(w), rvec(rng, tnorm))


def act(T, p):
    return S.se3_act(T, p)


def small(x, tol=TIGHT):
    return max(abs(v) for v in to_mp(x)) < tol


def line_pd(p, d):
    out = L.line_from_point_dir(p, d)
    assert out[6] == 0
    return out[:6]


# ----------------------------------------------------------- line from points
def test_from_points_contains_both_points():
    rng = np.random.default_rng(1)
    for scale in [1.0, 1e-3, 1e4]:
        for _ in range(6):
            p, q = rvec(rng, scale), rvec(rng, scale)
            out = L.line_from_points(p, q)
            assert len(out) == 7 and out[6] == 0
            s, s0 = out[0:3], out[3:6]
            assert abs(norm(s) - 1) < TIGHT
            assert abs(dot(s, sub(q, p)) - norm(sub(q, p))) < TIGHT * scale   # from p to q
            assert small(cross(s, sub(q, p)), TIGHT * scale)
            assert small(sub(cross(p, s), s0), TIGHT * scale * scale)         # p on L
            assert small(sub(cross(q, s), s0), TIGHT * scale * scale)         # q on L
            assert abs(dot(s, s0)) < TIGHT * scale


def test_from_points_degenerate():
    p = [1.5, -2.0, 0.25]
    assert L.line_from_points(p, p) == [0] * 6 + [1]
    assert L.line_from_points([0, 0, 0], [1e-160, 0, 0]) == [0] * 6 + [1]   # |q-p|^2 < tiny
    q = [1.5 + 2.0 ** -52, -2.0, 0.25]
    assert L.line_from_points(p, q)[6] == 0
    assert L.line_from_points([0, 0, 0], [1e-25, 0, 0])[6] == 0
    assert L.line_from_points([0, 0, 0], [1e-25, 0, 0], tiny=F_TINY) == [0] * 6 + [1]
    assert L.line_from_points([0, 0, 0], [1e-18, 0, 0], eps=F_EPS, tiny=F_TINY)[6] == 0


def test_from_point_dir_and_moment_independence():
    """Eq. 1.35: any point of the line gives the same moment."""
    rng = np.random.default_rng(2)
    for _ in range(10):
        p, d = rvec(rng, 3), rvec(rng)
        Lp = L.line_from_point_dir(p, d)
        assert Lp[6] == 0
        assert max_abs_diff(Lp[0:3], unit(d)) < TIGHT
        assert small(sub(cross(add(p, d), Lp[0:3]), Lp[3:6]))        # p + d on L
        for tau in [mpf("-7.5"), mpf("0.3"), mpf(12)]:
            k = add(p, mul(tau, d))
            assert max_abs_diff(L.line_from_point_dir(k, d), Lp) < TIGHT
            M = L.line_from_points(p, k)
            sign = 1 if tau > 0 else -1
            assert max_abs_diff(M[:6], mul(sign, Lp[:6])) < TIGHT
        assert max_abs_diff(L.line_from_point_dir(p, mul(mpf("4.5"), d)), Lp) < TIGHT
        assert max_abs_diff(L.line_from_point_dir(p, mul(-1, d))[:6], mul(-1, Lp[:6])) < TIGHT
    assert L.line_from_point_dir([1, 2, 3], [0, 0, 0]) == [0] * 6 + [1]
    assert L.line_from_point_dir([1, 2, 3], [0, 1e-200, 0]) == [0] * 6 + [1]
    assert L.line_from_point_dir([1, 2, 3], [0, 1e-25, 0], tiny=F_TINY) == [0] * 6 + [1]
    assert L.line_from_point_dir([1, 2, 3], [0, 1e-25, 0])[6] == 0


# ------------------------------------------------------- closest point, normalise
def test_closest_point():
    rng = np.random.default_rng(3)
    for _ in range(10):
        p, d = rvec(rng, 5), rvec(rng)
        Ln = line_pd(p, d)
        s = Ln[0:3]
        out = L.line_closest_point(Ln)
        assert len(out) == 4 and out[3] == 0
        c = out[0:3]
        assert small(sub(cross(c, s), Ln[3:6]))                      # c on the line
        assert abs(dot(c, s)) < TIGHT                                # perpendicular to s
        assert max_abs_diff(c, sub(p, mul(dot(p, s), s))) < TIGHT    # foot from the origin
        # the axis of a general screw (any magnitude m, pitch k) through the same c
        for m, k in [(mpf("2.5"), mpf("0.7")), (mpf("-0.3"), mpf(-4)), (mpf(1), mpf(0))]:
            Sc = L.screw_from_line(Ln, m, [k])
            assert max_abs_diff(L.line_closest_point(Sc), out) < TIGHT
    assert L.line_closest_point([0, 0, 0, 1, 2, 3]) == [0, 0, 0, 1]
    assert L.line_closest_point([1e-200, 0, 0, 1, 2, 3]) == [0, 0, 0, 1]
    assert L.line_closest_point([1e-25, 0, 0, 1, 2, 3], tiny=F_TINY) == [0, 0, 0, 1]
    assert L.line_closest_point([1e-25, 0, 0, 0, 0, 0])[3] == 0


def test_normalize():
    rng = np.random.default_rng(4)
    for _ in range(10):
        Ln = line_pd(rvec(rng, 2), rvec(rng))
        m, k = mpf(rng.uniform(0.1, 5)), mpf(rng.uniform(-3, 3))
        Sc = L.screw_from_line(Ln, m, k)
        assert max_abs_diff(L.line_normalize(Sc), Ln + [0]) < TIGHT
        assert max_abs_diff(L.line_normalize(L.screw_from_line(Ln, -m, k)),
                            mul(-1, Ln) + [0]) < TIGHT
        # the spec's equivalent form (w - (w.s) s)/|v| for an arbitrary dual vector
        A = to_mp(rng.standard_normal(6))
        v, w = A[0:3], A[3:6]
        s = unit(v)
        out = L.line_normalize(A)
        assert max_abs_diff(out, s + mul(1 / norm(v), sub(w, mul(dot(w, s), s))) + [0]) < TIGHT
    assert L.line_normalize([0, 0, 0, 4, 5, 6]) == [0] * 6 + [1]
    assert L.line_normalize([1e-25, 0, 0, 4, 5, 6], tiny=F_TINY) == [0] * 6 + [1]


def test_point_distance():
    rng = np.random.default_rng(5)
    for _ in range(10):
        Ln = line_pd(rvec(rng, 2), rvec(rng))
        s = Ln[0:3]
        c = L.line_closest_point(Ln)[0:3]
        u = perp_unit(rng, s)
        r, tau = mpf(rng.uniform(0, 4)), mpf(rng.uniform(-5, 5))
        p = add(add(c, mul(tau, s)), mul(r, u))
        out = L.line_point_distance(Ln, p)
        assert len(out) == 1 and abs(out[0] - r) < TIGHT
        Sc = L.screw_from_line(Ln, mpf("-3.5"), mpf("1.25"))          # any scale and pitch
        assert abs(L.line_point_distance(Sc, p)[0] - r) < TIGHT
        # the spec's form |v x (w - p x v)| / (v.v)
        v, w = Sc[0:3], Sc[3:6]
        assert abs(norm(cross(v, sub(w, cross(p, v)))) / dot(v, v) - r) < TIGHT
        assert abs(L.line_point_distance(Ln, c)[0]) < TIGHT
    assert L.line_point_distance([0, 0, 0, 1, 2, 3], [4, 5, 6]) == [0]


# ------------------------------------------------------- two lines: eq. 1.29-1.30
def kahan_angle(a, b):
    u, v = unit(a), unit(b)
    return 2 * mp.atan2(norm(sub(u, v)), norm(add(u, v)))


def check_normal(L1, L2, out, tol=TIGHT):
    """Documented properties of a regular (status 0) common normal."""
    assert len(out) == 13 and out[12] == 0
    N, p1, p2 = out[0:6], out[6:9], out[9:12]
    s1, s2 = unit(L1[0:3]), unit(L2[0:3])
    n = N[0:3]
    assert max_abs_diff(n, unit(cross(s1, s2))) < tol
    assert max_abs_diff(N[3:6], cross(p1, n)) < tol
    assert small(sub(cross(p1, L1[0:3]), L1[3:6]), tol)               # p1 on L1
    assert small(sub(cross(p2, L2[0:3]), L2[3:6]), tol)               # p2 on L2
    assert abs(dot(sub(p2, p1), s1)) < tol and abs(dot(sub(p2, p1), s2)) < tol
    a = dot(sub(p2, p1), n)
    assert small(sub(sub(p2, p1), mul(a, n)), tol)                    # p2 - p1 along n
    return N, p1, p2, a


def test_eq_1_29_1_30_random_lines():
    rng = np.random.default_rng(6)
    for _ in range(12):
        L1 = L.line_from_points(rvec(rng, 3), rvec(rng, 3))[:6]
        L2 = L.line_from_points(rvec(rng, 3), rvec(rng, 3))[:6]
        N, _, _, a = check_normal(L1, L2, L.line_common_normal(L1, L2))
        alpha = L.line_angle(L1, L2)
        assert len(alpha) == 1
        alpha = alpha[0]
        assert 0 <= alpha <= PI
        assert abs(alpha - kahan_angle(L1[0:3], L2[0:3])) < TIGHT
        assert abs(mp.cos(alpha) - dot(L1[0:3], L2[0:3])) < TIGHT
        ca, sa = mp.cos(alpha), mp.sin(alpha)
        assert max_abs_diff(L.dual_dot(L1, L2), [ca, -a * sa]) < TIGHT            # eq. 1.29
        assert max_abs_diff(L.dual_cross(L1, L2),                                 # eq. 1.30
                            mul(sa, N[0:3]) + add(mul(sa, N[3:6]), mul(a * ca, N[0:3]))) < TIGHT
        d = L.line_distance(L1, L2)
        assert len(d) == 1 and abs(d[0] - abs(a)) < TIGHT
        x = cross(L1[0:3], L2[0:3])            # the spec's closed form of the distance
        assert abs(d[0] - abs(dot(L1[0:3], L2[3:6]) + dot(L1[3:6], L2[0:3])) / norm(x)) < TIGHT
        # scale invariance (lines of any non-zero scale)
        m1, m2 = mpf("2.75"), mpf("0.125")
        M1, M2 = mul(m1, L1), mul(m2, L2)
        assert max_abs_diff(L.line_common_normal(M1, M2), L.line_common_normal(L1, L2)) < TIGHT
        assert abs(L.line_distance(M1, M2)[0] - d[0]) < TIGHT
        assert abs(L.line_angle(M1, M2)[0] - alpha) < TIGHT
        assert abs(L.line_angle(mul(-1, L1), L2)[0] - (PI - alpha)) < TIGHT
        # symmetric quantities
        assert abs(L.line_distance(L2, L1)[0] - d[0]) < TIGHT
        assert abs(L.line_angle(L2, L1)[0] - alpha) < TIGHT


@pytest.mark.parametrize("alpha", [mpf("1e-6"), mpf("0.4"), PI / 2, mpf(2), PI - mpf("1e-6")])
@pytest.mark.parametrize("a", [mpf(0), mpf("0.75"), mpf(-3)])
def test_common_normal_constructed(alpha, a):
    """Lines built around a known common normal: through p1 along s1 and through
    p2 = p1 + a n along s2 = cos(alpha) s1 + sin(alpha) n x s1 (so s1 x s2 = sin(alpha) n)."""
    rng = np.random.default_rng(7)
    p1, n = rvec(rng, 2), unit(rvec(rng))
    s1 = perp_unit(rng, n)
    s2 = add(mul(mp.cos(alpha), s1), mul(mp.sin(alpha), cross(n, s1)))
    p2 = add(p1, mul(a, n))
    L1 = line_pd(add(p1, mul(mpf("1.5"), s1)), s1)
    L2 = line_pd(add(p2, mul(mpf("-2.5"), s2)), mul(mpf(3), s2))
    out = L.line_common_normal(L1, L2)
    tol = TIGHT / min(1, mp.sin(alpha))                 # feet move like 1/sin(alpha)
    N, q1, q2, aa = check_normal(L1, L2, out, tol)
    assert max_abs_diff(q1, p1) < tol and max_abs_diff(q2, p2) < tol
    assert max_abs_diff(N, n + cross(p1, n)) < tol
    assert abs(aa - a) < tol
    assert abs(L.line_distance(L1, L2)[0] - abs(a)) < tol
    assert abs(L.line_angle(L1, L2)[0] - alpha) < TIGHT


def test_parallel_and_coincident():
    rng = np.random.default_rng(8)
    for _ in range(6):
        p, s = rvec(rng, 2), unit(rvec(rng))
        u = perp_unit(rng, s)
        r = mpf(rng.uniform(0.1, 3))
        L1 = line_pd(p, s)
        c1 = L.line_closest_point(L1)[0:3]
        for sign in [1, -1]:                                  # same or opposite direction
            L2 = line_pd(add(add(p, mul(r, u)), mul(mpf("0.7"), s)), mul(sign * 2, s))
            out = L.line_common_normal(L1, L2)
            assert len(out) == 13 and out[12] == 1
            assert max_abs_diff(out[6:9], c1) < TIGHT
            assert max_abs_diff(out[9:12], add(c1, mul(r, u))) < TIGHT
            assert max_abs_diff(out[0:6], u + cross(c1, u)) < TIGHT
            assert abs(L.line_distance(L1, L2)[0] - r) < TIGHT
            assert abs(L.line_angle(L1, L2)[0] - (0 if sign > 0 else PI)) < TIGHT
            # coincident: the same line from other points, either direction, any scale
            L3 = L.line_from_points(add(p, mul(mpf(4), s)), add(p, mul(sign * mpf("-1.5"), s)))
            out = L.line_common_normal(L1, mul(mpf("0.5"), L3[:6]))
            assert out[12] == 2 and out[0:6] == [0] * 6
            assert max_abs_diff(out[6:9], c1) < TIGHT and max_abs_diff(out[9:12], c1) < TIGHT
            assert L.line_distance(L1, L3[:6])[0] < TIGHT
        # nearly parallel: the threshold |x|^2 > eps |s1|^2 |s2|^2 (eps = 2^-52, or 2^-23)
        for ang, eps, expect in [("1e-9", 2.0 ** -52, 1), ("1e-6", 2.0 ** -52, 0),
                                 ("1e-4", F_EPS, 1), ("1e-3", F_EPS, 0)]:
            ang = mpf(ang)
            s2 = add(mul(mp.cos(ang), s), mul(mp.sin(ang), u))
            L2 = line_pd(add(p, mul(r, cross(s, u))), s2)
            tiny = F_TINY if eps == F_EPS else 2.0 ** -1022
            out = L.line_common_normal(L1, L2, eps=eps, tiny=tiny)
            assert out[12] == expect
            d = L.line_distance(L1, L2, eps=eps)[0]
            if expect == 1:                  # p1 = c1, p2 = the point of L2 closest to p1
                q1, q2 = out[6:9], out[9:12]
                assert max_abs_diff(q1, c1) < TIGHT
                assert small(sub(cross(q2, L2[0:3]), L2[3:6]))
                assert abs(dot(sub(q2, q1), L2[0:3])) < TIGHT
                assert max_abs_diff(out[0:3], unit(sub(q2, q1))) < TIGHT
                assert max_abs_diff(out[3:6], cross(q1, out[0:3])) < TIGHT
                c2 = L.line_closest_point(L2)[0:3]          # spec: c2's distance to L1
                assert abs(d - L.line_point_distance(L1, c2)[0]) < TIGHT
            else:
                check_normal(L1, L2, out, TIGHT / ang ** 2)
                assert abs(d - abs(dot(sub(out[9:12], out[6:9]), out[0:3]))) < TIGHT / ang ** 2
    # coincidence threshold |p2 - p1|^2 <= eps (|c1|^2 + |c2|^2) + tiny: |p2 - p1| <= 4.2e-8
    # in double, 9.8e-4 in float
    s, u = [mpf(0), mpf(0), mpf(1)], [mpf(1), mpf(0), mpf(0)]
    p = [mpf(0), mpf(2), mpf(0)]                        # |c1|^2 + |c2|^2 ~ 8
    L1 = line_pd(p, s)
    for r, eps, tiny, expect in [("1e-7", 2.0 ** -52, 2.0 ** -1022, 1),
                                 ("1e-9", 2.0 ** -52, 2.0 ** -1022, 2),
                                 ("1e-2", F_EPS, F_TINY, 1), ("1e-4", F_EPS, F_TINY, 2)]:
        r = mpf(r)
        L2 = line_pd(add(p, mul(r, u)), s)
        out = L.line_common_normal(L1, L2, eps=eps, tiny=tiny)
        assert out[12] == expect
        assert max_abs_diff(out[6:12], p + add(p, mul(r, u))) < TIGHT * r
        assert max_abs_diff(out[0:6], u + cross(p, u) if expect == 1 else [0] * 6) < TIGHT
    # zero directions: parallel, c = 0, so coincident at the origin
    z = [0, 0, 0, 1, 2, 3]
    assert L.line_common_normal(z, z) == [0] * 12 + [2]
    assert L.line_distance(z, z) == [0]
    assert L.line_angle(z, z) == [0]


# ------------------------------------------------------------- line motion
def test_line_transform():
    rng = np.random.default_rng(9)
    for angle in ["0.3", "2.0", "3.1"]:
        A, B = rnd_T(rng, angle, 3), rnd_T(rng, "1.2", 1)
        p, q = rvec(rng, 2), rvec(rng, 2)
        Lpq = L.line_from_points(p, q)[:6]
        Lt = L.line_transform(A, Lpq)
        assert len(Lt) == 6
        assert max_abs_diff(Lt, L.line_from_points(act(A, p), act(A, q))[:6]) < TIGHT
        assert max_abs_diff(L.line_transform(B, Lt),
                            L.line_transform(S.se3_compose(B, A), Lpq)) < TIGHT
        # screws: magnitude and pitch are invariant
        m, k = mpf("1.75"), mpf("-0.6")
        assert max_abs_diff(L.line_transform(A, L.screw_from_line(Lpq, m, k)),
                            L.screw_from_line(Lt, m, k)) < TIGHT
        # distance and angle between lines are invariant
        L2 = L.line_from_points(rvec(rng), rvec(rng))[:6]
        L2t = L.line_transform(A, L2)
        assert abs(L.line_distance(Lt, L2t)[0] - L.line_distance(Lpq, L2)[0]) < TIGHT
        assert abs(L.line_angle(Lt, L2t)[0] - L.line_angle(Lpq, L2)[0]) < TIGHT
        # the last row of T is not read
        Ag = A[:12] + [7, 8, 9, 10]
        assert L.line_transform(Ag, Lpq) == Lt
    I16 = [int(i == j) for i in range(4) for j in range(4)]
    assert L.line_transform(I16, [1, 2, 3, 4, 5, 6]) == [1, 2, 3, 4, 5, 6]


def test_dual_algebra():
    A, B = [1, 2, 3, 4, 5, 6], [7, 8, 9, 10, 11, 12]
    assert L.dual_dot(A, B) == [50, 68 + 122]
    rng = np.random.default_rng(10)
    for _ in range(5):
        A, B = to_mp(rng.standard_normal(6)), to_mp(rng.standard_normal(6))
        a, a0, b, b0 = A[0:3], A[3:6], B[0:3], B[3:6]
        # dual part = the bilinear cross terms of (a + a0) x (b + b0)
        C = L.dual_cross(A, B)
        full = cross(add(a, a0), add(b, b0))
        assert max_abs_diff(C, cross(a, b) + sub(sub(full, cross(a, b)), cross(a0, b0))) < TIGHT
        assert max_abs_diff(C, mul(-1, L.dual_cross(B, A))) < TIGHT
        full = dot(add(a, a0), add(b, b0))
        assert max_abs_diff(L.dual_dot(A, B), [dot(a, b), full - dot(a, b) - dot(a0, b0)]) < TIGHT
        assert L.dual_dot(A, B) == L.dual_dot(B, A)


# ------------------------------------------------------------------- screws
def test_screw_pitch_and_line_roundtrip():
    rng = np.random.default_rng(11)
    for _ in range(8):
        Ln = line_pd(rvec(rng, 2), rvec(rng))
        m, k = mpf(rng.uniform(0.2, 4)), mpf(rng.uniform(-2, 2))
        Sc = L.screw_from_line(Ln, [m], k)
        assert len(Sc) == 6
        assert max_abs_diff(L.screw_pitch(Sc), [k, 0]) < TIGHT
        assert max_abs_diff(L.screw_pitch(mul(mpf(-5), Sc)), [k, 0]) < TIGHT   # scale-free
        out = L.screw_to_line(Sc)
        assert len(out) == 9 and out[8] == 0
        assert max_abs_diff(out, Ln + [m, k, 0]) < TIGHT
        # any dual vector is a screw: screw_from_line(screw_to_line(S)) = S
        A = to_mp(rng.standard_normal(6) * rng.uniform(0.01, 100))
        out = L.screw_to_line(A)
        assert out[8] == 0 and abs(norm(out[0:3]) - 1) < TIGHT
        assert abs(dot(out[0:3], out[3:6])) < TIGHT
        assert max_abs_diff(L.screw_from_line(out[0:6], out[6], [out[7]]), A) < TIGHT * norm(A)
    assert L.screw_pitch([0, 0, 0, 1, 2, 3]) == [0, 1]
    assert L.screw_pitch([1e-25, 0, 0, 1, 2, 3], tiny=F_TINY) == [0, 1]
    assert L.screw_to_line([0, 0, 0, 1, 2, 3]) == [0] * 8 + [1]
    assert L.screw_to_line([0, 1e-170, 0, 1, 2, 3]) == [0] * 8 + [1]
    assert L.screw_to_line([1, 0, 0, 0, 2, 3]) == [1, 0, 0, 0, 2, 3, 1, 0, 0]


def closed_form_c(s, d, phi):
    """The corrected eq. 1.47 with b = tan(phi/2) s (conventions.md errata)."""
    b = mul(mp.tan(phi / 2), s)
    bb = dot(b, b)
    return mul(mpf(1) / 2, add(mul(1 / bb, cross(b, d)), sub(d, mul(dot(b, d) / bb, b))))


def check_screw(T, out, angle=None):
    assert len(out) == 9 and out[8] == 0
    s, c, phi, t = out[0:3], out[3:6], out[6], out[7]
    R, d = S.se3_to_rt(T)[:9], S.se3_to_rt(T)[9:]
    cn = max(1, norm(c))
    assert abs(norm(s) - 1) < TIGHT and abs(dot(c, s)) < TIGHT * cn
    assert 0 <= phi <= PI
    if angle is not None:
        assert abs(phi - angle) < TIGHT
    assert max_abs_diff(L.screw_to_se3(s, c, phi, t), T) < TIGHT
    assert abs(t - dot(s, d)) < TIGHT                                          # eq. 1.48
    assert max_abs_diff(c, closed_form_c(s, d, phi)) < TIGHT * cn              # eq. 1.47
    # defining property R c + d = c + t s, and the invariant line (eq. 1.39)
    Rc = [dot(R[3 * i:3 * i + 3], c) for i in range(3)]
    assert max_abs_diff(add(Rc, d), add(c, mul(t, s))) < TIGHT * cn
    ax = L.line_from_point_dir(c, s)[:6]
    assert max_abs_diff(L.line_transform(T, ax), ax) < TIGHT * cn
    return s, c, phi, t


ANGLES = [mpf("1e-12"), mpf("1e-6"), mpf("0.5"), mpf(1), mpf("2.5"), PI - mpf("1e-9"),
          PI - mpf("1e-12")]


@pytest.mark.parametrize("angle", ANGLES)
def test_se3_to_screw_roundtrip(angle):
    rng = np.random.default_rng(12)
    for tnorm in [1.0, 50.0]:
        T = rnd_T(rng, angle, tnorm)
        check_screw(T, L.se3_to_screw(T), angle)
        # = twist_to_screw(se3_log(T)), and se3_exp(screw_to_twist(...)) = screw_to_se3(...)
        out = L.se3_to_screw(T)
        assert max_abs_diff(L.twist_to_screw(S.se3_log(T)), out) < TIGHT * max(1, norm(out[3:6]))
        xi = L.screw_to_twist(out[0:3], out[3:6], out[6], [out[7]])
        assert max_abs_diff(S.se3_exp(xi), T) < TIGHT


def test_se3_to_screw_examples_and_pi():
    # conventions.md: a quarter turn about z through (1, 0, 0) has d = (1, -1, 0)
    T = [0, -1, 0, 1, 1, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 1]
    out = L.se3_to_screw(T)
    assert max_abs_diff(out, [0, 0, 1, 1, 0, 0, PI / 2, 0, 0]) < TIGHT
    b, d = [0, 0, 1], [1, -1, 0]               # the printed eq. 1.47 is wrong: (0, 1, 0)
    printed = mul(mpf(1) / 2, add(cross(b, d), sub(mul(dot(b, d), b), d)))
    assert max_abs_diff(printed, [0, 1, 0]) < TIGHT
    # rotations by exactly pi (R = 2 u u^T - I): both (s, t) and (-s, -t) are right
    rng = np.random.default_rng(13)
    for u in ([1, 0, 0], [-1, 2, -3], [1, 1, 0]):
        u = to_mp(u)
        n2 = dot(u, u)
        R = [2 * u[i] * u[j] / n2 - int(i == j) for i in range(3) for j in range(3)]
        T = S.se3_from_rt(R, rvec(rng, 3))
        s, c, phi, t = check_screw(T, L.se3_to_screw(T), PI)
        assert max_abs_diff(L.screw_to_se3(mul(-1, s), c, phi, -t), T) < TIGHT
        k = max(range(3), key=lambda i: (abs(s[i]), -i))                # so3_log's rule
        assert s[k] > 0


def test_se3_to_screw_double_input():
    """A double-rounded T: the rotation is projected to SO(3); the result reproduces T
    to double rounding and the projected T to the oracle's precision."""
    rng = np.random.default_rng(14)
    for angle in ["0.8", "3.14159"]:
        Td = to_mp(to_float(rnd_T(rng, angle, 3)))
        out = L.se3_to_screw(Td)
        check_screw(S.se3_project(Td), out)
        assert max_abs_diff(L.screw_to_se3(out[0:3], out[3:6], out[6], out[7]), Td) < 1e-14


def test_se3_to_screw_degenerate():
    I16 = [int(i == j) for i in range(4) for j in range(4)]
    assert L.se3_to_screw(I16) == [0, 0, 1, 0, 0, 0, 0, 0, 2]
    Tt = [1, 0, 0, 3, 0, 1, 0, -4, 0, 0, 1, 0, 0, 0, 0, 1]
    assert max_abs_diff(L.se3_to_screw(Tt), [mpf(3) / 5, mpf(-4) / 5, 0, 0, 0, 0, 0, 5, 1]) == 0
    assert L.twist_to_screw([3, -4, 0, 0, 0, 0]) == L.se3_to_screw(Tt)
    assert L.twist_to_screw([0] * 6) == [0, 0, 1, 0, 0, 0, 0, 0, 2]
    # a rotation with |w|^2 below tiny counts as none
    for ang, tiny, expect in [(1e-160, 2.0 ** -1022, 1), (1e-20, F_TINY, 1),
                              (1e-20, 2.0 ** -1022, 0)]:
        T = S.se3_from_rt(so3_exp([0, 0, ang]), [0, 0, 2])
        out = L.se3_to_screw(T, tiny=tiny)
        assert out[8] == expect
        if expect == 1:
            assert out == [0, 0, 1, 0, 0, 0, 0, 2, 1]
        else:
            check_screw(T, out, mpf(ang))
        xi = [0, 0, 2, 0, 0, ang]
        out = L.twist_to_screw(xi, tiny=tiny)
        assert out[8] == expect
    T = S.se3_from_rt(so3_exp([0, 1e-160, 0]), [0, 0, 1e-160])
    assert L.se3_to_screw(T) == [0, 0, 1, 0, 0, 0, 0, 0, 2]
    assert L.se3_to_screw(T, eps=F_EPS, tiny=F_TINY) == [0, 0, 1, 0, 0, 0, 0, 0, 2]
    assert L.twist_to_screw([1e-25, 0, 0, 0, 1e-25, 0], tiny=F_TINY) == [0, 0, 1, 0, 0, 0, 0, 0, 2]
    assert L.twist_to_screw([1e-25, 0, 0, 0, 0, 0])[8] == 1


def test_screw_to_se3():
    """T = Trans(c + t s) Rot(phi s) Trans(-c); any point c of the axis; phi of any size."""
    rng = np.random.default_rng(15)
    for phi in [mpf(0), mpf("1e-9"), mpf("0.9"), mpf(-2), PI, mpf(7)]:
        s, c, t = unit(rvec(rng)), rvec(rng, 3), mpf(rng.uniform(-2, 2))
        T = L.screw_to_se3(s, c, [phi], t)
        I9 = [1, 0, 0, 0, 1, 0, 0, 0, 1]
        M = S.se3_compose(S.se3_from_rt(I9, add(c, mul(t, s))),
                          S.se3_compose(S.se3_from_rt(so3_exp(mul(phi, s)), [0, 0, 0]),
                                        S.se3_from_rt(I9, mul(-1, c))))
        assert T[12:] == [0, 0, 0, 1]
        assert max_abs_diff(T, M) < TIGHT
        assert max_abs_diff(L.screw_to_se3(s, add(c, mul(mpf("2.5"), s)), phi, t), T) < TIGHT
        assert max_abs_diff(S.se3_exp(L.screw_to_twist(s, c, phi, [t])), T) < TIGHT
    # s is used as given, not normalised: R = I + sin [s]x + (1 - cos) [s]x^2
    s = [mpf(2), 0, 0]
    T = L.screw_to_se3(s, [0, 0, 0], PI / 2, 0)
    assert max_abs_diff(T, [1, 0, 0, 0, 0, -3, -2, 0, 0, 2, -3, 0, 0, 0, 0, 1]) < TIGHT


def test_screw_xyz():
    rng = np.random.default_rng(16)
    axes = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    for phi, t in [(mpf("0.4"), mpf("1.5")), (mpf(-3), mpf(0)),
                   (rng.uniform(-4, 4), rng.uniform(-4, 4))]:
        for f, e in zip([L.screw_x, L.screw_y, L.screw_z], axes):
            T = f(phi, [t])
            assert max_abs_diff(T, L.screw_to_se3(e, [0, 0, 0], phi, t)) < TIGHT
            assert max_abs_diff(T, S.se3_from_rt(so3_exp(mul(mpf(phi), e)), mul(mpf(t), e))) < TIGHT
    h = PI / 2
    assert max_abs_diff(L.screw_z(h, 2), [0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 2, 0, 0, 0, 1]) < TIGHT
    assert max_abs_diff(L.screw_y(h, 2), [0, 0, 1, 0, 0, 1, 0, 2, -1, 0, 0, 0, 0, 0, 0, 1]) < TIGHT
    assert max_abs_diff(L.screw_x(h, 2), [1, 0, 0, 2, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1]) < TIGHT


@pytest.mark.parametrize("phi", [mpf("1e-12"), mpf("0.3"), mpf(3), mpf(4), mpf(10)])
def test_twist_to_screw_inverts_screw_to_twist(phi):
    """phi = |w| may exceed pi for twists.  At 80 digits: c ~ (perpendicular part of v)/phi,
    so the rounding of xi to the working precision is amplified by 1/phi."""
    with mp.workdps(80):
        _twist_roundtrip(phi)


def _twist_roundtrip(phi):
    rng = np.random.default_rng(17)
    s = unit(rvec(rng))
    c = cross(s, rvec(rng, 3))                       # c . s = 0
    t = mpf(rng.uniform(-3, 3))
    xi = L.screw_to_twist(s, c, phi, t)
    assert max_abs_diff(xi[3:6], mul(phi, s)) < TIGHT
    out = L.twist_to_screw(xi)
    assert len(out) == 9 and out[8] == 0
    assert max_abs_diff(out, s + c + [phi, t, 0]) < TIGHT
    # the spec's closed form c = w x v / phi^2 (eq. 1.32 on (w, v))
    v, w = xi[0:3], xi[3:6]
    assert max_abs_diff(out[3:6], mul(1 / dot(w, w), cross(w, v))) < TIGHT
    assert abs(out[7] - dot(v, out[0:3])) < TIGHT
