"""Checks of tests/oracle_se3.py against independent facts: closed forms and series
versus the summed matrix exponential, group identities, defining properties of the
adjoint, and numerical Jacobians versus their closed forms.  Few points: mpmath is slow."""
import random

import pytest
from mpmath import mp, mpf

import oracle as O
import oracle_se3 as S
from oracle import max_abs_diff, so3_exp, so3_hat, to_float, to_mp

TIGHT = mpf("1e-40")
I9 = [1, 0, 0, 0, 1, 0, 0, 0, 1]
I16 = [int(i == j) for i in range(4) for j in range(4)]
I36 = [int(i == j) for i in range(6) for j in range(6)]
PI = +mp.pi


def rnd_unit(rng, n=3):
    v = [mpf(rng.gauss(0, 1)) for _ in range(n)]
    r = norm(v)
    return [x / r for x in v]


def rnd_w(rng, angle):
    return [mpf(angle) * x for x in rnd_unit(rng)]


def rnd_xi(rng, angle, vnorm=1):
    return [mpf(vnorm) * x for x in rnd_unit(rng)] + rnd_w(rng, angle)


def rnd_T(rng, angle="1.3", tnorm=2):
    return S.se3_from_rt(so3_exp(rnd_w(rng, angle)), [mpf(tnorm) * x for x in rnd_unit(rng)])


def norm(v):
    return mp.sqrt(sum(x * x for x in to_mp(v)))


def mat(a, n):
    a = to_mp(a)
    return mp.matrix([a[n * i:n * i + n] for i in range(n)])


def flat(A):
    return [A[i, j] for i in range(A.rows) for j in range(A.cols)]


def mul(a, b, n):
    return flat(mat(a, n) * mat(b, n))


def neg(v):
    return [-x for x in to_mp(v)]


ANGLES = [mpf(0), mpf("1e-12"), mpf("1e-6"), mpf(1), PI - mpf("1e-9"), PI, mpf(5)]


# ------------------------------------------------------------------ basics
def test_hat_vee_and_layout():
    xi = [mpf(1), mpf(2), mpf(3), mpf(4), mpf(5), mpf(6)]
    X = S.se3_hat(xi)
    assert X == [0, -6, 5, 1, 6, 0, -4, 2, -5, 4, 0, 3, 0, 0, 0, 0]
    assert S.se3_vee(X) == xi
    assert S.se3_vee(list(range(16))) == [3, 7, 11, 9, 2, 4]
    R, t = so3_exp([0.3, -0.2, 0.9]), [mpf(7), mpf(8), mpf(9)]
    T = S.se3_from_rt(R, t)
    assert T == R[0:3] + [7] + R[3:6] + [8] + R[6:9] + [9, 0, 0, 0, 1]
    assert S.se3_to_rt(T) == R + t
    assert S.se3_exp([0.1, 0.2, 0.3, 0, 0, 0]) == [1, 0, 0, mpf(0.1), 0, 1, 0, mpf(0.2),
                                                   0, 0, 1, mpf(0.3), 0, 0, 0, 1]
    assert S.se3_log(I16) == [0] * 6
    assert S.se3_interp(I16, I16, [0.5]) == I16 and S.se3_interp(I16, I16, 0.5) == I16


# ---------------------------------------------------------------- exp, log
@pytest.mark.parametrize("vnorm", [1, 1000])
@pytest.mark.parametrize("angle", ANGLES)
def test_exp_vs_closed_form_and_expm(angle, vnorm):
    xi = rnd_xi(random.Random(str((angle, vnorm))), angle, vnorm)
    T = S.se3_exp(xi)
    assert T[12:] == [0, 0, 0, 1]
    assert max_abs_diff(T, S.se3_exp_closed(xi)) < TIGHT * vnorm
    with mp.workdps(90):
        E = flat(mp.expm(mat(S.se3_hat(xi), 4)))
    assert max_abs_diff(T, E) < TIGHT * vnorm
    R = S.se3_to_rt(T)[:9]
    assert max_abs_diff(flat(mat(R, 3) * mat(R, 3).T), I9) < TIGHT
    assert max_abs_diff(R, so3_exp(xi[3:])) < TIGHT


LOG_ANGLES = [mpf(0), mpf("1e-25"), mpf("1e-12"), mpf("1e-6"), mpf("0.5"), mpf(1), mpf("2.5"),
              PI - mpf("1e-9"), PI - mpf("1e-12")]


