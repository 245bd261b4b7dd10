"""A 3Dconnexion SpaceMouse as a teleop device, through ``pyspacemouse`` (hidapi).

The puck is a rate device: its deflection (-1..1 per axis) moves a virtual
controller at up to ``speed`` m/s, sent as an ordinary teleop message with
the clutch held while the puck is deflected. Rotations are ignored (the
tasks keep the hand pointing down). Left button: close / open the gripper;
right button: mark the next segment; both together: finish.
"""

from __future__ import annotations

import numpy as np

from torchrl_demoaug.teleop.messages import TeleopMessage

# Deflections below this are the puck's rest noise, not a push.
DEADBAND = 0.05
INSTALL_HINT = (
    "the SpaceMouse device needs the 'teleop' extra: pip install 'torchrl-demoaug[teleop]' "
    "(pyspacemouse), and the hidapi library (Debian: apt-get install libhidapi-hidraw0)"
)


class SpaceMouseReader:
    """SpaceMouse states (``t``, ``x``, ``y``, ``z``, ``buttons``) -> teleop messages; no hardware needed."""

    def __init__(self, speed: float = 0.25):
        self.speed = speed
        self.position = np.zeros(3)
        self.grip = 0.0
        self.last_t: float | None = None
        self.last_buttons = (0, 0)

    def message(self, state) -> TeleopMessage:
        deflection = np.array([state.x, state.y, state.z], dtype=np.float64)
        deflection[np.abs(deflection) < DEADBAND] = 0.0
        dt = 0.0 if self.last_t is None else max(0.0, state.t - self.last_t)
        self.last_t = state.t
        self.position = self.position + self.speed * dt * deflection
        buttons = (tuple(state.buttons) + (0, 0))[:2]
        left, right = buttons
        pressed_left = left and not self.last_buttons[0]
        self.last_buttons = buttons
        held = set()
        if left and right:
            held.add("finish")
        elif pressed_left:
            self.grip = 1.0 - self.grip
        elif right:
            held.add("mark")
        if deflection.any():
            held.add("clutch")
        return TeleopMessage(float(state.t), tuple(self.position.tolist()), grip=self.grip, buttons=frozenset(held))


class SpaceMouseDevice:
    """The first connected SpaceMouse, read without blocking at every tick."""

    name = "spacemouse"

    def __init__(self, speed: float = 0.25):
        try:
            import pyspacemouse
        except ImportError as error:  # pyspacemouse, or easyhid's libhidapi, is missing
            raise RuntimeError(f"{INSTALL_HINT} ({error})") from None
        self.device = pyspacemouse.open()
        if not self.device:
            raise RuntimeError("no SpaceMouse found: is it plugged in, and may this user read /dev/hidraw*?")
        self.reader = SpaceMouseReader(speed)

    def poll(self) -> list[str]:
        return [self.reader.message(self.device.read()).to_json()]

    def publish(self, scene: dict) -> None:
        """The SpaceMouse has no screen."""

    def close(self) -> None:
        self.device.close()
