"""From a device's controller pose to an end-effector target in the sim world frame: pure functions.

The chain, applied to every message (recorder.py):

1. calibration: device frame -> sim world frame (x forward, away from the robot
   base; y left; z up), a fixed 3x3 map per device;
2. clutch: while the clutch button is held the target follows the controller's
   displacement since the press; on a press the origin resets, so releasing,
   moving the hand back and pressing again never makes the robot jump
   (indexing, as with a mouse lifted off the table);
3. scaling: the displacement is multiplied by ``scale`` (>1: small hand motions
   cover the table; <1: fine placement);
4. workspace clipping: the target stays inside a box the arm can reach above the table.

The proportional controller that turns the target into an env action is the
augmenter's ``track`` (demos/augment.py): the recording is tracked the way the
augmentation will track it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from torchrl_demoaug.robot import MAX_GRIPPER_WIDTH

# Device frame -> sim frame, as rows of a matrix: sim = CALIBRATIONS[device] @ device.
CALIBRATIONS: dict[str, np.ndarray] = {
    # Unity (left-handed, y up, z forward, x right): the paper's Quest recordings, sim = [z, -x, y].
    "unity": np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
    # WebXR (right-handed, y up, -z forward, x right), user standing behind the robot base: sim = [-z, -x, y].
    "webxr": np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
    # pyspacemouse's HID z-up convention (x right, y forward, z up), the puck in front of the user: sim = [y, -x, z].
    "spacemouse": np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
    # The terminal keys are defined directly in the sim frame (keyboard.py).
    "keyboard": np.eye(3),
}


def calibrate(rotation: np.ndarray, position) -> np.ndarray:
    """``position [3]`` in the device frame -> the sim frame; ``rotation [3, 3]`` must be orthogonal (det +-1)."""
    rotation = np.asarray(rotation, dtype=np.float64)
    if rotation.shape != (3, 3) or not np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-9):
        raise ValueError(f"a calibration must be an orthogonal 3x3 matrix, got {rotation.tolist()}")
    return rotation @ np.asarray(position, dtype=np.float64)


@dataclass(frozen=True)
class Workspace:
    """The box the end-effector target is clipped to, sim frame, metres."""

    low: tuple[float, float, float] = (-0.3, -0.3, 0.0)
    high: tuple[float, float, float] = (0.3, 0.3, 0.4)

    def __post_init__(self):
        if len(self.low) != 3 or len(self.high) != 3 or not all(lo < hi for lo, hi in zip(self.low, self.high)):
            raise ValueError(f"workspace low {list(self.low)} must be below high {list(self.high)} on every axis")

    def clip(self, target) -> np.ndarray:
        return np.clip(np.asarray(target, dtype=np.float64), self.low, self.high)


@dataclass(frozen=True)
class Clutch:
    """The clutch's state: whether it was held at the last sample, and the origins taken at the press.

    ``device_origin``: the controller (sim frame, before scaling) at the press;
    ``target_origin``: the end-effector target at the press.
    """

    engaged: bool = False
    device_origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    target_origin: tuple[float, float, float] = (0.0, 0.0, 0.0)


def clutch_step(clutch: Clutch, held: bool, device_position, target, scale: float) -> tuple[Clutch, np.ndarray]:
    """One sample through the clutch: ``(new clutch state, new target [3])``.

    ``device_position``: the controller in the sim frame; ``target``: the current
    target. Released: the target stays. Pressed now: the origins reset to here
    (the target does not move on the press). Held: target = target_origin +
    scale * (device_position - device_origin).
    """
    device_position = np.asarray(device_position, dtype=np.float64)
    target = np.asarray(target, dtype=np.float64)
    if not held:
        return Clutch(False, clutch.device_origin, clutch.target_origin), target
    if not clutch.engaged:
        return Clutch(True, tuple(device_position), tuple(target)), target
    moved = np.asarray(clutch.target_origin) + scale * (device_position - np.asarray(clutch.device_origin))
    return clutch, moved


def gripper_width(grip: float) -> float:
    """Width target for a gripper command: 0 -> fully open, 1 -> closed."""
    return MAX_GRIPPER_WIDTH * (1.0 - float(np.clip(grip, 0.0, 1.0)))


@dataclass(frozen=True, eq=False)  # compared through as_dict: the rotation is an array
class Mapping:
    """A device's calibration, the scale of its displacements and the workspace."""

    rotation: np.ndarray
    scale: float = 1.0
    workspace: Workspace = Workspace()

    def __post_init__(self):
        if not self.scale > 0:
            raise ValueError(f"scale must be positive, got {self.scale}")

    @classmethod
    def for_device(cls, device: str, scale: float = 1.0, workspace: Workspace = Workspace()) -> Mapping:
        if device not in CALIBRATIONS:
            raise ValueError(f"no calibration for device {device!r}; known: {', '.join(CALIBRATIONS)}")
        return cls(CALIBRATIONS[device], scale, workspace)

    def step(self, clutch: Clutch, held: bool, device_position, target) -> tuple[Clutch, np.ndarray]:
        """Calibrate, clutch, scale and clip: ``(new clutch state, new target [3])``."""
        clutch, moved = clutch_step(clutch, held, calibrate(self.rotation, device_position), target, self.scale)
        return clutch, self.workspace.clip(moved)

    def as_dict(self) -> dict:
        return {
            "rotation": np.asarray(self.rotation).tolist(),
            "scale": self.scale,
            "workspace": {"low": list(self.workspace.low), "high": list(self.workspace.high)},
        }

    @classmethod
    def from_dict(cls, data: dict) -> Mapping:
        workspace = Workspace(tuple(data["workspace"]["low"]), tuple(data["workspace"]["high"]))
        return cls(np.array(data["rotation"], dtype=np.float64), float(data["scale"]), workspace)
