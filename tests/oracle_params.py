"""High-precision mpmath reference ("oracle") for further rotation parameters
(Cayley <-> quaternion, modified Rodrigues parameters), Euler-angle rates, the
nearest rotation to an arbitrary 3x3 matrix and a product metric on SE(3).

Written from the math alone (conventions.md, seeds 000 and 001), independent of
derive/ and generated/; it builds on the SO(3) oracle in oracle.py.

Conventions (those of oracle.py).  Active rotations X = R x; a 3x3 matrix is a
flat row-major list of 9, R[3*i + j] = R_ij; a 4x4 homogeneous T = [[R, t], [0, 1]]
is a flat row-major list of 16 (bottom row never read); a quaternion is
q = (w, x, y, z), Hamilton product, R(q) = seed 001 eq. 1.53 / |q|^2
(oracle.quat_to_rot); Euler angles are intrinsic, euler_xyz is R = X(a0) Y(a1) Z(a2)
(oracle._euler_to_rot), for the 12 sequences of oracle.EULER_SEQUENCES.  A rotation
by phi about the unit axis s is R = exp(phi [s]x).

  Cayley / Rodrigues vector   b     = tan(phi/2) s          (seed 001 eq. 1.51-1.52)
  modified Rodrigues (MRP)    sigma = tan(phi/4) s,  the "shadow" sigma' =
                              -sigma/|sigma|^2 = tan((phi - 2 pi)/4) s is the same
                              rotation; |sigma| <= 1 iff phi in [-pi, pi].
  Euler-angle rates           body angular velocity omega, R^T dR/dt = [omega]x
                              (the moving frame, matching R (+) w = R exp(w)),
                              omega = E(a) da/dt.

Inputs go through oracle.to_mp (exact for floats); outputs are flat lists of mpf
(a scalar output is one mpf; rot_nearest returns (R, dist)).  Every function
computes at the ambient mpmath precision (importing oracle raises mp.dps to at
least 50) and raises it internally where a formula is ill-conditioned.  Where the
math has no value a ValueError is raised (the C functions return a status there).
"""
from mpmath import mp, mpf

import oracle  # noqa: F401  (sets mp.dps >= 50)
from oracle import (_AXIS, _M, EULER_SEQUENCES, _elem_rot, _flat, _levi, gimbal_tol,
                    rot_to_axis_angle, so3_dist, so3_hat, to_mp)

__all__ = [
    "cayley_to_quat", "quat_to_cayley", "quat_to_mrp", "mrp_to_quat", "mrp_to_rot",
    "rot_to_mrp", "euler_rates", "euler_rates_inv", "euler_rates_det", "rot_nearest",
    "rot_nearest_tol", "se3_product_dist",
]


def _norm2(v):
    return sum(x * x for x in v)


def _scalar(s):
    s = to_mp(s)
    if len(s) != 1:
        raise ValueError("expected one number, got %d" % len(s))
    return s[0]


# ------------------------------------------------------------------- Cayley
def cayley_to_quat(b):
    """Unit quaternion of the Cayley vector b = tan(phi/2) s (seed 001 eq. 1.52):
    q = (1, b1, b2, b3) / sqrt(1 + |b|^2)  (= (cos(phi/2), sin(phi/2) s)), w > 0.
    Defined for every b; quat_to_rot(q) = cayley_to_rot(b) (eq. 1.51 = eq. 1.53)."""
    b = to_mp(b)
    n = mp.sqrt(1 + _norm2(b))
    return [1 / n] + [x / n for x in b]


def quat_to_cayley(q):
    """b = (x, y, z) / w for any q = (w, x, y, z) with w != 0 (q need not be unit;
    b is invariant under q -> k q, k != 0, in particular q -> -q).  Raises ValueError
    where w == 0 (a rotation by pi, or q = 0: b is infinite / undefined)."""
    w, x, y, z = to_mp(q)
    if w == 0:
        raise ValueError("quat_to_cayley: w = 0 (rotation by pi)")
    return [x / w, y / w, z / w]


