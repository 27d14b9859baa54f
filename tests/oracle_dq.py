"""High-precision mpmath reference ("oracle") for unit dual quaternions.

Written from the math alone (conventions.md, seed 001 sec. 1.4-1.5 and eq. 1.52-1.53),
independent of derive/ and generated/; it builds on oracle.py (quaternions),
oracle_se3.py and oracle_lines.py only for the helpers named below, and its
self-tests (test_oracle_dq.py) hold every function to its SE(3) / line route.

Conventions.  A dual quaternion sigma = q_r + eps q_d (eps^2 = 0) is a flat list of
8 numbers: q_r = (w, x, y, z) then q_d = (w, x, y, z); products of the parts are
Hamilton products (oracle.quat_mul).  It is a unit dual quaternion if |q_r| = 1 and
q_r . q_d = 0 (4-vector dot product).  The rigid motion T = [[R, t], [0, 1]]
(flat row-major 16, active, conventions.md) is represented by
    q_r = the unit quaternion of R (R = quat_to_rot(q_r), seed 001 eq. 1.53),
    q_d = 1/2 (0, t) q_r,        i.e.  t = vector part of 2 q_d q_r*,
and sigma and -sigma represent the same motion.  Points move as
sigma (1 + eps p) conj_both(sigma) = 1 + eps (R p + t), lines L = (s, s0) (direction,
moment, seed 001 eq. 1.25) as sigma (s + eps s0) sigma* = R s + eps (R s0 + t x R s)
(seed 001 eq. 1.38).  Composition: T(A B) = T(A) T(B) (the map is a homomorphism,
since conj_both reverses products).  Twists are xi = (v, omega), linear first;
exp(xi) = se3_exp(xi) corresponds to the dual-quaternion exponential of the pure
dual quaternion X = 1/2 (omega + eps v) (the differential at the identity of
sigma -> T maps X to hat(v, omega)).

Conjugates.  dq_conj = (q_r*, q_d*) (the inverse of a unit dual quaternion; reverses
products), dq_conj_dual = (q_r, -q_d) (keeps the order of products),
dq_conj_both = (q_r*, -q_d*) (reverses products).

Non-unit inputs.  Every function that reads a dual quaternion as a motion (dq_to_se3,
dq_act, dq_act_line, dq_log, dq_sclerp, dq_to_screw) first applies dq_normalize,
i.e. it uses the motion of sigma / |sigma| (dual-number norm); for a unit input this
changes nothing beyond rounding.  All of them, and dq_normalize, raise ValueError if
q_r = 0 (no motion).  dq_mul and the conjugates are plain algebra on any input.

Signs.  se3_to_dq returns w >= 0 (oracle.rot_to_quat's rule, including its rule at
w = 0: the largest-magnitude component of q_r positive, the first such index on a
tie).  dq_log, dq_to_screw and dq_sclerp pick between sigma and -sigma the same way:
w >= 0, and at w = 0 exactly the one whose q_r has its largest-magnitude component
positive -- so at a rotation by pi they agree with so3_log's sign rule (which
se3_log and se3_to_screw follow).

Precision.  Computation at mp.dps + 20 digits (dq_to_screw at 2 mp.dps + 20, like
oracle_lines, because the axis point c has condition ~1/phi), rounded to the ambient
precision (importing oracle sets mp.dps >= 50); inputs go through oracle.to_mp
(exact for floats); outputs are flat lists of mpf.
"""
from mpmath import mp, mpf

import oracle  # noqa: F401  (sets mp.dps >= 50)
from oracle import _largest_positive, quat_conj, quat_mul, quat_to_rot, rot_to_quat, to_mp
from oracle_se3 import _rt, _scalar, _T

__all__ = [
    "dq_mul", "dq_conj", "dq_conj_dual", "dq_conj_both", "se3_to_dq", "dq_to_se3",
    "dq_normalize", "dq_act", "dq_act_line", "dq_exp", "dq_log", "dq_sclerp",
    "screw_to_dq", "dq_to_screw", "dq_equal_mod_sign",
]

EPS = 2.0 ** -52
TINY = 2.2250738585072014e-308


# ------------------------------------------------------------------ helpers
def _wp(extra=20):
    return mp.workdps(mp.dps + extra)


def _round(x):
    return [+v for v in x]


def _vec(x, n):
    x = to_mp(x)
    assert len(x) == n, (len(x), n)
    return x


