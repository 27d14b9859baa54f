"""Inputs of each function, band by band, and the error against the oracle:
shared by the C and the CasADi tests.

Every catalogue function has a Case: how to make one sample of its inputs in
a band (`declared`: as the declaration types them), its reference in
tests/oracle.py, its bands and which angle the report plots its error against
(`near`).  Which inputs are rotations or transforms, whose derivatives are
compared along the group, the declaration says (derive/catalogue/).  Outputs are
compared entry by entry, the returned status included (it is the last
entry); where they scale with the inputs (products of quaternions of norm up
to 1e3) relative to max(1, the largest entry).  Where the answer is not unique (ω or −ω at θ = π, q or −q, an
axis and its opposite, slerp towards q or −q at a quarter turn), every
right answer is accepted.  Where the problem is ill-conditioned, the error
is measured in the geometry instead (see `cayley_error`, `euler_error`).
"""
from __future__ import annotations

import functools
import math
import os
import zlib
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

import oracle
import oracle_lines as lines
import oracle_dq as dqo
import oracle_params as params
import oracle_se3 as se3
from harness import BANDS, BOUND, DTYPE, _unit, angle, functions, rotation, rotation_vector

COUNT = {"random": 24, "small": 24, "near_pi": 24, "zero": 1, "pi": 8, "large": 40,
         "non_unit": 24, "gimbal": 24, "lock": 8, "parallel": 24, "tiny": 24,
         "close": 24}
DECLARATIONS = {f.name: f for f in functions()}
EPS = {"double": 2.0 ** -52, "float": 2.0 ** -23}
U = {p: e / 2 for p, e in EPS.items()}               # unit roundoff
TINY = {"double": 2.0 ** -1022, "float": 2.0 ** -126}  # the smallest normal numbers
QUAT_BANDS = BANDS + ("non_unit",)
EULER_BANDS = ("random", "gimbal", "lock", "large")
# inverse Jacobians exist for |w| < 2 pi: the 'large' band (up to 20) would meet its poles
INVERSE_BANDS = ("random", "small", "near_pi", "zero", "pi")
JACOBIAN = {"double": 1e-12, "float": 1e-5}
JACOBIAN_SAMPLES = 12            # per band: the oracle's Jacobians take 10-100 ms each
ROT_EULER_BANDS = ("random", "gimbal", "lock", "small", "near_pi", "zero", "pi")


def floats(x, dtype=np.float64) -> np.ndarray:
    return np.array([float(v) for v in oracle.to_mp(x)], dtype=dtype)


def near_pi(theta, precision) -> bool:
    """θ at π to the rounding of the input: ω and −ω are both right."""
    return math.pi - float(theta) < 2 * EPS[precision]


@dataclass(frozen=True)
class Case:
    # (rng, band, dtype) -> tuple of inputs; `declared`: each input of the band,
    # sampled as its declaration types it (a rotation, transform or quaternion)
    make: Callable
    reference: Callable                  # the oracle: mp inputs -> flat list of outputs
    bands: tuple = BANDS
    # (precision, inputs, reference) -> other right answers (sign choices at π)
    others: Callable = field(default=lambda precision, inputs, want: [])
    # a whole error function, where the plain comparison would be ill-conditioned
    error: Callable | None = None
    # outputs that scale with the inputs (|q| up to 1e3): the error relative to
    # max(1, largest entry of the reference)
    relative: bool = False
    # bands where the outputs are ill-conditioned in the inputs: tests that
    # compare two evaluations of the same formula (printing fidelity,
    # derivatives) leave them out
    ill_conditioned: tuple = ()
    # the bound per precision where it is not BOUND (the Jacobians')
    bound: dict | None = None
    # at most this many samples per band (where the oracle is slow)
    count: int | None = None
    # inputs -> the factor by which rounding errors grow with them (the error
    # is divided by it): e.g. |angle|/π for an angle that multiplies the axis
    growth: Callable | None = None
    # reference -> a scale per entry, in place of `relative`'s one for all,
    # where the entries differ in size (a screw's point c grows like |d|/φ,
    # its axis, angle and slide do not)
    scales: Callable | None = None
    # the output entry with a cone point (a distance at 0, the declaration's
    # `kink`) where the reference is a list: derivative tests allow for it
    kink_entry: int | None = None
    # inputs -> the angle of the rotation the band is about (the report plots the
    # error against its distance from 0 or π); None: that of the first input
    near: Callable | None = None


# ------------------------------------------------- distance from the singular point
def rotation_angle(x) -> float:
    """The angle of a rotation given as a matrix (9), a transform (16), a
    rotation vector (3), a twist (6), a quaternion (4) or a dual quaternion (8)."""
    x = np.asarray(x, dtype=float).ravel()
    if x.size == 8:                               # a dual quaternion: its q_r
        x = x[:4]
    if x.size == 16:                              # a transform: its rotation
        x = x.reshape(4, 4)[:3, :3].ravel()
    elif x.size == 6:                             # a twist: its rotation vector
        x = x[3:]
    if x.size == 9:
        return float(oracle.mp.sqrt(sum(w * w for w in oracle.so3_log(x))))
    if x.size == 4:
        return 2 * math.atan2(float(np.linalg.norm(x[1:])), abs(float(x[0])))
    return float(np.linalg.norm(x))


def from_0_or_pi(theta: float) -> float:
    return min(theta, abs(math.pi - theta))


def near_first(inputs) -> float:
    """The default Case.near: the first input's angle from 0 or π."""
    return from_0_or_pi(rotation_angle(inputs[0]))


def near_second(inputs) -> float:
    """The second input's (a product's factor, an increment of plus)."""
    return from_0_or_pi(rotation_angle(inputs[1]))


def near_between(later: int):
    """The angle of R1ᵀ R2 (of transforms: of their rotations), R2 the input
    at index `later` of the first two: minus (R2, R1), dist and interp (R1, R2)."""
    def near(inputs):
        A, B = (np.asarray(x, dtype=float).ravel() for x in inputs[:2])
        if A.size == 8:                           # dual quaternions: their q_r
            first, second = (A[:4], B[:4]) if later == 1 else (B[:4], A[:4])
            return from_0_or_pi(rotation_angle(oracle.to_float(
                oracle.quat_mul(oracle.quat_conj(first), second))))
        if A.size == 16:
            A, B = A.reshape(4, 4)[:3, :3].ravel(), B.reshape(4, 4)[:3, :3].ravel()
        R2, R1 = (A, B) if later == 0 else (B, A)
        return from_0_or_pi(rotation_angle(oracle.to_float(
            oracle.so3_compose(oracle.so3_inverse(R1), R2))))
    return near


def near_skew(inputs) -> float:
    """A skew matrix (or a twist's 4x4 matrix): the angle of its vector."""
    W = np.asarray(inputs[0], dtype=float).reshape(-1)
    W = W.reshape(4, 4)[:3, :3].ravel() if W.size == 16 else W
    return from_0_or_pi(float(np.linalg.norm([W[7], W[2], W[3]])))


def near_lock(seq: str, angles=None):
    """Euler angles (or the angles of a rotation matrix): |sin a1| for a
    proper sequence, |cos a1| for a Tait-Bryan one: the distance from gimbal lock."""
    def near(inputs):
        a1 = float(inputs[0][1] if angles is None else angles(inputs[0])[1])
        return abs(math.sin(a1)) if seq[0] == seq[2] else abs(math.cos(a1))
    return near


def _slerp_near(inputs) -> float:
    return from_0_or_pi(rotation_angle(oracle.to_float(
        oracle.quat_mul(oracle.quat_conj(inputs[0]), inputs[1]))))


def _cayley_near(inputs) -> float:
    return from_0_or_pi(2 * math.atan(float(np.linalg.norm(inputs[0]))))


def _axis_angle_near(inputs) -> float:
    return from_0_or_pi(abs(float(inputs[1][0])))


