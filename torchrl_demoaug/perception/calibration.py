"""Camera calibration for a wrist camera: intrinsics plus the hand-eye transform, saved as JSON.

Intrinsics come from the device (the RealSense reports its factory
calibration). The hand-eye transform ``ee_from_camera`` (the camera's pose in
the end-effector frame) is measured from one tag at a known pose: each robot
pose ``i`` gives ``ee_from_camera = inv(base_from_ee_i) @ base_from_tag @
inv(camera_from_tag_i)``; their average starts a least-squares fit of the
tag's corners over all poses at once. The fit's reprojection error and the
spread of the single-pose estimates are kept in the file.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from torchrl_demoaug.perception.detection import TagDetection, tag_corners
from torchrl_demoaug.perception.intrinsics import CameraIntrinsics
from torchrl_demoaug.perception.transforms import (
    average_transforms,
    invert_transform,
    make_transform,
    rotation_angle,
    rotation_from_vector,
    rotation_vector,
)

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
    reprojection_rms_px: float  # of the tag's corners in all views, with the solved transform
    position_spread_mm: float  # RMS distance of the single-view estimates of the camera position from the result
    rotation_spread_deg: float  # RMS angle of the single-view estimates from the result


def _reprojection_residuals(ee_from_camera, base_from_ee_poses, corner_pixels, base_corners, intrinsics) -> np.ndarray:
    residuals = []
    for base_from_ee, pixels in zip(base_from_ee_poses, corner_pixels):
        camera_from_base = invert_transform(base_from_ee @ ee_from_camera)
        rvec = rotation_vector(camera_from_base[:3, :3])
        projected, _ = cv2.projectPoints(
            base_corners, rvec, camera_from_base[:3, 3], intrinsics.matrix, intrinsics.distortion_coefficients
        )
        residuals.append((projected.reshape(-1, 2) - pixels).ravel())
    return np.concatenate(residuals)


def _refine(initial: np.ndarray, residual_fn, iterations: int = 30) -> np.ndarray:
    """Levenberg-Marquardt over the transform's rotation vector and translation (numerical Jacobian)."""

    def transform(params):
        return make_transform(rotation_from_vector(params[:3]), params[3:])

    params = np.concatenate([rotation_vector(initial[:3, :3]), initial[:3, 3]])
    residual = residual_fn(transform(params))
    damping, step = 1e-3, 1e-7
    for _ in range(iterations):
        jacobian = np.stack(
            [(residual_fn(transform(params + step * unit)) - residual) / step for unit in np.eye(6)], axis=1
        )
        normal = jacobian.T @ jacobian
        gradient = jacobian.T @ residual
        while damping < 1e8:
            candidate = params - np.linalg.solve(normal + damping * np.diag(np.diag(normal) + 1e-12), gradient)
            candidate_residual = residual_fn(transform(candidate))
            if candidate_residual @ candidate_residual < residual @ residual:
                params, residual, damping = candidate, candidate_residual, damping / 3
                break
            damping *= 3
        else:
            break  # no step improves: converged
    return transform(params)


def hand_eye_from_known_tag(
    base_from_ee_poses: list[np.ndarray],
    detections: list[TagDetection],
    base_from_tag: np.ndarray,
    tag_size: float,
    intrinsics: CameraIntrinsics,
) -> HandEyeResult:
    """The camera's pose in the EE frame from views of one tag whose pose in the base frame is known.

    Each view alone gives an estimate; their mean starts a least-squares fit
    of the tag's corners over all views at once, which is far better
    conditioned than any single view (a tag seen nearly face-on pins its
    position well but its tilt poorly).
    """
    if len(base_from_ee_poses) != len(detections) or not detections:
        raise ValueError("need one detection for every base_from_ee, and at least one of each")
    estimates = [
        invert_transform(base_from_ee) @ base_from_tag @ invert_transform(detection.camera_from_tag)
        for base_from_ee, detection in zip(base_from_ee_poses, detections)
    ]
    base_corners = (tag_corners(tag_size) @ base_from_tag[:3, :3].T + base_from_tag[:3, 3]).astype(np.float64)
    pixels = [d.corners for d in detections]

    def residual_fn(ee_from_camera):
        return _reprojection_residuals(ee_from_camera, base_from_ee_poses, pixels, base_corners, intrinsics)

    solved = _refine(average_transforms(estimates), residual_fn)
    residual = residual_fn(solved).reshape(-1, 2)
    position_spread = np.sqrt(np.mean([np.sum((e[:3, 3] - solved[:3, 3]) ** 2) for e in estimates]))
    rotation_spread = np.sqrt(np.mean([rotation_angle(solved[:3, :3].T @ e[:3, :3]) ** 2 for e in estimates]))
    return HandEyeResult(
        ee_from_camera=solved,
        reprojection_rms_px=float(np.sqrt(np.mean(np.sum(residual**2, axis=1)))),
        position_spread_mm=float(1000 * position_spread),
        rotation_spread_deg=float(np.degrees(rotation_spread)),
    )
