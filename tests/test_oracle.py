"""Checks of tests/oracle.py against independent facts (mpmath expm/logm/sqrtm,
closed-form Jacobians, polynomials).  Only a handful of points: mpmath is slow."""
import random

import pytest
from mpmath import mp, mpf

import oracle as O
from oracle import (hessian, jacobian, max_abs_diff, so3_act, so3_compose, so3_dist,
                    so3_exp, so3_hat, so3_inverse, so3_log, so3_minus, so3_plus,
                    so3_project, so3_vee, to_float, to_mp)

TIGHT = mpf("1e-40")
I9 = [1, 0, 0, 0, 1, 0, 0, 0, 1]


def rnd_axis(rng):
    v = [mpf(rng.gauss(0, 1)) for _ in range(3)]
    n = mp.sqrt(sum(x * x for x in v))
    return [x / n for x in v]


def rnd_w(rng, angle):
    return [mpf(angle) * x for x in rnd_axis(rng)]


def norm(v):
    return mp.sqrt(sum(x * x for x in v))


def M(a):
    a = to_mp(a)
    return mp.matrix([a[0:3], a[3:6], a[6:9]])


def flat(A):
    return [A[i, j] for i in range(A.rows) for j in range(A.cols)]


def E(k):
    return [mpf(int(i == k)) for i in range(3)]


# ------------------------------------------------------------------ basics
def test_precision_default_and_context():
    assert mp.dps >= O.DPS == 50
    d = mp.dps
    with O.precision(70):
        assert mp.dps == 70
    assert mp.dps == d


def test_to_mp_is_exact():
    x = to_mp([0.1, -3, 1e-300, [2.5, (7,)]])
    assert x[0] == mpf("0.1000000000000000055511151231257827021181583404541015625")
    assert x[1:] == [-3, mpf(1e-300), mpf(2.5), 7]
    assert to_mp(mp.matrix([[1, 2], [3, 4]])) == [1, 2, 3, 4]          # row-major
    assert to_float(to_mp([0.1, 1e-300])) == [0.1, 1e-300]
    assert to_mp(mp.pi) == [+mp.pi]                              # constants are not floats
    np = pytest.importorskip("numpy")
    assert to_mp(np.float32(0.1)) == [mpf(float(np.float32(0.1)))]


def test_hat_vee():
    a, b = [mpf(1), mpf(-2), mpf(3)], [mpf("0.5"), mpf(4), mpf(-1)]
    W = so3_hat(a)
    assert W == [0, -3, -2, 3, 0, -1, 2, 1, 0]
    assert so3_vee(W) == a
    cross = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    assert so3_act(W, b) == cross
    # vee reads (W_21, W_02, W_10) only
    assert so3_vee([0, 1, 2, 3, 4, 5, 6, 7, 8]) == [7, 2, 3]


# --------------------------------------------------------------------- exp
EXP_ANGLES = ["0.3", "1.7", "3.1", "3.14159", "1e-4", "1e-8", "1e-12", "1e-30"]


@pytest.mark.parametrize("angle", EXP_ANGLES)
def test_exp_vs_expm_and_orthogonality(angle):
    w = rnd_w(random.Random(angle), mpf(angle))
    R = so3_exp(w)
    assert max_abs_diff(R, flat(mp.expm(M(so3_hat(w))))) < TIGHT
    assert max_abs_diff(flat(M(R) * M(R).T), I9) < TIGHT
    assert abs(mp.det(M(R)) - 1) < TIGHT


def test_exp_at_zero_is_identity_exactly():
    assert so3_exp([0.0, 0.0, 0.0]) == I9
    assert so3_log(I9) == [0, 0, 0]


def test_exp_tiny_matches_series():
    w = [mpf("1e-20"), mpf("-3e-20"), mpf("2e-20")]
    W = M(so3_hat(w))
    series = mp.eye(3) + W + W * W / 2 + W * W * W / 6
    assert max_abs_diff(so3_exp(w), flat(series)) < mpf("1e-65")


# --------------------------------------------------------------------- log
LOG_ANGLES = ["0.2", "1.0", "1.5", "2.0", "2.9", "1e-6", "1e-12", "1e-25",
              mp.pi - mpf("1e-6"), mp.pi - mpf("1e-10"), mp.pi - mpf("1e-12")]


