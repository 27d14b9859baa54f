"""High-precision mpmath reference ("oracle") for the SO(3) functions.

Written from the math alone (conventions.md and seed 000), independent of
derive/ and generated/.  Conventions: active rotations X = R x; a 3x3 matrix is
a flat row-major list, R[3*i + j] = R_ij; R (+) w = R exp(w) and
R2 (-) R1 = log(R1^T R2) (right / body-frame perturbations);
dist(R1, R2) = |log(R1^T R2)|.

Precision.  Every function computes at the ambient mpmath precision; importing
this module raises mp.dps to at least DPS = 50.  `with precision(60): ...`
(an alias of mp.workdps) raises it for a block.  jacobian() and hessian()
raise it themselves (default max(60, mp.dps + 10)).

Inputs go through to_mp(), which converts Python/NumPy floats *exactly* (a
double is a dyadic rational and an mpf holds it exactly), so the oracle
evaluates each function at exactly the numbers a C function receives.
Outputs are flat lists of mpf (so3_dist returns one mpf); to_float() rounds.
"""
import mpmath
from mpmath import mp, mpf

DPS = 50
if mp.dps < DPS:
    mp.dps = DPS


def precision(dps):
    """Context manager: compute with `dps` decimal digits inside the block."""
    return mp.workdps(dps)


def _flatten(x):
    if isinstance(x, mpmath.matrix):
        return [x[i, j] for i in range(x.rows) for j in range(x.cols)]
    if getattr(x, "ndim", None) == 0:                 # 0-d numpy array
        return [x.item()]
    if isinstance(x, (str, bytes)) or not hasattr(x, "__iter__"):
        return [x]
    return [v for e in x for v in _flatten(e)]


def to_mp(x):
    """Flat list of mpf from a scalar, a (nested) list/tuple, a numpy array or an
    mp.matrix (row-major).  Floats (also numpy float32/64) and ints are converted
    exactly; mpmath constants such as mp.pi and strings are rounded to mp.dps."""
    return [mpf(v) for v in _flatten(x)]   # exact for float/int; numpy via npconvert


def to_float(x):
    """Round an mpf or a (nested) list of mpf to Python floats (flat list)."""
    if isinstance(x, mpf):
        return float(x)
    return [float(v) for v in _flatten(x)]


def max_abs_diff(a, b):
    """max_i |a_i - b_i| as an mpf (inputs as accepted by to_mp)."""
    a, b = to_mp(a), to_mp(b)
    assert len(a) == len(b), (len(a), len(b))
    return max(abs(x - y) for x, y in zip(a, b))


def _M(a):
    """Flat row-major list of 9 -> 3x3 mp.matrix."""
    a = to_mp(a)
    return mp.matrix([a[0:3], a[3:6], a[6:9]])


def _flat(M):
    return [M[i, j] for i in range(M.rows) for j in range(M.cols)]


# --------------------------------------------------------------------- so(3)
def so3_hat(w):
    """hat(w) = [[0,-w3,w2],[w3,0,-w1],[-w2,w1,0]] (seed 000 eq. 4), flat 9."""
    w1, w2, w3 = to_mp(w)
    z = mpf(0)
    return [z, -w3, w2, w3, z, -w1, -w2, w1, z]


def so3_vee(W):
    """vee(W) = (W_21, W_02, W_10) = (W[7], W[2], W[3]).  Reads those three
    entries only; no antisymmetrisation, so vee(hat(w)) = w."""
    W = to_mp(W)
    return [W[7], W[2], W[3]]


def so3_exp(w):
    """Rodrigues: exp(hat w) = I + A W + B W^2, theta = |w|, with
    A = sin(t)/t = sinc(t) and B = (1 - cos t)/t^2 = sinc(t/2)^2 / 2.
    Both are even analytic functions of t, evaluated without cancellation, so the
    result is accurate (and smooth under finite differences) at t = 0 and tiny t."""
    w = to_mp(w)
    t = mp.sqrt(sum(x * x for x in w))
    A = mp.sinc(t)
    B = mp.sinc(t / 2) ** 2 / 2
    W = _M(so3_hat(w))
    return _flat(mp.eye(3) + A * W + B * (W * W))


