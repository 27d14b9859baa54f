"""The CasADi lines and screws at their degenerate points, where they are
differentiable: values, Jacobians and Hessians against central differences
of the oracle (tests/oracle_lines.py) at 60 digits.

Not tested here, as not differentiable there: a zero direction (the status
branches), intersecting lines (the distance has a kink), parallel lines
(the common normal is not unique), and the screw axis of a displacement at
φ = 0 (c runs off to infinity) and at φ = π exactly (s or −s)."""
import math

import casadi as ca
import numpy as np
import pytest

import oracle
import oracle_lines as lines
import oracle_se3
import rbm_casadi
from test_casadi import DERIVATIVE_TOL, _compare, _derivatives

S = np.array([2.0, -3.0, 6.0]) / 7.0
C = np.array([0.5, 1.0, 0.25]) - np.dot([0.5, 1.0, 0.25], S) * S      # c ⊥ s
T0_TWIST = np.array([0.3, -0.2, 0.7, 0.4, -0.1, 0.2])


def _outputs(out):
    return ca.vertcat(*[ca.vec(o.T) for o in (out if isinstance(out, tuple) else (out,))])


@pytest.mark.parametrize("phi", [0.0, 1e-8, 1.0, math.pi - 1e-6, math.pi])
def test_screw_to_se3_in_phi_and_t(phi):
    """T(φ, t) is smooth in φ: at 0 and π too."""
    fun = _derivatives(lambda x: rbm_casadi.screw_to_se3(S, C, x[0], x[1]), 2)
    _compare("screw_to_se3", phi, fun, lambda x: lines.screw_to_se3(S, C, x[0], x[1]),
             np.array([phi, 0.3]), DERIVATIVE_TOL)


def _pose(phi):
    """A displacement by φ about the axis (S, C), slide 0.2, as an mp list and a DM."""
    T = lines.screw_to_se3(S, C, phi, 0.2)
    return T, ca.DM(np.reshape([float(v) for v in T], (4, 4)))


@pytest.mark.parametrize("phi", [1.0, 2.5, math.pi - 1e-4, math.pi - 1e-6])
def test_se3_to_screw_on_the_group(phi):
    """u ↦ se3_to_screw(T exp(u)) at u = 0, up to π (the near-π branch of log)."""
    T_mp, T = _pose(phi)
    fun = _derivatives(lambda u: _outputs(rbm_casadi.se3_to_screw(T @ rbm_casadi.se3_exp(u))), 6)
    _compare("se3_to_screw", phi, fun,
             lambda u: lines.se3_to_screw(oracle_se3.se3_plus(T_mp, u)), np.zeros(6),
             DERIVATIVE_TOL)


@pytest.mark.parametrize("theta", [1.0, math.pi, 4.0])
def test_twist_to_screw(theta):
    """ξ ↦ (s, c, φ, t) is smooth wherever ω ≠ 0, |ω| = π and beyond too."""
    xi = np.concatenate([[0.4, -0.3, 0.8], theta * S])
    fun = _derivatives(lambda x: _outputs(rbm_casadi.twist_to_screw(x)), 6)
    _compare("twist_to_screw", theta, fun, lines.twist_to_screw, xi, DERIVATIVE_TOL)


def _line(c, s):
    s = np.asarray(s, float) / np.linalg.norm(s)
    return np.concatenate([s, np.cross(c, s)])


def _line_of(x, cross, norm):
    """The line through the point x[:3] along x[3:] (not normalised before)."""
    s = x[3:6] / norm(x[3:6])
    return s, cross(x[:3], s)


@pytest.mark.parametrize("alpha", [1.0, 1e-3])
def test_two_lines(alpha):
    """line_common_normal, line_distance and line_angle of skew lines, nearly
    parallel too (α = 1e-3, still above the switch), as functions of a point
    and a direction of each line: smooth.  (Perturbing the six numbers of a
    line freely would leave the lines; there the functions are not defined
    alike.)"""
    x0 = np.array([0.2, -0.4, 1.0, 1.0, 0.0, 0.0,
                   0.1, 0.5, -0.3, math.cos(alpha), math.sin(alpha), 0.0])

    def sx_line(x):
        s, m = _line_of(x, ca.cross, ca.norm_2)
        return ca.vertcat(s, m)

    def mp_line(x):
        n = oracle.mp.sqrt(sum(e * e for e in x[3:6]))
        s = [e / n for e in x[3:6]]
        p = x[:3]
        return s + [p[1] * s[2] - p[2] * s[1], p[2] * s[0] - p[0] * s[2], p[0] * s[1] - p[1] * s[0]]
    for name in ("line_common_normal", "line_distance", "line_angle"):
        f = getattr(rbm_casadi, name)
        fun = _derivatives(lambda x: _outputs(f(sx_line(x[:6]), sx_line(x[6:]))), 12)
        _compare(name, alpha, fun, lambda x: getattr(lines, name)(mp_line(x[:6]), mp_line(x[6:])),
                 x0, DERIVATIVE_TOL * (1 if alpha > 0.1 else 1e6))   # ∂² grows like 1/α³


def test_line_from_close_points():
    """|q − p| = 1e-6: smooth, with derivatives of order 1/|q − p|^k.  The
    moment p × q/|q − p| is as accurate as the problem allows, which is a
    relative u |p| |q|/|q − p| (about 4e-11 here): the k-th derivatives are
    compared relative to 1/|q − p|^k, within 1e-10."""
    p = np.array([0.3, -0.2, 0.5])
    q = p + 1e-6 * S
    x0 = np.concatenate([p, q])
    fun = _derivatives(lambda x: _outputs(rbm_casadi.line_from_points(x[:3], x[3:])), 6)
    out = fun(ca.DM(x0))
    ref = lambda x: lines.line_from_points(x[:3], x[3:])      # noqa: E731
    x_mp = oracle.to_mp(x0)
    want = [np.array([float(v) for v in ref(x_mp)]),
            np.array([[float(v) for v in row] for row in oracle.jacobian(ref, x_mp)])]
    got = [np.array(out[0]).ravel(), np.array(out[1])]
    hessians = oracle.hessian(ref, x_mp)
    for k, (g, w) in enumerate(zip(got + [np.array(h) for h in out[2:]],
                                   want + [np.array([[float(v) for v in row] for row in H])
                                           for H in hessians])):
        order = min(k, 2)
        assert np.all(np.isfinite(g))
        assert np.max(np.abs(g - w)) * 1e-6 ** order <= 1e-10, (k, np.max(np.abs(g - w)))


def test_screw_to_line_and_pitch():
    """screw_to_line and screw_pitch of a screw with pitch 0.3 (smooth: v ≠ 0)."""
    S6 = np.concatenate([2.0 * S, 2.0 * (np.cross(C, S) + 0.3 * S)])
    for name in ("screw_to_line", "screw_pitch", "line_normalize", "line_closest_point"):
        f = getattr(rbm_casadi, name)
        fun = _derivatives(lambda x: _outputs(f(x)), 6)
        _compare(name, 0.3, fun, getattr(lines, name), S6, DERIVATIVE_TOL)