# ------------------------------------------------------------------ sampling
def quaternion(rng, band, dtype=np.float64):
    """A quaternion of a rotation of the band, either sign; 'non_unit': a random
    rotation with |q| log-uniform in [1e-3, 1e3]."""
    w = rotation_vector(rng, "random" if band == "non_unit" else band)
    q = [x * (1 if rng.random() < 0.5 else -1) for x in oracle.quat_exp(w)]
    if band == "non_unit":
        q = [x * 10 ** rng.uniform(-3, 3) for x in q]
    return floats(q, dtype)


def declared(name):
    """The make of a function whose inputs are all typed in its declaration:
    each a rotation, transform or quaternion of the band."""
    sample = {"so3": lambda rng, b, t: rotation(rotation_vector(rng, b), t),
              "se3": transform, "quat": quaternion}
    inputs = DECLARATIONS[name].inputs
    untyped = [a.name for a in inputs if a.manifold not in sample]
    if untyped:
        raise ValueError(f"{name}: inputs {untyped} are not typed rotation, transform or "
                         f"quaternion in the declaration; give the Case its own make")
    return lambda rng, band, dtype: tuple(sample[a.manifold](rng, band, dtype) for a in inputs)


def euler_angles(rng, band, seq):
    """a0, a2 uniform in (−π, π); a1 in its range ('random'), within 1e-12..1e-2
    of gimbal lock ('gimbal'), at it to double rounding ('lock'); or all three
    uniform in [−20, 20] ('large')."""
    proper = seq[0] == seq[2]
    a = rng.uniform(-math.pi, math.pi, size=3)
    locks = (0.0, math.pi) if proper else (-math.pi / 2, math.pi / 2)
    lock = locks[rng.integers(2)]
    inward = 1.0 if lock == locks[0] else -1.0
    if band == "random":
        a[1] = rng.uniform(0, math.pi) if proper else rng.uniform(-math.pi / 2, math.pi / 2)
    elif band == "gimbal":
        a[1] = lock + inward * 10 ** rng.uniform(-12, -2)
    elif band == "lock":
        a[1] = lock
    else:
        a = rng.uniform(-20, 20, size=3)
    return a


def _minus_inputs(rng, band, dtype):
    R1 = rotation(rotation_vector(rng, "random"), dtype)
    w = rotation_vector(rng, band)
    R2 = np.array([float(x) for x in oracle.so3_plus(oracle.to_mp(R1), w)], dtype=dtype)
    return R2, R1


def _slerp_inputs(rng, band, dtype):
    """p random, q = p d with d of the band (their relative rotation), s in [−0.5, 1.5]."""
    p = quaternion(rng, "random")
    d = quaternion(rng, "random" if band == "non_unit" else band)
    q = floats(oracle.quat_mul(p, d))
    if band == "non_unit":
        p, q = p * 10 ** rng.uniform(-3, 3), q * 10 ** rng.uniform(-3, 3)
    return p.astype(dtype), q.astype(dtype), np.array([rng.uniform(-0.5, 1.5)], dtype)


# ------------------------------------------------- references and right answers
def _log_others(precision, inputs, want):
    """ω and −ω at θ = π."""
    theta = oracle.mp.sqrt(sum(w * w for w in want))
    return [[-w for w in want]] if near_pi(theta, precision) else []


def _quat_others(precision, inputs, want):
    """q and −q where w = 0 to rounding (a rotation by π)."""
    return [[-w for w in want]] if abs(want[0]) < 2 * EPS[precision] else []


def _axis_angle_others(precision, inputs, want):
    return [[-w for w in want[:3]] + want[3:]] if near_pi(want[3], precision) else []


def _slerp_others(precision, inputs, want):
    """At a quarter turn of p*q (a rotation by π) the nearer of q, −q is a tie:
    the path the oracle did not take (written here: oracle.quat_slerp would
    flip the other way back)."""
    mp = oracle.mp
    p, q, s = (oracle.to_mp(x) for x in inputs)
    d = oracle.quat_mul(oracle.quat_conj(p), q)
    if abs(d[0]) > 8 * EPS[precision] * mp.sqrt(sum(x * x for x in d)):
        return []
    norm_p, norm_q = (mp.sqrt(sum(x * x for x in v)) for v in (p, q))
    other = 1 if d[0] < 0 else -1             # the oracle went to −q if d0 < 0
    a, b = [x / norm_p for x in p], [other * x / norm_q for x in q]
    omega = mp.acos(sum(x * y for x, y in zip(a, b)))     # near π/2: well-conditioned
    ka, kb = (mp.sin(k * omega) / mp.sin(omega) for k in (1 - s[0], s[0]))
    return [[norm_p * (ka * x + kb * y) for x, y in zip(a, b)]]


def _with_status(f, status=0):
    return lambda *x: list(f(*x)) + [status]


def cayley_error(precision, inputs, got):
    """rot_to_cayley.  Status 1 exactly where |b| ≥ 1/u (up to a factor 2 of
    rounding), then b is the unit axis (either sign).  Otherwise b is compared
    as the rotation it gives: |Δb| / (1 + |b|²), the change of the angle per
    unit of b (|b| = tan(φ/2) grows like 2/(π − φ) near π, where the rounding
    of R leaves it a relative uncertainty u/(π − φ))."""
    R = inputs[0]
    status = int(got[-1])
    u = U[precision]
    w = oracle.so3_log(R)
    theta = oracle.mp.sqrt(sum(x * x for x in w))
    size = abs(oracle.mp.tan(theta / 2))   # |b|, huge at π to 50 digits
    if status == 1:
        assert size >= 1 / (2 * u), ("status 1 for a finite b", size)
        n = [x / theta for x in w]
        got = oracle.to_mp(got[:3])
        return float(min(max(abs(g - s * x) for g, x in zip(got, n)) for s in (1, -1)))
    assert status == 0 and size <= 2 / u, ("status 0 for an infinite b", size)
    b = oracle.rot_to_cayley(R)
    return float(max(abs(g - x) for g, x in zip(oracle.to_mp(got[:3]), b)) / (1 + size**2))


def _adjugate(M):
    """The adjugate of a 3×3 matrix (flat, row-major): the transpose of its cofactors."""
    def m(i, j):
        return M[3 * (i % 3) + (j % 3)]
    return [m(j + 1, i + 1) * m(j + 2, i + 2) - m(j + 1, i + 2) * m(j + 2, i + 1)
            for i in range(3) for j in range(3)]


def rates_inv_growth(seq):
    """max(1, 1/|det E|): E⁻¹ ~ 1/det E, whose rounding of a1 alone moves it by
    u/|det E| relative."""
    def growth(inputs):
        return float(max(1, 1 / max(abs(params.euler_rates_det(seq, oracle.to_mp(inputs[0]))),
                                    oracle.mpf(2) ** -60)))
    return growth


def rates_inv_error(seq):
    """euler_SEQ_rates_inv.  Status 1 exactly where |det E| ≤ u (up to a
    factor 2 of rounding), then the adjugate of E; otherwise E⁻¹.  Relative to
    the largest entry, and divided by max(1, 1/|det E|): E⁻¹ ~ 1/det E, whose
    rounding of a1 alone moves it by u/|det E| relative."""
    def error(precision, inputs, got):
        a = oracle.to_mp(inputs[0])
        status, got = int(got[9]), oracle.to_mp(got[:9])
        E, F = params.euler_rates(seq, a), abs(params.euler_rates_det(seq, a))
        u = U[precision]
        if status == 1:
            assert F <= 2 * u, ("status 1 off gimbal lock", F)
            want, growth = _adjugate(E), 1
        else:
            assert F >= u / 2, ("status 0 at gimbal lock", F)
            want, growth = params.euler_rates_inv(seq, a), rates_inv_growth(seq)(inputs)
        scale = max(1, max(abs(x) for x in want))
        return float(max(abs(g - w) for g, w in zip(got, want)) / scale / growth)
    return error