# ---------------------------------------------------------------------- MRP
def quat_to_mrp(q):
    """Modified Rodrigues parameters sigma = tan(phi/4) s with |sigma| <= 1 of any
    non-zero q = (w, v) (not necessarily unit), n = |q|:
      w >= 0:  sigma =  v / (n + w)
      w <  0:  sigma = -v / (n - w)   (= v'/(n + w') for q' = -q, same rotation).
    (For unit q = (cos(phi/2), sin(phi/2) s): sin(phi/2)/(1 + cos(phi/2)) = tan(phi/4).)
    No cancellation: the denominator is >= n.  At w = 0 (phi = pi, |sigma| = 1) it is
    v / n, so there q and -q give sigma and -sigma (both valid).  Invariant under
    q -> k q for k > 0, and for k < 0 unless w = 0.  Raises ValueError for q = 0."""
    w, x, y, z = to_mp(q)
    n = mp.sqrt(w * w + x * x + y * y + z * z)
    if n == 0:
        raise ValueError("quat_to_mrp: zero quaternion")
    d = n + w if w >= 0 else -(n - w)
    return [x / d, y / d, z / d]


def mrp_to_quat(sigma):
    """q = (1 - |sigma|^2, 2 sigma) / (1 + |sigma|^2), a unit quaternion
    ((1 - t^2)/(1 + t^2) = cos(2 atan t), 2t/(1 + t^2) = sin(2 atan t) with
    t = tan(phi/4)).  Not re-signed: w < 0 when |sigma| > 1 (a shadow-set input
    gives -q of the short-set quaternion), w = 0 when |sigma| = 1."""
    s = to_mp(sigma)
    n2 = _norm2(s)
    d = 1 + n2
    return [(1 - n2) / d] + [2 * x / d for x in s]


def mrp_to_rot(sigma):
    """Active rotation matrix of the MRP sigma (closed form):
      R = I + (8 S^2 + 4 (1 - |sigma|^2) S) / (1 + |sigma|^2)^2,   S = [sigma]x.
    From R(q) = I + 2 w [v]x + 2 [v]x^2 for a unit q = (w, v) (eq. 1.53) with
    w = (1 - |sigma|^2)/(1 + |sigma|^2), v = 2 sigma/(1 + |sigma|^2).  The sign of the
    linear term is + for the active convention (verified in the tests against
    quat_to_rot(mrp_to_quat(sigma)) and so3_exp(phi s)); the passive (attitude) form
    with -4 (1 - |sigma|^2) S is its transpose.  Defined for every sigma;
    mrp_to_rot(sigma) = mrp_to_rot(-sigma / |sigma|^2) (shadow set)."""
    s = to_mp(sigma)
    n2 = _norm2(s)
    S = _M(so3_hat(s))
    d = (1 + n2) ** 2
    return _flat(mp.eye(3) + (8 * (S * S) + 4 * (1 - n2) * S) / d)


def rot_to_mrp(R):
    """sigma = tan(phi/4) s with phi in [0, pi] (so |sigma| <= 1), where
    [s1, s2, s3, phi] = oracle.rot_to_axis_angle(R) (R projected to SO(3) first).
    phi = 0 gives sigma = 0 exactly.  At phi = pi exactly both sigma and -sigma are
    valid (|sigma| = 1): the returned one is rot_to_axis_angle's axis s, i.e. the
    one with its largest-magnitude component positive (first index on a tie).
    Accurate to ~eps also for tiny phi (s and phi are each relatively accurate)."""
    s1, s2, s3, phi = rot_to_axis_angle(R)
    k = mp.tan(phi / 4)
    return [k * s1, k * s2, k * s3]


# -------------------------------------------------------------- Euler rates
def _seq_axes(seq):
    if seq not in EULER_SEQUENCES:
        raise ValueError("unknown Euler sequence %r" % (seq,))
    return [_AXIS[c] for c in seq]