@pytest.mark.parametrize("angle", LOG_ANGLES)
def test_log_exp_roundtrip(angle):
    w = rnd_w(random.Random(str(angle)), mpf(angle))
    assert max_abs_diff(so3_log(so3_exp(w)), w) < TIGHT


@pytest.mark.parametrize("angle", ["0.4", "1.3", "2.5"])
def test_log_vs_logm(angle):
    R = so3_exp(rnd_w(random.Random(angle), mpf(angle)))
    assert max_abs_diff(so3_log(R), so3_vee(flat(mp.logm(M(R))))) < TIGHT


@pytest.mark.parametrize("angle", ["1e-12", "1.0", mp.pi - mpf("1e-12")])
def test_log_of_double_rounded_matrix(angle):
    w = rnd_w(random.Random(str(angle)), mpf(angle))
    Rd = to_mp(to_float(so3_exp(w)))                 # what a C function receives
    # projection = polar factor R (R^T R)^(-1/2) computed independently
    polar = M(Rd) * mp.inverse(mp.sqrtm(M(Rd).T * M(Rd)))
    P = so3_project(Rd)
    assert max_abs_diff(P, flat(polar)) < TIGHT
    assert max_abs_diff(flat(M(P).T * M(P)), I9) < TIGHT
    v = so3_log(Rd)
    assert max_abs_diff(so3_exp(v), P) < TIGHT        # exact log of the projection
    assert max_abs_diff(v, w) < 1e-15                 # and close to the original


def test_log_at_pi():
    # exactly pi about x: a = 0, documented sign rule -> (+pi, 0, 0)
    assert max_abs_diff(so3_log([1, 0, 0, 0, -1, 0, 0, 0, -1]), [mp.pi, 0, 0]) < TIGHT
    # exactly pi about (1,1,0)/sqrt2 (R = 2uu^T - I, exact in doubles); tie -> first index
    v = so3_log([0, 1, 0, 1, 0, 0, 0, 0, -1])
    assert max_abs_diff(v, [mp.pi / mp.sqrt(2), mp.pi / mp.sqrt(2), 0]) < TIGHT
    # exactly pi about (-1,2,-3)/|.|: largest component (index 2) comes out positive
    u = [mpf(-1), mpf(2), mpf(-3)]
    n2 = sum(x * x for x in u)
    R = [2 * u[i] * u[j] / n2 - int(i == j) for i in range(3) for j in range(3)]
    v = so3_log(R)
    assert abs(norm(v) - mp.pi) < TIGHT and v[2] > 0
    assert max_abs_diff(so3_exp(v), R) < TIGHT
    # pi rotation at high precision and rounded to doubles: |w| = pi, exp(w) = R
    w = rnd_w(random.Random(5), mp.pi)
    for Rx, tol in [(so3_exp(w), TIGHT), (to_mp(to_float(so3_exp(w))), 1e-15)]:
        v = so3_log(Rx)
        assert abs(norm(v) - mp.pi) < tol
        assert max_abs_diff(so3_exp(v), Rx) < tol
        assert min(max_abs_diff(v, w), max_abs_diff(v, [-x for x in w])) < tol


def test_log_rejects_reflection():
    with pytest.raises(ValueError):
        so3_log([-1, 0, 0, 0, 1, 0, 0, 0, 1])


# ---------------------------------------------------------------- group ops
def test_group_operations():
    rng = random.Random(11)
    A, B = so3_exp(rnd_w(rng, "1.1")), so3_exp(rnd_w(rng, "2.3"))
    w, p = rnd_w(rng, "0.7"), [mpf(1), mpf(-2), mpf("0.5")]
    assert so3_compose(A, B) == flat(M(A) * M(B))
    assert max_abs_diff(so3_compose(A, so3_inverse(A)), I9) < TIGHT
    assert so3_act(A, p) == flat(M(A) * mp.matrix(p))
    assert max_abs_diff(so3_plus(A, w), flat(M(A) * mp.expm(M(so3_hat(w))))) < TIGHT
    assert max_abs_diff(so3_minus(so3_plus(A, w), A), w) < TIGHT
    assert abs(so3_dist(A, so3_plus(A, w)) - norm(w)) < TIGHT
    assert abs(so3_dist(A, B) - so3_dist(B, A)) < TIGHT
    assert abs(so3_dist(A, A)) < TIGHT


