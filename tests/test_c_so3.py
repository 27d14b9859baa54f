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
from cases import CASES, EPS, error, samples
from harness import BANDS, BOUND, DTYPE, record, rotation, rotation_vector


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
