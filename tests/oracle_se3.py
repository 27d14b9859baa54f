"""High-precision mpmath reference ("oracle") for the SE(3) functions and the
tangent-space Jacobians of SO(3) and SE(3).

Written from the math alone (conventions.md, seeds 000 and 001), independent of
derive/ and generated/; it builds on the SO(3) oracle in oracle.py.

Conventions.  T is a 4x4 homogeneous matrix [[R, t], [0, 0, 0, 1]] as a flat
row-major list of 16 (T[4*i + j] = T_ij); the bottom row of an input is never
read and that of an output is exactly (0, 0, 0, 1).  A twist is xi = (v, w),
linear part first, angular part second (6 numbers), and
  hat(xi) = [[ [w]x, v ], [0, 0]],   exp(xi) = matrix exponential of hat(xi).
Perturbations are on the right (body frame): T (+) xi = T exp(xi),
T2 (-) T1 = log(T1^-1 T2), d(T1, T2) = |T2 (-) T1| (Euclidean norm in R^6).
6x6 matrices (adjoint, Jacobians) are flat row-major lists of 36 acting on
(v, w) ordered twists.

Precision.  Every function computes at the ambient mpmath precision (importing
oracle raises mp.dps to at least 50) and raises it internally where a formula
cancels; inputs go through oracle.to_mp (exact for floats), outputs are flat
lists of mpf (se3_dist returns one mpf).

Jacobians.  tangent_jacobian(f, x, space_in, space_out) differentiates
  eps -> minus_out(f(plus_in(x, eps)), f(x))   at eps = 0
by central differences at raised precision (default 2 * mp.dps digits, step
h = 2^-round(dps log2(10) / 3), about 1e-33 at 100 digits); truncation ~h^2 and
rounding ~10^-dps / h are both ~1e-66, so the result (rounded to the ambient
precision) is accurate to ~1e-50 wherever f is smooth on a ball of radius >> h
(for functions involving log this means pi - theta >> h).  The named
Jacobians below are defined this way, directly from their definitions; the
*_series functions are independent closed forms (summed power series) that the
self-tests compare against.
"""
from mpmath import mp, mpf

import oracle  # noqa: F401  (sets mp.dps >= 50)
from oracle import _M, _flat, so3_exp, so3_hat, so3_log, so3_project, to_mp

__all__ = [
    "se3_compose", "se3_inverse", "se3_relative", "se3_act", "se3_act_dir",
    "se3_from_rt", "se3_to_rt", "se3_hat", "se3_vee", "se3_project", "se3_exp",
    "se3_exp_closed", "se3_log", "se3_plus", "se3_minus", "se3_dist", "se3_interp",
    "so3_interp", "se3_adjoint", "se3_ad", "tangent_jacobian", "group_jacobian",
    "so3_jac_right", "so3_jac_left", "so3_jac_right_inv", "so3_jac_left_inv",
    "se3_jac_right", "se3_jac_left", "se3_jac_right_inv", "se3_jac_left_inv",
    "so3_jac_left_series", "so3_jac_right_series", "so3_jac_left_inv_series",
    "so3_jac_right_inv_series", "se3_jac_left_series", "se3_jac_right_series",
    "se3_jac_left_inv_series", "se3_jac_right_inv_series",
    "so3_plus_jac", "so3_minus_jac", "so3_act_jac",
    "se3_plus_jac", "se3_minus_jac", "se3_act_jac",
]


# ------------------------------------------------------------------ helpers
def _norm(v):
    return mp.sqrt(sum(x * x for x in v))


def _scalar(s):
    """A number given as a scalar or as a list of one."""
    s = to_mp(s)
    assert len(s) == 1, s
    return s[0]


def _rt(T):
    """(R as a 3x3 mp.matrix, t as a 3x1 mp.matrix) from a flat 16 (bottom row unread)."""
    T = to_mp(T)
    assert len(T) == 16, len(T)
    return mp.matrix([T[0:3], T[4:7], T[8:11]]), mp.matrix([T[3], T[7], T[11]])


