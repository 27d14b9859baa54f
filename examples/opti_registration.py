"""Point-set registration with casadi.Opti: the pose T that best maps points
p_k onto their noisy images q_k, min ½ Σ |T p_k − q_k|² over T = T0 ⊕ ξ
(rbm_casadi.se3_plus, se3_act), checked against the closed-form SVD solution
(Kabsch, Horn).

    .venv/bin/python examples/opti_registration.py
"""
import numpy as np

import rbm_casadi as rbm
from opti_problems import num, register, registration_data


def kabsch(P, Q):
    """The least-squares rotation and translation with q ≈ R p + t, from the SVD
    of the cross-covariance of the centred points (det R = +1)."""
    p, q = P.mean(axis=1, keepdims=True), Q.mean(axis=1, keepdims=True)
    U, _, Vt = np.linalg.svd((Q - q) @ (P - p).T)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    T = np.eye(4)
    T[:3, :3] = U @ D @ Vt
    T[:3, 3:] = q - T[:3, :3] @ p
    return T


if __name__ == "__main__":
    T_true, P, Q = registration_data(n=30, noise=0.01)
    T, iterations = register(P, Q)                 # from T0 = I, ξ = 0
    error = num(rbm.se3_minus, T, T_true).ravel()  # log(T_true⁻¹ T) = (v, ω)
    print(f"{P.shape[1]} point pairs, noise 0.01; true rotation angle "
          f"{np.linalg.norm(num(rbm.so3_log, T_true[:3, :3])):.2f} rad")
    print(f"Opti (ξ from 0): {iterations} IPOPT iterations; error against the truth: "
          f"|v| = {np.linalg.norm(error[:3]):.1e} m, |ω| = {np.linalg.norm(error[3:]):.1e} rad")
    print(f"against the SVD solution: max |ΔT| = {np.abs(T - kabsch(P, Q)).max():.1e}")