def _dot(a, b):
    return sum((x * y for x, y in zip(a, b)), mpf(0))


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _norm(a):
    return mp.sqrt(_dot(a, a))


def _mul(k, a):
    return [k * x for x in a]


def _add(a, b):
    return [x + y for x, y in zip(a, b)]


def _sub(a, b):
    return [x - y for x, y in zip(a, b)]


def _pure(v):
    """The pure quaternion (0, v)."""
    return [mpf(0)] + list(v)


def _c3(h):
    """(sin h - h cos h) / h^3, an even entire function (1/3 at h = 0): below |h| = 1 the
    alternating series sum_j (-1)^j h^(2j) (2j + 2) / (2j + 3)! (no cancellation), the
    formula above."""
    if abs(h) >= 1:
        return (mp.sin(h) - h * mp.cos(h)) / h ** 3
    h2 = h * h
    s, j = mpf(0), 0
    fact = mpf(6)                                   # (2j + 3)!
    while True:
        term = (2 * j + 2) * h2 ** j / fact
        s += term if j % 2 == 0 else -term
        if term < mp.eps * abs(s) / 4:
            return s
        j += 1
        fact *= (2 * j + 2) * (2 * j + 3)


def _unit(Q):
    """dq_normalize at the working precision (no rounding), Q a list of 8 mpf."""
    qr, qd = Q[0:4], Q[4:8]
    n2 = _dot(qr, qr)
    if n2 == 0:
        raise ValueError("dual quaternion with q_r = 0")
    n = mp.sqrt(n2)
    k = _dot(qr, qd) / n2
    return [x / n for x in qr] + [(y - k * x) / n for x, y in zip(qr, qd)]


def _canonical_sign(Q):
    """Q or -Q: w >= 0; at w = 0 exactly the one whose q_r has its largest-magnitude
    component positive (first index on a tie; oracle.rot_to_quat / so3_log's rule)."""
    if Q[0] > 0:
        return list(Q)
    if Q[0] < 0:
        return [-x for x in Q]
    return list(Q) if _largest_positive(Q[0:4]) == list(Q[0:4]) else [-x for x in Q]


# ---------------------------------------------------------------- algebra
def dq_mul(A, B):
    """(a_r + eps a_d)(b_r + eps b_d) = a_r b_r + eps (a_r b_d + a_d b_r), Hamilton
    products; flat 8.  Any inputs (no normalisation)."""
    A, B = _vec(A, 8), _vec(B, 8)
    with _wp():
        r = quat_mul(A[0:4], B[0:4])
        d = _add(quat_mul(A[0:4], B[4:8]), quat_mul(A[4:8], B[0:4]))
    return _round(r + d)


def dq_conj(Q):
    """Quaternion conjugate of both parts, (q_r*, q_d*): the inverse of a unit dual
    quaternion; (A B)* = B* A*."""
    Q = _vec(Q, 8)
    return quat_conj(Q[0:4]) + quat_conj(Q[4:8])


def dq_conj_dual(Q):
    """Dual-number conjugate (q_r, -q_d); conj_dual(A B) = conj_dual(A) conj_dual(B)."""
    Q = _vec(Q, 8)
    return Q[0:4] + [-x for x in Q[4:8]]


def dq_conj_both(Q):
    """Both conjugates (q_r*, -q_d*); reverses products.  Used for points:
    sigma (1 + eps p) conj_both(sigma) = 1 + eps (R p + t)."""
    Q = _vec(Q, 8)
    return quat_conj(Q[0:4]) + [-x for x in quat_conj(Q[4:8])]


def dq_normalize(Q):
    """The unit dual quaternion sigma / |sigma| (dual-number division), flat 8:
      sigma sigma* = |q_r|^2 + eps 2 (q_r . q_d)  (a dual number; q_r q_d* + q_d q_r* is
      twice the scalar part of q_d q_r*, i.e. 2 q_r . q_d), so
      |sigma| = sqrt(sigma sigma*) = n + eps (q_r . q_d)/n,  n = |q_r|
    (sqrt(a + eps b) = sqrt(a) + eps b / (2 sqrt a)), and with
    1/(n + eps m) = 1/n - eps m/n^2:
      q_r' = q_r / n,   q_d' = q_d / n - (q_r . q_d / n^2) q_r'.
    Then |q_r'| = 1 and q_r' . q_d' = q_r . q_d / n^2 - q_r . q_d / n^2 = 0.  It removes
    exactly a positive dual-number factor: dq_normalize((a + eps b) sigma) =
    dq_normalize(sigma) for a > 0, and a unit sigma is returned unchanged; the motion is
    unchanged too (R(q_r) is scale-invariant and the vector part of q_d' q_r'* is that
    of q_d q_r* / n^2: the correction only changes the scalar part).  It is not the
    Euclidean nearest point of the unit dual quaternions in R^8; it is the
    normalisation of the dual-number norm.  ValueError for q_r = 0."""
    Q = _vec(Q, 8)
    with _wp():
        out = _unit(Q)
    return _round(out)