def _T(R, t):
    """Flat 16 of [[R, t], [0, 0, 0, 1]] from a 3x3 and a 3-vector (matrices or lists)."""
    R, t = to_mp(R), to_mp(t)
    z, o = mpf(0), mpf(1)
    return R[0:3] + [t[0]] + R[3:6] + [t[1]] + R[6:9] + [t[2]] + [z, z, z, o]


def _round(x):
    """Round a flat list (or a list of lists) to the ambient precision."""
    return [_round(e) if isinstance(e, list) else +e for e in x]


def _mat(a, n):
    """Flat row-major list of n*n -> n x n mp.matrix."""
    a = to_mp(a)
    assert len(a) == n * n, (len(a), n)
    return mp.matrix([a[n * i:n * i + n] for i in range(n)])


def _maxabs(A):
    return max(abs(A[i, j]) for i in range(A.rows) for j in range(A.cols))


# ---------------------------------------------------------------- group ops
def se3_compose(A, B):
    """A B = [[Ra Rb, Ra tb + ta], [0, 1]], flat 16."""
    Ra, ta = _rt(A)
    Rb, tb = _rt(B)
    return _T(_flat(Ra * Rb), _flat(Ra * tb + ta))


def se3_inverse(T):
    """T^-1 = [[R^T, -R^T t], [0, 1]] (exact for a rotation R; R used as given), flat 16."""
    R, t = _rt(T)
    return _T(_flat(R.T), _flat(-(R.T * t)))


def se3_relative(T2, T1):
    """T2 T1^-1, flat 16."""
    return se3_compose(T2, se3_inverse(T1))


def se3_act(T, p):
    """R p + t (a point), flat 3."""
    R, t = _rt(T)
    return _flat(R * mp.matrix(to_mp(p)) + t)


def se3_act_dir(T, d):
    """R d (a direction: the translation does not act), flat 3."""
    R, _ = _rt(T)
    return _flat(R * mp.matrix(to_mp(d)))


def se3_from_rt(R, t):
    """[[R, t], [0, 0, 0, 1]] from R (flat 9) and t (3), flat 16."""
    return _T(R, t)


def se3_to_rt(T):
    """R (flat 9) followed by t (3): 12 numbers."""
    R, t = _rt(T)
    return _flat(R) + _flat(t)


def se3_hat(xi):
    """hat(v, w) = [[ [w]x, v ], [0, 0, 0, 0]], flat 16."""
    xi = to_mp(xi)
    W = so3_hat(xi[3:6])
    z = mpf(0)
    return W[0:3] + [xi[0]] + W[3:6] + [xi[1]] + W[6:9] + [xi[2]] + [z, z, z, z]


def se3_vee(X):
    """(v, w) from a 4x4: v = last column (X03, X13, X23), w = (X21, X02, X10).
    Reads those six entries only, so vee(hat(xi)) = xi."""
    X = to_mp(X)
    return [X[3], X[7], X[11], X[9], X[2], X[4]]


def se3_project(T):
    """T with its rotation block replaced by the nearest rotation (oracle.so3_project)."""
    R, t = _rt(T)
    return _T(so3_project(_flat(R)), _flat(t))


