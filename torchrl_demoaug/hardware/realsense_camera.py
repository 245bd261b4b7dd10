"""An Intel RealSense colour stream (the paper's D415) as a camera source, through ``pyrealsense2``.

The intrinsics are the device's factory calibration. RealSense reports the
principal point with OpenCV's pixel convention, and the D415's colour stream
has no distortion (its "inverse Brown-Conrady" coefficients are all zero);
a stream with non-zero distortion of a model OpenCV cannot apply is refused.
"""

from __future__ import annotations

import numpy as np

from torchrl_demoaug.hardware.camera import Frame
from torchrl_demoaug.perception.intrinsics import CameraIntrinsics


def _import_pyrealsense2():
    try:
        import pyrealsense2
    except ImportError as error:
        raise ImportError(
            "the RealSense camera needs pyrealsense2 (pip install 'torchrl-demoaug[hardware]'; "
            f"on Debian/Ubuntu also apt-get install libusb-1.0-0): {error}"
        ) from error
    return pyrealsense2


def intrinsics_from_realsense(intrinsics) -> CameraIntrinsics:
    """Convert a ``pyrealsense2.intrinsics`` into ours."""
    rs = _import_pyrealsense2()
    coefficients = tuple(float(c) for c in intrinsics.coeffs)
    if any(coefficients) and intrinsics.model != rs.distortion.brown_conrady:
        raise ValueError(
            f"the stream's distortion model {intrinsics.model} with coefficients {coefficients} has no OpenCV "
            "equivalent: calibrate the intrinsics with OpenCV instead"
        )
    return CameraIntrinsics(
        width=int(intrinsics.width),
        height=int(intrinsics.height),
        fx=float(intrinsics.fx),
        fy=float(intrinsics.fy),
        cx=float(intrinsics.ppx),
        cy=float(intrinsics.ppy),
        distortion=coefficients if any(coefficients) else (),  # Brown-Conrady is OpenCV's k1, k2, p1, p2, k3
    )


class RealSenseCamera:
    def __init__(
        self, width: int = 640, height: int = 480, fps: int = 30, serial: str | None = None, timeout_s: float = 1.0
    ):
        rs = _import_pyrealsense2()
        self._timeout_ms = int(1000 * timeout_s)
        config = rs.config()
        if serial:
            config.enable_device(serial)
        config.enable_stream(rs.stream.color, width, height, rs.format.rgb8, fps)
        self._pipeline = rs.pipeline()
        profile = self._pipeline.start(config)
        stream = profile.get_stream(rs.stream.color).as_video_stream_profile()
        self._intrinsics = intrinsics_from_realsense(stream.get_intrinsics())
        self.serial = profile.get_device().get_info(rs.camera_info.serial_number)

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return self._intrinsics

    def read(self) -> Frame:
        frames = self._pipeline.wait_for_frames(self._timeout_ms)
        while True:  # drain the queue: the newest frame, not the oldest waiting one
            newer = self._pipeline.poll_for_frames()
            if not newer:
                break
            frames = newer
        color = frames.get_color_frame()
        # The frame's own capture time (ms), so velocities are not skewed by USB and queueing delays.
        return Frame(rgb=np.asanyarray(color.get_data()).copy(), timestamp=color.get_timestamp() / 1000.0)

    def close(self) -> None:
        self._pipeline.stop()
