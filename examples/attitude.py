"""The measurement model of an attitude filter, with its Jacobian.

    rbm-derive attitude.py --out generated

The attitude q rotates body coordinates to world coordinates (v_w = R(q) v_b).
A resting accelerometer measures the specific force g_w = (0, 0, g) in body
coordinates, a magnetometer the local field m_w; both are R(q)^T times their
world vectors.  The Jacobians take the right perturbation q (1, d/2), the
error-state of a multiplicative EKF (examples/firmware/attitude_ekf.c).
"""
import rbm_derive as rbm


def measurement(q, g_w, m_w):
    """The accelerometer and magnetometer readings predicted from q."""
    R = rbm.quat.to_rot(q)
    return R.T * g_w, R.T * m_w


FUNCTIONS = [
    rbm.Function(name="attitude_measurement", math=measurement,
                 inputs=(rbm.quaternion("q"), rbm.vector("g_w", 3), rbm.vector("m_w", 3)),
                 outputs=(rbm.vector("a", 3), rbm.vector("m", 3)), jacobians=("q",),
                 note="q need not be unit: R(q) is the rotation of q/|q|."),
]
