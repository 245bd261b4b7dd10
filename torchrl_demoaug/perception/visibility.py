"""Whether a block lies wholly inside a camera's image: used to place blocks where a camera sees them."""

from __future__ import annotations

import numpy as np

from torchrl_demoaug.perception.intrinsics import CameraIntrinsics
from torchrl_demoaug.perception.transforms import invert_transform

IMAGE_MARGIN_PX = 8  # a block closer than this to the image border does not count as seen whole


def project(points_world: np.ndarray, world_from_camera: np.ndarray, intrinsics: CameraIntrinsics):
    """Pixel coordinates ``[N, 2]`` and depths ``[N]`` of world points (pinhole, no distortion)."""
    camera_from_world = invert_transform(world_from_camera)
    points = points_world @ camera_from_world[:3, :3].T + camera_from_world[:3, 3]
    depth = points[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = intrinsics.fx * points[:, 0] / depth + intrinsics.cx
        v = intrinsics.fy * points[:, 1] / depth + intrinsics.cy
    return np.stack([u, v], axis=1), depth


def box_fully_visible(
    world_from_box: np.ndarray, half_size: float, world_from_camera: np.ndarray, intrinsics: CameraIntrinsics
) -> bool:
    """All eight corners of a cube of ``half_size`` in front of the camera and inside the image margin."""
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)
    corners = (signs * half_size) @ world_from_box[:3, :3].T + world_from_box[:3, 3]
    pixels, depth = project(corners, world_from_camera, intrinsics)
    inside_u = (pixels[:, 0] >= IMAGE_MARGIN_PX) & (pixels[:, 0] <= intrinsics.width - 1 - IMAGE_MARGIN_PX)
    inside_v = (pixels[:, 1] >= IMAGE_MARGIN_PX) & (pixels[:, 1] <= intrinsics.height - 1 - IMAGE_MARGIN_PX)
    return bool((depth > 0).all() and (inside_u & inside_v).all())
