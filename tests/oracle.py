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
