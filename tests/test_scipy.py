"""Every Euler sequence against SciPy's Rotation (upper-case axes: intrinsic),
both ways, and the quaternion functions against SciPy's (scalar last there),
as a cross-check of the conventions beside the mpmath oracle."""
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation       # a test dependency (pyproject.toml)

from cases import CASES, euler_angles
SEQUENCES = sorted({n.split("_")[1] for n in CASES if n.startswith("euler_")})


@pytest.mark.parametrize("seq", SEQUENCES)
def test_euler_against_scipy(clib, seq):
    rng = np.random.default_rng(SEQUENCES.index(seq))
    to_rot, to_quat = clib[(f"euler_{seq}_to_rot", "double")], clib[(f"euler_{seq}_to_quat",
                                                                      "double")]
    back = clib[(f"rot_to_euler_{seq}", "double")]
    for band in ("random", "large"):
        for _ in range(20):
            a = euler_angles(rng, band, seq)
            r = Rotation.from_euler(seq.upper(), a)
            R = r.as_matrix().ravel()
            assert np.allclose(to_rot(a), R, rtol=0, atol=1e-14), a
            x, y, z, w = r.as_quat()
            q = to_quat(a)
            assert np.allclose(q * np.sign(q[0] * w or 1), [w, x, y, z], rtol=0, atol=1e-14)
            angles, status = back(R)
            assert status[0] == 0
            want = Rotation.from_matrix(R.reshape(3, 3)).as_euler(seq.upper())
            diff = np.abs(np.angle(np.exp(1j * (angles - want))))   # modulo 2π
            assert np.all(diff <= 1e-12), (a, angles, want)


def test_quaternions_against_scipy(clib):
    rng = np.random.default_rng(7)
    to_rot, from_rot = clib[("quat_to_rot", "double")], clib[("rot_to_quat", "double")]
    mul, act = clib[("quat_mul", "double")], clib[("quat_act", "double")]
    for _ in range(50):
        p, q = Rotation.random(2, random_state=rng)
        x, y, z, w = q.as_quat()
        qq = np.array([w, x, y, z])
        assert np.allclose(to_rot(3.0 * qq), q.as_matrix().ravel(), rtol=0, atol=1e-14)
        back = from_rot(q.as_matrix().ravel())
        assert np.allclose(back, qq * math.copysign(1, w), rtol=0, atol=1e-14)
        x, y, z, w = (p * q).as_quat()
        px, py, pz, pw = p.as_quat()
        pq = mul(np.array([pw, px, py, pz]), qq)
        assert min(np.max(np.abs(pq - sign * np.array([w, x, y, z]))) for sign in (1, -1)) \
            <= 1e-14, pq
        v = rng.normal(size=3)
        assert np.allclose(act(qq, v), q.apply(v), rtol=0, atol=1e-14)
