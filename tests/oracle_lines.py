"""High-precision mpmath reference ("oracle") for lines, dual vectors and screws.

Written from the math alone (seed 001 sec. 1.4-1.5, eq. 1.24-1.48, with the
errata of conventions.md for eq. 1.43-1.47, and the function list in the spec),
independent of derive/ and generated/; it builds on oracle.py and oracle_se3.py.

Conventions.  A line, dual vector or screw is 6 numbers (v, w) = (direction,
moment): L = s + eps s0 with s0 = c x s for any point c of the line (eq. 1.25);
a line has |s| = 1 and s . s0 = 0 (eq. 1.26).  A general screw is
S = m s + eps (m c x s + m k s) (eq. 1.31): magnitude m, pitch k.  Its axis is the
line through c = v x w / (v . v) (eq. 1.32) along v.  A transform T is a flat
row-major 4x4 [[R, d], [0, 0, 0, 1]] (T[4*i + j]); the last row of an input is
never read.  The screw axis of a displacement (Chasles) is (s, c, phi, t): unit
direction s, the point c of the axis closest to the origin (c . s = 0), angle
phi in [0, pi] and slide t, so that T x = R (x - c) + c + t s, i.e.
R c + d = c + t s (the corrected eq. 1.43).  A twist is xi = (v, w), linear part
first (oracle_se3).  Angles are in radians.

Outputs.  Every function returns ONE flat list of mpf: the outputs in the order
of the spec, the int status last (as mpf 0, 1 or 2) where there is one;
line_point_distance, line_distance and line_angle return a list of one mpf.
Scalar inputs (m, k, phi, t) may be a number or a list of one number.

Thresholds.  The degenerate branches follow the spec with the double-precision
constants as keyword defaults, eps=2.0**-52 and tiny=2.2250738585072014e-308 (the
smallest normal double); the float tests pass eps=2.0**-23,
tiny=1.1754943508222875e-38.  The comparisons are made on the exact (high
precision) values of the inputs.

Precision.  Inputs go through oracle.to_mp (exact for floats).  Every function
computes at 2 * mp.dps + 20 digits (so products and cross products of the inputs
are exact or nearly so, and differences of them do not cancel) and more where a
linear system is ill-conditioned (se3_to_screw, twist_to_screw at small phi,
line_common_normal for nearly parallel lines); results are rounded to the
ambient precision (importing oracle sets mp.dps >= 50).

Independence.  The closed forms of the spec are not copied where a more direct
definition exists: the feet of the common normal come from minimising the
distance between the two parametrised lines (2x2 normal equations); the screw
axis of a displacement from solving its defining property R c + d = c + t s,
c . s = 0 as a 4x4 linear system in (c, t) (not from eq. 1.47 nor t = s . d);
twist_to_screw likewise from v = phi c x s + t s, c . s = 0; line_transform by
the dual orthogonal matrix [[R, 0], [D R, R]] as a 6x6 product (eq. 1.36-1.38).
"""
from mpmath import mp, mpf

import oracle  # noqa: F401  (sets mp.dps >= 50)
from oracle import so3_hat, so3_log, so3_project, to_mp
from oracle_se3 import _scalar

__all__ = [
    "line_from_points", "line_from_point_dir", "line_closest_point", "line_normalize",
    "line_point_distance", "line_distance", "line_angle", "line_common_normal",
    "line_transform", "dual_dot", "dual_cross", "screw_pitch", "screw_from_line",
    "screw_to_line", "se3_to_screw", "screw_to_se3", "screw_x", "screw_y", "screw_z",
    "screw_to_twist", "twist_to_screw",
]

EPS = 2.0 ** -52
TINY = 2.2250738585072014e-308


# ------------------------------------------------------------------ helpers
def _hp(extra=0):
    """Working precision for a function body: 2 * dps + 20 (+ extra) digits."""
    return mp.workdps(2 * mp.dps + 20 + extra)


def _round(x):
    return [+v for v in x]


def _vec(x, n):
    x = to_mp(x)
    assert len(x) == n, (len(x), n)
    return x


def _add(a, b):
    return [x + y for x, y in zip(a, b)]