@pytest.mark.parametrize("vnorm", [1, 1000])
@pytest.mark.parametrize("angle", LOG_ANGLES)
def test_log_exp_roundtrip(angle, vnorm):
    xi = rnd_xi(random.Random(str((angle, vnorm, "log"))), angle, vnorm)
    assert max_abs_diff(S.se3_log(S.se3_exp(xi)), xi) < TIGHT * vnorm


@pytest.mark.parametrize("angle", [mpf("0.7"), PI - mpf("1e-12"), mpf(5)])
def test_exp_of_log(angle):
    """exp(log T) = T (angle 5 > pi wraps to 2 pi - 5), also for a double-rounded T
    (then it is the rotation-projected T)."""
    T = S.se3_exp(rnd_xi(random.Random(str(angle)), angle, 3))
    xi = S.se3_log(T)
    assert norm(xi[3:]) <= PI
    assert max_abs_diff(S.se3_exp(xi), T) < TIGHT
    Td = to_mp(to_float(T))
    assert max_abs_diff(S.se3_exp(S.se3_log(Td)), S.se3_project(Td)) < TIGHT
    assert max_abs_diff(S.se3_exp(S.se3_log(Td)), Td) < 1e-14


def test_log_at_pi():
    rng = random.Random(3)
    for u in ([mpf(1), mpf(0), mpf(0)], [mpf(-1), mpf(2), mpf(-3)], [mpf(1), mpf(1), mpf(0)]):
        n2 = sum(x * x for x in u)
        R = [2 * u[i] * u[j] / n2 - int(i == j) for i in range(3) for j in range(3)]  # exact pi
        T = S.se3_from_rt(R, [mpf(rng.uniform(-5, 5)) for _ in range(3)])
        xi = S.se3_log(T)
        w = xi[3:]
        assert abs(norm(w) - PI) < TIGHT
        k = max(range(3), key=lambda i: (abs(w[i]), -i))       # documented sign rule
        assert w[k] > 0
        assert max_abs_diff(S.se3_exp(xi), T) < TIGHT
        # the other log (-w, V(-w)^-1 t) is equally valid and of the same norm
        V = mat(S.so3_jac_left_series(neg(w)), 3)
        other = flat(mp.lu_solve(V, mp.matrix(S.se3_to_rt(T)[9:]))) + neg(w)
        assert max_abs_diff(S.se3_exp(other), T) < TIGHT
        assert abs(norm(other) - norm(xi)) < TIGHT


# ---------------------------------------------------------------- group ops
def test_group_operations():
    rng = random.Random(11)
    A, B, C = rnd_T(rng), rnd_T(rng, "2.9", 10), rnd_T(rng, "0.2", "0.1")
    p = [mpf(1), mpf(-2), mpf("0.5")]
    assert max_abs_diff(S.se3_compose(A, B), mul(A, B, 4)) < TIGHT
    assert max_abs_diff(S.se3_compose(S.se3_compose(A, B), C),
                        S.se3_compose(A, S.se3_compose(B, C))) < TIGHT
    assert max_abs_diff(S.se3_compose(A, S.se3_inverse(A)), I16) < TIGHT
    assert max_abs_diff(S.se3_compose(S.se3_inverse(A), A), I16) < TIGHT
    assert max_abs_diff(S.se3_inverse(A), flat(mp.inverse(mat(A, 4)))) < TIGHT
    assert max_abs_diff(S.se3_relative(A, B), mul(A, S.se3_inverse(B), 4)) < TIGHT
    assert max_abs_diff(S.se3_act(A, p), flat(mat(A, 4) * mp.matrix(p + [1]))[:3]) < TIGHT
    assert max_abs_diff(S.se3_act_dir(A, p), flat(mat(A, 4) * mp.matrix(p + [0]))[:3]) < TIGHT
    xi = rnd_xi(rng, "0.8", 2)
    assert max_abs_diff(S.se3_plus(A, xi), mul(A, S.se3_exp(xi), 4)) < TIGHT
    assert max_abs_diff(S.se3_minus(S.se3_plus(A, xi), A), xi) < TIGHT
    assert max_abs_diff(S.se3_exp(neg(xi)), S.se3_inverse(S.se3_exp(xi))) < TIGHT


def test_distance():
    rng = random.Random(12)
    for _ in range(3):
        M1, M2 = rnd_T(rng, "2.0", 3), rnd_T(rng, "1.0", 1)
        assert S.se3_dist(M1, M1) == 0
        assert abs(S.se3_dist(M1, M2) - S.se3_dist(M2, M1)) < TIGHT
        xi = rnd_xi(rng, "2.2", 4)
        assert abs(S.se3_dist(M1, S.se3_plus(M1, xi)) - norm(xi)) < TIGHT
        # left invariance d(G M1, G M2) = d(M1, M2)
        G = rnd_T(rng)
        assert abs(S.se3_dist(S.se3_compose(G, M1), S.se3_compose(G, M2))
                   - S.se3_dist(M1, M2)) < TIGHT


