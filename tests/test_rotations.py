import mujoco
import numpy as np

from torchrl_demoaug.sim.rotations import cross, quat_to_euler, rotate_by_quat


def _random_quats(n, seed=0):
    q = np.random.default_rng(seed).normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_cross_matches_numpy():
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=(5, 3, 3)), rng.normal(size=(1, 3, 3))
    np.testing.assert_allclose(cross(a, b), np.cross(a, b))


def test_rotate_by_quat_matches_mujoco():
    quats, v = _random_quats(20), np.random.default_rng(2).normal(size=(20, 3))
    expected = np.empty_like(v)
    for i in range(20):
        mujoco.mju_rotVecQuat(expected[i], v[i], quats[i])
    np.testing.assert_allclose(rotate_by_quat(quats, v), expected, atol=1e-12)


def test_euler_round_trip():
    # Rebuild the rotation from extrinsic x-y-z angles (R = Rz @ Ry @ Rx) and compare.
    quats = _random_quats(20, seed=3)
    for q, (roll, pitch, yaw) in zip(quats, quat_to_euler(quats)):
        mat = np.empty(9)
        mujoco.mju_quat2Mat(mat, q)
        cx, sx, cy, sy, cz, sz = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
        rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
        rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
        np.testing.assert_allclose(rz @ ry @ rx, mat.reshape(3, 3), atol=1e-9)
