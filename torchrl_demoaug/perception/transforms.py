"""Rigid transforms as 4x4 numpy matrices, and the rotation conversions perception needs.

A transform is named ``a_from_b``: it maps coordinates in frame ``b`` to frame
``a`` (``world_from_camera @ p_camera = p_world``). Quaternions are
(w, x, y, z) like MuJoCo's; Euler angles are computed by the sim's own
``quat_to_euler`` so that hardware and sim observations share one convention.
"""

from __future__ import annotations

import cv2
import mujoco
import numpy as np

from torchrl_demoaug.sim.rotations import quat_to_euler

# A MuJoCo camera looks along its -z axis with y up; an OpenCV camera looks
# along +z with y down. Right-multiplying a MuJoCo camera's orientation by this
# gives the OpenCV camera's (it is its own inverse).
MUJOCO_FROM_OPENCV_CAMERA = np.diag([1.0, -1.0, -1.0])


def make_transform(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    transform = np.eye(4)
    transform[:3, :3] = rotation
    transform[:3, 3] = np.asarray(translation, dtype=np.float64).reshape(3)
    return transform


def translation_only(translation) -> np.ndarray:
    return make_transform(np.eye(3), translation)


def invert_transform(transform: np.ndarray) -> np.ndarray:
    rotation, translation = transform[:3, :3], transform[:3, 3]
    return make_transform(rotation.T, -rotation.T @ translation)


def rotation_from_quat(quat_wxyz) -> np.ndarray:
    matrix = np.zeros(9)
    mujoco.mju_quat2Mat(matrix, np.asarray(quat_wxyz, dtype=np.float64) / np.linalg.norm(quat_wxyz))
    return matrix.reshape(3, 3)


def quat_from_rotation(rotation: np.ndarray) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation, dtype=np.float64).reshape(9))
    return quat


def euler_from_rotation(rotation: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw exactly as the sim observation reports them for the same orientation."""
    return quat_to_euler(quat_from_rotation(rotation))


def rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """Axis * angle (radians) of a rotation matrix."""
    vector, _ = cv2.Rodrigues(np.ascontiguousarray(rotation, dtype=np.float64))
    return vector.reshape(3)


def rotation_from_vector(vector) -> np.ndarray:
    matrix, _ = cv2.Rodrigues(np.asarray(vector, dtype=np.float64).reshape(3, 1))
    return matrix


def rotation_angle(rotation: np.ndarray) -> float:
    """Angle (radians, in [0, pi]) of a rotation matrix."""
    return float(np.arccos(np.clip((np.trace(rotation) - 1.0) / 2.0, -1.0, 1.0)))


def rotation_about_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def nearest_rotation(matrix: np.ndarray) -> np.ndarray:
    """The rotation closest (Frobenius) to ``matrix``: used to average rotations."""
    u, _, vt = np.linalg.svd(matrix)
    fix = np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))])
    return u @ fix @ vt


def average_transforms(transforms: list[np.ndarray]) -> np.ndarray:
    """Mean of nearby rigid transforms: mean translation, rotation projected from the mean matrix."""
    stack = np.stack(transforms)
    return make_transform(nearest_rotation(stack[:, :3, :3].mean(axis=0)), stack[:, :3, 3].mean(axis=0))