# ------------------------------------------------------------------ exp/log
def se3_exp(xi):
    """exp(hat xi) = sum_n hat(xi)^n / n!, summed to convergence.
    hat(xi)^n = [[W^n, W^(n-1) v], [0, 0]] (W = [w]x, theta = |w|), so the n-th term
    is bounded by (theta^n + theta^(n-1) |v|) / n! <= max(1, |v|) e^theta.  The sum
    is formed with 10 + theta/ln 10 + log10(1 + |v|) guard digits (absolute error
    ~10^-(dps+10)) and stops once n >= 2 theta and that bound is below the working
    epsilon (the tail is then at most twice the bound).  w = 0 gives [[I, v], [0, 1]]
    exactly."""
    xi = to_mp(xi)
    th, nv = _norm(xi[3:6]), _norm(xi[0:3])
    g = 10 + int(mp.ceil(th / mp.ln(10))) + int(mp.ceil(mp.log10(1 + nv)))
    with mp.workdps(mp.dps + g):
        X = _mat(se3_hat(xi), 4)
        S, P = mp.eye(4), mp.eye(4)
        r_prev, n = mpf(1), 0                     # r_n = theta^n / n!
        while True:
            n += 1
            P = P * X / n
            S += P
            r = r_prev * th / n
            bound = r + r_prev * nv / n
            r_prev = r
            if n >= 2 * th and bound < mp.eps:
                break
        out = _flat(S)
    return _round(out)


def _c1(th):
    """(1 - cos th) / th^2 = sinc(th/2)^2 / 2 (no cancellation)."""
    return mp.sinc(th / 2) ** 2 / 2


def _c2(th):
    """(th - sin th) / th^3 = (1 - sinc th) / th^2; the alternating series
    sum_k (-1)^k th^(2k) / (2k+3)! below th = 1 (no cancellation), the formula above."""
    if th >= 1:
        return (1 - mp.sinc(th)) / th ** 2
    s, term, k = mpf(0), mpf(1) / 6, 0
    while abs(term) > mp.eps * s / 4 or k == 0:
        s += term
        k += 1
        term = -term * th * th / ((2 * k + 2) * (2 * k + 3))
    return s


def se3_exp_closed(xi):
    """Closed form of exp(xi): R = exp(w) (Rodrigues, oracle.so3_exp), t = V v with
    V = I + (1 - cos th)/th^2 W + (th - sin th)/th^3 W^2 (the left Jacobian of SO(3)).
    A second implementation of se3_exp, for cross-checks."""
    xi = to_mp(xi)
    v, w = xi[0:3], xi[3:6]
    with mp.workdps(mp.dps + 10):
        th, W = _norm(w), _M(so3_hat(w))
        V = mp.eye(3) + _c1(th) * W + _c2(th) * (W * W)
        t = _flat(V * mp.matrix(v))
    return _round(_T(so3_exp(w), t))


def se3_log(T):
    """xi = (v, w) with exp(xi) = T and |w| <= pi.
    w = oracle.so3_log(R) (R projected to SO(3) first; accurate near 0 and pi), then
    v solves t = V(w) v, V(w) = sum_n [w]x^n / (n+1)! the left Jacobian of SO(3)
    (in closed form, as in se3_exp_closed; the self-tests compare it with the
    series, so3_jac_left_series), by LU at 10 extra digits; for |w| <= pi the singular values
    of V lie in [2/pi, 1], so this is well conditioned.  t is used as given.
    At theta = pi exactly, (v, w) and (V(-w)^-1 t, -w) are both logs of T, of equal
    norm; the returned w follows so3_log's rule (its largest-magnitude component is
    positive, the first such index on a tie) and v is the one that goes with it."""
    R, t = _rt(T)
    w = so3_log(_flat(R))
    with mp.workdps(mp.dps + 10):
        th, W = _norm(w), _M(so3_hat(w))
        V = mp.eye(3) + _c1(th) * W + _c2(th) * (W * W)    # the closed form of the series
        v = _flat(mp.lu_solve(V, t))
    return _round(v) + w


def se3_plus(T, xi):
    """T (+) xi = T exp(xi), T used as given, flat 16; exp by its closed form
    (se3_exp_closed, which the self-tests hold to the summed series)."""
    return se3_compose(T, se3_exp_closed(xi))


def se3_minus(T2, T1):
    """T2 (-) T1 = log(T1^-1 T2), the rotation blocks of T1, T2 first projected to SO(3)."""
    return se3_log(se3_compose(se3_inverse(se3_project(T1)), se3_project(T2)))