# ------------------------------------------------------------- derivatives
def test_jacobian_and_hessian_of_polynomial():
    def f(x):
        a, b, c = x
        return [a * a * b + 3 * b * c ** 3, a * b * c]

    x = [mpf("0.3"), mpf("-1.2"), mpf("2.0")]
    a, b, c = x
    J = jacobian(f, x)
    Jx = [[2 * a * b, a * a + 3 * c ** 3, 9 * b * c * c], [b * c, a * c, a * b]]
    assert len(J) == 2 and len(J[0]) == 3                     # rows = outputs
    assert max_abs_diff(J, Jx) < mpf("1e-35")
    H = hessian(f, x)
    Hx = [[[2 * b, 2 * a, 0], [2 * a, 0, 9 * c * c], [0, 9 * c * c, 18 * b * c]],
          [[0, c, b], [c, 0, a], [b, a, 0]]]
    assert max_abs_diff(H, Hx) < mpf("1e-25")
    assert max_abs_diff(jacobian(lambda y: y[0] * y[1], [2, 3]), [[3, 2]]) < mpf("1e-35")


def test_exp_derivatives_at_zero_are_generators():
    J = jacobian(so3_exp, [0.0, 0.0, 0.0])
    for k in range(3):
        assert max_abs_diff([J[r][k] for r in range(9)], so3_hat(E(k))) < mpf("1e-35")
    H = hessian(so3_exp, [0.0, 0.0, 0.0])                    # (G_i G_j + G_j G_i)/2
    for i in range(3):
        for j in range(3):
            Gi, Gj = M(so3_hat(E(i))), M(so3_hat(E(j)))
            want = flat((Gi * Gj + Gj * Gi) / 2)
            assert max_abs_diff([H[r][i][j] for r in range(9)], want) < mpf("1e-25")


def Jr(w):
    """Right Jacobian of SO(3): exp(w + dw) = exp(w) exp(Jr(w) dw).  Closed form,
    evaluated at 3x the digits to absorb its cancellation at tiny |w|."""
    with mp.workdps(3 * mp.dps):
        t, W = norm(w), M(so3_hat(w))
        return mp.eye(3) - (1 - mp.cos(t)) / t ** 2 * W + (t - mp.sin(t)) / t ** 3 * W * W


def Jr_inv(w):
    with mp.workdps(3 * mp.dps):
        t, W = norm(w), M(so3_hat(w))
        return mp.eye(3) + W / 2 + (1 / t ** 2 - (1 + mp.cos(t)) / (2 * t * mp.sin(t))) * W * W


DER_ANGLES = ["1e-8", "1e-4", "1.0", mp.pi - mpf("1e-6"), mp.pi - mpf("1e-10")]


@pytest.mark.parametrize("angle", DER_ANGLES)
def test_first_derivatives_vs_closed_form(angle):
    with O.precision(60):
        w0 = rnd_w(random.Random(str(angle)), mpf(angle))
        R0 = so3_exp(w0)
        # d/dv log(exp(w0)^T exp(w0 + v)) at 0 = Jr(w0)
        J = jacobian(lambda v: so3_minus(so3_exp([a + b for a, b in zip(w0, v)]), R0), [0] * 3)
        assert max_abs_diff(J, flat(Jr(w0))) < mpf("1e-30")
        # d/dv log(R0 exp(v)) at 0 = Jr(w0)^-1
        J = jacobian(lambda v: so3_log(so3_plus(R0, v)), [0] * 3)
        assert max_abs_diff(J, flat(Jr_inv(w0))) < mpf("1e-30")


@pytest.mark.parametrize("angle", ["1e-6", mp.pi - mpf("1e-10")])
def test_log_hessian_vs_closed_form(angle):
    """d/dv log(R0 exp v) = Jr^-1(log(R0 exp v)) Jr(v); differentiate that once more."""
    with O.precision(60):
        w0 = rnd_w(random.Random("h" + str(angle)), mpf(angle))
        R0 = so3_exp(w0)
        f = lambda v: so3_log(so3_plus(R0, v))

        def g(v):                                         # closed-form first derivative
            Jv = Jr(v) if norm(v) > 0 else mp.eye(3)
            return flat(Jr_inv(f(v)) * Jv)

        H = hessian(f, [0] * 3)
        dG = jacobian(g, [0] * 3)                            # dG[3k+i][j] = d2 f_k/dv_i dv_j
        want = [[[dG[3 * k + i][j] for j in range(3)] for i in range(3)] for k in range(3)]
        assert max_abs_diff(H, want) < mpf("1e-20")