def test_interpolation():
    rng = random.Random(13)
    T1, T2 = rnd_T(rng, "0.4", 2), rnd_T(rng, "2.6", 5)
    assert max_abs_diff(S.se3_interp(T1, T2, 0), T1) < TIGHT
    assert max_abs_diff(S.se3_interp(T1, T2, [1]), T2) < TIGHT
    d = S.se3_dist(T1, T2)
    for s in ["0.25", "0.5", "0.9"]:
        M = S.se3_interp(T1, T2, mpf(s))
        assert abs(S.se3_dist(T1, M) - mpf(s) * d) < TIGHT
        assert abs(S.se3_dist(M, T2) - (1 - mpf(s)) * d) < TIGHT
    R1, R2 = so3_exp(rnd_w(rng, "0.3")), so3_exp(rnd_w(rng, "2.0"))
    assert max_abs_diff(S.so3_interp(R1, R2, 0), R1) < TIGHT
    assert max_abs_diff(S.so3_interp(R1, R2, [1.0]), R2) < TIGHT
    Rm = S.so3_interp(R1, R2, "0.3")
    assert abs(O.so3_dist(R1, Rm) - mpf("0.3") * O.so3_dist(R1, R2)) < TIGHT


# ------------------------------------------------------------------ adjoint
def test_adjoint_defining_property():
    rng = random.Random(14)
    for _ in range(3):
        T, xi = rnd_T(rng, "2.1", 3), rnd_xi(rng, "1.1", 2)
        Ad = S.se3_adjoint(T)
        lhs = S.se3_exp(flat(mat(Ad, 6) * mp.matrix(xi)))
        rhs = S.se3_relative(S.se3_compose(T, S.se3_exp(xi)), T)
        assert max_abs_diff(lhs, rhs) < TIGHT
        # infinitesimal version: hat(Ad xi) = T hat(xi) T^-1
        X = mat(T, 4) * mat(S.se3_hat(xi), 4) * mp.inverse(mat(T, 4))
        assert max_abs_diff(S.se3_vee(flat(X)), flat(mat(Ad, 6) * mp.matrix(xi))) < TIGHT
    A, B = rnd_T(rng), rnd_T(rng, "0.5", 7)
    assert max_abs_diff(S.se3_adjoint(S.se3_compose(A, B)),
                        mul(S.se3_adjoint(A), S.se3_adjoint(B), 6)) < TIGHT
    assert max_abs_diff(S.se3_adjoint(S.se3_inverse(A)),
                        flat(mp.inverse(mat(S.se3_adjoint(A), 6)))) < TIGHT
    # ad: ad_xi eta = vee([hat xi, hat eta]) and Ad_exp(xi) = exp(ad_xi)
    xi, eta = rnd_xi(rng, "1.4", 2), rnd_xi(rng, "0.6", 1)
    Xi, Eta = mat(S.se3_hat(xi), 4), mat(S.se3_hat(eta), 4)
    assert max_abs_diff(flat(mat(S.se3_ad(xi), 6) * mp.matrix(eta)),
                        S.se3_vee(flat(Xi * Eta - Eta * Xi))) < TIGHT
    assert max_abs_diff(S.se3_adjoint(S.se3_exp(xi)), flat(mp.expm(mat(S.se3_ad(xi), 6)))) < TIGHT


# -------------------------------------------------------------- Jacobians
def test_tangent_jacobian_of_known_maps():
    def f(x):
        a, b, c = x
        return [a * a * b + 3 * b * c ** 3, a * b * c]

    x = [mpf("0.3"), mpf("-1.2"), mpf("2.0")]
    a, b, c = x
    d = mp.dps
    J = S.tangent_jacobian(f, x)
    assert mp.dps == d
    want = [[2 * a * b, a * a + 3 * c ** 3, 9 * b * c * c], [b * c, a * c, a * b]]
    assert max_abs_diff(J, want) < mpf("1e-48")
    # derivative of R exp(e) p in e is -R [p]x, and of exp(e) R p is -[R p]x
    R, p = so3_exp([0.4, -1.0, 2.0]), [mpf(1), mpf(2), mpf(-3)]
    J = S.tangent_jacobian(lambda X: O.so3_act(X, p), R, "so3")
    assert max_abs_diff(J, neg(mul(R, so3_hat(p), 3))) < mpf("1e-48")
    J = S.tangent_jacobian(lambda X: O.so3_act(X, p), R, "so3_left")
    assert max_abs_diff(J, neg(so3_hat(O.so3_act(R, p)))) < mpf("1e-48")
    assert S.group_jacobian is S.tangent_jacobian


