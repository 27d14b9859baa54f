"""Rotation averaging with casadi.Opti: absolute rotations R_i from noisy
relative ones Z_ij ≈ R_iᵀ R_j, min ½ Σ |R_j ⊖ (R_i Z_ij)|² (rbm_casadi.so3_minus:
the geodesic distance) over R_i = R0_i ⊕ w_i, checked against first-order
optimality: the gradient of the cost with respect to each R_i, computed here
from SciPy's rotation vectors, is zero.

    .venv/bin/python examples/opti_rotation_averaging.py
"""
import numpy as np
from scipy.spatial.transform import Rotation

from opti_problems import average_rotations, rotation_graph


def gradient(R, graph):
    """d cost / dε_i for R_i exp(ε_i), per rotation (N × 3): an edge with
    r = log(Z_ijᵀ R_iᵀ R_j) adds r to node j and −R_iᵀ R_j r to node i
    (Jr(r)⁻ᵀ r = r); the prior log(truth_0ᵀ R_0) adds itself to node 0."""
    g = np.zeros((len(R), 3))
    for (i, j), Z in zip(graph.edges, graph.Z):
        r = Rotation.from_matrix(Z.T @ R[i].T @ R[j]).as_rotvec()
        g[j] += r
        g[i] -= R[i].T @ R[j] @ r
    g[0] += Rotation.from_matrix(graph.truth[0].T @ R[0]).as_rotvec()
    return g


def angle_errors(R, truth):
    return np.array([np.linalg.norm(Rotation.from_matrix(a.T @ b).as_rotvec())
                     for a, b in zip(R, truth)])


if __name__ == "__main__":
    graph = rotation_graph(n=20, extra=40, sigma=0.05)
    R, cost, iterations = average_rotations(graph)
    print(f"{len(R)} rotations, {len(graph.edges)} relative measurements, noise 0.05 rad")
    print(f"chained start: mean error {angle_errors(graph.start, graph.truth).mean():.3f} rad;"
          f" Opti optimum: {angle_errors(R, graph.truth).mean():.3f} rad"
          f" ({iterations} IPOPT iterations, cost {cost:.6f})")
    print(f"largest gradient entry (SciPy): {np.abs(gradient(R, graph)).max():.1e} at the optimum, "
          f"{np.abs(gradient(graph.start, graph)).max():.1e} at the start")
