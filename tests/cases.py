"""Inputs of each function, band by band, and the error against the oracle:
shared by the C and the CasADi tests."""
import math

import numpy as np

import oracle
from harness import BANDS, DTYPE, rotation, rotation_vector

COUNT = {"random": 40, "small": 40, "near_pi": 40, "zero": 1, "pi": 8, "large": 100}
EPS = {"double": 2.0 ** -52, "float": 2.0 ** -23}


def _minus_inputs(rng, band, dtype):
    R1 = rotation(rotation_vector(rng, "random"), dtype)
    w = rotation_vector(rng, band)
    R2 = np.array([float(x) for x in oracle.so3_plus(oracle.to_mp(R1), w)], dtype=dtype)
    return R2, R1


# For each function: the inputs of one sample of the band, and the oracle.
CASES = {
    "so3_hat": (lambda rng, b, t: (rotation_vector(rng, b),), oracle.so3_hat),
    "so3_vee": (lambda rng, b, t: (np.array([float(x) for x in oracle.so3_hat(
        rotation_vector(rng, b))]),), oracle.so3_vee),
    "so3_exp": (lambda rng, b, t: (rotation_vector(rng, b),), oracle.so3_exp),
    "so3_log": (lambda rng, b, t: (rotation(rotation_vector(rng, b), t),), oracle.so3_log),
    "so3_compose": (lambda rng, b, t: (rotation(rotation_vector(rng, "random"), t),
                                       rotation(rotation_vector(rng, b), t)), oracle.so3_compose),
    "so3_inverse": (lambda rng, b, t: (rotation(rotation_vector(rng, b), t),), oracle.so3_inverse),
    "so3_act": (lambda rng, b, t: (rotation(rotation_vector(rng, b), t), rng.normal(size=3)),
                oracle.so3_act),
    "so3_plus": (lambda rng, b, t: (rotation(rotation_vector(rng, "random"), t),
                                    rotation_vector(rng, b)), oracle.so3_plus),
    "so3_minus": (_minus_inputs, oracle.so3_minus),
    "so3_dist": (lambda rng, b, t: _minus_inputs(rng, b, t)[::-1], oracle.so3_dist),
}
TANGENT_VALUED = {"so3_log", "so3_minus"}       # results defined up to ±ω at θ = π
# Inputs that are rotations: derivatives are compared along the group,
# R exp(u) at u = 0, since off SO(3) the formulas need not agree.
ROTATION_INPUTS = {"so3_log": {0}, "so3_compose": {0, 1}, "so3_inverse": {0}, "so3_act": {0},
                   "so3_plus": {0}, "so3_minus": {0, 1}, "so3_dist": {0, 1}}


def samples(name, band, precision):
    make, _ = CASES[name]
    rng = np.random.default_rng([sorted(CASES).index(name), BANDS.index(band), len(precision)])
    for _ in range(COUNT[band]):
        yield [np.asarray(x, dtype=DTYPE[precision]) for x in make(rng, band, DTYPE[precision])]


def error(name, precision, inputs, got):
    """max |C − oracle| per entry, allowing −ω where the input is ambiguous."""
    want = oracle.to_mp(CASES[name][1](*[oracle.to_mp(x) for x in inputs]))
    got = oracle.to_mp(got)
    assert len(got) == len(want), (name, len(got), len(want))
    err = float(max(abs(g - w) for g, w in zip(got, want)))
    if name in TANGENT_VALUED:
        theta = float(oracle.mp.sqrt(sum(w * w for w in want)))
        if math.pi - theta < 2 * EPS[precision]:          # θ at π, to the input's rounding
            err = min(err, float(max(abs(g + w) for g, w in zip(got, want))))
    return err
