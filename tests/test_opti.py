"""casadi.Opti with rbm_casadi on the three problems of examples/opti_problems.py,
each against an answer found another way: registration against the SVD
solution (Kabsch), the pose graph against the ground truth (exactly for
exact measurements, within the noise otherwise) and against GTSAM's
Levenberg–Marquardt on the same graph, rotation averaging against the ground
truth and against first-order optimality and SciPy's least squares, both
computed with SciPy's rotations."""
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import scipy.sparse
from scipy import optimize, stats
from scipy.spatial.transform import Rotation

import harness

ROOT = Path(__file__).resolve().parent.parent
sys.path.append(str(ROOT / "examples"))
import opti_problems as op  # noqa: E402  (examples/ on the path)


def summary(line):
    """A line for the end-of-run report (conftest.py)."""
    harness.SUMMARY["casadi.Opti problems (examples/opti_*.py)"].append(line)


def kabsch(P, Q):
    """argmin over rotations R and t of Σ |R p_k + t − q_k|²: R = U diag(1, 1, ±1) Vᵀ
    from the SVD U S Vᵀ of Σ (q_k − q̄)(p_k − p̄)ᵀ, t = q̄ − R p̄."""
    p, q = P.mean(axis=1), Q.mean(axis=1)
    U, _, Vt = np.linalg.svd((Q - q[:, None]) @ (P - p[:, None]).T)
    R = U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt
    return R, q - R @ p


def twist(rng, scale):
    """exp(ξ) for ξ normal with standard deviation scale per entry."""
    return np.array(ca.DM(op.rbm.se3_exp(rng.normal(size=6) * scale)))


# a. registration -------------------------------------------------------------------

@pytest.mark.parametrize("noise, seed, guess", [(0.0, 1, 0.0), (0.01, 1, 0.0), (0.05, 3, 0.5),
                                                (0.2, 4, 1.0)])
def test_registration_matches_svd_solution(noise, seed, guess):
    T_true, P, Q = op.registration_data(n=25, noise=noise, seed=seed)
    T0 = twist(np.random.default_rng(seed), guess) if guess else np.eye(4)
    T, _ = op.register(P, Q, T0)
    R, t = kabsch(P, Q)
    assert np.abs(T[:3, :3] - R).max() < 1e-9
    assert np.abs(T[:3, 3] - t).max() < 1e-9
    assert np.allclose(T[3], [0, 0, 0, 1])
    if noise == 0.0:
        assert np.abs(T - T_true).max() < 1e-9


# b. pose graph -------------------------------------------------------------------------

GRAPH = {"rings": 10, "per_ring": 10}           # 100 poses, 189 edges


@pytest.fixture(scope="module")
def graph():
    return op.sphere_graph(**GRAPH)


@pytest.fixture(scope="module")
def optimum(graph):
    return op.solve_pose_graph(graph)


def se3_log(T):
    """log of a 4×4 rigid transform, from SciPy's rotation vector: (v, ω)."""
    w = Rotation.from_matrix(T[:3, :3]).as_rotvec()
    th = np.linalg.norm(w)
    W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    c = (1 - th / 2 / np.tan(th / 2)) / th**2 if th > 1e-6 else 1 / 12
    return np.r_[(np.eye(3) - W / 2 + c * W @ W) @ T[:3, 3], w]


def test_pose_graph_exact_measurements_give_the_truth():
    """Exact edges and a start perturbed by 0.1-size twists: the optimum is the truth."""
    exact = op.sphere_graph(**GRAPH, noise=False)
    rng = np.random.default_rng(5)
    start = np.array([T @ twist(rng, 0.1) for T in exact.truth])
    T, _, cost, _ = op.solve_pose_graph(replace(exact, start=start))
    assert np.abs(T - exact.truth).max() < 1e-8
    assert cost < 1e-12