def euler_rates_det(seq, a):
    """det E(a) in closed form, with i, j the first two axes of seq:
      Tait-Bryan (i, j, k distinct):  det E =  eps_ijk cos(a1)
           (+cos a1 for xyz, yzx, zxy; -cos a1 for xzy, yxz, zyx)
      proper Euler (i, j, i):         det E = -sin(a1)   (all six sequences).
    Derivation: det[C^T B^T e_i, C^T e_j, e_k'] = det[B^T e_i, e_j, e_k'] (C e_k' = e_k',
    k' the third axis of seq) = (B(a1)^T e_i) . (e_j x e_k')."""
    i, j, k3 = _seq_axes(seq)
    a1 = to_mp(a)[1]
    if k3 != i:
        return _levi(i, j, k3) * mp.cos(a1)
    return -mp.sin(a1)


def _euler_rates_at(seq, a):
    i, j, k3 = _seq_axes(seq)
    a = to_mp(a)
    if len(a) != 3:
        raise ValueError("expected 3 angles")
    B, C = _elem_rot(j, a[1]), _elem_rot(k3, a[2])
    e = [mp.matrix([1 if r == n else 0 for r in range(3)]) for n in range(3)]
    cols = [C.T * (B.T * e[i]), C.T * e[j], e[k3]]
    return mp.matrix([[cols[c][r] for c in range(3)] for r in range(3)])


def euler_rates(seq, a):
    """E(a), flat 3x3, with omega = E(a) da/dt the BODY angular velocity
    (R^T dR/dt = [omega]x) of the intrinsic R = A(a0) B(a1) C(a2) of sequence seq
    (oracle._euler_to_rot).  Since dA/da0 = A [e_A]x and [Q^T u]x = Q^T [u]x Q,
      R^T dR/dt = [C^T B^T e_A] da0 + [C^T e_B] da1 + [e_C] da2,
    so the columns of E are C(a2)^T B(a1)^T e_A, C(a2)^T e_B, e_C.
    det E: see euler_rates_det.  Raises ValueError for an unknown seq."""
    return _flat(_euler_rates_at(seq, a))


def euler_rates_inv(seq, a):
    """E(a)^-1, flat 3x3 (da/dt = E^-1 omega), by mpmath matrix inversion of E(a)
    formed with 10 + max(0, -log10 |det E|) guard digits (E^-1 ~ 1/det E), rounded
    back to the ambient precision.  Raises ValueError at gimbal lock, i.e. when
    |det E| <= oracle.gimbal_tol() (zero to working precision; det E = eps_ijk cos a1
    for Tait-Bryan, -sin a1 for proper Euler sequences: a1 = +-pi/2, resp. 0 or pi)."""
    det = euler_rates_det(seq, a)
    if abs(det) <= gimbal_tol():
        raise ValueError("euler_rates_inv: gimbal lock (det E = 0) for %s" % seq)
    extra = 10 + max(0, int(-mp.log10(abs(det))))
    with mp.workdps(mp.dps + extra):
        Ei = mp.inverse(_euler_rates_at(seq, a))
        out = _flat(Ei)
    return [+x for x in out]


# --------------------------------------------------------- nearest rotation
def rot_nearest_tol():
    """Relative threshold for the uniqueness test of rot_nearest: 2^20 eps of the
    working precision (oracle.gimbal_tol())."""
    return gimbal_tol()


