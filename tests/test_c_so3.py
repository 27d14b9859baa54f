"""The generated C (double and float) against the mpmath oracle, band by band.

The oracle evaluates the exact inputs the C function receives (the doubles or
floats after rounding).  Where the answer is not unique — log of a rotation
by π: ω and −ω — either passes.  Where rounding makes the input itself
ambiguous (the rounded matrix is within a few ulps of a rotation by π, so
its angle may lie on either side of π), ω and −ω also both pass, and the
round trip exp(log R) = R is checked instead.
"""
import math

import numpy as np
import pytest

import harness
import oracle
from harness import BANDS, BOUND, DTYPE, angle, record, rotation, rotation_vector

COUNT = {"random": 40, "small": 40, "near_pi": 40, "zero": 1, "pi": 8}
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


def samples(name, band, precision):
    make, _ = CASES[name]
    rng = np.random.default_rng([sorted(CASES).index(name), BANDS.index(band), len(precision)])
    for _ in range(COUNT[band]):
        yield [np.asarray(x, dtype=DTYPE[precision]) for x in make(rng, band, DTYPE[precision])]


def error(name, precision, inputs, got):
    """max |C − oracle| per entry, allowing −ω where the input is ambiguous."""
    want = oracle.to_mp(CASES[name][1](*[oracle.to_mp(x) for x in inputs]))
    got = oracle.to_mp(got)
    err = float(max(abs(g - w) for g, w in zip(got, want)))
    if name in TANGENT_VALUED:
        theta = float(oracle.mp.sqrt(sum(w * w for w in want)))
        if math.pi - theta < 8 * EPS[precision]:          # θ at π, to the input's rounding
            err = min(err, float(max(abs(g + w) for g, w in zip(got, want))))
    return err


def test_every_function_has_a_case():
    assert sorted(CASES) == sorted(f.name for f in harness.functions())


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("band", BANDS)
@pytest.mark.parametrize("name", sorted(CASES))
def test_against_oracle(clib, name, band, precision):
    f = clib[(name, precision)]
    worst = 0.0
    for inputs in samples(name, band, precision):
        worst = max(worst, error(name, precision, inputs, f(*inputs)))
    record(name, precision, band, worst)
    assert worst <= BOUND[precision], f"{name} {precision} {band}: worst error {worst:.3g}"


@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("band", ["near_pi", "pi"])
def test_log_round_trip_near_pi(clib, band, precision):
    """exp(log R) = R, whichever of ±ω log chose."""
    log = clib[("so3_log", precision)]
    for (R,) in samples("so3_log", band, precision):
        back = oracle.so3_exp(oracle.to_mp(log(R)))
        err = float(max(abs(a - b) for a, b in zip(back, oracle.to_mp(R))))
        assert err <= 2 * BOUND[precision], (band, err)


@pytest.mark.parametrize("precision", ["double", "float"])
def test_log_norm_at_most_pi(clib, precision):
    log = clib[("so3_log", precision)]
    for band in BANDS:
        for (R,) in samples("so3_log", band, precision):
            assert float(np.linalg.norm(log(R).astype(float))) <= math.pi + 4 * EPS[precision]


@pytest.mark.parametrize("precision", ["double", "float"])
def test_outputs_may_alias_inputs(clib, precision):
    """rbm_so3_compose(A, B, A) and friends: the result as if not aliased."""
    import ctypes
    rng = np.random.default_rng(5)
    t = DTYPE[precision]
    A = rotation(rotation_vector(rng, "random"), t)
    B = rotation(rotation_vector(rng, "random"), t)
    f = clib[("so3_compose", precision)]
    expected = f(A, B)
    buf = A.copy()
    f.fn(buf.ctypes.data_as(f.ptr), B.ctypes.data_as(f.ptr), buf.ctypes.data_as(f.ptr))
    assert np.array_equal(buf, expected)
    R = rotation(rotation_vector(rng, "near_pi"), t)
    log = clib[("so3_log", precision)]
    expected = log(R)
    buf = R.copy()
    log.fn(buf.ctypes.data_as(log.ptr), buf.ctypes.data_as(log.ptr))
    assert np.array_equal(buf[:3], expected)