def _sub(a, b):
    return [x - y for x, y in zip(a, b)]


def _mul(k, a):
    return [k * x for x in a]


def _dot(a, b):
    return sum((x * y for x, y in zip(a, b)), mpf(0))


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _norm(a):
    return mp.sqrt(_dot(a, a))


def _zeros(n):
    return [mpf(0)] * n


def _st(k):
    return mpf(k)


def _axis_point(v, w, tiny):
    """c = v x w / (v . v) (eq. 1.32): the point of the axis of (v, w) closest to the
    origin; c = 0 if v . v < tiny."""
    vv = _dot(v, v)
    if vv < tiny:
        return _zeros(3)
    return _mul(1 / vv, _cross(v, w))


def _perp(x, v):
    """The component of x perpendicular to v (v != 0)."""
    return _sub(x, _mul(_dot(x, v) / _dot(v, v), v))


def _closest_on_axis(p, v, c, tiny):
    """The point of the line through c along v closest to p (c itself if v . v < tiny)."""
    if _dot(v, v) < tiny:
        return list(c)
    return _add(c, _mul(_dot(_sub(p, c), v) / _dot(v, v), v))


def _rd(T):
    """(R as a 3x3 mp.matrix, d as a list of 3) of a flat 16; the last row is unread."""
    T = _vec(T, 16)
    return mp.matrix([T[0:3], T[4:7], T[8:11]]), [T[3], T[7], T[11]]


def _T(R, d):
    """Flat 16 [[R, d], [0, 0, 0, 1]] from a 3x3 mp.matrix and a list of 3."""
    z, o = mpf(0), mpf(1)
    out = []
    for i in range(3):
        out += [R[i, 0], R[i, 1], R[i, 2], d[i]]
    return out + [z, z, z, o]


# ---------------------------------------------------------- lines, dual vectors
def line_from_points(p, q, eps=EPS, tiny=TINY):
    """The line through p and q, directed from p to q: s = (q - p)/|q - p|, s0 = p x s
    (eq. 1.25) -> L[6], status.  Status 1 if |q - p|^2 < tiny: L = 0."""
    p, q = _vec(p, 3), _vec(q, 3)
    with _hp():
        d = _sub(q, p)
        if _dot(d, d) < tiny:
            out = _zeros(6) + [_st(1)]
        else:
            s = _mul(1 / _norm(d), d)
            out = s + _cross(p, s) + [_st(0)]
    return _round(out)


def line_from_point_dir(p, d, eps=EPS, tiny=TINY):
    """The line through p along d: s = d/|d|, s0 = p x s -> L[6], status.
    Status 1 if |d|^2 < tiny: L = 0."""
    p, d = _vec(p, 3), _vec(d, 3)
    with _hp():
        if _dot(d, d) < tiny:
            out = _zeros(6) + [_st(1)]
        else:
            s = _mul(1 / _norm(d), d)
            out = s + _cross(p, s) + [_st(0)]
    return _round(out)


def line_closest_point(L, eps=EPS, tiny=TINY):
    """c = v x w / (v . v) (eq. 1.32-1.34): the point of the axis of any dual vector
    (v, w) closest to the origin -> c[3], status.  Status 1 if v . v < tiny: c = 0."""
    L = _vec(L, 6)
    v, w = L[0:3], L[3:6]
    with _hp():
        st = 1 if _dot(v, v) < tiny else 0
        out = _axis_point(v, w, tiny) + [_st(st)]
    return _round(out)


def line_normalize(L, eps=EPS, tiny=TINY):
    """The line of the axis of (v, w): s = v/|v|, s0 = c x s with c = line_closest_point
    (the pitch part of w along v is dropped) -> Ln[6], status.
    Status 1 if v . v < tiny: Ln = 0."""
    L = _vec(L, 6)
    v, w = L[0:3], L[3:6]
    with _hp():
        if _dot(v, v) < tiny:
            out = _zeros(6) + [_st(1)]
        else:
            s = _mul(1 / _norm(v), v)
            out = s + _cross(_axis_point(v, w, tiny), s) + [_st(0)]
    return _round(out)