def test_pose_graph_is_within_the_noise_of_the_truth(graph, optimum):
    """The error δ_i = log(T̂_i⁻¹ T_i) of the estimate against the truth is, to
    first order, normal with covariance H⁻¹, H = JᵀJ the information at T̂
    (J: the whitened residuals' Jacobian in right perturbations of T̂, by
    casadi.jacobian of the whole residual vector): δᵀHδ is below the 99.9%
    point of χ²(6N); the odometry start is far outside."""
    T = optimum[0]

    def statistic(estimate):
        ls = op.pose_graph_problem(replace(graph, start=estimate))
        J = ca.Function("J", [ls.x], [ca.jacobian(ls.residuals(), ls.x)])(np.zeros(ls.n))
        J = scipy.sparse.csc_matrix(J.sparse())
        delta = np.concatenate([se3_log(np.linalg.inv(a) @ b)
                                for a, b in zip(estimate, graph.truth)])
        return float(delta @ (J.T @ (J @ delta)))

    bound = stats.chi2.ppf(0.999, 6 * len(T))
    at_optimum, at_start = statistic(T), statistic(graph.start)
    summary(f"pose graph, {len(T)} poses: δᵀHδ = {at_optimum:.0f} at the optimum, "
            f"{at_start:.3g} at the odometry start; χ²(6N) 99.9% point {bound:.0f}")
    assert at_optimum < bound < at_start
    assert np.abs(T[0] - graph.truth[0]).max() < 1e-9          # the prior holds exactly


def test_assembled_hessians_are_casadis():
    """The assembled Gauss–Newton Hessian is triu(JᵀJ) with J from casadi.jacobian of
    the whole residual vector, and the assembled exact one casadi.hessian of the cost."""
    graph = op.sphere_graph(rings=3, per_ring=4)
    ls = op.pose_graph_problem(graph)
    x = np.random.default_rng(6).normal(size=ls.n) * 0.1

    def at_x(e):
        return np.array(ca.Function("e", [ls.x], [e])(x))

    J = at_x(ca.jacobian(ls.residuals(), ls.x))
    H = at_x(ca.hessian(ls.cost(), ls.x)[0])
    assert np.abs(at_x(ls.hessian()) - np.triu(J.T @ J)).max() < 1e-9 * np.abs(J.T @ J).max()
    assert np.abs(at_x(ls.hessian(exact=True)) - np.triu(H)).max() < 1e-9 * np.abs(H).max()


@pytest.mark.parametrize("hessian", ["exact", "casadi"])
def test_exact_hessians_reach_the_same_optimum(hessian):
    graph = op.sphere_graph(rings=3, per_ring=6, seed=7)
    T_gn, _, cost_gn, _ = op.solve_pose_graph(graph)
    T_exact, _, cost_exact, _ = op.solve_pose_graph(graph, hessian=hessian, tol=1e-10)
    assert np.abs(T_gn - T_exact).max() < 1e-7
    assert abs(cost_gn - cost_exact) <= 1e-9 * cost_exact


@pytest.fixture(scope="module")
def gtsam():
    """GTSAM, skipped where absent, but required where RBM_REQUIRE_TOOLCHAINS is
    set (CI): `make` installs it where pip has a wheel for the platform."""
    if os.environ.get("RBM_REQUIRE_TOOLCHAINS"):
        import gtsam
    else:
        gtsam = pytest.importorskip("gtsam", reason="GTSAM (pip install -e '.[opti]') is "
                                    "the independent pose-graph solver")
    if not op.gtsam_charts_are_expmap():
        pytest.skip("this GTSAM build's Pose3 chart is not Expmap/Logmap: its BetweenFactor "
                    "error is another function than log(Z⁻¹ T_i⁻¹ T_j)")
    return gtsam


def test_pose_graph_cost_is_gtsams(gtsam, graph):
    """The same function: Opti's cost and GTSAM's factor-graph error agree at the
    odometry start and at random points around it."""
    ls = op.pose_graph_problem(graph)
    cost = ca.Function("f", [ls.x], [ls.cost()])
    factors, _, _ = op.gtsam_pose_graph(graph)
    rng = np.random.default_rng(8)
    for scale in (0.0, 0.01, 0.3):
        x = rng.normal(size=ls.n) * scale
        ours = float(cost(x))
        theirs = factors.error(op.gtsam_values(op.poses(graph, x)))
        assert abs(ours - theirs) <= 1e-12 * theirs


