"""Limits on where and how fast the end effector may be sent, and when an episode must stop.

Targets are first limited in speed (the displacement per control step may not
exceed ``max_ee_speed * period``), then clipped into the workspace box. Both
are in the sim's world frame (table top at z = 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SafetyLimits:
    # Box around the table area of the tasks (blocks and goals within +-0.15 m,
    # goals up to 0.22 m high), with room for the start and survey poses.
    workspace_min: tuple[float, float, float] = (-0.25, -0.3, 0.01)
    workspace_max: tuple[float, float, float] = (0.25, 0.3, 0.5)
    max_ee_speed: float = 0.25  # m/s of commanded target motion
    max_frames_unseen: int = 10  # a block unseen for more frames than this ends the episode

    def __post_init__(self):
        low, high = np.asarray(self.workspace_min), np.asarray(self.workspace_max)
        if low.shape != (3,) or high.shape != (3,) or not (low < high).all():
            raise ValueError(
                f"the workspace box needs min < max on x, y and z, got {self.workspace_min}, {self.workspace_max}"
            )
        if self.max_ee_speed <= 0:
            raise ValueError(f"max_ee_speed must be positive, got {self.max_ee_speed}")
        if self.max_frames_unseen < 0:
            raise ValueError(f"max_frames_unseen must be >= 0, got {self.max_frames_unseen}")

    def contains(self, position: np.ndarray) -> bool:
        position = np.asarray(position)
        return bool((position >= self.workspace_min).all() and (position <= self.workspace_max).all())

    def clip_to_workspace(self, position: np.ndarray) -> np.ndarray:
        return np.clip(position, self.workspace_min, self.workspace_max)

    def periods_to_reach(self, current: np.ndarray, target: np.ndarray, period: float) -> int:
        """Control periods of ``period`` s that the speed cap needs to carry the target from ``current`` to
        ``target`` (at least 1)."""
        length = float(np.linalg.norm(np.asarray(target, dtype=np.float64) - current))
        # A hair of slack: a displacement of exactly n caps is n periods, not n + 1 by rounding.
        return max(1, math.ceil(length / (self.max_ee_speed * period) - 1e-9))

    def step_target(self, current: np.ndarray, target: np.ndarray, period: float) -> tuple[np.ndarray, bool]:
        """The target actually sent for one control step, and whether the limits changed it."""
        displacement = np.asarray(target, dtype=np.float64) - current
        length = np.linalg.norm(displacement)
        longest = self.max_ee_speed * period
        if length > longest:
            displacement *= longest / length
        safe = self.clip_to_workspace(current + displacement)
        return safe, bool(length > longest or not np.allclose(safe, current + displacement))
