"""Record a demonstration by teleoperation: one message stream from interchangeable devices
(WebXR page, SpaceMouse, keyboard), mapped to the sim, recorded and replayable (docs/DEMOS.md)."""

from torchrl_demoaug.teleop.log import TeleopLog, read_log, replay
from torchrl_demoaug.teleop.mapping import CALIBRATIONS, Clutch, Mapping, Workspace, calibrate, clutch_step
from torchrl_demoaug.teleop.messages import MAX_MESSAGE_BYTES, MessageError, MessageStats, TeleopMessage, parse_message
from torchrl_demoaug.teleop.recorder import DemoRecorder

__all__ = [
    "CALIBRATIONS",
    "MAX_MESSAGE_BYTES",
    "Clutch",
    "DemoRecorder",
    "Mapping",
    "MessageError",
    "MessageStats",
    "TeleopLog",
    "TeleopMessage",
    "Workspace",
    "calibrate",
    "clutch_step",
    "parse_message",
    "read_log",
    "replay",
]
