"""A pose graph with casadi.Opti: poses on a sphere, odometry and loop-closure
edges whose residuals are rbm_casadi.se3_minus, solved from the odometry start
over ξ_i (T_i = T0_i ⊕ ξ_i) with IPOPT and a Gauss–Newton Hessian; compared
with the ground truth and, where installed, with GTSAM's Levenberg–Marquardt on
the same graph (pip install -e '.[opti]').

    .venv/bin/python examples/opti_pose_graph.py
"""
import time

import numpy as np

import rbm_casadi as rbm
from opti_problems import gtsam_pose_graph, num, solve_pose_graph, sphere_graph


def errors(T, truth):
    """RMS translation (m) and rotation (rad) error of the poses T."""
    e = np.array([num(rbm.se3_minus, a, b).ravel() for a, b in zip(T, truth)])
    return np.sqrt((e[:, :3] ** 2).sum(1).mean()), np.sqrt((e[:, 3:] ** 2).sum(1).mean())


if __name__ == "__main__":
    graph = sphere_graph(rings=20, per_ring=20)        # 400 poses
    print(f"{len(graph.truth)} poses, {len(graph.edges)} edges; noise "
          f"σ_t = {graph.sigma[0]} m, σ_r = {graph.sigma[3]} rad")
    print("odometry start: RMS error %.3f m, %.4f rad" % errors(graph.start, graph.truth))
    t = time.perf_counter()
    T, xi, cost, stats = solve_pose_graph(graph)
    t = time.perf_counter() - t
    print("Opti optimum:   RMS error %.3f m, %.4f rad" % errors(T, graph.truth)
          + f"; cost {cost:.6f}, {stats['iter_count']} IPOPT iterations, {t:.2f} s,"
          f" largest correction |ω| = {np.linalg.norm(xi[:, 3:], axis=1).max():.2f} rad")
    try:
        import gtsam  # noqa: F401
    except ImportError:
        print("GTSAM is not installed: pip install -e '.[opti]' to compare")
    else:
        t = time.perf_counter()
        factors, result, optimizer = gtsam_pose_graph(graph)
        t = time.perf_counter() - t
        Tg = np.array([result.atPose3(i).matrix() for i in range(len(T))])
        print(f"GTSAM LM:       cost {factors.error(result):.6f}, {optimizer.iterations()} "
              f"iterations, {t:.2f} s; max |ΔT| from Opti's {np.abs(Tg - T).max():.1e}")