def line_point_distance(L, p, eps=EPS, tiny=TINY):
    """[distance from p to the axis of (v, w)] = |component of p - c perpendicular
    to v|, c = line_closest_point(L).  [0] if v . v < tiny (the spec says v = 0 gives
    0; the same threshold as line_closest_point is used for v . v < tiny)."""
    L, p = _vec(L, 6), _vec(p, 3)
    v, w = L[0:3], L[3:6]
    with _hp():
        if _dot(v, v) < tiny:
            out = [mpf(0)]
        else:
            out = [_norm(_perp(_sub(p, _axis_point(v, w, tiny)), v))]
    return _round(out)


def _parallel(v1, v2, eps):
    """Spec item 6: parallel unless |v1 x v2|^2 > eps |v1|^2 |v2|^2."""
    x = _cross(v1, v2)
    return not _dot(x, x) > eps * _dot(v1, v1) * _dot(v2, v2)


def _feet(v1, c1, v2, c2):
    """Feet p1 = c1 + a v1, p2 = c2 + b v2 minimising |p2 - p1|^2 (non-parallel v1, v2):
    the normal equations
        [ v1.v1  -v1.v2 ] [a]   [ (c2 - c1).v1 ]
        [ v1.v2  -v2.v2 ] [b] = [ (c2 - c1).v2 ],
    solved by LU at extra precision (their condition number grows like 1/sin^2)."""
    with mp.workdps(mp.dps + 40):
        r = _sub(c2, c1)
        A = mp.matrix([[_dot(v1, v1), -_dot(v1, v2)], [_dot(v1, v2), -_dot(v2, v2)]])
        ab = mp.lu_solve(A, mp.matrix([_dot(r, v1), _dot(r, v2)]))
        p1 = _add(c1, _mul(ab[0], v1))
        p2 = _add(c2, _mul(ab[1], v2))
    return [+x for x in p1], [+x for x in p2]


def line_distance(L1, L2, eps=EPS, tiny=TINY):
    """[d], the distance between the axes of two lines (any non-zero scale).
    Not parallel (|v1 x v2|^2 > eps |v1|^2 |v2|^2): d = |p2 - p1| with p1, p2 the
    feet of the common normal (the closest points, by minimisation).
    Parallel: d = the distance from c2 to the axis of L1 (= |s1 x (c2 - c1)|/|s1|),
    c_i = line_closest_point(L_i).
    (Not in the spec: if v1 . v1 < tiny the distance from c1 = 0 to the axis of L2
    is returned, and 0 if both directions are below tiny.)
    For lines (v . w = 0) this equals the spec's |s1.w2 + w1.s2| / |s1 x s2|; for
    general screws it is the distance between their axes (the spec's formula then
    picks up the pitches: + (k1 + k2) s1.s2 / |x| inside the absolute value)."""
    L1, L2 = _vec(L1, 6), _vec(L2, 6)
    v1, w1, v2, w2 = L1[0:3], L1[3:6], L2[0:3], L2[3:6]
    with _hp():
        c1, c2 = _axis_point(v1, w1, tiny), _axis_point(v2, w2, tiny)
        if not _parallel(v1, v2, eps):
            p1, p2 = _feet(v1, c1, v2, c2)
            d = _norm(_sub(p2, p1))
        elif _dot(v1, v1) >= tiny:
            d = _norm(_perp(_sub(c2, c1), v1))
        else:
            d = _norm(_sub(_closest_on_axis(c1, v2, c2, tiny), c1))
        out = [d]
    return _round(out)


def line_angle(L1, L2):
    """[alpha] = [atan2(|s1 x s2|, s1 . s2)] in [0, pi], the angle between the
    directions (any scale; 0 if a direction is zero, as atan2(0, 0) = 0)."""
    L1, L2 = _vec(L1, 6), _vec(L2, 6)
    s1, s2 = L1[0:3], L2[0:3]
    with _hp():
        out = [mp.atan2(_norm(_cross(s1, s2)), _dot(s1, s2))]
    return _round(out)


