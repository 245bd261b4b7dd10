"""Pinhole camera intrinsics (OpenCV conventions), from a device or from a MuJoCo camera."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class CameraIntrinsics:
    """Image size, focal lengths and principal point in pixels, and OpenCV distortion coefficients.

    Pixel coordinates are OpenCV's, as calibration tools and RealSense report
    them: the centre of the top-left pixel is (0, 0). (pupil-apriltags puts it
    at (0.5, 0.5); detection.py shifts its corners.)
    """

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    distortion: tuple[float, ...] = field(default=())  # k1, k2, p1, p2[, k3]; empty for none

    @classmethod
    def from_vertical_fov(cls, fovy_degrees: float, width: int, height: int) -> CameraIntrinsics:
        """A MuJoCo camera's intrinsics: square pixels, optical axis through the image centre."""
        focal = (height / 2.0) / math.tan(math.radians(fovy_degrees) / 2.0)
        return cls(width=width, height=height, fx=focal, fy=focal, cx=(width - 1) / 2.0, cy=(height - 1) / 2.0)

    @property
    def is_centred_pinhole(self) -> bool:
        """Square pixels, centred principal point, no distortion: what a MuJoCo camera can render."""
        centred = (self.cx, self.cy) == ((self.width - 1) / 2.0, (self.height - 1) / 2.0)
        return centred and abs(self.fx - self.fy) <= 1e-9 * self.fy and not any(self.distortion)

    @property
    def vertical_fov_degrees(self) -> float:
        return math.degrees(2.0 * math.atan((self.height / 2.0) / self.fy))

    @property
    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def distortion_coefficients(self) -> np.ndarray:
        return np.asarray(self.distortion, dtype=np.float64)

    def to_dict(self) -> dict:
        return {
            "width": self.width,
            "height": self.height,
            "fx": self.fx,
            "fy": self.fy,
            "cx": self.cx,
            "cy": self.cy,
            "distortion": list(self.distortion),
        }

    @classmethod
    def from_dict(cls, values: dict) -> CameraIntrinsics:
        return cls(
            width=int(values["width"]),
            height=int(values["height"]),
            fx=float(values["fx"]),
            fy=float(values["fy"]),
            cx=float(values["cx"]),
            cy=float(values["cy"]),
            distortion=tuple(float(v) for v in values.get("distortion", ())),
        )
