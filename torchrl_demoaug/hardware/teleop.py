"""Record a demonstration on the robot by teleoperation, in the project's demo format (demos/format.py).

The operator drives the end effector from the keyboard through the hardware
env, so the safety limits hold and the scene (block starts, goals) comes
from the perception. Every step's measured end-effector position and gripper
width becomes a waypoint. Keys (one press = one control step of motion;
holding a key repeats it):

    w / s   +x / -x        a / d   +y / -y        r / f   +z / -z
    space   close / open the gripper
    m       mark the task's next segment (pick_and_place: z_start, stack: switch)
    q       finish the demonstration

Any source with the same ``poll()`` (a SpaceMouse, a VR controller) can
stand in for the keyboard.
"""

from __future__ import annotations

import os
import select
import sys
import termios
import tty
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from torchrl_demoaug.demos.format import REQUIRED_SEGMENTS, Demonstration
from torchrl_demoaug.hardware.env import FrankaHardwareEnv

_DIRECTIONS = {
    "w": (1, 0, 0),
    "s": (-1, 0, 0),
    "a": (0, 1, 0),
    "d": (0, -1, 0),
    "r": (0, 0, 1),
    "f": (0, 0, -1),
}
OPEN, CLOSE = 1.0, -1.0


@dataclass
class TeleopCommand:
    action: np.ndarray  # [4], in the env's action range
    mark: bool  # mark the next segment at this step
    finish: bool


class KeyboardTeleop:
    """Reads key presses from ``fd`` (a terminal in cbreak mode, or any pipe) without blocking."""

    def __init__(self, fd: int, speed: float = 0.5):
        self.fd = fd
        self.speed = speed  # fraction of the full action per key press
        self.gripper = OPEN

    @classmethod
    @contextmanager
    def from_terminal(cls, speed: float = 0.5):
        """Keys from stdin, unbuffered and not echoed, for the duration of the block (Ctrl-C still works)."""
        fd = sys.stdin.fileno()
        saved = termios.tcgetattr(fd)
        tty.setcbreak(fd)
        try:
            yield cls(fd, speed)
        finally:
            termios.tcsetattr(fd, termios.TCSADRAIN, saved)

    def _pending_keys(self) -> str:
        keys = b""
        while select.select([self.fd], [], [], 0.0)[0]:
            chunk = os.read(self.fd, 64)
            if not chunk:
                break
            keys += chunk
        return keys.decode(errors="ignore").lower()

    def poll(self) -> TeleopCommand:
        direction = np.zeros(3)
        mark = finish = False
        for key in self._pending_keys():
            if key in _DIRECTIONS:
                direction += _DIRECTIONS[key]
            elif key == " ":
                self.gripper = CLOSE if self.gripper == OPEN else OPEN
            elif key == "m":
                mark = True
            elif key == "q":
                finish = True
        action = np.concatenate([np.clip(direction * self.speed, -1.0, 1.0), [self.gripper]])
        return TeleopCommand(action, mark, finish)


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
    return [*observation[:3], observation[6]]