def test_log_jacobian_wrt_matrix_entries_at_identity():
    """Tangent directions R -> R + h hat(e_k) give e_k; symmetric ones give 0."""
    J = jacobian(so3_log, I9)
    for k in range(3):
        assert max_abs_diff(flat(mp.matrix(J) * mp.matrix(so3_hat(E(k)))), E(k)) < mpf("1e-35")
    S = [1, 2, 3, 2, 5, 6, 3, 6, 9]
    assert max_abs_diff(flat(mp.matrix(J) * mp.matrix(S)), [0, 0, 0]) < mpf("1e-35")


# ================================================= rotation parametrisations
from oracle import (EULER_SEQUENCES, axis_angle_to_rot, cayley_to_rot, quat_act,  # noqa: E402
                    quat_conj, quat_exp, quat_log, quat_mul, quat_normalize, quat_slerp,
                    quat_to_rot, rot_to_axis_angle, rot_to_cayley, rot_to_quat)

ELEM = {"x": 0, "y": 1, "z": 2}


def rnd_quat(rng, scale=1):
    return [mpf(scale) * mpf(rng.gauss(0, 1)) for _ in range(4)]


def qdiff_pm(p, q):
    """Distance between p and the nearer of +-q."""
    return min(max_abs_diff(p, q), max_abs_diff(p, [-x for x in q]))


# ------------------------------------------------------------------- Cayley
def eq_1_51(b):
    b1, b2, b3 = to_mp(b)
    d = 1 + b1 * b1 + b2 * b2 + b3 * b3
    R = [1 + b1 * b1 - b2 * b2 - b3 * b3, 2 * (b1 * b2 - b3), 2 * (b1 * b3 + b2),
         2 * (b1 * b2 + b3), 1 - b1 * b1 + b2 * b2 - b3 * b3, 2 * (b2 * b3 - b1),
         2 * (b1 * b3 - b2), 2 * (b2 * b3 + b1), 1 - b1 * b1 - b2 * b2 + b3 * b3]
    return [x / d for x in R]


@pytest.mark.parametrize("size", ["1e-30", "1e-8", "0.4", "1.0", "7.5", "1e8"])
def test_cayley_vs_eq_1_51_and_exp(size):
    b = rnd_w(random.Random("c" + size), mpf(size))
    R = cayley_to_rot(b)
    assert max_abs_diff(R, eq_1_51(b)) < TIGHT
    nb = norm(b)
    assert max_abs_diff(R, so3_exp([2 * mp.atan(nb) * x / nb for x in b])) < TIGHT
    # rot_to_cayley inverts it (relative error ~ eps |b|^2 near phi = pi)
    assert max_abs_diff(rot_to_cayley(R), b) < TIGHT * max(1, nb) ** 2
    # eq. 1.14: B = (R - I)(R + I)^-1
    Bm = (M(R) - mp.eye(3)) * mp.inverse(M(R) + mp.eye(3))
    assert max_abs_diff(so3_vee(flat(Bm)), b) < TIGHT * max(1, nb) ** 2


def test_cayley_special_points():
    assert cayley_to_rot([0, 0, 0]) == I9
    assert rot_to_cayley(I9) == [0, 0, 0]
    # quarter turn about z: b = tan(pi/4) e_z = e_z
    assert max_abs_diff(cayley_to_rot([0, 0, 1]), [0, -1, 0, 1, 0, 0, 0, 0, 1]) < TIGHT
    assert max_abs_diff(rot_to_cayley([0, -1, 0, 1, 0, 0, 0, 0, 1]), [0, 0, 1]) < TIGHT
    for Rpi in ([1, 0, 0, 0, -1, 0, 0, 0, -1], [0, 1, 0, 1, 0, 0, 0, 0, -1]):
        with pytest.raises(ValueError):
            rot_to_cayley(Rpi)
    # double-rounded input: b of the projection
    b = [mpf("0.3"), mpf("-0.2"), mpf("0.9")]
    Rd = to_mp(to_float(cayley_to_rot(b)))
    assert max_abs_diff(cayley_to_rot(rot_to_cayley(Rd)), so3_project(Rd)) < TIGHT
    assert max_abs_diff(rot_to_cayley(Rd), b) < 1e-15