# --------------------------------------------------------- SE(3) <-> dq
def se3_to_dq(T):
    """Unit dual quaternion of T, flat 8: q_r = oracle.rot_to_quat(R) (R projected to
    SO(3) first; w >= 0, and at w = 0 its largest-magnitude component positive),
    q_d = 1/2 (0, t) q_r, t used as given.  The last row of T is not read."""
    R, t = _rt(T)
    with _wp():
        qr = rot_to_quat([R[i, j] for i in range(3) for j in range(3)])
        qd = _mul(mpf(1) / 2, quat_mul(_pure([t[0], t[1], t[2]]), qr))
    return _round(qr + qd)


def _motion(U):
    """(R flat 9, t list of 3) of a unit U (working precision)."""
    return quat_to_rot(U[0:4]), _mul(2, quat_mul(U[4:8], quat_conj(U[0:4]))[1:4])


def dq_to_se3(Q):
    """T (flat 16, last row exactly (0, 0, 0, 1)) of the motion of Q, any Q with q_r != 0.
    Computed from U = dq_normalize(Q): R = quat_to_rot(u_r), t = vector part of
    2 u_d u_r*.  For a non-unit Q this is the same as R = quat_to_rot(q_r) (eq. 1.53
    divided by |q_r|^2) and t = vector part of 2 q_d q_r* / |q_r|^2: normalisation
    changes only the scalar part of q_d q_r* (see dq_normalize), so the component of
    q_d along q_r is ignored.  ValueError for q_r = 0."""
    Q = _vec(Q, 8)
    with _wp():
        R, t = _motion(_unit(Q))
        out = _T(R, t)
    return _round(out)


def dq_act(Q, p):
    """p' = R p + t (flat 3) computed through the dual-quaternion product
    U (1 + eps p) conj_both(U) = 1 + eps p', U = dq_normalize(Q) (ValueError if q_r = 0).
    For unit U the product is exactly 1 + eps (0, R p + t) (u_r u_r* = 1,
    u_d u_r* = (0, t/2) and u_r u_d* = (0, -t/2)); its dual vector part is returned."""
    Q, p = _vec(Q, 8), _vec(p, 3)
    with _wp():
        U = _unit(Q)
        one = [mpf(1), mpf(0), mpf(0), mpf(0)] + _pure(p)
        P = _mul8(_mul8(U, one), dq_conj_both(U))
    return _round(P[5:8])


def dq_act_line(Q, L):
    """The Pluecker line L = (s, s0) moved (flat 6): U (s + eps s0) U* with s, s0 as pure
    quaternions, U = dq_normalize(Q), U* = dq_conj(U); = (R s, R s0 + t x R s)
    (seed 001 eq. 1.38; the dual part is u_r s0 u_r* + u_d s u_r* + u_r s u_d* and the
    last two give (t R s - R s t)/2 = t x R s).  Any dual vector (s, s0) is moved this
    way (no line constraints needed).  ValueError if q_r = 0."""
    Q, L = _vec(Q, 8), _vec(L, 6)
    with _wp():
        U = _unit(Q)
        P = _mul8(_mul8(U, _pure(L[0:3]) + _pure(L[3:6])), dq_conj(U))
    return _round(P[1:4] + P[5:8])


def _mul8(A, B):
    """dq_mul at the working precision (no rounding)."""
    return quat_mul(A[0:4], B[0:4]) + _add(quat_mul(A[0:4], B[4:8]), quat_mul(A[4:8], B[0:4]))


# ----------------------------------------------------------------- exp / log
def _exp(xi):
    """dq_exp at the working precision."""
    v, w = xi[0:3], xi[3:6]
    a, b = _mul(mpf(1) / 2, w), _mul(mpf(1) / 2, v)
    h = _norm(a)
    g = mp.sinc(h)
    ab = _dot(a, b)
    qr = [mp.cos(h)] + _mul(g, a)
    qd = [-ab * g] + _sub(_mul(g, b), _mul(ab * _c3(h), a))
    return qr + qd