def se3_dist(T1, T2):
    """d(T1, T2) = |log(T1^-1 T2)| (Euclidean norm of the 6-vector), an mpf."""
    return _norm(se3_minus(T2, T1))


def se3_interp(T1, T2, s):
    """T1 exp(s log(T1^-1 T2)) (s a number or a list of one); s = 0 gives T1 (as
    given), s = 1 gives T2 (projected)."""
    s = _scalar(s)
    return se3_plus(T1, [s * x for x in se3_minus(T2, T1)])


def so3_interp(R1, R2, s):
    """R1 exp(s log(R1^T R2)), flat 9 (oracle.so3_minus projects R1 and R2)."""
    s = _scalar(s)
    return oracle.so3_plus(R1, [s * x for x in oracle.so3_minus(R2, R1)])


def se3_adjoint(T):
    """Ad_T = [[R, [t]x R], [0, R]] (6x6 on (v, w)), the matrix with
    T exp(xi) T^-1 = exp(Ad_T xi); flat 36."""
    R, t = _rt(T)
    tR = _M(so3_hat(_flat(t))) * R
    A = mp.zeros(6, 6)
    for i in range(3):
        for j in range(3):
            A[i, j] = A[i + 3, j + 3] = R[i, j]
            A[i, j + 3] = tR[i, j]
    return _flat(A)


def se3_ad(xi):
    """ad_xi = [[ [w]x, [v]x ], [0, [w]x ]] (6x6 on (v, w)): ad_xi eta = vee([hat xi, hat eta]);
    Ad_exp(xi) = exp(ad_xi).  Flat 36."""
    xi = to_mp(xi)
    W, Vx = _M(so3_hat(xi[3:6])), _M(so3_hat(xi[0:3]))
    A = mp.zeros(6, 6)
    for i in range(3):
        for j in range(3):
            A[i, j] = A[i + 3, j + 3] = W[i, j]
            A[i, j + 3] = Vx[i, j]
    return _flat(A)


# ------------------------------------------------------- tangent Jacobians
def _vec_plus(x, e):
    return [a + b for a, b in zip(x, e)]


def _vec_minus(y, y0):
    return [a - b for a, b in zip(to_mp(y), to_mp(y0))]


SPACES = {
    # name: (plus(x, eps), minus(y, y0), tangent dimension or None = len(x))
    "vec": (_vec_plus, _vec_minus, None),
    "so3": (lambda R, e: oracle.so3_plus(R, e), lambda y, y0: oracle.so3_minus(y, y0), 3),
    "so3_left": (lambda R, e: oracle.so3_compose(so3_exp(e), R),
                 lambda y, y0: so3_log(oracle.so3_compose(y, oracle.so3_inverse(y0))), 3),
    "se3": (se3_plus, se3_minus, 6),
    "se3_left": (lambda T, e: se3_compose(se3_exp(e), T),
                 lambda y, y0: se3_log(se3_relative(se3_project(y), se3_project(y0))), 6),
}