# --------------------------------------------------------------- quaternions
@pytest.mark.parametrize("angle", ["0", "1e-30", "1e-9", "0.7", "2.2", "3.1",
                                   mp.pi - mpf("1e-12")])
def test_quat_exp_log_and_rot(angle):
    w = rnd_w(random.Random("q" + str(angle)), mpf(angle))
    q = quat_exp(w)
    assert abs(norm(q) - 1) < TIGHT and q[0] >= 0
    assert max_abs_diff(quat_to_rot(q), so3_exp(w)) < TIGHT
    assert max_abs_diff(quat_log(q), w) < TIGHT
    assert max_abs_diff(quat_log([-x for x in q]), w) < TIGHT           # q ~ -q
    assert max_abs_diff(quat_log([mpf("3.5") * x for x in q]), w) < TIGHT  # any scale
    # rot_to_quat inverts quat_to_rot (w >= 0 here, so no sign ambiguity)
    assert max_abs_diff(rot_to_quat(so3_exp(w)), q) < TIGHT


def test_quat_exp_log_tiny_and_exact():
    assert quat_exp([0, 0, 0]) == [1, 0, 0, 0]
    assert quat_log([1, 0, 0, 0]) == [0, 0, 0]
    assert quat_log([-2.5, 0, 0, 0]) == [0, 0, 0]
    # tiny vector part, non-unit q: t/|u| -> 2/|w|
    v = quat_log([-2, 1e-30, 0, -3e-30])
    assert max_abs_diff(v, [mpf(-1e-30), 0, mpf(3e-30)]) < mpf("1e-75")
    w = [mpf("1e-40"), mpf("2e-40"), mpf("-1e-40")]
    assert max_abs_diff(quat_exp(w), [1 - norm(w) ** 2 / 8] + [x / 2 for x in w]) < mpf("1e-90")
    # w = 0: t = pi, v = pi u/|u|
    assert max_abs_diff(quat_log([0, 0, 3, -4]), [0, 3 * mp.pi / 5, -4 * mp.pi / 5]) < TIGHT
    with pytest.raises(ValueError):
        quat_log([0, 0, 0, 0])


def test_quat_to_rot_any_scale_and_errors():
    rng = random.Random(21)
    q = rnd_quat(rng)
    R = quat_to_rot(q)
    assert max_abs_diff(flat(M(R) * M(R).T), I9) < TIGHT and abs(mp.det(M(R)) - 1) < TIGHT
    for k in (mpf(-1), mpf("1e-20"), mpf("3e15")):
        assert max_abs_diff(quat_to_rot([k * x for x in q]), R) < TIGHT
    # (cos(phi/2), sin(phi/2) s) rotates by phi about s (eq. 1.52-1.53)
    s, phi = rnd_axis(rng), mpf("1.3")
    qa = [mp.cos(phi / 2)] + [mp.sin(phi / 2) * x for x in s]
    assert max_abs_diff(quat_to_rot(qa), flat(mp.expm(M(so3_hat([phi * x for x in s]))))) < TIGHT
    for f in (quat_to_rot, quat_normalize):
        with pytest.raises(ValueError):
            f([0, 0, 0, 0])
    qn = quat_normalize(q)
    assert abs(norm(qn) - 1) < TIGHT and max_abs_diff([x * norm(q) for x in qn], q) < TIGHT


def test_rot_to_quat_roundtrip_and_pi():
    rng = random.Random(22)
    for _ in range(4):
        q = rnd_quat(rng, "0.3")
        qr = rot_to_quat(quat_to_rot(q))
        assert qr[0] >= 0 and abs(norm(qr) - 1) < TIGHT
        assert qdiff_pm(qr, [x / norm(q) for x in q]) < TIGHT
    # near pi: w tiny, still accurate
    w = rnd_w(rng, mp.pi - mpf("1e-20"))
    assert max_abs_diff(rot_to_quat(so3_exp(w)), quat_exp(w)) < TIGHT
    # exactly pi: w = 0 exactly, largest-magnitude component positive
    assert max_abs_diff(rot_to_quat([1, 0, 0, 0, -1, 0, 0, 0, -1]), [0, 1, 0, 0]) < TIGHT
    u = [mpf(-1), mpf(2), mpf(-3)]
    n2 = sum(x * x for x in u)
    R = [2 * u[i] * u[j] / n2 - int(i == j) for i in range(3) for j in range(3)]
    q = rot_to_quat(R)
    assert q[0] == 0 and max_abs_diff(q, [0] + [-x / mp.sqrt(n2) for x in u]) < TIGHT
    # double-rounded input: quaternion of the projection
    Rd = to_mp(to_float(so3_exp(rnd_w(rng, "2.0"))))
    assert max_abs_diff(quat_to_rot(rot_to_quat(Rd)), so3_project(Rd)) < TIGHT


