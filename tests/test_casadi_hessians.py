"""Second derivatives of every CasADi function at the singular points — θ = 0
exactly, tiny θ, θ near π — against central differences of the oracle, with
the inputs perturbed as in test_casadi.py (rotations on the group)."""
import casadi as ca
import numpy as np
import pytest

import harness
import oracle
from cases import CASES, samples
from test_casadi import SPECS, _probe

# θ = 0 exactly, tiny θ and θ near π: where the textbook formulas give NaN or
# lose their digits.  A function with a kink (the distances at 0: its
# declaration says where) is not differentiable there.
SINGULAR = ("zero", "small", "near_pi")
HESSIAN_BANDS = [(n, b) for n in sorted(CASES) for b in CASES[n].bands
                 if b in SINGULAR and b not in CASES[n].ill_conditioned
                 and not (b == "zero" and SPECS[n].kink)]
# The Jacobians of exp, log, ⊕ and ⊖ (their Case has a `count`) beyond θ = 0:
# their oracles (summed series) take up to a minute per Hessian, so they are a
# file of their own (tests/test_casadi_hessians_of_jacobians.py) that
# pytest-xdist can give to another worker.
SLOW = [(n, b) for n, b in HESSIAN_BANDS if CASES[n].count and b != "zero"]


@pytest.mark.parametrize("name, band", [nb for nb in HESSIAN_BANDS if nb not in SLOW])
def test_hessians_at_the_singular_points(name, band):
    """The Hessian of every output entry of every function at θ = 0, tiny θ and
    θ near π (one sample of its band), against central differences of the
    oracle, within 1e-8 relative to the largest second derivative (the
    rounding of the input rotations, 1e-16 off SO(3), moves Hessians near π by
    far more than the 1e-12 of the Jacobians)."""
    inputs = next(iter(samples(name, band, "double")))
    x, y, reference = _probe(name, inputs)
    n = x.shape[0]
    hessians = ca.Function("H", [x], [ca.hessian(y[k], x)[0] for k in range(y.shape[0])])
    out = hessians(np.zeros(n))
    got = [np.array(H) for H in (out if isinstance(out, (list, tuple)) else [out])]
    want = [np.array([[float(v) for v in row] for row in H])
            for H in oracle.hessian(reference, [0.0] * n)]
    if CASES[name].kink_entry is not None:      # a distance near its cone point: 1/dist
        got.pop(CASES[name].kink_entry)
        want.pop(CASES[name].kink_entry)
    scale = max(1.0, max(np.max(np.abs(w)) for w in want))
    err = max(np.max(np.abs(g - w)) for g, w in zip(got, want)) / scale
    harness.SUMMARY["CasADi Hessians at the singular points (relative error, against "
                    "the oracle)"].append(f"{name:<26} {band:<8} {err:.1e}")
    assert all(np.all(np.isfinite(g)) for g in got)
    assert err <= 1e-8, (band, err)