def tangent_jacobian(f, x, space_in="vec", space_out="vec", h=None, dps=None):
    """J (rows = output tangent components, columns = input tangent components) with
      minus_out(f(plus_in(x, eps)), f(x)) = J eps + O(eps^2),
    i.e. the derivative of the map eps -> minus_out(f(x (+) eps), f(x)) at eps = 0.
    Spaces (names in SPACES, or a tuple (plus, minus, dim)):
      "vec"      x + eps, y - y0 (plain vectors, any length)
      "so3"      R exp(eps), log(R0^T R)              (right perturbation, 3)
      "so3_left" exp(eps) R, log(R R0^T)              (left perturbation, 3)
      "se3"      T exp(eps), log(T0^-1 T)             (right, 6, eps = (v, w))
      "se3_left" exp(eps) T, log(T T0^-1)             (left, 6)
    Central differences (m(+h e_k) - m(-h e_k)) / (2h), m(eps) = minus_out(...), at
    `dps` digits (default 2 * mp.dps) with h = 2^-round(dps log2(10) / 3) (a power of
    two, so x + h is exact for double inputs): truncation ~h^2 |m'''|/6 and rounding
    ~10^-dps/h, both ~10^(-2 dps/3).  The result is rounded to the ambient precision.
    Valid where m is smooth within a radius >> h (log-based maps: pi - theta >> h)."""
    p_in = SPACES[space_in] if isinstance(space_in, str) else space_in
    m_out = SPACES[space_out] if isinstance(space_out, str) else space_out
    plus, minus = p_in[0], m_out[1]
    dps = 2 * mp.dps if dps is None else dps
    with mp.workdps(dps):
        x = to_mp(x)
        n = p_in[2] if p_in[2] is not None else len(x)
        h = mpf(2) ** (-int(mp.nint(dps * mp.log(10, 2) / 3))) if h is None else mpf(h)
        y0 = to_mp(f(x))
        cols = []
        for k in range(n):
            e = [mpf(0)] * n
            e[k] = h
            yp = to_mp(f(plus(x, e)))
            e[k] = -h
            ym = to_mp(f(plus(x, e)))
            dp, dm = to_mp(minus(yp, y0)), to_mp(minus(ym, y0))
            cols.append([(a - b) / (2 * h) for a, b in zip(dp, dm)])
        J = [[col[i] for col in cols] for i in range(len(cols[0]))]
    return _round(J)


group_jacobian = tangent_jacobian   # the same helper under its other name


def _flatJ(J):
    return [v for row in J for v in row]


def _inv_flat(J, n):
    """Inverse of a flat n x n matrix, at 10 extra digits, flat."""
    with mp.workdps(mp.dps + 10):
        out = _flat(mp.inverse(_mat(J, n)))
    return _round(out)


def so3_jac_right(w):
    """Jr(w) with exp(w + d) = exp(w) exp(Jr d) + O(d^2): the derivative of
    d -> log(exp(w)^T exp(w + d)), numerically (tangent_jacobian).  Flat 9."""
    return _flatJ(tangent_jacobian(so3_exp, w, "vec", "so3"))


def so3_jac_left(w):
    """Jl(w) with exp(w + d) = exp(Jl d) exp(w): the derivative of
    d -> log(exp(w + d) exp(w)^T), numerically.  Flat 9."""
    return _flatJ(tangent_jacobian(so3_exp, w, "vec", "so3_left"))


def so3_jac_right_inv(w):
    """Jr(w)^-1 (matrix inverse of so3_jac_right; defined unless |w| = 2 pi k, k >= 1).
    For |w| < pi it is also the derivative of e -> log(exp(w) exp(e)).  Flat 9."""
    return _inv_flat(so3_jac_right(w), 3)


def so3_jac_left_inv(w):
    """Jl(w)^-1 (matrix inverse of so3_jac_left).  Flat 9."""
    return _inv_flat(so3_jac_left(w), 3)


def se3_jac_right(xi):
    """Jr(xi) with exp(xi + d) = exp(xi) exp(Jr d) (xi, d = (v, w)), numerically.  Flat 36."""
    return _flatJ(tangent_jacobian(se3_exp, xi, "vec", "se3"))


def se3_jac_left(xi):
    """Jl(xi) with exp(xi + d) = exp(Jl d) exp(xi), numerically.  Flat 36."""
    return _flatJ(tangent_jacobian(se3_exp, xi, "vec", "se3_left"))


def se3_jac_right_inv(xi):
    """Jr(xi)^-1 (matrix inverse of se3_jac_right).  Flat 36."""
    return _inv_flat(se3_jac_right(xi), 6)


