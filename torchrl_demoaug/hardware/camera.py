"""What every camera source gives the hardware env: RGB frames with a timestamp, and its intrinsics."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from torchrl_demoaug.perception.intrinsics import CameraIntrinsics


@dataclass(frozen=True)
class Frame:
    rgb: np.ndarray  # [height, width, 3] uint8
    timestamp: float  # seconds; only differences matter (finite-difference velocities)


class CameraSource(Protocol):
    """A wrist camera: ``read`` returns the newest frame (never a queued, stale one)."""

    @property
    def intrinsics(self) -> CameraIntrinsics: ...

    def read(self) -> Frame: ...

    def close(self) -> None: ...
