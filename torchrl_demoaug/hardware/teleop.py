"""Record a demonstration on the robot by teleoperation, in the project's demo format (demos/format.py).

The operator drives the end effector from the keyboard through the hardware
env, so the safety limits hold and the scene (block starts, goals) comes
from the perception. Every step's measured end-effector position and gripper
width becomes a waypoint. The keys are the teleop keyboard device's
(torchrl_demoaug/teleop/keyboard.py: w/s, a/d, r/f move along x, y, z; space
toggles the gripper; m marks a segment; q finishes); one press is one control
step of motion, and holding a key repeats it.

Any source with the same ``poll()`` (a SpaceMouse, a VR controller) can
stand in for the keyboard.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from torchrl_demoaug.demos.format import REQUIRED_SEGMENTS, Demonstration
from torchrl_demoaug.envs.layout import ee_position_and_width
from torchrl_demoaug.hardware.env import FrankaHardwareEnv
from torchrl_demoaug.teleop.keyboard import KeyboardDevice, terminal_keys
from torchrl_demoaug.teleop.messages import parse_message

OPEN, CLOSE = 1.0, -1.0


@dataclass
class TeleopCommand:
    action: np.ndarray  # [4], in the env's action range
    mark: bool  # mark the next segment at this step
    finish: bool


class KeyboardTeleop:
    """The teleop keyboard device (torchrl_demoaug/teleop/keyboard.py) read as env actions.

    The device moves a virtual controller by one unit per key press; here each
    unit of its displacement since the last poll is ``speed`` of the full action.
    """

    def __init__(self, fd: int, speed: float = 0.5):
        self.device = KeyboardDevice(fd, step=1.0)
        self.speed = speed  # fraction of the full action per key press

    @classmethod
    @contextmanager
    def from_terminal(cls, speed: float = 0.5):
        """Keys from stdin, unbuffered and not echoed, for the duration of the block (Ctrl-C still works)."""
        with terminal_keys() as fd:
            yield cls(fd, speed)

    def poll(self) -> TeleopCommand:
        before = self.device.position
        messages = [parse_message(raw) for raw in self.device.poll()]
        displacement = self.device.position - before
        buttons = set().union(*(m.buttons for m in messages))
        gripper = CLOSE if self.device.grip > 0.5 else OPEN
        action = np.concatenate([np.clip(displacement * self.speed, -1.0, 1.0), [gripper]])
        return TeleopCommand(action, "mark" in buttons, "finish" in buttons)


def record_demonstration(env: FrankaHardwareEnv, teleop, path: str | Path, description: str = "") -> Demonstration:
    """Run one teleoperated episode on ``env`` and save it as a demonstration file at ``path``.

    The episode ends on the teleop's finish key or when the env ends it (its
    episode length, or a safety stop); a demonstration that misses a segment
    marker its task needs is refused (``ValueError``) and nothing is written.
    """
    required = list(REQUIRED_SEGMENTS[env.task.name])
    td = env.reset()
    if env.parked:
        raise RuntimeError(f"the env parked before the demonstration started: {env.park_reason}")
    object_starts = td["achieved_goal"].reshape(-1, 3).numpy().astype(np.float64)
    goals = td["desired_goal"].reshape(-1, 3).numpy().astype(np.float64)
    waypoints = [_waypoint(td)]
    segments: dict[str, int] = {}
    while True:
        command = teleop.poll()
        if command.mark and len(segments) < len(required):
            segments[required[len(segments)]] = len(waypoints) - 1
        if command.finish:
            env.end_episode("finished by the operator")
            break
        td["action"] = torch.as_tensor(command.action, dtype=torch.float32).reshape(1, 4)
        td = env.step(td)["next"]
        waypoints.append(_waypoint(td))
        if bool(td["done"]):
            break
    demonstration = Demonstration(
        task=env.task.name,
        waypoints=np.array(waypoints),
        object_starts=object_starts,
        goals=goals,
        segments=segments,
        source={
            "kind": "hardware teleoperation",
            "control_period_s": env.config.control_period,
            "stop_reason": env.last_stop_reason,
            "description": description,
        },
    )
    demonstration.save(path)
    return demonstration


def _waypoint(td) -> list[float]:
    observation = td["observation"].reshape(-1).numpy().astype(np.float64)
    return list(ee_position_and_width(observation))