def euler_error(seq):
    """rot_to_euler_SEQ.  Status 1 exactly where |cos a1| (Tait–Bryan) or
    |sin a1| (proper), F, is at most u (up to rounding), with a2 = 0.  The
    angles a0 and a2 have condition number 1/F (only a0 ± a2 is defined at
    the lock), so their error is measured times min(1, F); a1 is compared
    as it is.  tests/test_c_values.py also checks that the angles rebuild R."""
    def error(precision, inputs, got):
        R = inputs[0]
        got = oracle.to_mp(got)
        status = int(got[3])
        want = getattr(oracle, f"rot_to_euler_{seq}")(R)
        F = abs(oracle.mp.sin(want[1]) if seq[0] == seq[2] else oracle.mp.cos(want[1]))
        u = U[precision]
        if status == 1:
            assert F <= 2 * u and got[2] == 0, ("status 1 off gimbal lock", F, got)
            return float(abs(got[1] - want[1]))
        assert F >= u / 2, ("status 0 at gimbal lock", F)
        pi = oracle.mp.pi
        assert all(-pi < a <= pi for a in got[:3:2]), ("a0 or a2 outside (-pi, pi]", got)
        err = max(_angle_difference(g, w) for g, w in zip(got[:3:2], want[::2]))
        return float(max(err * min(1, F), abs(got[1] - want[1])))
    return error


def _angle_difference(a, b):
    """|a − b| modulo 2π (−π and π are the same angle)."""
    d = abs(a - b)
    return min(d, abs(d - 2 * oracle.mp.pi))


def _rot_to_euler_inputs(seq):
    def make(rng, band, dtype):
        if band in EULER_BANDS:
            a = euler_angles(rng, band, seq)
            return (floats(getattr(oracle, f"euler_{seq}_to_rot")(a), dtype),)
        return (rotation(rotation_vector(rng, band), dtype),)
    return make


def _euler_cases():
    cases = {}
    for seq in oracle.EULER_SEQUENCES:
        def angles(rng, band, dtype, seq=seq):
            return (euler_angles(rng, band, seq).astype(dtype),)
        cases[f"euler_{seq}_to_rot"] = Case(angles, getattr(oracle, f"euler_{seq}_to_rot"),
                                            EULER_BANDS, near=near_lock(seq))
        cases[f"euler_{seq}_to_quat"] = Case(angles, getattr(oracle, f"euler_{seq}_to_quat"),
                                             EULER_BANDS, near=near_lock(seq))
        cases[f"euler_{seq}_rates"] = Case(angles, lambda a, seq=seq: params.euler_rates(seq, a),
                                           EULER_BANDS, relative=True, near=near_lock(seq))
        cases[f"euler_{seq}_rates_inv"] = Case(angles, _with_status(
            lambda a, seq=seq: params.euler_rates_inv(seq, a)), EULER_BANDS,
                                               error=rates_inv_error(seq), near=near_lock(seq),
                                               growth=rates_inv_growth(seq),
                                               ill_conditioned=("gimbal", "lock"))
        cases[f"rot_to_euler_{seq}"] = Case(
            _rot_to_euler_inputs(seq),
            _with_status(getattr(oracle, f"rot_to_euler_{seq}")), ROT_EULER_BANDS, error=euler_error(seq),
            # the identity is at gimbal lock where the first axis is repeated
            ill_conditioned=("gimbal", "lock") + (("zero",) if seq[0] == seq[2] else ()),
            near=near_lock(seq, getattr(oracle, f"rot_to_euler_{seq}")))
    return cases


def _unit_axis(rng, band, dtype):
    """A non-unit axis (norm log-uniform in [1e-3, 1e3]) and a signed angle of the band."""
    w = rotation_vector(rng, band)
    axis = w / (np.linalg.norm(w) or 1.0) if np.any(w) else rng.normal(size=3)
    sign = 1 if rng.random() < 0.5 else -1
    return ((axis * 10 ** rng.uniform(-3, 3)).astype(dtype),
            np.array([sign * np.linalg.norm(w)], dtype))


def _cayley_vector(rng, band, dtype):
    """b = tan(φ/2) s for φ of the band (up to |b| ~ 2e12 near π)."""
    w = rotation_vector(rng, band)
    theta = np.linalg.norm(w)
    b = [x * oracle.mp.tan(oracle.mpf(theta) / 2) / theta if theta else 0 * x
         for x in oracle.to_mp(w)]
    return (floats(b, dtype),)


def _mrp_vector(rng, band, dtype):
    """σ = tan(φ/4) s for φ of the band up to π (|σ| ≤ 1), or, half the time,
    its shadow −σ/|σ|² (|σ| ≥ 1, up to 4e12 for the smallest angles)."""
    w = rotation_vector(rng, "random" if band == "large" else band)
    theta = np.linalg.norm(w)
    s = [x * oracle.mp.tan(oracle.mpf(theta) / 4) / theta if theta else 0 * x
         for x in oracle.to_mp(w)]
    ss = sum(x * x for x in s)
    if band == "large" or (ss and rng.random() < 0.5):
        s = [-x / ss for x in s]
    return (floats(s, dtype),)


def _mrp_near(inputs) -> float:
    n = float(np.linalg.norm(inputs[0]))
    return from_0_or_pi(4 * math.atan(min(n, 1 / n) if n else 0.0))


def _mrp_others(precision, inputs, want):
    """σ and −σ at a rotation by π to rounding (|σ| = 1, w = 0)."""
    return [[-x for x in want]] if abs(1 - sum(x * x for x in want)) < 8 * EPS[precision] else []


def quat_cayley_error(precision, inputs, got):
    """quat_to_cayley.  Status 1 exactly where |w| ≤ u (|x| + |y| + |z|) (up to
    a factor 2 of rounding) or |w| is below the smallest normal number, then
    b is the unit axis with the sign of w; otherwise b = v/w relative to
    max(1, |b|): each entry is a quotient of two inputs."""
    q = oracle.to_mp(inputs[0])
    w, v = q[0], q[1:]
    u = U[precision]
    status = int(got[-1])
    got = oracle.to_mp(got[:3])
    one = sum(abs(x) for x in v)
    if status == 1:
        assert abs(w) <= max(2 * u * one, TINY[precision]), ("status 1 for a finite b", q)
        n = oracle.mp.sqrt(sum(x * x for x in v))
        sign = -1 if w < 0 else 1
        return float(max(abs(g - sign * x / n) for g, x in zip(got, v)))
    assert status == 0 and abs(w) >= u * one / 2, ("status 0 for a half turn", q)
    b = params.quat_to_cayley(q)
    return float(max(abs(g - x) for g, x in zip(got, b)) / max(1, max(abs(x) for x in b)))


def _nearest_inputs(rng, band, dtype):
    """M for rot_nearest: a rotation of the band plus a drift of 10^U(-17, -1)
    in each entry (the series below 2e-5 in double, 1e-2 in float; the
    eigenvector beyond); 'non_unit': any matrix, normal entries times
    10^U(-3, 3) (half of them with det M < 0); 'lock': near a matrix whose
    nearest rotation is not unique, U diag(s1, s2, d s3) V^T with
    s2 + d s3 = g s1, g = 10^U(-7, -1): rank 2 with s2 small, det < 0 with s2
    near s3, or s2 and s3 both small."""
    if band == "non_unit":
        return (np.array(rng.normal(size=9) * 10 ** rng.uniform(-3, 3), dtype),)
    if band == "lock":
        g, kind = 10 ** rng.uniform(-7, -1), rng.integers(3)
        s = ([1, g, 0], [1, 0.5 + g / 2, -(0.5 - g / 2)], [1, g / 2, g / 2 * rng.uniform()])[kind]
        U, V = (rotation(rotation_vector(rng, "random"), np.float64).reshape(3, 3) for _ in "UV")
        return (np.array((U @ np.diag(s) @ V.T).ravel() * 10 ** rng.uniform(-3, 3), dtype),)
    R = rotation(rotation_vector(rng, band), np.float64)
    return (np.array(R + rng.normal(size=9) * 10 ** rng.uniform(-17, -1), dtype),)


