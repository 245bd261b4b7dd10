"""Camera calibration for a wrist camera: intrinsics plus the hand-eye transform, saved as JSON.

Intrinsics come from the device (the RealSense reports its factory
calibration). The hand-eye transform ``ee_from_camera`` (the camera's pose in
the end-effector frame) is measured from one tag at a known pose: each robot
pose ``i`` gives ``ee_from_camera = inv(base_from_ee_i) @ base_from_tag @
inv(camera_from_tag_i)``, and the estimates of several poses are averaged.
The per-pose disagreement is kept in the file as the calibration's residual.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from torchrl_demoaug.perception.intrinsics import CameraIntrinsics
from torchrl_demoaug.perception.transforms import average_transforms, invert_transform, rotation_angle

CALIBRATION_FORMAT = "torchrl_demoaug.camera_calibration"
CALIBRATION_VERSION = 1


@dataclass
class CameraCalibration:
    intrinsics: CameraIntrinsics
    ee_from_camera: np.ndarray  # [4, 4], OpenCV camera axes
    source: dict = field(default_factory=dict)  # how it was obtained: device serial, residuals, date

    def world_from_camera(self, world_from_ee: np.ndarray) -> np.ndarray:
        return world_from_ee @ self.ee_from_camera

    def save(self, path: str | os.PathLike) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        document = {
            "format": CALIBRATION_FORMAT,
            "version": CALIBRATION_VERSION,
            "intrinsics": self.intrinsics.to_dict(),
            "ee_from_camera": np.asarray(self.ee_from_camera).tolist(),
            "source": self.source,
        }
        path.write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> CameraCalibration:
        path = Path(path)
        document = json.loads(path.read_text(encoding="utf-8"))
        if document.get("format") != CALIBRATION_FORMAT or document.get("version") != CALIBRATION_VERSION:
            raise ValueError(
                f"{path}: not a camera calibration of version {CALIBRATION_VERSION} "
                f"(format {document.get('format')!r}, version {document.get('version')!r})"
            )
        transform = np.array(document["ee_from_camera"], dtype=np.float64)
        if transform.shape != (4, 4) or not np.allclose(transform[:3, :3] @ transform[:3, :3].T, np.eye(3), atol=1e-6):
            raise ValueError(f"{path}: ee_from_camera is not a rigid 4x4 transform")
        return cls(CameraIntrinsics.from_dict(document["intrinsics"]), transform, dict(document.get("source", {})))


@dataclass(frozen=True)
class HandEyeResult:
    ee_from_camera: np.ndarray
    position_residual_mm: float  # RMS distance of the per-pose estimates of the camera position from their mean
    rotation_residual_deg: float  # RMS angle of the per-pose estimates from their mean


def hand_eye_from_known_tag(
    base_from_ee_poses: list[np.ndarray], camera_from_tag_poses: list[np.ndarray], base_from_tag: np.ndarray
) -> HandEyeResult:
    """The camera's pose in the EE frame from views of one tag whose pose in the base frame is known."""
    if len(base_from_ee_poses) != len(camera_from_tag_poses) or not base_from_ee_poses:
        raise ValueError("need one camera_from_tag for every base_from_ee, and at least one of each")
    estimates = [
        invert_transform(base_from_ee) @ base_from_tag @ invert_transform(camera_from_tag)
        for base_from_ee, camera_from_tag in zip(base_from_ee_poses, camera_from_tag_poses)
    ]
    mean = average_transforms(estimates)
    position_rms = np.sqrt(np.mean([np.sum((e[:3, 3] - mean[:3, 3]) ** 2) for e in estimates]))
    rotation_rms = np.sqrt(np.mean([rotation_angle(mean[:3, :3].T @ e[:3, :3]) ** 2 for e in estimates]))
    return HandEyeResult(mean, float(1000 * position_rms), float(np.degrees(rotation_rms)))