def line_common_normal(L1, L2, eps=EPS, tiny=TINY):
    """N[6], p1[3], p2[3], status: the common normal of two lines (spec item 8).
    Not parallel (as in line_distance), status 0: p1 on L1 and p2 on L2 minimise
    |p2 - p1| (normal equations), n = (s1 x s2)/|s1 x s2|, N = (n, p1 x n).  For unit
    lines, eq. 1.29-1.30 then hold with alpha = line_angle and a = (p2 - p1) . n.
    Parallel, status 1: p1 = c1 (line_closest_point of L1), p2 = the point of the axis
    of L2 closest to p1, n = (p2 - p1)/|p2 - p1|, N = (n, p1 x n).
    Coincident, status 2 (parallel and |p2 - p1|^2 <= eps (|c1|^2 + |c2|^2) + tiny):
    N = 0, p1 and p2 as in the parallel case.
    (Not in the spec: a direction with v . v < tiny has c = 0, and p2 = c2 if it is
    L2's; zero directions count as parallel.)"""
    L1, L2 = _vec(L1, 6), _vec(L2, 6)
    v1, w1, v2, w2 = L1[0:3], L1[3:6], L2[0:3], L2[3:6]
    with _hp():
        c1, c2 = _axis_point(v1, w1, tiny), _axis_point(v2, w2, tiny)
        if not _parallel(v1, v2, eps):
            p1, p2 = _feet(v1, c1, v2, c2)
            x = _cross(v1, v2)
            n = _mul(1 / _norm(x), x)
            out = n + _cross(p1, n) + p1 + p2 + [_st(0)]
        else:
            p1 = c1
            p2 = _closest_on_axis(p1, v2, c2, tiny)
            r = _sub(p2, p1)
            if _dot(r, r) <= mpf(eps) * (_dot(c1, c1) + _dot(c2, c2)) + tiny:
                out = _zeros(6) + p1 + p2 + [_st(2)]
            else:
                n = _mul(1 / _norm(r), r)
                out = n + _cross(p1, n) + p1 + p2 + [_st(1)]
    return _round(out)


def line_transform(T, L):
    """Lt[6] = [T^] L with the dual orthogonal matrix [T^] = [R] + eps [D][R]
    (eq. 1.36-1.38), D = [d]x, applied as the 6x6 real matrix [[R, 0], [D R, R]] to
    (s, s0); R used as given.  For a rotation R this is the line through T c along R s."""
    R, d = _rd(T)
    L = _vec(L, 6)
    with _hp():
        DR = oracle._M(so3_hat(d)) * R
        M = mp.zeros(6, 6)
        for i in range(3):
            for j in range(3):
                M[i, j] = M[i + 3, j + 3] = R[i, j]
                M[i + 3, j] = DR[i, j]
        out = [(M * mp.matrix(L))[i] for i in range(6)]
    return _round(out)


def dual_dot(A, B):
    """d[2] = (a . b, a . b0 + a0 . b) (eq. 1.27), A = (a, a0), B = (b, b0)."""
    A, B = _vec(A, 6), _vec(B, 6)
    with _hp():
        out = [_dot(A[0:3], B[0:3]), _dot(A[0:3], B[3:6]) + _dot(A[3:6], B[0:3])]
    return _round(out)


def dual_cross(A, B):
    """C[6] = (a x b, a x b0 + a0 x b) (eq. 1.28)."""
    A, B = _vec(A, 6), _vec(B, 6)
    with _hp():
        out = _cross(A[0:3], B[0:3]) + _add(_cross(A[0:3], B[3:6]), _cross(A[3:6], B[0:3]))
    return _round(out)


# ------------------------------------------------------------------- screws
def screw_pitch(S, eps=EPS, tiny=TINY):
    """k, status: k = v . w / (v . v), the pitch of S = m s + eps (m c x s + m k s)
    (eq. 1.31).  Status 1 if v . v < tiny: k = 0."""
    S = _vec(S, 6)
    v, w = S[0:3], S[3:6]
    with _hp():
        vv = _dot(v, v)
        out = [mpf(0), _st(1)] if vv < tiny else [_dot(v, w) / vv, _st(0)]
    return _round(out)