def _nearest_reference(M) -> list:
    """R (9 entries), dist, status 0: the C's outputs, from the oracle."""
    R, dist = params.rot_nearest(M)
    return list(R) + [dist, 0]


def _nearest_near(inputs) -> float:
    """The angle of the nearest rotation from 0 or π (0 where it is not unique)."""
    try:
        R, _ = params.rot_nearest(oracle.to_mp(inputs[0]))
    except ValueError:
        return 0.0
    return from_0_or_pi(rotation_angle([float(x) for x in R]))


# s2 + d s3 below which rot_nearest may say 'not unique' (status 1): ten times
# its documented thresholds
NEAREST_GAP = {"double": 1e-4, "float": 1e-2}


def nearest_error(precision, inputs, got):
    """rot_nearest.  The nearest rotation has condition number s1/gap, gap =
    s2 + d s3 (s1 ≥ s2 ≥ s3 the singular values of M, d the sign of det M): R
    is compared times gap/s1, dist relative to max(1, s1).  Status 1 (R = I)
    only where gap ≤ NEAREST_GAP s1; status 0 where the oracle finds the
    nearest rotation not unique fails."""
    M = oracle.to_mp(inputs[0])
    with oracle.mp.workdps(60):
        A = oracle.mp.matrix([M[0:3], M[3:6], M[6:9]])
        s = sorted(oracle.mp.svd_r(A, compute_uv=False), reverse=True)
        det = oracle.mp.det(A)
        gap = s[1] + (1 if det >= 0 else -1) * s[2]
    status = int(got[-1])
    if status == 1:
        assert gap <= NEAREST_GAP[precision] * s[0], ("status 1 for a unique nearest rotation",
                                                      float(gap / s[0]))
        assert list(got[:9]) == [1, 0, 0, 0, 1, 0, 0, 0, 1], ("status 1 with R != I", got[:9])
        dist = oracle.mp.sqrt(sum((m - i) ** 2 for m, i in zip(M, [1, 0, 0, 0, 1, 0, 0, 0, 1])))
        return float(abs(got[9] - dist) / max(1, s[0]))
    R, dist = params.rot_nearest(M)
    return float(max(max(abs(g - r) for g, r in zip(got[:9], R)) * gap / s[0],
                     abs(got[9] - dist) / max(1, s[0])))


CASES = {
    "so3_hat": Case(lambda rng, b, t: (rotation_vector(rng, b),), oracle.so3_hat),
    "so3_vee": Case(lambda rng, b, t: (floats(oracle.so3_hat(rotation_vector(rng, b))),),
                    oracle.so3_vee, near=near_skew),
    "so3_exp": Case(lambda rng, b, t: (rotation_vector(rng, b),), oracle.so3_exp),
    "so3_log": Case(declared, oracle.so3_log, others=_log_others),
    "so3_compose": Case(lambda rng, b, t: (rotation(rotation_vector(rng, "random"), t),
                                           rotation(rotation_vector(rng, b), t)),
                        oracle.so3_compose, near=near_second),
    "so3_inverse": Case(declared, oracle.so3_inverse),
    "so3_act": Case(lambda rng, b, t: (rotation(rotation_vector(rng, b), t), rng.normal(size=3)),
                    oracle.so3_act),
    "so3_plus": Case(lambda rng, b, t: (rotation(rotation_vector(rng, "random"), t),
                                        rotation_vector(rng, b)), oracle.so3_plus,
                     near=near_second),
    "so3_minus": Case(_minus_inputs, oracle.so3_minus,
                      others=_log_others, near=near_between(0)),
    "so3_dist": Case(lambda rng, b, t: _minus_inputs(rng, b, t)[::-1], oracle.so3_dist, ill_conditioned=("zero",),
                     near=near_between(1)),   # |w| at 0
    "quat_to_rot": Case(declared, oracle.quat_to_rot,
                        QUAT_BANDS),
    "rot_to_quat": Case(declared, oracle.rot_to_quat, others=_quat_others),
    "quat_mul": Case(lambda rng, b, t: (quaternion(rng, "non_unit", t), quaternion(rng, b, t)),
                     oracle.quat_mul, QUAT_BANDS, relative=True, near=near_second),
    "quat_conj": Case(declared, oracle.quat_conj, QUAT_BANDS,
                      relative=True),
    "quat_act": Case(lambda rng, b, t: (quaternion(rng, b, t), rng.normal(size=3)),
                     oracle.quat_act, QUAT_BANDS),
    "quat_normalize": Case(declared,
                           _with_status(oracle.quat_normalize), QUAT_BANDS),
    "quat_exp": Case(lambda rng, b, t: (rotation_vector(rng, b),), oracle.quat_exp),
    "quat_log": Case(declared, oracle.quat_log, QUAT_BANDS,
                     others=_log_others),
    # 'pi': a half turn between the ends, two paths (either is right; the
    # rounding of the inputs picks one): no derivative, no printing comparison
    "quat_slerp": Case(_slerp_inputs, lambda p, q, s: oracle.quat_slerp(p, q, s[0]), QUAT_BANDS,
                       others=_slerp_others, relative=True, ill_conditioned=("pi",),
                       near=_slerp_near),
    "cayley_to_rot": Case(_cayley_vector, oracle.cayley_to_rot,
                          ("random", "small", "near_pi", "zero"), near=_cayley_near),
    "rot_to_cayley": Case(declared, _with_status(oracle.rot_to_cayley),
                          error=cayley_error, ill_conditioned=("near_pi", "pi")),
    "cayley_to_quat": Case(_cayley_vector, params.cayley_to_quat,
                           ("random", "small", "near_pi", "zero"), near=_cayley_near),
    "quat_to_cayley": Case(declared, _with_status(params.quat_to_cayley), QUAT_BANDS,
                           error=quat_cayley_error, ill_conditioned=("near_pi", "pi")),
    "mrp_to_quat": Case(_mrp_vector, params.mrp_to_quat, near=_mrp_near),
    "mrp_to_rot": Case(_mrp_vector, params.mrp_to_rot, near=_mrp_near),
    "quat_to_mrp": Case(declared, params.quat_to_mrp, QUAT_BANDS, others=_mrp_others),
    "rot_to_mrp": Case(declared, params.rot_to_mrp, others=_mrp_others),
    # the angle multiplies the (normalised) axis: a relative rounding error u of
    # the rotation vector is an error |angle| u of the rotation ('large': |angle| ≤ 20)
    "axis_angle_to_rot": Case(_unit_axis, _with_status(
        lambda axis, angle: oracle.axis_angle_to_rot(axis, angle[0])),
        growth=lambda inputs: max(1.0, abs(float(inputs[1][0])) / math.pi),
        near=_axis_angle_near),
    "rot_nearest": Case(_nearest_inputs, _nearest_reference, QUAT_BANDS + ("lock",),
                        error=nearest_error, kink_entry=9, ill_conditioned=("lock",),
                        near=_nearest_near),
    "rot_to_axis_angle": Case(declared, oracle.rot_to_axis_angle,
                              others=_axis_angle_others,
                              ill_conditioned=("zero",)),    # the axis of the identity
    **_euler_cases(),
}


# ------------------------------------------------------------------- SE(3)
def translation(rng):
    """A random direction times a length log-uniform in [1e-3, 1e3]."""
    d = rng.normal(size=3)
    return d / np.linalg.norm(d) * 10 ** rng.uniform(-3, 3)


