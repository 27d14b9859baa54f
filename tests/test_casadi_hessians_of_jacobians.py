"""The Hessians of the Jacobians of exp, log, ⊕ and ⊖ at tiny θ and near π
(test_casadi_hessians.py has every other function, and these at θ = 0): a
file of its own, as their oracles take up to a minute each."""
import pytest

from test_casadi_hessians import SLOW, test_hessians_at_the_singular_points as check


@pytest.mark.parametrize("name, band", SLOW)
def test_hessians_of_the_jacobians(name, band):
    check(name, band)