def screw_from_line(L, m, k):
    """S[6] = m s + eps (m s0 + m k s) (eq. 1.31), L = (s, s0) used as given."""
    L = _vec(L, 6)
    m, k = _scalar(m), _scalar(k)
    s, s0 = L[0:3], L[3:6]
    with _hp():
        out = _mul(m, s) + _add(_mul(m, s0), _mul(m * k, s))
    return _round(out)


def screw_to_line(S, eps=EPS, tiny=TINY):
    """L[6], m, k, status: m = |v|, k = v . w / (v . v), L = line_normalize(S) (the
    unit line of the axis), so that screw_from_line(L, m, k) = S.
    Status 1 if v . v < tiny: L = 0, m = 0, k = 0."""
    S = _vec(S, 6)
    v, w = S[0:3], S[3:6]
    with _hp():
        vv = _dot(v, v)
        if vv < tiny:
            out = _zeros(8) + [_st(1)]
        else:
            m = mp.sqrt(vv)
            s = _mul(1 / m, v)
            out = s + _cross(_axis_point(v, w, tiny), s) + [m, _dot(v, w) / vv, _st(0)]
    return _round(out)


def _phi_digits(phi):
    """Extra digits for a system whose condition number grows like 1/phi."""
    if phi >= 1:
        return 10
    return 10 + int(mp.ceil(-mp.log10(phi)))


def se3_to_screw(T, eps=EPS, tiny=TINY):
    """s[3], c[3], phi, t, status: the screw axis of X = R x + d (Chasles, sec. 1.5).
    R is first projected to SO(3) (oracle.so3_project; a double-rounded R is not
    exactly orthogonal) and w = so3_log(R): phi = |w| in [0, pi], s = w/phi.  Then
    (c, t) solve the defining property of the axis (corrected eq. 1.43)
        R c + d = c + t s,   c . s = 0,
    i.e. the 4x4 system [[I - R, s], [s^T, 0]] (c, t) = (d, 0), non-singular for
    0 < phi <= pi (condition ~ 1/sin(phi/2); solved with extra digits), with R the
    projected rotation exp(w) and I - R formed from w without cancellation.
    At phi = pi, (s, t) and (-s, -t) are both right; s follows so3_log's sign rule.
    Status 1 (pure translation), |w|^2 < tiny and |d|^2 >= tiny: s = d/|d|, c = 0,
    phi = 0, t = |d|.  Status 2 (identity), both < tiny: s = (0, 0, 1), c = 0, phi = 0,
    t = 0."""
    R, d = _rd(T)
    with _hp():
        w = so3_log(so3_project([R[i, j] for i in range(3) for j in range(3)]), project=False)
        ww = _dot(w, w)
        if ww < tiny:
            if _dot(d, d) >= tiny:
                out = _mul(1 / _norm(d), d) + _zeros(3) + [mpf(0), _norm(d), _st(1)]
            else:
                out = [mpf(0), mpf(0), mpf(1)] + _zeros(3) + [mpf(0), mpf(0), _st(2)]
        else:
            phi = mp.sqrt(ww)
            s = _mul(1 / phi, w)
            with mp.workdps(mp.dps + _phi_digits(phi)):
                # I - R for R = exp(w) (the projected R), formed without cancellation as
                # -(sinc(phi) W + (1 - cos phi)/phi^2 W^2), W = [w]x
                W = oracle._M(so3_hat(w))
                IR = -(mp.sinc(phi) * W + mp.sinc(phi / 2) ** 2 / 2 * (W * W))
                M = mp.zeros(4, 4)
                for i in range(3):
                    for j in range(3):
                        M[i, j] = IR[i, j]
                    M[i, 3] = M[3, i] = s[i]
                x = mp.lu_solve(M, mp.matrix(d + [mpf(0)]))
                c, t = [x[0], x[1], x[2]], x[3]
            out = s + [+v for v in c] + [phi, +t, _st(0)]
    return _round(out)


