import mujoco
import numpy as np

from torchrl_demoaug.sim.rotations import mat_to_euler, quat_to_euler


def _random_quats(n, seed=0):
    q = np.random.default_rng(seed).normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_euler_angles_of_matrices_and_quaternions_agree():
    # Batched as the env calls it: [N worlds, n blocks, ...].
    quats = _random_quats(20).reshape(10, 2, 4)
    mats = np.empty((10, 2, 9))
    for i, k in np.ndindex(10, 2):
        mujoco.mju_quat2Mat(mats[i, k], quats[i, k])
    np.testing.assert_allclose(mat_to_euler(mats.reshape(10, 2, 3, 3)), quat_to_euler(quats), atol=1e-12)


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
