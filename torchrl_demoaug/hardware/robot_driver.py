"""What the hardware env needs from a robot, whichever is at the other end (a Franka, or the sim).

All positions are in the robot's base frame; the env maps them to the sim's
world frame. The end effector's orientation is locked pointing down with the
fingers along the base's y axis (the sim's pose), so motions only take a
position. Motions and gripper commands return at once; ``advance`` lets the
robot's time run for one control period.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

# End effector pointing down, fingers along base y: the Franka's O_T_EE
# rotation at its default pose, and the orientation robot.Panda locks in sim.
LOCKED_EE_ROTATION = np.diag([1.0, -1.0, -1.0])


class RobotError(RuntimeError):
    """The robot stopped or cannot be reached: a reflex, a violated limit, a lost connection."""


@dataclass(frozen=True)
class RobotState:
    base_from_ee: np.ndarray  # [4, 4]
    ee_velocity: np.ndarray  # [3] m/s, base frame
    gripper_width: float  # metres
    time: float  # seconds on the driver's clock

    @property
    def ee_position(self) -> np.ndarray:
        return self.base_from_ee[:3, 3]


class RobotDriver(Protocol):
    def read_state(self) -> RobotState:
        """The current state; raises RobotError if the robot reports an error."""
        ...

    def move_ee(self, position: np.ndarray) -> None:
        """Start moving the end effector to ``position`` (base frame), replacing any running motion."""
        ...

    def move_gripper(self, width: float) -> None:
        """Start opening or closing the gripper towards ``width`` metres (closing grasps with force)."""
        ...

    def is_moving(self) -> bool: ...

    def advance(self, period: float) -> float:
        """Return once ``period`` seconds have passed since the previous call returned; gives the seconds that did."""
        ...

    def hold(self) -> None:
        """Stop smoothly where the arm is (the gripper keeps its grip)."""
        ...

    def recover(self) -> None:
        """Clear a recoverable error (after a reflex); raises RobotError if the robot cannot resume."""
        ...

    def close(self) -> None: ...