def screw_to_se3(s, c, phi, t):
    """T[16] of the screw motion (spec item 16): s taken as unit as given (not
    normalised), c any point of the axis:
        R = I + sin(phi) [s]x + (1 - cos phi) [s]x^2   (Rodrigues, 1 - cos = 2 sin^2(phi/2)),
        d = (I - R) c + t s,   last row (0, 0, 0, 1),
    so T x = R (x - c) + c + t s.  I - R is formed directly (no cancellation)."""
    s, c = _vec(s, 3), _vec(c, 3)
    phi, t = _scalar(phi), _scalar(t)
    with _hp():
        S = oracle._M(so3_hat(s))
        K = mp.sin(phi) * S + 2 * mp.sin(phi / 2) ** 2 * (S * S)      # R - I
        R = mp.eye(3) + K
        IRc = -(K * mp.matrix(c))
        d = [IRc[i] + t * s[i] for i in range(3)]
        out = _T(R, d)
    return _round(out)


def _screw_axis(k, phi, t):
    """Eq. 1.58-1.59: rotation by phi about coordinate axis k through the origin and
    slide t along it."""
    phi, t = _scalar(phi), _scalar(t)
    with _hp():
        co, si = mp.cos(phi), mp.sin(phi)
        i, j = (k + 1) % 3, (k + 2) % 3          # (y, z), (z, x), (x, y)
        R = mp.eye(3)
        R[i, i], R[i, j], R[j, i], R[j, j] = co, -si, si, co
        d = [mpf(0)] * 3
        d[k] = t
        out = _T(R, d)
    return _round(out)


def screw_x(phi, t):
    """T[16] = [[1,0,0,t],[0,cos,-sin,0],[0,sin,cos,0],[0,0,0,1]] (eq. 1.58-1.59)."""
    return _screw_axis(0, phi, t)


def screw_y(phi, t):
    """T[16] = [[cos,0,sin,0],[0,1,0,t],[-sin,0,cos,0],[0,0,0,1]]."""
    return _screw_axis(1, phi, t)


def screw_z(phi, t):
    """T[16] = [[cos,-sin,0,0],[sin,cos,0,0],[0,0,1,t],[0,0,0,1]]."""
    return _screw_axis(2, phi, t)


def screw_to_twist(s, c, phi, t):
    """xi[6] = (v, w), w = phi s, v = phi (c x s) + t s: the twist with
    se3_exp(xi) = screw_to_se3(s, c, phi, t) (pitch t/phi)."""
    s, c = _vec(s, 3), _vec(c, 3)
    phi, t = _scalar(phi), _scalar(t)
    with _hp():
        out = _add(_mul(phi, _cross(c, s)), _mul(t, s)) + _mul(phi, s)
    return _round(out)


def twist_to_screw(xi, eps=EPS, tiny=TINY):
    """s[3], c[3], phi, t, status of xi = (v, w): phi = |w| (may exceed pi), s = w/phi,
    and (c, t) solving v = phi (c x s) + t s, c . s = 0 (the inverse of screw_to_twist),
    as the 4x4 system [[-phi [s]x, s], [s^T, 0]] (c, t) = (v, 0) (condition ~ 1/phi;
    extra digits).
    Status 1, |w|^2 < tiny and |v|^2 >= tiny: s = v/|v|, c = 0, phi = 0, t = |v|.
    Status 2, both < tiny: s = (0, 0, 1), c = 0, phi = 0, t = 0."""
    xi = _vec(xi, 6)
    v, w = xi[0:3], xi[3:6]
    with _hp():
        ww = _dot(w, w)
        if ww < tiny:
            if _dot(v, v) >= tiny:
                out = _mul(1 / _norm(v), v) + _zeros(3) + [mpf(0), _norm(v), _st(1)]
            else:
                out = [mpf(0), mpf(0), mpf(1)] + _zeros(3) + [mpf(0), mpf(0), _st(2)]
        else:
            phi = mp.sqrt(ww)
            s = _mul(1 / phi, w)
            with mp.workdps(mp.dps + _phi_digits(phi)):
                Sx = oracle._M(so3_hat(s))
                M = mp.zeros(4, 4)
                for i in range(3):
                    for j in range(3):
                        M[i, j] = -phi * Sx[i, j]
                    M[i, 3] = M[3, i] = s[i]
                x = mp.lu_solve(M, mp.matrix(v + [mpf(0)]))
                c, t = [x[0], x[1], x[2]], x[3]
            out = s + [+u for u in c] + [phi, +t, _st(0)]
    return _round(out)