def test_quat_mul_conj_act():
    rng = random.Random(23)
    p, q, r = rnd_quat(rng), rnd_quat(rng), rnd_quat(rng)
    assert max_abs_diff(quat_mul(quat_mul(p, q), r), quat_mul(p, quat_mul(q, r))) < TIGHT
    assert max_abs_diff(quat_to_rot(quat_mul(p, q)), so3_compose(quat_to_rot(p), quat_to_rot(q))) < TIGHT
    assert quat_mul([1, 0, 0, 0], q) == q and quat_mul(q, [1, 0, 0, 0]) == q
    # i j = k, j i = -k, i i = -1 (Hamilton)
    assert quat_mul([0, 1, 0, 0], [0, 0, 1, 0]) == [0, 0, 0, 1]
    assert quat_mul([0, 0, 1, 0], [0, 1, 0, 0]) == [0, 0, 0, -1]
    assert quat_mul([0, 1, 0, 0], [0, 1, 0, 0]) == [-1, 0, 0, 0]
    assert quat_conj(q) == [q[0], -q[1], -q[2], -q[3]]
    assert max_abs_diff(quat_mul(q, quat_conj(q)), [norm(q) ** 2, 0, 0, 0]) < TIGHT
    v = [mpf(1), mpf("-2.5"), mpf("0.25")]
    sandwich = quat_mul(quat_mul(q, [0] + v), quat_conj(q))
    n2 = norm(q) ** 2
    assert abs(sandwich[0]) < TIGHT
    assert max_abs_diff(quat_act(q, v), [x / n2 for x in sandwich[1:]]) < TIGHT
    assert max_abs_diff(quat_act(q, v), so3_act(quat_to_rot(q), v)) < TIGHT


def angle_between(p, q):
    """Rotation angle between the unit quaternions p, q (in [0, pi])."""
    return norm(quat_log(quat_mul(quat_conj(p), q)))


def ang4(a, b):
    """Angle between unit 4-vectors a and b (in [0, pi])."""
    return 2 * mp.atan2(norm([x - y for x, y in zip(a, b)]), norm([x + y for x, y in zip(a, b)]))


def test_quat_slerp():
    rng = random.Random(24)
    p, q = rnd_quat(rng, 2), rnd_quat(rng, "0.5")
    if sum(a * b for a, b in zip(p, q)) > 0:
        q = [-x for x in q]                              # force the shortest-path flip
    P, Q = quat_normalize(p), quat_normalize(q)
    assert max_abs_diff(quat_slerp(p, q, 0), p) < TIGHT
    assert max_abs_diff(quat_slerp(p, q, 1), [-norm(p) * x for x in Q]) < TIGHT
    O = angle_between(P, Q)                               # rotation angle from P to Q
    assert O <= mp.pi
    for s in ["0.25", "0.5", "0.9", "-0.3", "1.7"]:
        s = mpf(s)
        r = quat_slerp(p, q, s)
        assert abs(norm(r) - norm(p)) < TIGHT
        rn = quat_normalize(r)
        # constant angular speed on the unit sphere S^3 (from P and from -Q)
        assert abs(ang4(P, rn) - abs(s) * O / 2) < TIGHT
        assert abs(ang4([-x for x in Q], rn) - abs(1 - s) * O / 2) < TIGHT
        if 0 <= s <= 1:                                   # and as rotations
            assert abs(angle_between(P, rn) - s * O) < TIGHT
            assert abs(angle_between(Q, rn) - (1 - s) * O) < TIGHT
        # = R(p) exp(s log(R(p)^T R(q)))
        want = so3_plus(quat_to_rot(p), [s * x for x in so3_minus(quat_to_rot(q), quat_to_rot(p))])
        assert max_abs_diff(quat_to_rot(r), want) < TIGHT
    # p = q and tiny angles: exact limit (1 - s) p + s q
    assert max_abs_diff(quat_slerp(p, [3 * x for x in p], "0.3"), p) < TIGHT
    q2 = quat_mul(P, quat_exp([mpf("1e-30"), 0, 0]))
    r = quat_slerp(P, q2, "0.5")
    assert max_abs_diff(r, quat_mul(P, quat_exp([mpf("5e-31"), 0, 0]))) < TIGHT


