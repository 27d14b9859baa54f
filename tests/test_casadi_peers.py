"""rbm_casadi beside the CasADi Lie-group libraries cyecca and liecasadi
(wrapped in bench/casadi_peers.py): where a peer's derivatives are NaN, rbm's
are finite and match the oracle; where a peer's log is off near π, rbm's is
exact; rbm's SX graphs against the textbook formulas of bench/run.py.
A peer that is not installed is skipped, with the reason (liecasadi, which
`make` installs, is required where RBM_REQUIRE_TOOLCHAINS is set, as in CI)."""
import math
import os
import sys

import numpy as np
import pytest

from harness import ROOT

sys.path.append(str(ROOT / "bench"))
import casadi_peers as cp  # noqa: E402  (bench/ on the path)

PEERS = ("cyecca", "cyecca_quat", "liecasadi")
DERIVATIVE_TOL = 1e-8        # the goal for value, gradient and Hessian
LOG_TOL = 1e-14              # the bound in double
LARGE = 1e-6                 # a peer's log error counted as large


@pytest.fixture(scope="module")
def rbm():
    return cp.load("rbm")


@pytest.fixture(scope="module", params=PEERS)
def peer(request):
    module = "cyecca" if request.param.startswith("cyecca") else request.param
    if module == "liecasadi" and os.environ.get("RBM_REQUIRE_TOOLCHAINS"):
        __import__(module)          # `make` installs it (the opti extra): CI fails, not skips
    pytest.importorskip(module, reason=cp.missing_reason(request.param))
    return cp.load(request.param)


def _has_nan(impl, kind, theta):
    value, jacobian, hessians = cp.derivatives(impl, kind, theta)
    return any(np.isnan(a).any() for a in [value, jacobian, *hessians])


def test_peer_wrappers_follow_rbm_conventions(peer):
    """At θ = 1 each wrapped peer gives the oracle's exp and log(exp(u)) = u, so
    matrices are row-major and twists (v, w) as in rbm."""
    for kind in cp.KINDS:
        value = cp.derivatives(peer, kind, 1.0)[0]
        assert np.max(np.abs(value - cp.reference_value(kind, 1.0))) <= 1e-14, kind


def test_rbm_derivatives_exact_where_the_peer_gives_nan(peer, rbm):
    """At every probe point where the peer's value, gradient or Hessian has a NaN,
    rbm's are finite and within 1e-8 of the oracle (60-digit differences)."""
    points = [(kind, theta) for kind in cp.KINDS for theta in cp.THETAS
              if _has_nan(peer, kind, theta)]
    if not points:
        pytest.skip(f"{peer.name} gives no NaN at the probe points")
    for kind, theta in points:
        errors = cp.derivative_errors(rbm, kind, theta)
        assert all(math.isfinite(e) for e in errors), (kind, theta, errors)
        assert max(errors) <= DERIVATIVE_TOL, (kind, theta, errors)


def test_rbm_log_exact_near_pi_where_the_peer_is_off(peer, rbm):
    """At exp(θ n) rounded to double, θ = π − 1e-6 and π (either sign accepted at π):
    where the peer's log is off by more than 1e-6 (or NaN), rbm's is within 1e-14."""
    points = [(group, where) for group in ("so3", "se3") for where in cp.WHERE
              if not cp.log_error(peer, group, where) <= LARGE]
    if not points:
        pytest.skip(f"{peer.name}'s log is within {LARGE} near π")
    for group, where in points:
        assert cp.log_error(rbm, group, where) <= LOG_TOL, (group, where)


@pytest.mark.parametrize("name", ["so3_exp"])
def test_sx_graph_no_larger_than_textbook(rbm, name):
    """n_instructions of rbm's SX Function against bench/run.py's textbook_casadi().
    Not so3_log: rbm's carries a near-π branch (the axis from the symmetric
    part) and a Taylor branch at 0, the textbook's acos log neither (it is off
    by 1e-4 at π − 1e-6 and by 2.7 at π); bench/casadi_peers.py prints both
    sizes."""
    textbook = cp.load("textbook")
    ours, theirs = cp.sx_size(rbm, name)[0], cp.sx_size(textbook, name)[0]
    assert ours <= theirs, f"{name}: rbm {ours} instructions, textbook {theirs}"