def so3_project(R):
    """Nearest rotation (Frobenius norm): the orthogonal polar factor
    R (R^T R)^(-1/2), computed by Newton's iteration X <- (X + X^-T)/2, which
    converges quadratically (2-4 steps from a double-rounded rotation).
    Raises ValueError if det R <= 0 (no nearby rotation)."""
    X = _M(R)
    if not mp.det(X) > 0:
        raise ValueError("so3_project: det(R) <= 0")
    for _ in range(100):
        Xn = (X + mp.inverse(X).T) / 2
        step = mp.mnorm(Xn - X, 1)
        X = Xn
        if step <= 100 * mp.eps:
            break
    return _flat(X)


def so3_log(R, project=True):
    """w with exp(w) = R and |w| <= pi (seed 000 sec. 1.3), R first projected to
    SO(3) (so3_project) since a double-rounded R is not exactly orthogonal.

    With R = c I + s hat(u) + (1 - c) u u^T (c = cos t, s = sin t):
      a = vee(R - R^T)/2 = s u,  c = (tr R - 1)/2,  t = atan2(|a|, c).
    * c >= 0 (t <= pi/2): w = (t / |a|) a, and w = 0 if a = 0.  t/|a| is the
      ratio of two relatively accurate numbers, so tiny t is exact to precision.
    * c < 0 (t > pi/2, including t -> pi): u u^T = ((R + R^T)/2 - c I)/(1 - c);
      u = column k / sqrt(diag k), k = largest diagonal entry, sign chosen so
      u . a >= 0; w = t u.  Absolute error ~ eps even at pi - 1e-12.
    * t = pi exactly (a = 0, w and -w both valid): the returned w has its
      largest-magnitude component positive (on a tie, the first such index).
    Off SO(3), derivatives w.r.t. the 9 entries are those of log(project(R)):
    symmetric perturbations R -> R + R S (S = S^T) have zero first derivative."""
    Q = _M(so3_project(R) if project else R)
    a = [(Q[2, 1] - Q[1, 2]) / 2, (Q[0, 2] - Q[2, 0]) / 2, (Q[1, 0] - Q[0, 1]) / 2]
    s = mp.sqrt(sum(x * x for x in a))
    c = (Q[0, 0] + Q[1, 1] + Q[2, 2] - 1) / 2
    t = mp.atan2(s, c)
    if c >= 0:
        k = t / s if s != 0 else mpf(1)
        return [k * x for x in a]
    B = [[((Q[i, j] + Q[j, i]) / 2 - (c if i == j else 0)) / (1 - c)
          for j in range(3)] for i in range(3)]
    k = max(range(3), key=lambda i: (B[i][i], -i))
    u = [B[i][k] / mp.sqrt(B[k][k]) for i in range(3)]
    if sum(x * y for x, y in zip(u, a)) < 0:
        u = [-x for x in u]
    return [t * x for x in u]


def so3_compose(A, B):
    """A B (exact product of the given matrices), flat 9."""
    return _flat(_M(A) * _M(B))


def so3_inverse(R):
    """R^T (the inverse of a rotation), flat 9."""
    return _flat(_M(R).T)


def so3_act(R, p):
    """R p, flat 3."""
    return _flat(_M(R) * mp.matrix(to_mp(p)))


def so3_plus(R, w):
    """R (+) w = R exp(w) (seed 000 sec. 5), R used as given (no projection)."""
    return so3_compose(R, so3_exp(w))


def so3_minus(R2, R1):
    """R2 (-) R1 = log(R1^T R2), with R1 and R2 each projected to SO(3) first."""
    return so3_log(so3_compose(so3_inverse(so3_project(R1)), so3_project(R2)))


def so3_dist(R1, R2):
    """|log(R1^T R2)| (seed 000 sec. 4), an mpf."""
    return mp.sqrt(sum(x * x for x in so3_minus(R2, R1)))