def se3_jac_left_inv(xi):
    """Jl(xi)^-1 (matrix inverse of se3_jac_left).  Flat 36."""
    return _inv_flat(se3_jac_left(xi), 6)


# ------------------------------------------------ closed forms (power series)
def _power_series(A, coef, major, rho):
    """sum_n coef(n) A^n for a square mp.matrix A whose eigenvalues have modulus <= rho
    (plus a nilpotent part), at 10 + rho/ln 10 + log10(1 + max|A|) guard digits.
    major(n) >= |coef(n)| is a majorant that decreases geometrically; the sum stops
    when major(n) max|A^n| is below the working epsilon for two consecutive n past
    n = 2 rho + 2 (powers grow at most like n rho^n there)."""
    g = 10 + int(mp.ceil(rho / mp.ln(10))) + int(mp.ceil(mp.log10(1 + _maxabs(A))))
    with mp.workdps(mp.dps + g):
        P = mp.eye(A.rows)
        S = coef(0) * P
        n, small = 0, 0
        while small < 2:
            n += 1
            P = P * A
            c = coef(n)
            if c:
                S += c * P
            small = small + 1 if (n > 2 * rho + 2 and major(n) * _maxabs(P) < mp.eps) else 0
        out = _flat(S)
    return _round(out)


def _phi1(A, rho):
    """sum_n A^n / (n+1)!."""
    return _power_series(A, lambda n: 1 / mp.factorial(n + 1),
                         lambda n: 1 / mp.factorial(n + 1), rho)


def _phi1_inverse(A, rho):
    """(sum_n A^n/(n+1)!)^-1 = (A/(e^A - 1)) = sum_n B_n A^n / n! (B_1 = -1/2), for
    spectral radius rho < 2 pi, as the inverse (at 10 extra digits) of the
    factorially converging sum: near rho = pi the Bernoulli series' terms shrink
    only like (rho / 2 pi)^n, four times as many of them."""
    if not rho < 2 * mp.pi:
        raise ValueError("inverse of (e^A - 1)/A: theta >= 2 pi")
    return _inv_flat(_phi1(A, rho), A.rows)


def so3_jac_left_series(w):
    """Jl(w) = sum_n [w]x^n / (n+1)! (closed form of so3_jac_left), flat 9."""
    w = to_mp(w)
    return _phi1(_M(so3_hat(w)), _norm(w))


def so3_jac_right_series(w):
    """Jr(w) = Jl(-w) = sum_n (-[w]x)^n / (n+1)!, flat 9."""
    return so3_jac_left_series([-x for x in to_mp(w)])


def so3_jac_left_inv_series(w):
    """Jl(w)^-1 = sum_n B_n [w]x^n / n! (Bernoulli numbers, B_1 = -1/2; |w| < 2 pi), flat 9."""
    w = to_mp(w)
    return _phi1_inverse(_M(so3_hat(w)), _norm(w))


def so3_jac_right_inv_series(w):
    """Jr(w)^-1 = Jl(-w)^-1, flat 9."""
    return so3_jac_left_inv_series([-x for x in to_mp(w)])


def se3_jac_left_series(xi):
    """Jl(xi) = sum_n ad_xi^n / (n+1)! (se3_ad), flat 36."""
    xi = to_mp(xi)
    return _phi1(_mat(se3_ad(xi), 6), _norm(xi[3:6]))


def se3_jac_right_series(xi):
    """Jr(xi) = Jl(-xi), flat 36."""
    return se3_jac_left_series([-x for x in to_mp(xi)])


def se3_jac_left_inv_series(xi):
    """Jl(xi)^-1 = sum_n B_n ad_xi^n / n! (|w| < 2 pi), flat 36."""
    xi = to_mp(xi)
    return _phi1_inverse(_mat(se3_ad(xi), 6), _norm(xi[3:6]))


