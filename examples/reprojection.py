"""The reprojection error of a pinhole camera, with its Jacobians.

    rbm-derive reprojection.py --out generated

The camera pose T maps camera coordinates to world coordinates (x_w = T x_c);
the world point p is seen at x_c = T^-1 p and projected with the intrinsics
K = (fx, fy, cx, cy) to (fx x/z + cx, fy y/z + cy); the residual is that
minus the measured pixel uv.
"""
import numpy as np
import sympy as sp

import rbm_derive as rbm


def reprojection(T, p, K, uv):
    """e = pi(K, T^-1 p) - uv, the pinhole projection of the world point p."""
    x = rbm.se3.act(rbm.se3.inverse(T), p)
    return sp.Matrix([K[0] * x[0] / x[2] + K[2] - uv[0],
                      K[1] * x[1] / x[2] + K[3] - uv[1]])


def in_view(T, p, K, uv):
    """The point at least 0.1 in front of the camera and within 60 degrees of
    its axis, the focal lengths positive: where the residual is well-conditioned."""
    x = T[:3, :3].T @ (p - T[:3, 3])
    return x[2] > max(0.1, 0.5 * np.linalg.norm(x)) and K[0] > 0.1 and K[1] > 0.1


FUNCTIONS = [
    rbm.Function(name="reprojection", math=reprojection,
                 inputs=(rbm.transform("T"), rbm.vector("p", 3), rbm.vector("K", 4),
                         rbm.vector("uv", 2)),
                 outputs=(rbm.vector("e", 2),), jacobians=("T", "p"),
                 note="The point must be in front of the camera: z > 0 in camera coordinates.",
                 domain=in_view,
                 bad_input="A point in the camera's plane (z = 0) divides by zero: Inf or NaN. "
                           "T need not be rigid: its rotation block is transposed, not "
                           "inverted."),
]
