"""Everything a hardware episode did, step by step, written to disk as TensorDicts.

One folder per episode under the recorder's directory:

- ``steps/``: a memory-mapped TensorDict with batch size ``[T]`` in TorchRL's
  layout (root keys before the step, ``"next"`` after it; what the Collector
  sees) plus ``"telemetry"``: where the arm was when the step's target was
  computed and the target actually sent (after the safety limits), whether
  the limits changed it, the measured block poses
  (position + quaternion w, x, y, z; NaN where a block was not seen), unseen
  frame counts, every tag detection (ids padded with -1, corners, decision
  margins), and the step's wall-clock duration;
- ``images/``: every ``image_every``-th camera frame (``pixels [I, H, W, 3]``
  and the step it belongs to, ``step [I]``; the reset's first frame is step -1);
- ``summary.json``: success, steps, why it stopped, goals and block starts.

``summary.json`` beside the episodes lists all of them.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase

from torchrl_demoaug.perception.block_measurement import BlockMeasurement
from torchrl_demoaug.perception.detection import TagDetection
from torchrl_demoaug.perception.transforms import quat_from_rotation


@dataclass
class StepTelemetry:
    ee_at_command: np.ndarray  # [3] world frame, where the arm was when the target was computed
    ee_target: np.ndarray  # [3] world frame, what was sent
    gripper_target: float
    target_limited: bool  # the speed cap or the workspace box changed the policy's target
    detections: list[TagDetection]
    measurements: dict[int, BlockMeasurement]
    frames_unseen: np.ndarray  # [n_blocks]
    duration: float  # seconds the step took
    image: np.ndarray | None = None
    control_periods: int = 1  # periods the step took (more than 1: stretched by the speed cap)


@dataclass
class EpisodeSummary:
    index: int
    steps: int
    success: bool
    stop_reason: str  # "time limit" for a complete episode
    object_starts: list
    goals: list
    true_success: bool | None = None  # a twin's episode scored by its physics too (success is by perception)


class EpisodeRecorder:
    def __init__(self, directory: str | Path, n_blocks: int, image_every: int = 10, max_tags: int = 16):
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.n_blocks = n_blocks
        self.image_every = image_every
        self.max_tags = max_tags
        self.summaries: list[EpisodeSummary] = []
        self._steps: list[TensorDictBase] = []
        self._images: list[tuple[int, np.ndarray]] = []

    def begin_episode(self, first_image: np.ndarray | None) -> None:
        self._steps, self._images = [], []
        if first_image is not None:
            self._images.append((-1, first_image))

    def record_step(self, before: TensorDictBase, after: TensorDictBase, telemetry: StepTelemetry) -> None:
        step = len(self._steps)
        keys = ("observation", "achieved_goal", "desired_goal", "is_success", "unstable", "action")
        row = before.select(*keys, strict=False).clone()
        row.set("next", after.clone())
        row.set("telemetry", self._telemetry_td(telemetry, row.batch_size))
        self._steps.append(row)
        if telemetry.image is not None and step % self.image_every == 0:
            self._images.append((step, telemetry.image))

    def _telemetry_td(self, telemetry: StepTelemetry, batch_size) -> TensorDict:
        poses = np.full((self.n_blocks, 7), np.nan)
        for block, measurement in telemetry.measurements.items():
            poses[block] = np.concatenate([measurement.position, quat_from_rotation(measurement.rotation)])
        ids = np.full(self.max_tags, -1, np.int64)
        corners = np.full((self.max_tags, 4, 2), np.nan)
        margins = np.full(self.max_tags, np.nan)
        for i, detection in enumerate(telemetry.detections[: self.max_tags]):
            ids[i], corners[i], margins[i] = detection.tag_id, detection.corners, detection.decision_margin
        values = {
            "ee_at_command": telemetry.ee_at_command,
            "ee_target": telemetry.ee_target,
            "gripper_target": np.array([telemetry.gripper_target]),
            "target_limited": np.array([telemetry.target_limited]),
            "block_pose_measured": poses,
            "frames_unseen": telemetry.frames_unseen.astype(np.int64),
            "tag_ids": ids,
            "tag_corners": corners,
            "tag_decision_margin": margins,
            "duration": np.array([telemetry.duration]),
            "control_periods": np.array([telemetry.control_periods]),
        }
        # The env's batch size is [1]: give every entry that leading dimension.
        return TensorDict({k: torch.as_tensor(np.asarray(v))[None] for k, v in values.items()}, batch_size=batch_size)

    def end_episode(self, summary: EpisodeSummary) -> Path:
        folder = self.directory / f"episode_{summary.index:04d}"
        folder.mkdir(parents=True, exist_ok=True)
        if self._steps:
            # [T, 1] -> [T]: one env, one episode.
            torch.stack(self._steps).squeeze(1).memmap(folder / "steps")
        if self._images:
            steps, pixels = zip(*self._images)
            images = TensorDict(
                {"pixels": torch.as_tensor(np.stack(pixels)), "step": torch.as_tensor(steps)}, batch_size=[len(steps)]
            )
            images.memmap(folder / "images")
        (folder / "summary.json").write_text(json.dumps(summary.__dict__, indent=2) + "\n", encoding="utf-8")
        self.summaries.append(summary)
        (self.directory / "summary.json").write_text(
            json.dumps([s.__dict__ for s in self.summaries], indent=2) + "\n", encoding="utf-8"
        )
        self._steps, self._images = [], []
        return folder


def load_episode(folder: str | Path) -> tuple[TensorDict | None, TensorDict | None, dict]:
    """``(steps, images, summary)`` of a recorded episode; a part that was not recorded is None."""
    folder = Path(folder)
    steps = TensorDict.load_memmap(folder / "steps") if (folder / "steps").exists() else None
    images = TensorDict.load_memmap(folder / "images") if (folder / "images").exists() else None
    return steps, images, json.loads((folder / "summary.json").read_text(encoding="utf-8"))