def dq_exp(xi):
    """exp(X), X = 1/2 (omega + eps v) as a pure dual quaternion, xi = (v, omega); flat 8;
    dq_to_se3(dq_exp(xi)) = se3_exp(xi) for every xi (any |omega|).
    Closed form: with a = omega/2, b = v/2 (pure quaternions), X = a + eps b and
    X^2 = a^2 + eps (a b + b a) = -(h^2 + eps 2 a.b) = -H^2 with the dual angle
    H = h + eps h_d, h = |omega|/2, h_d = a.b / h.  Hence
      exp(X) = cos(H) + (sin(H)/H) X,   f(h + eps h_d) = f(h) + eps h_d f'(h),
    and, with sinc(h) = sin(h)/h and c3(h) = (sin h - h cos h)/h^3 (so that
    h_d (sin H/H)' = -(a.b) c3(h), h_d sin h = (a.b) sinc(h); no division by h):
      q_r = (cos h,  sinc(h) a)                       = (cos(h), sin(h) n), n = omega/|omega|
      q_d = (-(a.b) sinc(h),  sinc(h) b - (a.b) c3(h) a).
    sinc and c3 are even entire functions (c3 by its series below h = 1), so omega = 0
    gives (1, 0, 0, 0, 0, v/2) exactly and tiny omega is exact to precision.
    The result is unit (|q_r| = 1, q_r . q_d = -(a.b) sinc cos h + sinc^2 (a.b)
    - (a.b) c3 sinc h^2 = 0)."""
    xi = _vec(xi, 6)
    with _wp():
        out = _exp(xi)
    return _round(out)


def _log(U):
    """dq_log of a unit U at the working precision."""
    U = _canonical_sign(U)
    w, u = U[0], U[1:4]
    d0, dv = U[4], U[5:8]
    h = mp.atan2(_norm(u), w)                      # in [0, pi/2]
    g = mp.sinc(h)                                 # >= 2/pi
    a = _mul(1 / g, u)                             # omega / 2
    ab = -d0 / g                                   # a . b
    b = _mul(1 / g, _add(dv, _mul(ab * _c3(h), a)))  # v / 2
    return _mul(2, b) + _mul(2, a)


def dq_log(Q):
    """xi = (v, omega), |omega| <= pi, with dq_exp(xi) = +-U, U = dq_normalize(Q); flat 6;
    xi = se3_log(dq_to_se3(Q)).  ValueError if q_r = 0.
    The sign: U -> -U if w < 0, and at w = 0 (|omega| = pi, where both signs give a log
    of the same motion, (v, omega) and (v', -omega)) the one whose q_r has its
    largest-magnitude component positive, i.e. omega's largest-magnitude component is
    positive (so3_log's / se3_log's rule at pi).  Then, inverting dq_exp's closed form:
      h = atan2(|u_v|, w) in [0, pi/2],  a = u_v / sinc(h)  (omega = 2 a),
      a.b = -d_0 / sinc(h),  b = (d_v + (a.b) c3(h) a) / sinc(h)  (v = 2 b),
    with q_r = (w, u_v), q_d = (d_0, d_v); sinc(h) >= 2/pi on [0, pi/2], so there is no
    singularity at 0 (tiny angles exact) nor at pi."""
    Q = _vec(Q, 8)
    with _wp():
        out = _log(_unit(Q))
    return _round(out)


def dq_sclerp(A, B, s):
    """Screw linear interpolation A' (A'* B')^s (flat 8), A' = dq_normalize(A),
    B' = dq_normalize(B), computed as A' dq_exp(s dq_log(D)), D = A'* B' (dq_conj is the
    inverse); dq_log takes D -> -D when D's w < 0 (the shortest path; at w = 0, a
    relative rotation by pi, its sign rule).  s any real (a number or a list of one).
    s = 0 gives exactly A' (dq_exp(0) = 1; so A itself for unit A, never -A), s = 1
    gives +-B'.  dq_to_se3 of the result is se3_interp(dq_to_se3(A), dq_to_se3(B), s)
    = T_A exp(s log(T_A^-1 T_B)).  ValueError if a q_r is 0."""
    A, B = _vec(A, 8), _vec(B, 8)
    s = _scalar(s)
    with _wp():
        Au, Bu = _unit(A), _unit(B)
        D = _mul8(dq_conj(Au), Bu)
        if D[0] < 0:
            D = [-x for x in D]
        xi = _log(_unit(D))
        out = _mul8(Au, _exp(_mul(s, xi)))
    return _round(out)