SO3_JAC_ANGLES = ANGLES


@pytest.mark.parametrize("angle", SO3_JAC_ANGLES)
def test_so3_jacobians_vs_series(angle):
    w = rnd_w(random.Random(str(angle) + "j"), angle)
    Jr, Jl = S.so3_jac_right(w), S.so3_jac_left(w)
    assert max_abs_diff(Jr, S.so3_jac_right_series(w)) < TIGHT
    assert max_abs_diff(Jl, S.so3_jac_left_series(w)) < TIGHT
    assert max_abs_diff(Jl, S.so3_jac_right(neg(w))) < TIGHT               # Jr(w) = Jl(-w)
    assert max_abs_diff(Jl, mul(so3_exp(w), Jr, 3)) < TIGHT                 # Jl = R Jr
    th, W = norm(w), mat(so3_hat(w), 3)                                     # Rodrigues form
    assert max_abs_diff(Jr, flat(mp.eye(3) - S._c1(th) * W + S._c2(th) * W * W)) < TIGHT
    Jri, Jli = S.so3_jac_right_inv(w), S.so3_jac_left_inv(w)
    assert max_abs_diff(Jri, S.so3_jac_right_inv_series(w)) < TIGHT
    assert max_abs_diff(Jli, S.so3_jac_left_inv_series(w)) < TIGHT
    assert max_abs_diff(mul(Jri, Jr, 3), I9) < TIGHT
    assert max_abs_diff(mul(Jl, Jli, 3), I9) < TIGHT
    if th < PI - mpf("1e-20"):   # Jr^-1 = d/de log(exp(w) exp(e)) (log inverts exp there)
        R = so3_exp(w)
        J = S.tangent_jacobian(lambda e: so3_log_plus(R, e), [0, 0, 0])
        assert max_abs_diff(J, Jri) < TIGHT


def so3_log_plus(R, e):
    return O.so3_log(O.so3_plus(R, e))


SE3_JAC_CASES = [(mpf(0), 1), (mpf("1e-6"), 1000), (mpf(1), 1), (PI - mpf("1e-9"), 1000),
                 (mpf(5), 1)]


@pytest.mark.parametrize("angle,vnorm", SE3_JAC_CASES)
def test_se3_jacobians_vs_series(angle, vnorm):
    xi = rnd_xi(random.Random(str((angle, vnorm)) + "J"), angle, vnorm)
    tol = TIGHT * vnorm
    Jr, Jl = S.se3_jac_right(xi), S.se3_jac_left(xi)
    assert max_abs_diff(Jr, S.se3_jac_right_series(xi)) < tol
    assert max_abs_diff(Jl, S.se3_jac_left_series(xi)) < tol
    assert max_abs_diff(Jl, mul(S.se3_adjoint(S.se3_exp(xi)), Jr, 6)) < tol   # Jl = Ad Jr
    assert max_abs_diff(S.se3_jac_left_series(neg(xi)), Jr) < tol              # Jr(xi) = Jl(-xi)
    Jri, Jli = S.se3_jac_right_inv_series(xi), S.se3_jac_left_inv_series(xi)
    assert max_abs_diff(mul(Jri, Jr, 6), I36) < tol
    assert max_abs_diff(mul(Jl, Jli, 6), I36) < tol
    # block structure [[Jl(w), Q], [0, Jl(w)]]
    Jw = S.so3_jac_left_series(xi[3:])
    A = mat(Jl, 6)
    assert max_abs_diff([A[i, j] for i in range(3) for j in range(3)], Jw) < tol
    assert max_abs_diff([A[i + 3, j] for i in range(3) for j in range(3)], [0] * 9) < tol


@pytest.mark.parametrize("angle", [mpf("1e-9"), PI - mpf("1e-9")])
def test_se3_inverse_jacobians(angle):
    xi = rnd_xi(random.Random(str(angle) + "I"), angle, 3)
    assert max_abs_diff(S.se3_jac_right_inv(xi), S.se3_jac_right_inv_series(xi)) < TIGHT
    assert max_abs_diff(S.se3_jac_left_inv(xi), S.se3_jac_left_inv_series(xi)) < TIGHT
    # Jr^-1 = d/de log(exp(xi) exp(e)) for |w| < pi
    T = S.se3_exp(xi)
    J = S.tangent_jacobian(lambda e: S.se3_log(S.se3_plus(T, e)), [0] * 6)
    assert max_abs_diff(J, S.se3_jac_right_inv_series(xi)) < TIGHT