def test_pose_graph_matches_gtsam(gtsam, graph, optimum):
    T, _, cost, stats_ = optimum
    factors, result, optimizer = op.gtsam_pose_graph(graph)
    Tg = np.array([result.atPose3(i).matrix() for i in range(len(T))])
    cost_g = factors.error(result)
    summary(f"pose graph, {len(T)} poses: |ΔT| ≤ {np.abs(T - Tg).max():.1e} and "
            f"relative Δcost {abs(cost - cost_g) / cost_g:.1e} against GTSAM "
            f"({stats_['iter_count']} IPOPT, {optimizer.iterations()} LM iterations)")
    assert abs(cost - cost_g) <= 1e-6 * cost_g
    assert np.abs(T - Tg).max() < 1e-6


# c. rotation averaging -----------------------------------------------------------------

def rotvec(R):
    return Rotation.from_matrix(R).as_rotvec()


def riemannian_gradient(R, graph):
    """d cost/dε_i for R_i exp(ε_i): an edge r = log(Z_ijᵀ R_iᵀ R_j) adds r to
    node j and −R_iᵀ R_j r to node i (because Jr(r)⁻ᵀ r = r); the prior r_0 =
    log(truth_0ᵀ R_0) adds r_0 to node 0."""
    g = np.zeros((len(R), 3))
    for (i, j), Z in zip(graph.edges, graph.Z):
        r = rotvec(Z.T @ R[i].T @ R[j])
        g[j] += r
        g[i] -= R[i].T @ R[j] @ r
    g[0] += rotvec(graph.truth[0].T @ R[0])
    return g


def test_rotation_averaging_exact_measurements_give_the_truth():
    graph = op.rotation_graph(n=15, extra=20, sigma=0.0, seed=9)
    rng = np.random.default_rng(9)
    start = np.array([R @ Rotation.from_rotvec(rng.normal(size=3) * 0.2).as_matrix()
                      for R in graph.truth])
    R, cost, _ = op.average_rotations(replace(graph, start=start))
    assert np.abs(R - graph.truth).max() < 1e-9
    assert cost < 1e-16


def test_rotation_averaging_is_stationary_and_matches_scipy():
    graph = op.rotation_graph(n=15, extra=25, sigma=0.1, seed=10)
    R, cost, _ = op.average_rotations(graph)
    g_start = np.abs(riemannian_gradient(graph.start, graph)).max()
    assert np.abs(riemannian_gradient(R, graph)).max() < 1e-9 * g_start

    def residuals(v):
        """The same cost for SciPy, over rotation vectors v_i: R_i = R0_i exp(v_i)."""
        Rv = graph.start @ Rotation.from_rotvec(v.reshape(-1, 3)).as_matrix()
        r = [rotvec(Z.T @ Rv[i].T @ Rv[j]) for (i, j), Z in zip(graph.edges, graph.Z)]
        return np.concatenate(r + [rotvec(graph.truth[0].T @ Rv[0])])

    fit = optimize.least_squares(residuals, np.zeros(3 * len(R)), xtol=1e-15, ftol=1e-15,
                                 gtol=1e-15)
    Rs = graph.start @ Rotation.from_rotvec(fit.x.reshape(-1, 3)).as_matrix()
    assert np.abs(R - Rs).max() < 1e-7
    assert abs(cost - fit.cost) <= 1e-9 * fit.cost


# the examples run --------------------------------------------------------------------

@pytest.mark.parametrize("name", ["opti_registration", "opti_pose_graph",
                                  "opti_rotation_averaging"])
def test_example_runs(name):
    out = subprocess.run([sys.executable, str(ROOT / "examples" / f"{name}.py")],
                         capture_output=True, text=True, timeout=120, check=True).stdout
    assert len(out.splitlines()) >= 3
