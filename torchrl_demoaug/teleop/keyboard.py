"""The terminal keyboard as a teleop device: the always-available fallback.

Keys move a virtual controller in the sim frame (one press = ``step`` metres;
a held key repeats at the terminal's rate) and the device sends it as an
ordinary teleop message, with the clutch held: there is no hand to re-centre.

    w / s   +x / -x (away from / towards the robot base)
    a / d   +y / -y (left / right, seen from the base)
    r / f   +z / -z
    space   close / open the gripper
    m       mark the task's next segment (pick_and_place: z_start, stack: switch)
    q       finish the recording
"""

from __future__ import annotations

import os
import select
import sys
import termios
import time
import tty
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import numpy as np

from torchrl_demoaug.teleop.messages import TeleopMessage

KEY_DIRECTIONS = {
    "w": (1, 0, 0),
    "s": (-1, 0, 0),
    "a": (0, 1, 0),
    "d": (0, -1, 0),
    "r": (0, 0, 1),
    "f": (0, 0, -1),
}
KEY_HELP = "w/s: x, a/d: y, r/f: z, space: gripper, m: mark segment, q: finish"


def read_pending_keys(fd: int) -> str:
    """Every key waiting on ``fd``, without blocking (lower case; undecodable bytes dropped)."""
    keys = b""
    while select.select([fd], [], [], 0.0)[0]:
        chunk = os.read(fd, 64)
        if not chunk:
            break
        keys += chunk
    return keys.decode(errors="ignore").lower()


@contextmanager
def terminal_keys() -> Iterator[int]:
    """stdin unbuffered and not echoed for the duration of the block (Ctrl-C still works); yields its fd."""
    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd)
    tty.setcbreak(fd)
    try:
        yield fd
    finally:
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)


class KeyboardDevice:
    """Key presses on ``fd`` (a terminal in cbreak mode, or any pipe) -> teleop messages."""

    name = "keyboard"

    def __init__(self, fd: int, step: float = 0.01, clock: Callable[[], float] = time.monotonic):
        self.fd = fd
        self.step = step
        self.clock = clock
        self.position = np.zeros(3)
        self.grip = 0.0

    def keys_to_messages(self, keys: str) -> list[TeleopMessage]:
        """Apply ``keys`` to the virtual controller: no message when none is a teleop key, two when
        ``m`` or ``q`` was pressed (button down, then up, so that every press is a new press)."""
        buttons = {"clutch"}
        used = False
        for key in keys:
            if key in KEY_DIRECTIONS:
                self.position = self.position + self.step * np.array(KEY_DIRECTIONS[key], dtype=np.float64)
            elif key == " ":
                self.grip = 1.0 - self.grip
            elif key == "m":
                buttons.add("mark")
            elif key == "q":
                buttons.add("finish")
            else:
                continue
            used = True
        if not used:
            return []
        now, position = self.clock(), tuple(self.position.tolist())
        held = TeleopMessage(now, position, grip=self.grip, buttons=frozenset(buttons))
        if buttons == {"clutch"}:
            return [held]
        return [held, TeleopMessage(now, position, grip=self.grip, buttons=frozenset({"clutch"}))]

    def poll(self) -> list[str]:
        return [message.to_json() for message in self.keys_to_messages(read_pending_keys(self.fd))]

    def publish(self, scene: dict) -> None:
        """The terminal shows no scene (the MuJoCo viewer or the web page does)."""

    def close(self) -> None:
        """The terminal is restored by ``terminal_keys``."""