@pytest.mark.parametrize("angle", [mpf("1e-10"), mpf("1.2"), PI - mpf("1e-9")])
def test_so3_operation_jacobians(angle):
    rng = random.Random(str(angle) + "op")
    R, w = so3_exp(rnd_w(rng, "2.0")), rnd_w(rng, angle)
    J = S.so3_plus_jac(R, w)
    assert max_abs_diff(J[:9], O.so3_inverse(so3_exp(w))) < TIGHT          # exp(w)^T
    assert max_abs_diff(J[9:], S.so3_jac_right_series(w)) < TIGHT
    R2 = O.so3_plus(R, w)
    J = S.so3_minus_jac(R2, R)
    wm = O.so3_minus(R2, R)
    assert max_abs_diff(J[:9], S.so3_jac_right_inv_series(wm)) < TIGHT
    assert max_abs_diff(J[9:], neg(S.so3_jac_left_inv_series(wm))) < TIGHT
    p = [mpf(3), mpf("-0.5"), mpf(2)]
    J = S.so3_act_jac(R, p)
    assert max_abs_diff(J[:9], neg(mul(R, so3_hat(p), 3))) < TIGHT
    assert max_abs_diff(J[9:], R) < TIGHT


@pytest.mark.parametrize("angle,vnorm", [(mpf("1e-10"), 1), (mpf("1.2"), 100),
                                         (PI - mpf("1e-9"), 3)])
def test_se3_operation_jacobians(angle, vnorm):
    rng = random.Random(str((angle, vnorm)) + "op")
    T, xi = rnd_T(rng, "2.0", 3), rnd_xi(rng, angle, vnorm)
    tol = TIGHT * vnorm
    J = S.se3_plus_jac(T, xi)
    assert max_abs_diff(J[:36], S.se3_adjoint(S.se3_exp(neg(xi)))) < tol
    assert max_abs_diff(J[36:], S.se3_jac_right_series(xi)) < tol
    T2 = S.se3_plus(T, xi)
    J = S.se3_minus_jac(T2, T)
    xm = S.se3_minus(T2, T)
    assert max_abs_diff(xm, xi) < tol
    assert max_abs_diff(J[:36], S.se3_jac_right_inv_series(xm)) < tol
    assert max_abs_diff(J[36:], neg(S.se3_jac_left_inv_series(xm))) < tol
    p = [mpf(3), mpf("-0.5"), mpf(2)]
    J = S.se3_act_jac(T, p)
    R = S.se3_to_rt(T)[:9]
    RP = neg(mul(R, so3_hat(p), 3))
    want = [R[3 * i + j] for i in range(3) for j in range(3)]
    JT = [R[3 * i:3 * i + 3] + RP[3 * i:3 * i + 3] for i in range(3)]
    assert max_abs_diff(J[:18], [x for row in JT for x in row]) < TIGHT
    assert max_abs_diff(J[18:], want) < TIGHT


def test_jacobians_accept_double_inputs():
    """Double-rounded (slightly non-orthogonal) inputs: T exp(e) moves the translation
    with the given R while se3_minus projects only the rotation blocks, so the numerical
    Jacobian matches the closed form at the projected inputs to ~1e-16 (not exactly)."""
    rng = random.Random(15)
    T1 = to_mp(to_float(rnd_T(rng, "1.0", 2)))
    T2 = to_mp(to_float(rnd_T(rng, "2.0", 2)))
    J = S.se3_minus_jac(T2, T1)
    xm = S.se3_minus(T2, T1)
    assert max_abs_diff(J[:36], S.se3_jac_right_inv_series(xm)) < 1e-14
    assert max_abs_diff(J[36:], neg(S.se3_jac_left_inv_series(xm))) < 1e-14
    R1, R2 = to_mp(to_float(so3_exp([0.3, 0.2, -1.0]))), to_mp(to_float(so3_exp([1.0, 2.0, 0.5])))
    J = S.so3_minus_jac(R2, R1)                         # rotations alone: exact
    wm = O.so3_minus(R2, R1)
    assert max_abs_diff(J[:9], S.so3_jac_right_inv_series(wm)) < TIGHT
    assert max_abs_diff(J[9:], neg(S.so3_jac_left_inv_series(wm))) < TIGHT