# ------------------------------------------------------------------- screws
def screw_to_dq(s, c, phi, t):
    """The dual quaternion of oracle_lines.screw_to_se3(s, c, phi, t) (flat 8) from the
    dual angle Phi = phi + eps t and the screw line S = s + eps (c x s) (pure dual
    quaternion): q = cos(Phi/2) + sin(Phi/2) S, i.e. (f(x + eps y) = f(x) + eps y f'(x))
      q_r = (cos(phi/2), sin(phi/2) s),
      q_d = (-(t/2) sin(phi/2),  sin(phi/2) (c x s) + (t/2) cos(phi/2) s).
    s is used as given (unit for a motion, as in screw_to_se3); c is any point of the
    axis (its component along s does not change c x s).  For phi in [0, pi] w >= 0, so
    it equals se3_to_dq(screw_to_se3(...)) (at phi = pi up to se3_to_dq's sign rule);
    other phi give the continuation (-q for phi in (pi, 3 pi))."""
    s, c = _vec(s, 3), _vec(c, 3)
    phi, t = _scalar(phi), _scalar(t)
    with _wp():
        co, si = mp.cos(phi / 2), mp.sin(phi / 2)
        qr = [co] + _mul(si, s)
        qd = [-t / 2 * si] + _add(_mul(si, _cross(c, s)), _mul(t / 2 * co, s))
    return _round(qr + qd)


def dq_to_screw(Q, eps=EPS, tiny=TINY):
    """s[3], c[3], phi, t, status (flat 9, status as mpf last) of the motion of
    U = dq_normalize(Q), with the conventions of oracle_lines.se3_to_screw: unit s,
    c the point of the axis closest to the origin (c . s = 0), phi in [0, pi], t the
    slide; equal to se3_to_screw(dq_to_se3(Q)).  ValueError if q_r = 0.
    U is given the sign of dq_log (w >= 0; at w = 0 the largest-magnitude component of
    q_r positive, so that at phi = pi s follows so3_log's rule); then, with
    q_r = (w, u), q_d = (d_0, d_v) and screw_to_dq's form (w = cos(phi/2),
    u = sin(phi/2) s, d_0 = -(t/2) sin(phi/2), d_v = sin(phi/2) c x s + (t/2) cos(phi/2) s):
      phi = 2 atan2(|u|, w),  s = u / |u|,
      t = 2 (w (s . d_v) - |u| d_0)          (= t (cos^2 + sin^2)),
      c = u x d_v / |u|^2                    (s x (c x s) = c for c . s = 0).
    Degenerate cases as se3_to_screw, on the rotation vector phi s and the translation
    d = vector part of 2 u_d u_r*: status 1 (pure translation) if phi^2 < tiny and
    |d|^2 >= tiny: s = d/|d|, c = 0, phi = 0, t = |d|; status 2 (identity) if both are
    < tiny: s = (0, 0, 1), c = 0, phi = 0, t = 0.  Computed at 2 mp.dps + 20 digits
    (c has condition ~1/phi).  eps is unused (kept for the signature of
    se3_to_screw)."""
    Q = _vec(Q, 8)
    z = mpf(0)
    with mp.workdps(2 * mp.dps + 20):
        U = _canonical_sign(_unit(Q))
        w, u, d0, dv = U[0], U[1:4], U[4], U[5:8]
        nu = _norm(u)
        phi = 2 * mp.atan2(nu, w)
        if phi * phi < tiny:
            d = _motion(U)[1]
            if _dot(d, d) >= tiny:
                out = _mul(1 / _norm(d), d) + [z, z, z, z, _norm(d), mpf(1)]
            else:
                out = [z, z, mpf(1), z, z, z, z, z, mpf(2)]
        else:
            s = _mul(1 / nu, u)
            t = 2 * (w * _dot(s, dv) - nu * d0)
            c = _mul(1 / (nu * nu), _cross(u, dv))
            out = s + c + [phi, t, z]
    return _round(out)


# ------------------------------------------------------------- test helper
def dq_equal_mod_sign(A, B):
    """min(max|A - B|, max|-A - B|) as an mpf: the distance of two dual quaternions as
    motions (A and -A are the same motion)."""
    A, B = to_mp(A), to_mp(B)
    assert len(A) == len(B), (len(A), len(B))
    return min(max(abs(x - y) for x, y in zip(A, B)), max(abs(x + y) for x, y in zip(A, B)))