# ---------------------------------------------------------------- axis-angle
def test_axis_angle():
    rng = random.Random(25)
    for angle in ["1e-20", "0.8", "2.9", mp.pi - mpf("1e-12")]:
        s, t = rnd_axis(rng), mpf(angle)
        R = axis_angle_to_rot([mpf("2.5") * x for x in s], t)      # non-unit axis
        assert max_abs_diff(R, so3_exp([t * x for x in s])) < TIGHT
        aa = rot_to_axis_angle(R)
        assert len(aa) == 4 and abs(norm(aa[:3]) - 1) < TIGHT
        assert max_abs_diff(aa, s + [t]) < TIGHT * (1 if t > mpf("1e-10") else mpf("1e25"))
    # negative angle: same rotation as (-axis, |angle|)
    R = axis_angle_to_rot([0, 0, 2], -1)
    assert max_abs_diff(rot_to_axis_angle(R), [0, 0, -1, 1]) < TIGHT
    assert rot_to_axis_angle(I9) == [1, 0, 0, 0]
    aa = rot_to_axis_angle([-1, 0, 0, 0, 1, 0, 0, 0, -1])                # pi about y
    assert max_abs_diff(aa, [0, 1, 0, mp.pi]) < TIGHT
    u = [mpf(2), mpf(-1), mpf(-3)]
    n2 = sum(x * x for x in u)
    aa = rot_to_axis_angle([2 * u[i] * u[j] / n2 - int(i == j) for i in range(3) for j in range(3)])
    assert max_abs_diff(aa, [-x / mp.sqrt(n2) for x in u] + [mp.pi]) < TIGHT
    with pytest.raises(ValueError):
        axis_angle_to_rot([0, 0, 0], 1)


# -------------------------------------------------------------- Euler angles
def proper(seq):
    return seq[0] == seq[2]


def rnd_euler(rng, seq):
    a1 = rng.uniform(0.05, 3.09) if proper(seq) else rng.uniform(-1.52, 1.52)
    return [mpf(rng.uniform(-3.1, 3.1)), mpf(a1), mpf(rng.uniform(-3.1, 3.1))]


def test_euler_sequences_exist():
    assert len(EULER_SEQUENCES) == 12 and len(set(EULER_SEQUENCES)) == 12
    for seq in EULER_SEQUENCES:
        for name in ("euler_%s_to_rot", "euler_%s_to_quat", "rot_to_euler_%s"):
            assert callable(getattr(O, name % seq)) and getattr(O, name % seq).__name__ == name % seq


@pytest.mark.parametrize("seq", EULER_SEQUENCES)
def test_euler_roundtrip_and_quat(seq):
    to_rot, to_quat = getattr(O, "euler_%s_to_rot" % seq), getattr(O, "euler_%s_to_quat" % seq)
    from_rot = getattr(O, "rot_to_euler_%s" % seq)
    rng = random.Random(seq)
    for a in [rnd_euler(rng, seq), rnd_euler(rng, seq)]:
        R = to_rot(a)
        # product of exponentials about the coordinate axes, in order (intrinsic)
        want = mp.eye(3)
        for ch, t in zip(seq, a):
            want = want * mp.expm(M(so3_hat([t * x for x in E(ELEM[ch])])))
        assert max_abs_diff(R, flat(want)) < TIGHT
        q = to_quat(a)
        assert abs(norm(q) - 1) < TIGHT
        assert max_abs_diff(quat_to_rot(q), R) < TIGHT
        assert max_abs_diff(from_rot(R), a) < TIGHT
    # the edges of the ranges: a0 = pi stays pi; a1 at its bound minus a little
    lo, hi = (mpf("1e-8"), mp.pi - mpf("1e-8")) if proper(seq) else \
        (-mp.pi / 2 + mpf("1e-8"), mp.pi / 2 - mpf("1e-8"))
    for a in ([mp.pi - mpf("1e-45"), lo, mpf("0.4")], [mpf("-0.7"), hi, -mp.pi + mpf("1e-45")]):
        assert max_abs_diff(from_rot(to_rot(a)), a) < mpf("1e-35")
    # a rotation by pi about the first axis: a0 = +pi (not -pi), a1 = a2 = 0 ...
    n = ELEM[seq[0]]
    Rx = [(1 if r == c == n else -1 if r == c else 0) for r in range(3) for c in range(3)]
    assert from_rot(Rx) == [+mp.pi, 0, 0]         # (for proper sequences: gimbal lock)
    # double-rounded input: angles of the projection
    a = rnd_euler(rng, seq)
    Rd = to_mp(to_float(to_rot(a)))
    ad = from_rot(Rd)
    assert max_abs_diff(to_rot(ad), so3_project(Rd)) < TIGHT and max_abs_diff(ad, a) < 1e-14


