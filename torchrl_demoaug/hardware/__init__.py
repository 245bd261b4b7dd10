"""The real robot: the Franka hardware env, its drivers and cameras, safety, recording, and digital twins.

``FrankaHardwareEnv`` has the sim task's specs, so the sim's Collector,
policies and checkpoints run on it unchanged. Its robot is a ``RobotDriver``
(``FrankyDriver`` for a Franka or franky-sim, ``MujocoDriver`` for the
project's sim) and its camera a ``CameraSource`` (``RealSenseCamera``, or
``SimulatedCamera`` rendering a ``TagScene``). See docs/HARDWARE.md.
"""

from torchrl_demoaug.hardware.camera import CameraSource, Frame
from torchrl_demoaug.hardware.env import FrankaHardwareEnv, HardwareEnvConfig
from torchrl_demoaug.hardware.goals import FixedGoals, GoalTag
from torchrl_demoaug.hardware.interrupt import OperatorInterrupt
from torchrl_demoaug.hardware.operator import ConsoleOperator, Operator, TwinOperator
from torchrl_demoaug.hardware.policy_loading import load_policy
from torchrl_demoaug.hardware.recording import EpisodeRecorder, load_episode
from torchrl_demoaug.hardware.robot_driver import RobotDriver, RobotError, RobotState
from torchrl_demoaug.hardware.safety import SafetyLimits

__all__ = [
    "CameraSource",
    "ConsoleOperator",
    "EpisodeRecorder",
    "FixedGoals",
    "Frame",
    "FrankaHardwareEnv",
    "GoalTag",
    "HardwareEnvConfig",
    "Operator",
    "OperatorInterrupt",
    "RobotDriver",
    "RobotError",
    "RobotState",
    "SafetyLimits",
    "TwinOperator",
    "load_episode",
    "load_policy",
]