def transform(rng, band, dtype=np.float64):
    """T = [[exp(w), t], [0, 1]], w of the band, t as `translation`, rounded."""
    R = rotation(rotation_vector(rng, band), dtype).reshape(3, 3)
    T = np.eye(4, dtype=dtype)
    T[:3, :3], T[:3, 3] = R, translation(rng)
    return T.ravel()


def twist(rng, band, dtype=np.float64):
    """ξ = (v, w): v as `translation`, w a rotation vector of the band."""
    return np.concatenate([translation(rng), rotation_vector(rng, band)]).astype(dtype)


def _se3_minus_inputs(rng, band, dtype):
    """(T2, T1): T1 random, T2 = T1 exp(ξ) with ξ of the band (rounded)."""
    T1 = transform(rng, "random", dtype)
    T2 = floats(se3.se3_compose(oracle.to_mp(T1), se3.se3_exp_closed(twist(rng, band))), dtype)
    return T2, T1


def _product_dist_inputs(rng, band, dtype):
    """(T1, T2) as for se3_dist, and a length log-uniform in [1e-2, 1e2]."""
    T2, T1 = _se3_minus_inputs(rng, band, dtype)
    return T1, T2, np.array([10 ** rng.uniform(-2, 2)], dtype)


def _twist_of(w, t):
    """(Jl(w)⁻¹ t, w): the twist with rotation vector w whose exp translates by t."""
    v = se3.so3_jac_left_inv_series(w)
    return [sum(v[3 * i + j] * t[j] for j in range(3)) for i in range(3)] + list(w)


def _se3_log_others(precision, inputs, want):
    """At θ = π the twist of −w as well."""
    w = want[3:]
    theta = oracle.mp.sqrt(sum(x * x for x in w))
    if not near_pi(theta, precision):
        return []
    t = se3.se3_exp(want)[3:12:4]
    return [_twist_of([-x for x in w], t)]


def _interp_others(group):
    """At a half turn between the ends, the other geodesic too."""
    def others(precision, inputs, want):
        A, B, s = (oracle.to_mp(x) for x in inputs)
        if group == "se3":
            d = se3.se3_minus(B, A)
            w = d[3:]
        else:
            w = d = oracle.so3_minus(B, A)
        if not near_pi(oracle.mp.sqrt(sum(x * x for x in w)), precision):
            return []
        if group == "so3":
            return [oracle.so3_plus(A, [-s[0] * x for x in d])]
        other = _twist_of([-x for x in w], se3.se3_exp(d)[3:12:4])
        return [se3.se3_plus(A, [s[0] * x for x in other])]
    return others


def _interp_inputs(group):
    def make(rng, band, dtype):
        s = np.array([rng.uniform(-0.5, 1.5)], dtype)
        if group == "so3":
            return (*_minus_inputs(rng, band, dtype)[::-1], s)
        return (*_se3_minus_inputs(rng, band, dtype)[::-1], s)
    return make