@pytest.mark.parametrize("seq", EULER_SEQUENCES)
def test_euler_gimbal_lock(seq):
    to_rot, from_rot = getattr(O, "euler_%s_to_rot" % seq), getattr(O, "rot_to_euler_%s" % seq)
    locks = [mpf(0), +mp.pi] if proper(seq) else [mp.pi / 2, -mp.pi / 2]
    for a1 in locks:
        a = [mpf("0.4"), a1, mpf("-1.1")]
        R = to_rot(a)
        ar = from_rot(R)
        assert ar[2] == 0 and abs(ar[1] - a1) < TIGHT
        assert -mp.pi < ar[0] <= mp.pi
        assert max_abs_diff(to_rot(ar), R) < TIGHT
    # an exactly representable locked matrix (entries 0, +-1): no projection error
    for a1 in locks:
        R = [int(round(x)) for x in to_float(to_rot([mp.pi / 2, a1, 0]))]
        ar = from_rot(R)
        assert ar[2] == 0 and max_abs_diff(to_rot(ar), R) < TIGHT
    # close to (not at) the lock: exact angles, sensitivity ~ eps / |cos a1| (|sin a1|)
    for a1 in locks:
        a = [mpf("0.4"), a1 + (mpf("1e-20") if a1 <= 0 else -mpf("1e-20")), mpf("-1.1")]
        assert max_abs_diff(from_rot(to_rot(a)), a) < mpf("1e-28")
    # a double-rounded locked matrix is not locked (|cos a1| ~ 1e-17 >> gimbal_tol):
    # its angles reconstruct the projection
    Rd = to_mp(to_float(to_rot([mpf("0.4"), locks[0], mpf("-1.1")])))
    assert max_abs_diff(to_rot(from_rot(Rd)), so3_project(Rd)) < TIGHT


def test_euler_gimbal_lock_values():
    # X(a) Y(pi/2) Z(c) = X(a + c) Y(pi/2);  Z(a) Z(c) = Z(a + c);  Z(a) Y(pi) Z(c) = Z(a - c) Y(pi)
    a, c = mpf("0.4"), mpf("-1.1")
    assert max_abs_diff(O.rot_to_euler_xyz(O.euler_xyz_to_rot([a, mp.pi / 2, c])),
                        [a + c, mp.pi / 2, 0]) < TIGHT
    assert max_abs_diff(O.rot_to_euler_zyz(O.euler_zyz_to_rot([a, 0, c])), [a + c, 0, 0]) < TIGHT
    assert max_abs_diff(O.rot_to_euler_zyz(O.euler_zyz_to_rot([a, mp.pi, c])),
                        [a - c, mp.pi, 0]) < TIGHT
    assert O.gimbal_tol() < mpf("1e-40")


def test_euler_against_scipy():
    from scipy.spatial.transform import Rotation   # a test dependency (pyproject.toml)
    rng = random.Random(26)
    for seq in EULER_SEQUENCES:
        for _ in range(3):
            a = [rng.uniform(-3, 3), rng.uniform(0.1, 3.0), rng.uniform(-3, 3)]
            R = Rotation.from_euler(seq.upper(), a).as_matrix().ravel().tolist()
            assert max_abs_diff(getattr(O, "euler_%s_to_rot" % seq)(a), R) < 1e-14
            # and the angles scipy extracts agree (away from gimbal lock)
            ar = getattr(O, "rot_to_euler_%s" % seq)(R)
            assert max_abs_diff(Rotation.from_euler(seq.upper(), to_float(ar)).as_matrix().ravel(),
                                R) < 1e-14
            a_sp = Rotation.from_matrix([R[0:3], R[3:6], R[6:9]]).as_euler(seq.upper())
            assert max_abs_diff(ar, a_sp.tolist()) < 1e-12
