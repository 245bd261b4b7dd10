"""The project's MJCF wrist camera ("panda/wrist_camera") as the digital twin's ground truth.

Its intrinsics come from the camera's field of view and resolution, its
hand-eye transform (camera pose in the end-effector frame) from the model's
kinematics: what a calibration on the real robot has to measure.
"""

from __future__ import annotations

import mujoco
import numpy as np

from torchrl_demoaug.perception.intrinsics import CameraIntrinsics
from torchrl_demoaug.perception.transforms import MUJOCO_FROM_OPENCV_CAMERA, invert_transform, make_transform
from torchrl_demoaug.robot import EE_SITE
from torchrl_demoaug.sim.mjcf import ROBOT_PREFIX

WRIST_CAMERA = ROBOT_PREFIX + "wrist_camera"


def wrist_camera_intrinsics(model: mujoco.MjModel) -> CameraIntrinsics:
    camera = model.camera(WRIST_CAMERA)
    width, height = (int(v) for v in model.cam_resolution[camera.id])
    return CameraIntrinsics.from_vertical_fov(float(camera.fovy[0]), width, height)


def world_from_wrist_camera(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """OpenCV-convention pose of the wrist camera in the world (``data`` after a forward pass)."""
    camera_id = model.camera(WRIST_CAMERA).id
    rotation = data.cam_xmat[camera_id].reshape(3, 3) @ MUJOCO_FROM_OPENCV_CAMERA
    return make_transform(rotation, data.cam_xpos[camera_id])


def world_from_ee(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    site_id = model.site(EE_SITE).id
    return make_transform(data.site_xmat[site_id].reshape(3, 3), data.site_xpos[site_id])


def ee_from_wrist_camera(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """The hand-eye transform: fixed by the hand's geometry, whatever the arm's pose."""
    return invert_transform(world_from_ee(model, data)) @ world_from_wrist_camera(model, data)
