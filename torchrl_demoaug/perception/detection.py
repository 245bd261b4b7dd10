"""AprilTag detection (pupil-apriltags) and each tag's pose in the camera frame.

The pose is solved with OpenCV's IPPE_SQUARE from the detector's corners,
not with pupil-apriltags' own solver, which sometimes returns a reflection
(det R = -1). Tag frame (the AprilTag library's): origin at the tag centre,
x to the right of the upright tag, y down, z into the tag (away from a camera
that sees it).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import cv2
import numpy as np

from torchrl_demoaug.perception.apriltag_library import SafeDetector
from torchrl_demoaug.perception.intrinsics import CameraIntrinsics
from torchrl_demoaug.perception.tag_images import FAMILY
from torchrl_demoaug.perception.transforms import make_transform

# pupil-apriltags puts pixel centres at +0.5; OpenCV (and CameraIntrinsics) at 0.
_PUPIL_TO_OPENCV_PIXELS = -0.5
# Corners of a unit tag in the order pupil-apriltags reports them (bottom-left,
# bottom-right, top-right, top-left of the upright tag), which is also the
# order SOLVEPNP_IPPE_SQUARE requires.
_UNIT_CORNERS = np.array([[-0.5, 0.5, 0.0], [0.5, 0.5, 0.0], [0.5, -0.5, 0.0], [-0.5, -0.5, 0.0]])


def tag_corners(tag_size: float) -> np.ndarray:
    """The four corners ``[4, 3]`` of a tag in its own frame, in the detector's order."""
    return _UNIT_CORNERS * tag_size


@dataclass(frozen=True)
class TagDetection:
    tag_id: int
    corners: np.ndarray  # [4, 2] pixels (OpenCV convention), detector order (see _UNIT_CORNERS)
    decision_margin: float  # the detector's confidence; low values are unreliable decodes
    hamming: int  # bits corrected while decoding
    camera_from_tag: np.ndarray  # [4, 4], metres
    reprojection_error_px: float  # RMS over the four corners


class TagDetector:
    """Detects tag36h11 tags in RGB or grayscale images and solves their poses.

    ``tag_size`` is the black square's edge in metres; ``tag_sizes`` overrides
    it per tag id (a larger goal tag, say). Detections with more than
    ``max_hamming`` corrected bits or a decision margin below
    ``min_decision_margin`` are dropped: at these sizes they are false decodes.
    """

    def __init__(
        self,
        intrinsics: CameraIntrinsics,
        tag_size: float,
        tag_sizes: Mapping[int, float] | None = None,
        max_hamming: int = 0,
        min_decision_margin: float = 20.0,
        quad_decimate: float = 1.0,
        threads: int = 1,
    ):
        self.intrinsics = intrinsics
        self.tag_size = float(tag_size)
        self.tag_sizes = {int(k): float(v) for k, v in (tag_sizes or {}).items()}
        self.max_hamming = max_hamming
        self.min_decision_margin = min_decision_margin
        self._detector = SafeDetector(families=FAMILY, nthreads=threads, quad_decimate=quad_decimate, refine_edges=True)

    def size_of(self, tag_id: int) -> float:
        return self.tag_sizes.get(tag_id, self.tag_size)

    def detect(self, image: np.ndarray) -> list[TagDetection]:
        gray = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY) if image.ndim == 3 else image
        detections = []
        for raw in self._detector.detect(gray):
            if raw.hamming > self.max_hamming or raw.decision_margin < self.min_decision_margin:
                continue
            corners = np.asarray(raw.corners, dtype=np.float64) + _PUPIL_TO_OPENCV_PIXELS
            pose = self.solve_pose(corners, self.size_of(raw.tag_id))
            if pose is None:
                continue
            camera_from_tag, error = pose
            detections.append(
                TagDetection(
                    tag_id=int(raw.tag_id),
                    corners=corners,
                    decision_margin=float(raw.decision_margin),
                    hamming=int(raw.hamming),
                    camera_from_tag=camera_from_tag,
                    reprojection_error_px=error,
                )
            )
        return detections

    def solve_pose(self, corners: np.ndarray, tag_size: float) -> tuple[np.ndarray, float] | None:
        """``(camera_from_tag, rms reprojection error)`` of a square tag from its four corners, or None."""
        object_points = tag_corners(tag_size)
        matrix, distortion = self.intrinsics.matrix, self.intrinsics.distortion_coefficients
        ok, rvec, tvec = cv2.solvePnP(object_points, corners, matrix, distortion, flags=cv2.SOLVEPNP_IPPE_SQUARE)
        if not ok:
            return None
        projected, _ = cv2.projectPoints(object_points, rvec, tvec, matrix, distortion)
        error = float(np.sqrt(np.mean(np.sum((projected.reshape(4, 2) - corners) ** 2, axis=1))))
        rotation, _ = cv2.Rodrigues(rvec)
        return make_transform(rotation, tvec.reshape(3)), error