def _mat_vec(M, x):
    n = len(x)
    return [sum(M[n * i + j] * x[j] for j in range(n)) for i in range(len(M) // n)]


def _neg(x):
    return [-e for e in x]


def _so3_minus_jac(R2, R1):
    """Jr(w)⁻¹, −Jl(w)⁻¹ at w = R2 ⊖ R1 (tests/test_oracle_se3.py checks these
    closed forms against the oracle's numerical Jacobians of the definitions)."""
    w = oracle.so3_minus(R2, R1)
    return se3.so3_jac_right_inv_series(w) + _neg(se3.so3_jac_left_inv_series(w))


def _se3_minus_jac(T2, T1):
    xi = se3.se3_minus(T2, T1)
    return se3.se3_jac_right_inv_series(xi) + _neg(se3.se3_jac_left_inv_series(xi))


def _minus_jac_others(group):
    """At θ = π the Jacobians at the other log too."""
    def others(precision, inputs, want):
        A, B = (oracle.to_mp(x) for x in inputs)
        if group == "so3":
            w = oracle.so3_minus(A, B)
            other = _neg(w)
            jr, jl = se3.so3_jac_right_inv_series, se3.so3_jac_left_inv_series
            theta = oracle.mp.sqrt(sum(x * x for x in w))
        else:
            xi = se3.se3_minus(A, B)
            theta = oracle.mp.sqrt(sum(x * x for x in xi[3:]))
            other = _twist_of(_neg(xi[3:]), se3.se3_exp(xi)[3:12:4])
            jr, jl = se3.se3_jac_right_inv_series, se3.se3_jac_left_inv_series
        if not near_pi(theta, precision):
            return []
        return [jr(other) + _neg(jl(other))]
    return others


def _so3_plus_jac(R, w):
    """exp(w)ᵀ and Jr(w) (closed forms checked in tests/test_oracle_se3.py)."""
    return oracle.so3_inverse(oracle.so3_exp(w)) + se3.so3_jac_right_series(w)


def _se3_plus_jac(T, xi):
    """Ad(exp(−ξ)) and Jr(ξ) (closed forms checked in tests/test_oracle_se3.py)."""
    return se3.se3_adjoint(se3.se3_exp(_neg(xi))) + se3.se3_jac_right_series(xi)


def _se3_act_jac(T, p):
    """[R, −R [p]×] and R (checked in tests/test_oracle_se3.py)."""
    R = se3.se3_to_rt(T)[:9]
    RP = _neg(oracle.so3_compose(R, oracle.so3_hat(p)))
    return [x for i in range(3) for x in R[3 * i:3 * i + 3] + RP[3 * i:3 * i + 3]] + R


def _so3_act_jac(R, p):
    return _neg(oracle.so3_compose(R, oracle.so3_hat(p))) + list(R)


def _random_then(first, second):
    """(first of a random rotation, second of the band)."""
    return lambda rng, b, t: (first(rng, "random", t), second(rng, b, t))


SE3_CASES = {
    "se3_compose": Case(_random_then(transform, transform), se3.se3_compose, relative=True,
                        near=near_second),
    "se3_inverse": Case(declared, se3.se3_inverse,
                        relative=True),
    "se3_relative": Case(_random_then(transform, transform), se3.se3_relative,
                         relative=True),
    "se3_act": Case(lambda rng, b, t: (transform(rng, b, t), translation(rng).astype(t)),
                    se3.se3_act, relative=True),
    "se3_act_dir": Case(lambda rng, b, t: (transform(rng, b, t), translation(rng).astype(t)),
                        se3.se3_act_dir, relative=True),
    "se3_from_rt": Case(lambda rng, b, t: (rotation(rotation_vector(rng, b), t),
                                           translation(rng).astype(t)),
                        se3.se3_from_rt, relative=True),
    "se3_to_rt": Case(declared, se3.se3_to_rt, relative=True),
    "se3_hat": Case(lambda rng, b, t: (twist(rng, b, t),), se3.se3_hat, relative=True),
    "se3_vee": Case(lambda rng, b, t: (floats(se3.se3_hat(twist(rng, b)), t),), se3.se3_vee,
                    relative=True, near=near_skew),
    "se3_adjoint": Case(declared, se3.se3_adjoint,
                        relative=True),
    "se3_exp": Case(lambda rng, b, t: (twist(rng, b, t),), se3.se3_exp, relative=True),
    "se3_log": Case(declared, se3.se3_log, others=_se3_log_others, relative=True),
    "se3_plus": Case(_random_then(transform, twist), se3.se3_plus, relative=True,
                     near=near_second),
    "se3_minus": Case(_se3_minus_inputs, se3.se3_minus,
                      others=_se3_log_others, relative=True, near=near_between(0)),
    "se3_dist": Case(lambda rng, b, t: _se3_minus_inputs(rng, b, t)[::-1], se3.se3_dist, relative=True, ill_conditioned=("zero",),
                     near=near_between(1)),
    "se3_product_dist": Case(_product_dist_inputs,
                             lambda A, B, length: params.se3_product_dist(A, B, length[0]),
                             relative=True, ill_conditioned=("zero",), near=near_between(1)),
    "se3_interp": Case(_interp_inputs("se3"), lambda A, B, s: se3.se3_interp(A, B, s[0]), others=_interp_others("se3"),
                       relative=True, ill_conditioned=("pi",), near=near_between(1)),   # two paths, as slerp
    "so3_interp": Case(_interp_inputs("so3"), lambda A, B, s: se3.so3_interp(A, B, s[0]), others=_interp_others("so3"),
                       ill_conditioned=("pi",), near=near_between(1)),
    "so3_jac_left": Case(lambda rng, b, t: (rotation_vector(rng, b),),
                         se3.so3_jac_left_series, bound=JACOBIAN, count=JACOBIAN_SAMPLES),
    "so3_jac_right": Case(lambda rng, b, t: (rotation_vector(rng, b),),
                          se3.so3_jac_right_series, bound=JACOBIAN, count=JACOBIAN_SAMPLES),
    "so3_jac_left_inv": Case(lambda rng, b, t: (rotation_vector(rng, b),),
                             se3.so3_jac_left_inv_series, INVERSE_BANDS, bound=JACOBIAN, count=JACOBIAN_SAMPLES),
    "so3_jac_right_inv": Case(lambda rng, b, t: (rotation_vector(rng, b),),
                              se3.so3_jac_right_inv_series, INVERSE_BANDS, bound=JACOBIAN, count=JACOBIAN_SAMPLES),
    "se3_jac_left": Case(lambda rng, b, t: (twist(rng, b, t),), se3.se3_jac_left_series,
                         relative=True, bound=JACOBIAN, count=JACOBIAN_SAMPLES),
    "se3_jac_right": Case(lambda rng, b, t: (twist(rng, b, t),), se3.se3_jac_right_series,
                          relative=True, bound=JACOBIAN, count=JACOBIAN_SAMPLES),
    "se3_jac_left_inv": Case(lambda rng, b, t: (twist(rng, b, t),),
                             se3.se3_jac_left_inv_series, INVERSE_BANDS, relative=True,
                             bound=JACOBIAN, count=JACOBIAN_SAMPLES),
    "se3_jac_right_inv": Case(lambda rng, b, t: (twist(rng, b, t),),
                              se3.se3_jac_right_inv_series, INVERSE_BANDS, relative=True,
                              bound=JACOBIAN, count=JACOBIAN_SAMPLES),
    "so3_plus_jac": Case(lambda rng, b, t: (rotation(rotation_vector(rng, "random"), t),
                                            rotation_vector(rng, b)), _so3_plus_jac,
                         bound=JACOBIAN, count=JACOBIAN_SAMPLES, near=near_second),
    "so3_minus_jac": Case(_minus_inputs, _so3_minus_jac,
                          others=_minus_jac_others("so3"), bound=JACOBIAN, count=JACOBIAN_SAMPLES,
                          near=near_between(0)),
    "so3_act_jac": Case(lambda rng, b, t: (rotation(rotation_vector(rng, b), t),
                                           rng.normal(size=3)), _so3_act_jac),      # plain products: the plain bound
    "se3_plus_jac": Case(_random_then(transform, twist), _se3_plus_jac, relative=True,
                         bound=JACOBIAN, count=JACOBIAN_SAMPLES, near=near_second),
    "se3_minus_jac": Case(_se3_minus_inputs, _se3_minus_jac,
                          others=_minus_jac_others("se3"), relative=True, bound=JACOBIAN,
                          count=JACOBIAN_SAMPLES, near=near_between(0)),
    "se3_act_jac": Case(lambda rng, b, t: (transform(rng, b, t), translation(rng).astype(t)),
                        _se3_act_jac, relative=True),
}
CASES.update(SE3_CASES)


# ----------------------------------------------------- lines and screws
# sin α of the switches: line_common_normal's √ε, line_distance's 4u
PARALLEL = {"double": (2.0 ** -26, 2.0 ** -51), "float": (2.0 ** -11.5, 2.0 ** -22)}


def line(rng, dtype=np.float64):
    """The line through a point (as `translation`) along a random unit direction."""
    s, c = _unit(rng), translation(rng)
    return np.concatenate([s, np.cross(c, s)]).astype(dtype)


def dual_vector(rng, dtype=np.float64):
    """A screw: a line times a magnitude in [0.1, 10], with a pitch in [−2, 2]."""
    L = line(rng)
    m, k = 10 ** rng.uniform(-1, 1), rng.uniform(-2, 2)
    return np.concatenate([m * L[:3], m * (L[3:] + k * L[:3])]).astype(dtype)


def _line_pair(rng, band, dtype):
    """Two lines: independent ('random'), or at an angle log-uniform in
    [1e-12, 1e-2], either way round, away from the precision's parallel
    switches by a factor of 10 ('parallel')."""
    L1 = line(rng, dtype)
    if band == "random":
        return L1, line(rng, dtype)
    switches = PARALLEL["double" if dtype == np.float64 else "float"]
    while True:
        alpha = 10 ** rng.uniform(-12, -2)
        if not any(k / 10 < alpha < k * 10 for k in switches):
            break
    s1 = L1[:3].astype(np.float64)
    across = np.cross(s1, _unit(rng))
    s2 = np.cos(alpha) * s1 + np.sin(alpha) * across / np.linalg.norm(across)
    s2 *= 1 if rng.random() < 0.5 else -1
    c2 = translation(rng)
    return L1, np.concatenate([s2, np.cross(c2, s2)]).astype(dtype)


def _pair_angle(inputs):
    s1, s2 = (oracle.to_mp(x)[:3] for x in inputs)
    x = [s1[1] * s2[2] - s1[2] * s2[1], s1[2] * s2[0] - s1[0] * s2[2],
         s1[0] * s2[1] - s1[1] * s2[0]]
    return oracle.mp.sqrt(sum(e * e for e in x)) / oracle.mp.sqrt(
        sum(e * e for e in s1) * sum(e * e for e in s2))


def _thresholds(precision):
    return {"eps": EPS[precision], "tiny": {"double": 2.2250738585072014e-308,
                                             "float": 1.1754943508222875e-38}[precision]}


def _distance_error(precision, inputs, got):
    """|d − oracle| with the precision's parallel switch (sin α ≤ 4u), relative to max(1, d)
    and divided by the condition number max(1, |c1| + |c2|)/(max(1, d) sin α)
    of the distance along the common normal (1 for parallel lines)."""
    switch = 4 * EPS[precision] ** 2                    # sin²α ≤ (4u)²: parallel
    want = lines.line_distance(*[oracle.to_mp(x) for x in inputs],
                               **dict(_thresholds(precision), eps=switch))
    sin_a = _pair_angle(inputs)
    c = [lines.line_closest_point(oracle.to_mp(x))[:3] for x in inputs]
    far = max(1, sum(oracle.mp.sqrt(sum(e * e for e in ci)) for ci in c))
    growth = 1 if sin_a ** 2 <= switch else far / max(1, abs(want[0])) / sin_a
    return float(abs(got[0] - want[0]) / max(1, abs(want[0])) / max(1, growth))


def _on_line(p, L):
    """The distance from p to the line L (unit direction)."""
    return lines.line_point_distance(L, p)[0]


def _common_normal_error(precision, inputs, got):
    """Against the oracle (with the precision's switch), and the geometry: p1 on
    L1, p2 on L2, p2 − p1 along n, N = (n, p1 × n); relative to max(1, |p1|,
    |p2|).  For lines that are not parallel the error but that of the feet'
    being on their lines is divided by the condition number 1/sin α: rounding
    the directions by u turns n by u/sin α and moves the feet by that times
    their distance from the origin."""
    L1, L2 = (oracle.to_mp(x) for x in inputs)
    want = lines.line_common_normal(L1, L2, **_thresholds(precision))
    if want[-1] != got[-1]:
        return math.inf
    scale = max(1, max(abs(x) for x in got[6:12]))
    n, p1, p2 = got[:3], got[6:9], got[9:12]

    def cross(a, b):
        return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    errs = [max(abs(g - w) for g, w in zip(got, want)) / scale]
    if got[-1] != 2:
        errs += [max(abs(a - b) for a, b in zip(cross(p1, n), got[3:6])) / scale,
                 max(abs(e) for e in cross([b - a for a, b in zip(p1, p2)], n)) / scale]
    growth = 1 / _pair_angle(inputs) if got[-1] == 0 else 1
    on_lines = max(_on_line(p1, L1), _on_line(p2, L2)) / scale    # well-conditioned
    return float(max(max(errs) / max(1, growth), on_lines))


def _screw_scales(want):
    """(s, c, φ, t, status): c relative to max(1, |c|), t to max(1, |t|), the
    unit axis s and the angle φ absolute."""
    c, t = max(1, max(abs(x) for x in want[3:6])), max(1, abs(want[7]))
    return [1, 1, 1, c, c, c, 1, t, 1]


def _screw_others(precision, inputs, want):
    """At φ = π, the axis −s with the slide −t as well."""
    if not near_pi(want[6], precision):
        return []
    return [[-x for x in want[:3]] + list(want[3:7]) + [-want[7], want[8]]]


def _zero_dir(make):
    """`make`, with the direction (the first three entries of the first input) zero in 'zero'."""
    def sample(rng, band, dtype):
        x = make(rng, dtype)
        if band == "zero":
            x = x.copy()
            x[:3] = 0
        return (x,)
    return sample


def _screw_motion(rng, band, dtype):
    """(s, c, φ, t): a unit s, c a point, φ an angle of the band, t in [−10, 10]
    ('tiny': a random angle, c and t scaled as by _tiny)."""
    c, t = translation(rng), rng.uniform(-10, 10)
    if band == "tiny":
        c, t = _tiny(c, rng), _tiny(t, rng)
    return (_unit(rng).astype(dtype), c.astype(dtype),
            np.array([angle(rng, "random" if band == "tiny" else band)], dtype),
            np.array([t], dtype))


def _twist_band(rng, band, dtype):
    """A twist of the band ('tiny': a random rotation, v scaled as by _tiny)."""
    xi = twist(rng, "random" if band == "tiny" else band)
    if band == "tiny":
        xi[:3] = _tiny(xi[:3], rng)
    return (xi.astype(dtype),)


def _tiny(x, rng):
    """x scaled by a factor log-uniform in [1e-12, 1e-6] (the 'tiny' band)."""
    return x * 10 ** rng.uniform(-12, -6)


def _displacement(rng, band, dtype):
    """T of a rotation of the band ('zero': R = I, a pure translation; 'tiny': a
    random rotation and a translation of length 1e-15..1e-3)."""
    T = transform(rng, "random" if band == "tiny" else band)
    if band == "tiny":
        T[3:12:4] = _tiny(T[3:12:4], rng)
    return (T.astype(dtype),)


def _pitch_growth(inputs):
    """|w|/|v| (at least 1); 1 for v = 0, where k = 0 exactly (status 1)."""
    v, w = (np.asarray(x, float) for x in (inputs[0][:3], inputs[0][3:]))
    nv = float(np.linalg.norm(v))
    return 1.0 if nv == 0 else max(1.0, float(np.linalg.norm(w)) / nv)


def _scalar_ref(f):
    return lambda *args: f(*[a[0] if len(a) == 1 else a for a in args])


def _two_points(rng, band, dtype):
    """Two points as `translation` ('random'), one twice ('zero'), or 'close':
    p up to 5e3 from the origin and q = p + |p| 10^U(-6, -2) in a random
    direction (the moment of such a line cancels if formed as p x q)."""
    p = translation(rng)
    if band == "zero":
        return (p.astype(dtype),) * 2
    if band == "close":
        p = p / np.linalg.norm(p) * 10 ** rng.uniform(0, math.log10(5e3))
        q = p + np.linalg.norm(p) * 10 ** rng.uniform(-6, -2) * _unit(rng)
        return p.astype(dtype), q.astype(dtype)
    return p.astype(dtype), translation(rng).astype(dtype)


# In 'zero' the status branch is taken: the outputs jump there (a zero direction
# has no line), so the tests of derivatives leave it out ('ill_conditioned').
LINE_CASES = {
    "line_from_points": Case(_two_points, lines.line_from_points, ("random", "zero", "close"),
                             relative=True, ill_conditioned=("zero",)),
    "line_from_point_dir": Case(
        lambda rng, b, t: (translation(rng).astype(t),
                           (0 if b == "zero" else 1) * translation(rng).astype(t)),
        lines.line_from_point_dir, ("random", "zero"), relative=True, ill_conditioned=("zero",)),
    "line_closest_point": Case(_zero_dir(dual_vector), lines.line_closest_point,
                               ("random", "zero"), relative=True, ill_conditioned=("zero",)),
    "line_normalize": Case(_zero_dir(dual_vector), lines.line_normalize, ("random", "zero"),
                           relative=True, ill_conditioned=("zero",)),
    "line_point_distance": Case(lambda rng, b, t: (dual_vector(rng, t), translation(rng).astype(t)),
                                lines.line_point_distance, ("random",), relative=True),
    "line_distance": Case(_line_pair, lines.line_distance, ("random", "parallel"),
                          error=_distance_error, ill_conditioned=("parallel",)),
    "line_angle": Case(_line_pair, lines.line_angle, ("random", "parallel")),
    "line_common_normal": Case(_line_pair, lines.line_common_normal, ("random", "parallel"),
                               error=_common_normal_error, ill_conditioned=("parallel",)),
    "line_transform": Case(lambda rng, b, t: (transform(rng, b, t), line(rng, t)),
                           lines.line_transform, ("random", "small", "near_pi"), relative=True),
    "dual_dot": Case(lambda rng, b, t: (dual_vector(rng, t), dual_vector(rng, t)),
                     lines.dual_dot, ("random",), relative=True),
    "dual_cross": Case(lambda rng, b, t: (dual_vector(rng, t), dual_vector(rng, t)),
                       lines.dual_cross, ("random",), relative=True),
    # k = v·w/v·v: rounding w by u |w| moves k by u |w|/|v|
    "screw_pitch": Case(_zero_dir(dual_vector), lines.screw_pitch, ("random", "zero"),
                        growth=_pitch_growth, ill_conditioned=("zero",)),
    "screw_from_line": Case(lambda rng, b, t: (line(rng, t), np.array([10 ** rng.uniform(-1, 1)], t),
                                               np.array([rng.uniform(-2, 2)], t)),
                            _scalar_ref(lines.screw_from_line), ("random",), relative=True),
    "screw_to_line": Case(_zero_dir(dual_vector), lines.screw_to_line, ("random", "zero"),
                          relative=True, ill_conditioned=("zero",)),
    # c grows like |d|/φ as φ → 0: its error is relative to it (_screw_scales)
    "se3_to_screw": Case(_displacement, lines.se3_to_screw, ("random", "small", "near_pi", "pi",
                                                             "zero", "tiny"), others=_screw_others, scales=_screw_scales,
                         ill_conditioned=("small", "zero")),
    "screw_to_se3": Case(_screw_motion, _scalar_ref(lines.screw_to_se3),
                         ("random", "small", "near_pi", "large", "tiny"), relative=True,
                         growth=lambda inputs: max(1.0, abs(float(inputs[2][0])) / math.pi)),
    **{f"screw_{a}": Case(lambda rng, b, t: (np.array([angle(rng, b)], t),
                                             np.array([rng.uniform(-10, 10)], t)),
                          _scalar_ref(getattr(lines, f"screw_{a}")), ("random", "large"),
                          relative=True,
                          growth=lambda inputs: max(1.0, abs(float(inputs[0][0])) / math.pi))
       for a in "xyz"},
    "screw_to_twist": Case(_screw_motion, _scalar_ref(lines.screw_to_twist), ("random",),
                           relative=True),
    "twist_to_screw": Case(_twist_band, lines.twist_to_screw,
                           ("random", "small", "zero", "large", "tiny"), scales=_screw_scales,
                           ill_conditioned=("small", "zero")),
}
CASES.update(LINE_CASES)


# ----------------------------------------------------------- dual quaternions
def dual_quaternion(rng, band, dtype=np.float64):
    """σ of a transform of the band (as `transform`), either sign, rounded."""
    Q = dqo.se3_to_dq(transform(rng, band))
    return floats([x * (1 if rng.random() < 0.5 else -1) for x in Q], dtype)


def _dq_from(make):
    """`make`'s inputs with each transform (16 entries) as its dual quaternion."""
    def sample(rng, band, dtype):
        return tuple(floats(dqo.se3_to_dq(x), dtype) if np.size(x) == 16 else x
                     for x in make(rng, band, dtype))
    return sample


def _dq_sign_others(precision, inputs, want):
    """σ and −σ are one motion: where the oracle's sign is a choice (w = 0 to
    rounding), the other sign too."""
    return [[-x for x in want]] if abs(want[0]) < 2 * EPS[precision] else []


def _dq_sclerp(A, B, s):
    """A (A* B)^s with A's scale (the contract for A not unit, which the
    derivative tests meet): A dq_exp(s dq_log(A* B)); dqo.dq_sclerp(A, B, s)
    for a unit A."""
    return dqo.dq_mul(A, dqo.dq_exp([s[0] * x for x in dqo.dq_log(dqo.dq_mul(dqo.dq_conj(A), B))]))


def _dq_sclerp_others(precision, inputs, want):
    """At a half turn between the ends, the path of the other twist of A* B too
    (as se3_interp's)."""
    A, B, s = (oracle.to_mp(x) for x in inputs)
    xi = dqo.dq_log(dqo.dq_mul(dqo.dq_conj(A), B))
    return [dqo.dq_mul(A, dqo.dq_exp([s[0] * x for x in other]))
            for other in _se3_log_others(precision, None, xi)]


def _dq_normalize_inputs(rng, band, dtype):
    """σ of the band times k, |k| log-uniform in [1e-3, 1e3], plus a drift of
    1e-6 relative in each entry (not unit)."""
    Q = np.asarray(dual_quaternion(rng, band), float)
    Q = Q * (1 + 1e-6 * rng.normal(size=8)) * 10 ** rng.uniform(-3, 3)
    return (Q.astype(dtype),)


DQ_BANDS = ("random", "small", "near_pi", "zero", "pi")
DQ_CASES = {
    "dq_mul": Case(lambda rng, b, t: (dual_quaternion(rng, "random", t), dual_quaternion(rng, b, t)),
                   dqo.dq_mul, DQ_BANDS, relative=True, near=near_second),
    "dq_conj": Case(lambda rng, b, t: (dual_quaternion(rng, b, t),), dqo.dq_conj, DQ_BANDS,
                    relative=True),
    "dq_conj_dual": Case(lambda rng, b, t: (dual_quaternion(rng, b, t),), dqo.dq_conj_dual,
                         DQ_BANDS, relative=True),
    "dq_conj_both": Case(lambda rng, b, t: (dual_quaternion(rng, b, t),), dqo.dq_conj_both,
                         DQ_BANDS, relative=True),
    "se3_to_dq": Case(declared, dqo.se3_to_dq, DQ_BANDS, others=_dq_sign_others, relative=True),
    "dq_to_se3": Case(lambda rng, b, t: (dual_quaternion(rng, b, t),), dqo.dq_to_se3, DQ_BANDS,
                      relative=True),
    "dq_normalize": Case(_dq_normalize_inputs, _with_status(dqo.dq_normalize), DQ_BANDS,
                         relative=True),
    "dq_act": Case(lambda rng, b, t: (dual_quaternion(rng, b, t), translation(rng).astype(t)),
                   dqo.dq_act, DQ_BANDS, relative=True),
    "dq_act_line": Case(lambda rng, b, t: (dual_quaternion(rng, b, t), line(rng, t)),
                        dqo.dq_act_line, DQ_BANDS, relative=True),
    "dq_exp": Case(lambda rng, b, t: (twist(rng, b, t),), dqo.dq_exp, relative=True),
    "dq_log": Case(lambda rng, b, t: (dual_quaternion(rng, b, t),), dqo.dq_log, DQ_BANDS,
                   others=_se3_log_others, relative=True),
    "dq_sclerp": Case(_dq_from(_interp_inputs("se3")), _dq_sclerp, DQ_BANDS,
                      others=_dq_sclerp_others, relative=True, ill_conditioned=("pi",),
                      near=near_between(1)),
    "screw_to_dq": Case(_screw_motion, _scalar_ref(dqo.screw_to_dq),
                        ("random", "small", "near_pi", "large", "tiny"), relative=True,
                        growth=lambda inputs: max(1.0, abs(float(inputs[2][0])) / math.pi)),
    "dq_to_screw": Case(_dq_from(_displacement), dqo.dq_to_screw,
                        ("random", "small", "near_pi", "pi", "zero", "tiny"), others=_screw_others,
                        scales=_screw_scales, ill_conditioned=("small", "zero")),
}
CASES.update(DQ_CASES)


def bound(name, precision):
    """The bound of the function's error (BOUND, or the Jacobians' looser one)."""
    return (CASES[name].bound or BOUND)[precision]


def samples(name, band, precision):
    """The inputs of the function in the band, a fixed list (seeded by the name)."""
    for inputs in _samples(name, band, precision):
        yield [x.copy() for x in inputs]


@functools.lru_cache(maxsize=None)
def _samples(name, band, precision):
    make = CASES[name].make
    make = declared(name) if make is declared else make
    rng = np.random.default_rng([zlib.crc32(name.encode()), BANDS.index(band)
                                 if band in BANDS else len(BANDS) + sorted(COUNT).index(band),
                                 len(precision)])
    count = min(COUNT[band], CASES[name].count or COUNT[band], CAP or COUNT[band])
    return tuple([np.asarray(x, dtype=DTYPE[precision]) for x in make(rng, band, DTYPE[precision])]
                 for _ in range(count))


# RBM_SAMPLES=n: at most n samples per band (the sanitizer run: memory errors
# do not need 24 samples of every band to show)
CAP = int(os.environ.get("RBM_SAMPLES", "0"))


def reference(name, inputs):
    """The oracle's outputs at the exact inputs, as a flat list of mpf
    (remembered: several tests and platforms ask for the same)."""
    key = (name,) + tuple((np.asarray(x).dtype.str, np.asarray(x).tobytes()) for x in inputs)
    if key not in _REFERENCES:
        _REFERENCES[key] = oracle.to_mp(CASES[name].reference(*[oracle.to_mp(x) for x in inputs]))
    return list(_REFERENCES[key])


_REFERENCES = {}


def error(name, precision, inputs, got):
    """max |C − oracle| per entry, or the case's own measure; the smallest
    over the right answers."""
    case = CASES[name]
    got = oracle.to_mp(got)
    if not all(math.isfinite(g) for g in got):       # no reference is NaN or Inf
        return math.inf
    if case.error is not None:
        return case.error(precision, inputs, got)
    want = reference(name, inputs)
    assert len(got) == len(want), (name, len(got), len(want))
    scale = max(1, max(abs(w) for w in want)) if case.relative else 1
    if case.growth is not None:
        scale *= case.growth(inputs)

    def deviation(answer):
        if case.scales is None:
            return max(abs(g - w) for g, w in zip(got, answer))
        return max(abs(g - w) / s for g, w, s in zip(got, answer, case.scales(answer)))
    return min(float(deviation(answer) / scale)
               for answer in [want] + case.others(precision, inputs, want))
