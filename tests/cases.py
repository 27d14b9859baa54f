"""Inputs of each function, band by band, and the error against the oracle:
shared by the C and the CasADi tests.

Every catalogue function has a Case: how to make one sample of its inputs in
a band, its reference in tests/oracle.py, its bands, and which inputs are
rotations (their derivatives are compared along the group).  Outputs are
compared entry by entry, the returned status included (it is the last
entry); where they scale with the inputs (products of quaternions of norm up
to 1e3) relative to max(1, the largest entry).  Where the answer is not unique (ω or −ω at θ = π, q or −q, an
axis and its opposite, slerp towards q or −q at a quarter turn), every
right answer is accepted.  Where the problem is ill-conditioned, the error
is measured in the geometry instead (see `cayley_error`, `euler_error`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

import oracle
from harness import BANDS, DTYPE, rotation, rotation_vector

COUNT = {"random": 40, "small": 40, "near_pi": 40, "zero": 1, "pi": 8, "large": 100,
         "non_unit": 40, "gimbal": 40, "lock": 8}
EPS = {"double": 2.0 ** -52, "float": 2.0 ** -23}
U = {p: e / 2 for p, e in EPS.items()}               # unit roundoff
QUAT_BANDS = BANDS + ("non_unit",)
EULER_BANDS = ("random", "gimbal", "lock", "large")
ROT_EULER_BANDS = ("random", "gimbal", "lock", "small", "near_pi", "zero", "pi")


def floats(x, dtype=np.float64) -> np.ndarray:
    return np.array([float(v) for v in oracle.to_mp(x)], dtype=dtype)


def near_pi(theta, precision) -> bool:
    """θ at π to the rounding of the input: ω and −ω are both right."""
    return math.pi - float(theta) < 2 * EPS[precision]


@dataclass(frozen=True)
class Case:
    make: Callable                       # (rng, band, dtype) -> tuple of inputs
    reference: Callable                  # the oracle: mp inputs -> flat list of outputs
    bands: tuple = BANDS
    rotations: frozenset = frozenset()   # indices of inputs that are rotation matrices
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


# ------------------------------------------------------------------ sampling
def quaternion(rng, band, dtype=np.float64):
    """A quaternion of a rotation of the band, either sign; 'non_unit': a random
    rotation with |q| log-uniform in [1e-3, 1e3]."""
    w = rotation_vector(rng, "random" if band == "non_unit" else band)
    q = [x * (1 if rng.random() < 0.5 else -1) for x in oracle.quat_exp(w)]
    if band == "non_unit":
        q = [x * 10 ** rng.uniform(-3, 3) for x in q]
    return floats(q, dtype)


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


def _rot(rng, band, dtype):
    return (rotation(rotation_vector(rng, band), dtype),)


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
        return _rot(rng, band, dtype)
    return make


def _euler_cases():
    cases = {}
    for seq in oracle.EULER_SEQUENCES:
        def angles(rng, band, dtype, seq=seq):
            return (euler_angles(rng, band, seq).astype(dtype),)
        cases[f"euler_{seq}_to_rot"] = Case(angles, getattr(oracle, f"euler_{seq}_to_rot"),
                                            EULER_BANDS)
        cases[f"euler_{seq}_to_quat"] = Case(angles, getattr(oracle, f"euler_{seq}_to_quat"),
                                             EULER_BANDS)
        cases[f"rot_to_euler_{seq}"] = Case(
            _rot_to_euler_inputs(seq),
            _with_status(getattr(oracle, f"rot_to_euler_{seq}")), ROT_EULER_BANDS,
            rotations=frozenset({0}), error=euler_error(seq),
            # the identity is at gimbal lock where the first axis is repeated
            ill_conditioned=("gimbal", "lock") + (("zero",) if seq[0] == seq[2] else ()))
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


CASES = {
    "so3_hat": Case(lambda rng, b, t: (rotation_vector(rng, b),), oracle.so3_hat),
    "so3_vee": Case(lambda rng, b, t: (floats(oracle.so3_hat(rotation_vector(rng, b))),),
                    oracle.so3_vee),
    "so3_exp": Case(lambda rng, b, t: (rotation_vector(rng, b),), oracle.so3_exp),
    "so3_log": Case(_rot, oracle.so3_log, rotations=frozenset({0}), others=_log_others),
    "so3_compose": Case(lambda rng, b, t: (rotation(rotation_vector(rng, "random"), t),
                                           rotation(rotation_vector(rng, b), t)),
                        oracle.so3_compose, rotations=frozenset({0, 1})),
    "so3_inverse": Case(_rot, oracle.so3_inverse, rotations=frozenset({0})),
    "so3_act": Case(lambda rng, b, t: (rotation(rotation_vector(rng, b), t), rng.normal(size=3)),
                    oracle.so3_act, rotations=frozenset({0})),
    "so3_plus": Case(lambda rng, b, t: (rotation(rotation_vector(rng, "random"), t),
                                        rotation_vector(rng, b)), oracle.so3_plus,
                     rotations=frozenset({0})),
    "so3_minus": Case(_minus_inputs, oracle.so3_minus, rotations=frozenset({0, 1}),
                      others=_log_others),
    "so3_dist": Case(lambda rng, b, t: _minus_inputs(rng, b, t)[::-1], oracle.so3_dist,
                     rotations=frozenset({0, 1}), ill_conditioned=("zero",)),   # |w| at 0
    "quat_to_rot": Case(lambda rng, b, t: (quaternion(rng, b, t),), oracle.quat_to_rot,
                        QUAT_BANDS),
    "rot_to_quat": Case(_rot, oracle.rot_to_quat, rotations=frozenset({0}), others=_quat_others),
    "quat_mul": Case(lambda rng, b, t: (quaternion(rng, "non_unit", t), quaternion(rng, b, t)),
                     oracle.quat_mul, QUAT_BANDS, relative=True),
    "quat_conj": Case(lambda rng, b, t: (quaternion(rng, b, t),), oracle.quat_conj, QUAT_BANDS,
                      relative=True),
    "quat_act": Case(lambda rng, b, t: (quaternion(rng, b, t), rng.normal(size=3)),
                     oracle.quat_act, QUAT_BANDS),
    "quat_normalize": Case(lambda rng, b, t: (quaternion(rng, b, t),),
                           _with_status(oracle.quat_normalize), QUAT_BANDS),
    "quat_exp": Case(lambda rng, b, t: (rotation_vector(rng, b),), oracle.quat_exp),
    "quat_log": Case(lambda rng, b, t: (quaternion(rng, b, t),), oracle.quat_log, QUAT_BANDS,
                     others=_log_others),
    "quat_slerp": Case(_slerp_inputs, lambda p, q, s: oracle.quat_slerp(p, q, s[0]), QUAT_BANDS,
                       others=_slerp_others, relative=True),
    "cayley_to_rot": Case(_cayley_vector, oracle.cayley_to_rot,
                          ("random", "small", "near_pi", "zero")),
    "rot_to_cayley": Case(_rot, _with_status(oracle.rot_to_cayley), rotations=frozenset({0}),
                          error=cayley_error, ill_conditioned=("near_pi", "pi")),
    "axis_angle_to_rot": Case(_unit_axis, _with_status(
        lambda axis, angle: oracle.axis_angle_to_rot(axis, angle[0]))),
    "rot_to_axis_angle": Case(_rot, oracle.rot_to_axis_angle, rotations=frozenset({0}),
                              others=_axis_angle_others,
                              ill_conditioned=("zero",)),    # the axis of the identity
    **_euler_cases(),
}


def samples(name, band, precision):
    make = CASES[name].make
    rng = np.random.default_rng([sorted(CASES).index(name), BANDS.index(band)
                                 if band in BANDS else len(BANDS) + sorted(COUNT).index(band),
                                 len(precision)])
    for _ in range(COUNT[band]):
        yield [np.asarray(x, dtype=DTYPE[precision]) for x in make(rng, band, DTYPE[precision])]


def reference(name, inputs):
    """The oracle's outputs at the exact inputs, as a flat list of mpf."""
    return oracle.to_mp(CASES[name].reference(*[oracle.to_mp(x) for x in inputs]))


def error(name, precision, inputs, got):
    """max |C − oracle| per entry, or the case's own measure; the smallest
    over the right answers."""
    case = CASES[name]
    got = oracle.to_mp(got)
    if case.error is not None:
        return case.error(precision, inputs, got)
    want = reference(name, inputs)
    assert len(got) == len(want), (name, len(got), len(want))
    scale = max(1, max(abs(w) for w in want)) if case.relative else 1
    return min(float(max(abs(g - w) for g, w in zip(got, answer)) / scale)
               for answer in [want] + case.others(precision, inputs, want))