def se3_jac_right_inv_series(xi):
    """Jr(xi)^-1 = Jl(-xi)^-1, flat 36."""
    return se3_jac_left_inv_series([-x for x in to_mp(xi)])


# ------------------------------------------------- Jacobians of operations
def so3_plus_jac(R, w):
    """J_R (9) + J_w (9) of Rn = R (+) w = R exp(w), numerically from the definitions
    (R exp(e)) (+) w = Rn exp(J_R e) and R (+) (w + d) = Rn exp(J_w d).
    (Closed forms: J_R = exp(w)^T, J_w = Jr(w).)"""
    JR = tangent_jacobian(lambda X: oracle.so3_plus(X, w), R, "so3", "so3")
    Jw = tangent_jacobian(lambda u: oracle.so3_plus(R, u), w, "vec", "so3")
    return _flatJ(JR) + _flatJ(Jw)


def so3_minus_jac(R2, R1):
    """J_R2 (9) + J_R1 (9) of w = R2 (-) R1 = log(R1^T R2), numerically from
    w(R2 exp(e), R1) = w + J_R2 e and w(R2, R1 exp(e)) = w + J_R1 e.
    (Closed forms: J_R2 = Jr(w)^-1, J_R1 = -Jl(w)^-1; needs pi - |w| >> 1e-33.)"""
    J2 = tangent_jacobian(lambda X: oracle.so3_minus(X, R1), R2, "so3", "vec")
    J1 = tangent_jacobian(lambda X: oracle.so3_minus(R2, X), R1, "so3", "vec")
    return _flatJ(J2) + _flatJ(J1)


def so3_act_jac(R, p):
    """J_R (9) = d(R exp(e) p)/de and J_p (9) = d(R p)/dp, numerically.
    (Closed forms: J_R = -R [p]x, J_p = R.)"""
    JR = tangent_jacobian(lambda X: oracle.so3_act(X, p), R, "so3", "vec")
    Jp = tangent_jacobian(lambda q: oracle.so3_act(R, q), p, "vec", "vec")
    return _flatJ(JR) + _flatJ(Jp)


def se3_plus_jac(T, xi):
    """J_T (36) + J_xi (36) of Tn = T exp(xi), numerically from
    (T exp(e)) (+) xi = Tn exp(J_T e) and T (+) (xi + d) = Tn exp(J_xi d).
    (Closed forms: J_T = Ad_exp(xi)^-1 = Ad_exp(-xi), J_xi = Jr(xi).)"""
    JT = tangent_jacobian(lambda X: se3_plus(X, xi), T, "se3", "se3")
    Jx = tangent_jacobian(lambda u: se3_plus(T, u), xi, "vec", "se3")
    return _flatJ(JT) + _flatJ(Jx)


def se3_minus_jac(T2, T1):
    """J_T2 (36) + J_T1 (36) of xi = T2 (-) T1 = log(T1^-1 T2), numerically from
    xi(T2 exp(e), T1) = xi + J_T2 e and xi(T2, T1 exp(e)) = xi + J_T1 e.
    (Closed forms: J_T2 = Jr(xi)^-1, J_T1 = -Jl(xi)^-1; needs pi - |w| >> 1e-33.)"""
    J2 = tangent_jacobian(lambda X: se3_minus(X, T1), T2, "se3", "vec")
    J1 = tangent_jacobian(lambda X: se3_minus(T2, X), T1, "se3", "vec")
    return _flatJ(J2) + _flatJ(J1)


def se3_act_jac(T, p):
    """J_T (18, 3x6) = d(T exp(e) p)/de (e = (v, w)) and J_p (9) = R, numerically.
    (Closed forms: J_T = [R, -R [p]x], J_p = R.)"""
    JT = tangent_jacobian(lambda X: se3_act(X, p), T, "se3", "vec")
    Jp = tangent_jacobian(lambda q: se3_act(T, q), p, "vec", "vec")
    return _flatJ(JT) + _flatJ(Jp)