def rot_nearest(M):
    """Rotation R in SO(3) nearest to an arbitrary 3x3 M in the Frobenius norm, and
    dist = ||M - R||_F:  (R flat 9, dist mpf).  With the SVD M = U diag(s1, s2, s3) V^T
    (mp.svd_r, s1 >= s2 >= s3 >= 0) and d = det(U V^T) = +-1:
      R = U diag(1, 1, d) V^T,   dist^2 = (s1 - 1)^2 + (s2 - 1)^2 + (s3 - d)^2.
    For det M > 0 this is the orthogonal polar factor M (M^T M)^(-1/2).
    Uniqueness rule.  ||M - R||^2 = |M|^2 + 3 - 2 tr(R^T M); with D = diag(s1, s2, d s3)
    and W in SO(3), tr(D W) = tr D - (1 - cos t) (u1^2 (D2 + D3) + u2^2 (D1 + D3)
    + u3^2 (D1 + D2)) for W = rotation by t about u, and the smallest pair sum is
    D2 + D3 = s2 + d s3 >= 0.  So the maximiser W = I is unique iff s2 + d s3 > 0, and
    it is not unique iff s2 + d s3 = 0, i.e. rank M <= 1 (s2 = s3 = 0, incl. M = 0),
    or det M < 0 with s2 = s3 (e.g. M = -I: every half-turn is nearest).  Raises
    ValueError when s2 + d s3 <= rot_nearest_tol() * s1 (zero to working precision
    relative to |M|).  (rank M = 2 with det M = 0 is unique: s2 > 0.)
    Near that set R is ill-conditioned (sensitivity ~ s1 / (s2 + d s3)); the SVD is
    redone with 10 + log10(s1 / (s2 + d s3)) guard digits, so R and dist are accurate
    to the ambient precision for the given M.  The sign d is decided at the raised
    precision (for det M = 0, s3 = 0 and either sign gives the same R)."""
    A = _M(M)

    def svd(extra):
        with mp.workdps(mp.dps + extra):
            U, S, Vt = mp.svd_r(A)
            order = sorted(range(3), key=lambda n: -S[n])
            U = mp.matrix([[U[r, n] for n in order] for r in range(3)])
            Vt = mp.matrix([[Vt[n, c] for c in range(3)] for n in order])
            s = [S[n] for n in order]
            d = mpf(1) if mp.det(U * Vt) > 0 else mpf(-1)
            return U, s, Vt, d, s[1] + d * s[2]

    extra = 10
    U, s, Vt, d, gap = svd(extra)
    if not gap > rot_nearest_tol() * s[0]:
        raise ValueError("rot_nearest: nearest rotation not unique (s2 + d s3 = 0)")
    lost = int(mp.ceil(mp.log10(s[0] / gap)))    # digits lost to the conditioning
    if lost > 2:
        extra += lost
        U, s, Vt, d, gap = svd(extra)
    with mp.workdps(mp.dps + extra):
        R = U * mp.diag([1, 1, d]) * Vt
        D = A - R
        dist = mp.sqrt(sum(D[r, c] ** 2 for r in range(3) for c in range(3)))
        out = _flat(R)
    return [+x for x in out], +dist


# ------------------------------------------------------ SE(3) product metric
def se3_product_dist(T1, T2, length):
    """Product (left-invariant) metric on SE(3) = SO(3) x R^3:
      d = sqrt((length * theta)^2 + |t1 - t2|^2),  theta = oracle.so3_dist(R1, R2)
    (the angle of R1^T R2, in [0, pi], R1 and R2 projected to SO(3)), t the translation
    columns of the flat 4x4 T = [[R, t], [0, 1]] (bottom row unread).  length > 0 is a
    length scale (the distance a point at that radius from the axis moves per radian).
    A true metric (the l2 product of two metrics), unlike |log(T1^-1 T2)| (seed 000
    sec. 4), which fails the triangle inequality.  Invariances:
      left  T -> T0 T (any T0 = (R0, t0)): R1^T R2 and |R0 (t1 - t2)| unchanged;
      right T -> T (R0, 0) (rotation only): theta of R0^T R1^T R2 R0 is that of R1^T R2,
        the translations are unchanged;
      NOT right T -> T (I, t0): t1 - t2 becomes t1 - t2 + (R1 - R2) t0.
    Raises ValueError unless length > 0."""
    L = _scalar(length)
    if not L > 0:
        raise ValueError("se3_product_dist: length must be > 0")
    T1, T2 = to_mp(T1), to_mp(T2)
    if len(T1) != 16 or len(T2) != 16:
        raise ValueError("se3_product_dist: expected 4x4 matrices (16 numbers)")
    R1 = T1[0:3] + T1[4:7] + T1[8:11]
    R2 = T2[0:3] + T2[4:7] + T2[8:11]
    th = so3_dist(R1, R2)
    dt = [T1[3] - T2[3], T1[7] - T2[7], T1[11] - T2[11]]
    return mp.sqrt((L * th) ** 2 + _norm2(dt))