# --------------------------------------------------------------- derivatives
def _default_dps(dps):
    return dps if dps is not None else max(60, mp.dps + 10)


def jacobian(f, x, h=None, dps=None):
    """J[i][k] = d f_i / d x_k (rows = outputs, columns = inputs) by central
    differences (f(x + h e_k) - f(x - h e_k)) / (2h) at `dps` digits (default
    max(60, mp.dps + 10)) with h = 10^-(dps//3) (1e-20 at 60 digits): truncation
    ~h^2 |f'''|, rounding ~eps/h, both ~1e-40.  f maps a flat list of mpf to a
    flat list (or a scalar, giving one row); x is converted with to_mp."""
    dps = _default_dps(dps)
    with mp.workdps(dps):
        x = to_mp(x)
        h = mpf(10) ** (-(dps // 3)) if h is None else mpf(h)
        cols = []
        for k in range(len(x)):
            xp, xm = list(x), list(x)
            xp[k] += h
            xm[k] -= h
            d = xp[k] - xm[k]                    # exact (Sterbenz): the true step
            fp, fm = to_mp(f(xp)), to_mp(f(xm))
            cols.append([(p - m) / d for p, m in zip(fp, fm)])
        return [[col[i] for col in cols] for i in range(len(cols[0]))] if cols else []


def hessian(f, x, h=None, dps=None):
    """H[k][i][j] = d^2 f_k / dx_i dx_j, one n x n list of lists per output k:
      i != j: (f(+h_i +h_j) - f(+h_i -h_j) - f(-h_i +h_j) + f(-h_i -h_j)) / (4h^2)
      i == j: (f(x + 2h e_i) - 2 f(x) + f(x - 2h e_i)) / (4h^2)
    at `dps` digits (default max(60, mp.dps + 10)), h = 10^-(dps//4) (1e-15 at 60
    digits): truncation ~h^2 |f''''|, rounding ~eps/h^2, both ~1e-30.
    Near theta = pi, log jumps from w to -w, so every sample must stay on one side:
    2h < pi - theta here (h < pi - theta for jacobian).  Below pi - theta ~ 1e-14
    pass a smaller h and a larger dps.  At theta = pi exactly it is one-sided."""
    dps = _default_dps(dps)
    with mp.workdps(dps):
        x = to_mp(x)
        n = len(x)
        h = mpf(10) ** (-(dps // 4)) if h is None else mpf(h)

        def F(*steps):                           # f at x + sum(sign * h e_i)
            y = list(x)
            for i, sgn in steps:
                y[i] += sgn * h
            return to_mp(f(y))

        f0 = F()
        m = len(f0)
        H = [[[None] * n for _ in range(n)] for _ in range(m)]
        for i in range(n):
            fp, fm = F((i, 2)), F((i, -2))
            for k in range(m):
                H[k][i][i] = (fp[k] - 2 * f0[k] + fm[k]) / (4 * h * h)
            for j in range(i + 1, n):
                pp, pm = F((i, 1), (j, 1)), F((i, 1), (j, -1))
                mp_, mm = F((i, -1), (j, 1)), F((i, -1), (j, -1))
                for k in range(m):
                    H[k][i][j] = H[k][j][i] = (pp[k] - pm[k] - mp_[k] + mm[k]) / (4 * h * h)
        return H


# ===================================================== rotation parametrisations
# Written from seed 001 (sec. 1.3.2, 1.6.1: eq. 1.14-1.16, 1.49-1.53) and
# conventions.md, independently of derive/ and generated/.  Same conventions as
# above: flat row-major lists of mpf, active rotations, ambient precision.
#
#   Cayley / Rodrigues vector  b = tan(phi/2) s,  R = (I - B)^-1 (I + B), B = hat(b)
#   quaternion                 q = (w, x, y, z), Hamilton product, R(q) = eq. 1.53
#                              divided by |q|^2 (so R(q) = R(q/|q|) = R(-q))
#   Euler angles               intrinsic, named by the axes in order of application:
#                              euler_xyz(a) is R = X(a0) Y(a1) Z(a2) (eq. 1.49-1.50);
#                              = SciPy Rotation.from_euler("XYZ", a) (upper case)
#   axis-angle                 R = exp(angle * axis / |axis|)
# Every R -> parameters function first projects R to SO(3) (so3_project).

def _norm(v):
    return mp.sqrt(sum(x * x for x in v))


def _dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _largest_positive(v):
    """v or -v, whichever has its largest-magnitude component positive (on a tie
    the first such index)."""
    k = max(range(len(v)), key=lambda i: (abs(v[i]), -i))
    return [-x for x in v] if v[k] < 0 else list(v)


# ------------------------------------------------------------------- Cayley
def cayley_to_rot(b):
    """R = (I - B)^-1 (I + B), B = hat(b) (seed 001 eq. 1.16), by mpmath matrix
    inversion.  det(I - B) = 1 + |b|^2 > 0, so it is defined for every b; the
    condition number of I - B grows like |b|, so log10(1 + |b|) + 10 guard digits
    are added and the result is rounded back to the ambient precision."""
    b = to_mp(b)
    extra = int(mp.log10(1 + _norm(b))) + 10
    with mp.workdps(mp.dps + extra):
        B = _M(so3_hat(b))
        I = mp.eye(3)
        R = _flat(mp.inverse(I - B) * (I + B))
    return [+x for x in R]


def rot_to_cayley(R):
    """b = tan(phi/2) s of Q = so3_project(R):  b = vee(Q - Q^T) / (1 + tr Q)
    (vee(Q - Q^T) = 2 sin(phi) s, 1 + tr Q = 2 (1 + cos phi), their ratio is
    sin/(1 + cos) = tan(phi/2)).  Raises ValueError if 1 + tr Q <= 0 (phi = pi,
    b infinite).  Near pi, b ~ 1/(pi - phi) and its relative error ~ eps/(pi-phi)^2
    is that of the problem (1 + tr Q is known to absolute ~eps only)."""
    Q = _M(so3_project(R))
    d = 1 + Q[0, 0] + Q[1, 1] + Q[2, 2]
    if not d > 0:
        raise ValueError("rot_to_cayley: rotation by pi (1 + tr R <= 0)")
    return [(Q[2, 1] - Q[1, 2]) / d, (Q[0, 2] - Q[2, 0]) / d, (Q[1, 0] - Q[0, 1]) / d]


# --------------------------------------------------------------- quaternions
def quat_to_rot(q):
    """R(q) of seed 001 eq. 1.53 divided by |q|^2, for any non-zero q = (w,x,y,z);
    R(q) = R(-q) = R(k q).  Raises ValueError for q = 0."""
    c0, c1, c2, c3 = to_mp(q)
    n2 = c0 * c0 + c1 * c1 + c2 * c2 + c3 * c3
    if n2 == 0:
        raise ValueError("quat_to_rot: zero quaternion")
    R = [c0 * c0 + c1 * c1 - c2 * c2 - c3 * c3, 2 * (c1 * c2 - c0 * c3), 2 * (c1 * c3 + c0 * c2),
         2 * (c1 * c2 + c0 * c3), c0 * c0 - c1 * c1 + c2 * c2 - c3 * c3, 2 * (c2 * c3 - c0 * c1),
         2 * (c1 * c3 - c0 * c2), 2 * (c2 * c3 + c0 * c1), c0 * c0 - c1 * c1 - c2 * c2 + c3 * c3]
    return [x / n2 for x in R]


def quat_exp(w):
    """Unit quaternion of the rotation vector w: (cos(t/2), sin(t/2) w/t), t = |w|,
    so quat_to_rot(quat_exp(w)) = so3_exp(w).  sin(t/2)/t = sinc(t/2)/2, so tiny t
    is exact and t = 0 gives (1, 0, 0, 0) exactly."""
    w = to_mp(w)
    t = _norm(w)
    k = mp.sinc(t / 2) / 2
    return [mp.cos(t / 2)] + [k * x for x in w]


def rot_to_quat(R):
    """Unit quaternion q = (w, x, y, z) of Q = so3_project(R) with w >= 0, from the
    rotation vector v = so3_log(Q) = t u (t in [0, pi]):  q = (cos(t/2), sin(t/2) u),
    the vector part as sinc(t/2)/2 * v (exact for tiny t).  For t > pi/2 the scalar
    part is taken as |a| / (2 sin(t/2)) with a = vee(Q - Q^T)/2 = sin(t) u (equal to
    cos(t/2), absolute error ~eps, and exactly 0 when a = 0).  At t = pi exactly
    (w = 0) q and -q are both valid: the returned q = (0, u) has its largest-magnitude
    component positive (so3_log's rule)."""
    Qf = so3_project(R)
    v = so3_log(Qf, project=False)
    t = _norm(v)
    Q = _M(Qf)
    if t > mp.pi / 2:
        a = [(Q[2, 1] - Q[1, 2]) / 2, (Q[0, 2] - Q[2, 0]) / 2, (Q[1, 0] - Q[0, 1]) / 2]
        w = _norm(a) / (2 * mp.sin(t / 2))
    else:
        w = mp.cos(t / 2)
    k = mp.sinc(t / 2) / 2
    q = [w] + [k * x for x in v]
    if w == 0:
        q = _largest_positive(q)
    return q


def quat_mul(p, q):
    """Hamilton product p q = (p0 q0 - pv.qv, p0 qv + q0 pv + pv x qv), flat 4."""
    p, q = to_mp(p), to_mp(q)
    pv, qv = p[1:], q[1:]
    c = _cross(pv, qv)
    return [p[0] * q[0] - _dot(pv, qv)] + [p[0] * qv[i] + q[0] * pv[i] + c[i] for i in range(3)]


def quat_conj(q):
    """(w, -x, -y, -z)."""
    w, x, y, z = to_mp(q)
    return [w, -x, -y, -z]


def quat_normalize(q):
    """q / |q|; raises ValueError for q = 0."""
    q = to_mp(q)
    n = _norm(q)
    if n == 0:
        raise ValueError("quat_normalize: zero quaternion")
    return [x / n for x in q]


def quat_act(q, p):
    """R(q) p for any non-zero q (= q (0, p) q* / |q|^2), flat 3."""
    return so3_act(quat_to_rot(q), p)


def quat_log(q):
    """Rotation vector v of R(q), |v| <= pi, for any non-zero q = (w, u):
    t = 2 atan2(|u|, |w|), v = sign(w) t u/|u|; v = 0 if u = 0; at w = 0 (t = pi)
    v = t u/|u| = pi u/|u|.  t/|u| is a ratio of relatively accurate numbers, so
    tiny |u| is exact (t/|u| -> 2/|w|).  Raises ValueError for q = 0."""
    w, x, y, z = to_mp(q)
    u = [x, y, z]
    n = _norm(u)
    if n == 0:
        if w == 0:
            raise ValueError("quat_log: zero quaternion")
        return [mpf(0)] * 3
    t = 2 * mp.atan2(n, abs(w))
    k = (-t if w < 0 else t) / n
    return [k * e for e in u]


def quat_slerp(p, q, s):
    """|p| slerp(P, Q, s) with P = p/|p|, Q = q/|q|, shortest path (Q -> -Q if
    P.Q < 0; P.Q = 0 keeps Q), any real s:
      slerp = sin((1-s) O)/sin O P + sin(s O)/sin O Q,  O = 2 atan2(|P - Q|, |P + Q|),
    the ratios evaluated as k sinc(k O)/sinc(O), so O = 0 (and tiny O) is exact:
    the coefficients become (1 - s, s).  Raises ValueError for p = 0 or q = 0."""
    p, q = to_mp(p), to_mp(q)
    np_ = _norm(p)
    P, Q = quat_normalize(p), quat_normalize(q)
    if _dot(P, Q) < 0:
        Q = [-x for x in Q]
    O = 2 * mp.atan2(_norm([a - b for a, b in zip(P, Q)]), _norm([a + b for a, b in zip(P, Q)]))
    s = to_mp(s)[0]
    sO = mp.sinc(O)
    ca = (1 - s) * mp.sinc((1 - s) * O) / sO
    cb = s * mp.sinc(s * O) / sO
    return [np_ * (ca * a + cb * b) for a, b in zip(P, Q)]


# ---------------------------------------------------------------- axis-angle
def axis_angle_to_rot(axis, angle):
    """exp(angle * axis/|axis|) (so3_exp); raises ValueError for a zero axis."""
    axis = to_mp(axis)
    n = _norm(axis)
    if n == 0:
        raise ValueError("axis_angle_to_rot: zero axis")
    a = to_mp(angle)[0]
    return so3_exp([a * x / n for x in axis])


def rot_to_axis_angle(R):
    """[s1, s2, s3, angle] of so3_project(R): unit axis s and angle in [0, pi] with
    R = exp(angle s), from v = so3_log(R): angle = |v|, s = v/|v|.  At the identity
    (v = 0): axis (1, 0, 0), angle 0.  At angle pi exactly both signs are valid: the
    axis has its largest-magnitude component positive (so3_log's rule)."""
    v = so3_log(R)
    t = _norm(v)
    if t == 0:
        return [mpf(1), mpf(0), mpf(0), mpf(0)]
    return [x / t for x in v] + [t]


# -------------------------------------------------------------- Euler angles
# Elementary rotations (eq. 1.49): E_n(t) = exp(t hat(e_n)), n = 0, 1, 2 for x, y, z.
# Intrinsic sequence "ijk": R = E_i(a0) E_j(a1) E_k(a2).  Extraction, derived from
# E_n(t) e_m = cos t e_m + sin t (e_n x e_m), e_i x e_j = eps_ijk e_k:
#
# Tait-Bryan (i, j, k distinct, sigma = eps_ijk):
#   column k:  R_ik = sigma sin a1,  R_jk = -sigma sin a0 cos a1,  R_kk = cos a0 cos a1
#   row i:     R_ii = cos a1 cos a2, R_ij = -sigma cos a1 sin a2
#   c1 = sqrt((R_ii^2 + R_ij^2 + R_jk^2 + R_kk^2)/2) = |cos a1|
#   a1 = atan2(sigma R_ik, c1) in [-pi/2, pi/2], a0 = atan2(-sigma R_jk, R_kk),
#   a2 = atan2(-sigma R_ij, R_ii)
# Proper Euler (i, j, i; k the third axis, sigma = eps_ijk):
#   column i:  R_ii = cos a1, R_ji = sin a1 sin a0, R_ki = -sigma sin a1 cos a0
#   row i:     R_ij = sin a1 sin a2, R_ik = sigma sin a1 cos a2
#   s1 = sqrt((R_ji^2 + R_ki^2 + R_ij^2 + R_ik^2)/2) = |sin a1|
#   a1 = atan2(s1, R_ii) in [0, pi], a0 = atan2(R_ji, -sigma R_ki),
#   a2 = atan2(R_ij, sigma R_ik)
# Gimbal lock (c1, resp. s1, <= GIMBAL_TOL: zero to working precision): a1 is set to
#   exactly +-pi/2 (sign of sigma R_ik), resp. 0 or pi (sign of R_ii), a2 = 0, and
#   R = E_i(a0) E_j(a1), whose column j is E_i(a0) e_j = cos a0 e_j + sigma sin a0 e_k:
#   a0 = atan2(sigma R_kj, R_jj)  (both families).
# a0, a2 in (-pi, pi] (atan2's range).  All atan2 arguments are entries (or sums of
# squares of entries) of Q, accurate to absolute ~eps, so the angles are accurate to
# ~eps except a0, a2 near gimbal lock, whose sensitivity ~1/c1 is that of the problem.

EULER_SEQUENCES = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx",
                   "xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
_AXIS = {"x": 0, "y": 1, "z": 2}


def gimbal_tol():
    """Threshold for gimbal lock in rot_to_euler_*: 2^20 eps of the working precision
    (~3e-45 at 50 digits): a double-rounded input is never treated as locked unless
    the relevant entries are (nearly) exactly zero."""
    return mp.eps * 2 ** 20


def _levi(i, j, k):
    return (i - j) * (j - k) * (k - i) // 2


def _elem_rot(n, t):
    c, s = mp.cos(t), mp.sin(t)
    if n == 0:
        return mp.matrix([[1, 0, 0], [0, c, -s], [0, s, c]])
    if n == 1:
        return mp.matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return mp.matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _elem_quat(n, t):
    q = [mp.cos(t / 2), mpf(0), mpf(0), mpf(0)]
    q[1 + n] = mp.sin(t / 2)
    return q


def _euler_to_rot(seq, a):
    a = to_mp(a)
    R = mp.eye(3)
    for ch, t in zip(seq, a):
        R = R * _elem_rot(_AXIS[ch], t)
    return _flat(R)


def _euler_to_quat(seq, a):
    a = to_mp(a)
    q = [mpf(1), mpf(0), mpf(0), mpf(0)]
    for ch, t in zip(seq, a):
        q = quat_mul(q, _elem_quat(_AXIS[ch], t))
    return q


def _rot_to_euler(seq, R):
    Q = _M(so3_project(R))
    i, j = _AXIS[seq[0]], _AXIS[seq[1]]
    k = 3 - i - j
    sg = _levi(i, j, k)
    tol = gimbal_tol()
    if seq[2] != seq[0]:                                   # Tait-Bryan
        c1 = mp.sqrt((Q[i, i] ** 2 + Q[i, j] ** 2 + Q[j, k] ** 2 + Q[k, k] ** 2) / 2)
        if c1 > tol:
            return [mp.atan2(-sg * Q[j, k], Q[k, k]), mp.atan2(sg * Q[i, k], c1),
                    mp.atan2(-sg * Q[i, j], Q[i, i])]
        a1 = mp.pi / 2 if sg * Q[i, k] > 0 else -mp.pi / 2
    else:                                                  # proper Euler
        s1 = mp.sqrt((Q[j, i] ** 2 + Q[k, i] ** 2 + Q[i, j] ** 2 + Q[i, k] ** 2) / 2)
        if s1 > tol:
            return [mp.atan2(Q[j, i], -sg * Q[k, i]), mp.atan2(s1, Q[i, i]),
                    mp.atan2(Q[i, j], sg * Q[i, k])]
        a1 = mpf(0) if Q[i, i] > 0 else +mp.pi
    return [mp.atan2(sg * Q[k, j], Q[j, j]), a1, mpf(0)]   # gimbal lock: a2 = 0


def _make_euler(seq):
    def to_rot(a):
        return _euler_to_rot(seq, a)

    def to_quat(a):
        return _euler_to_quat(seq, a)

    def from_rot(R):
        return _rot_to_euler(seq, R)

    A = seq.upper()
    to_rot.__doc__ = ("R = %s(a0) %s(a1) %s(a2) (intrinsic, eq. 1.49), flat 9; "
                      "= scipy Rotation.from_euler('%s', a)." % (A[0], A[1], A[2], A))
    to_quat.__doc__ = ("q_%s(a0) q_%s(a1) q_%s(a2) (Hamilton), q_n(t) = (cos(t/2), "
                       "sin(t/2) e_n); sign as the product gives it." % tuple(seq))
    from_rot.__doc__ = ("Angles (a0, a1, a2) of so3_project(R) for the intrinsic sequence "
                        "%s; a0, a2 in (-pi, pi], a1 in %s; gimbal lock -> a2 = 0."
                        % (A, "[0, pi]" if seq[0] == seq[2] else "[-pi/2, pi/2]"))
    for f, name in [(to_rot, "euler_%s_to_rot"), (to_quat, "euler_%s_to_quat"),
                    (from_rot, "rot_to_euler_%s")]:
        f.__name__ = f.__qualname__ = name % seq
        globals()[f.__name__] = f


for _seq in EULER_SEQUENCES:
    _make_euler(_seq)
del _seq
