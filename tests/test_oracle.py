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
