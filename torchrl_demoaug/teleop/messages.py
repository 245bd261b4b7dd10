"""The one teleoperation stream: a message per device sample, as JSON text, parsed strictly.

Every device (the WebXR page, the SpaceMouse, the keyboard) produces the same
message, so the recorder, the log and the replay never care where it came from::

    {"t": 12.345, "pos": [x, y, z], "quat": [x, y, z, w], "grip": 0.0, "buttons": ["clutch"]}

- ``t``: the device's clock, seconds (logged; the recorder runs on the sim clock);
- ``pos``: the controller position in the DEVICE's frame, metres (mapping.py
  turns it into the sim world frame);
- ``quat``: the controller orientation, unit quaternion (x, y, z, w) as WebXR
  gives it; logged, unused by the recorder (the tasks keep the hand pointing down);
- ``grip``: gripper command, 0 = open, 1 = closed;
- ``buttons``: the buttons held at this sample, a subset of BUTTONS.

Anything else (not JSON, a missing or extra field, a wrong type, a non-finite
number, more than MAX_MESSAGE_BYTES) is rejected with a ``MessageError`` that
says why; ``MessageStats`` counts what was accepted and rejected, by reason.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from dataclasses import dataclass, field

# A message is ~150 bytes; the cap leaves room for longer floats but keeps a hostile peer from feeding megabytes.
MAX_MESSAGE_BYTES = 2048
# clutch: held while the robot follows the controller; mark: the task's next segment; finish: end the recording.
BUTTONS = ("clutch", "mark", "finish")
FIELDS = ("t", "pos", "quat", "grip", "buttons")
IDENTITY_QUAT = (0.0, 0.0, 0.0, 1.0)


class MessageError(ValueError):
    """A teleop message that was dropped; ``reason`` is a short key for the counters."""

    def __init__(self, reason: str, detail: str):
        self.reason = reason
        super().__init__(f"{reason}: {detail}")


@dataclass(frozen=True)
class TeleopMessage:
    t: float
    pos: tuple[float, float, float]
    quat: tuple[float, float, float, float] = IDENTITY_QUAT
    grip: float = 0.0
    buttons: frozenset[str] = frozenset()

    def to_json(self) -> str:
        return json.dumps(
            {
                "t": self.t,
                "pos": list(self.pos),
                "quat": list(self.quat),
                "grip": self.grip,
                "buttons": sorted(self.buttons),
            },
            allow_nan=False,
        )


def _reject_constant(name: str):
    raise MessageError("non_finite", f"{name} is not a number")


def _numbers(value, name: str, length: int) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != length:
        raise MessageError("bad_field", f"{name} must be a list of {length} numbers, got {str(value)[:40]}")
    return tuple(_number(v, name) for v in value)


def _number(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise MessageError("bad_field", f"{name} must be a number, got {str(value)[:40]}")
    if not math.isfinite(value):
        raise MessageError("non_finite", f"{name} is not finite")
    return float(value)


def parse_message(raw: str | bytes) -> TeleopMessage:
    """The message in ``raw`` (one WebSocket text frame, one log entry), or ``MessageError``."""
    if isinstance(raw, bytes):  # the page sends text frames; a binary frame is somebody else's
        raise MessageError("binary", f"binary frame of {len(raw)} bytes")
    if len(raw) > MAX_MESSAGE_BYTES:  # len(str) <= its UTF-8 size, so this check never lets a big one through
        raise MessageError("oversized", f"{len(raw)} characters, the limit is {MAX_MESSAGE_BYTES} bytes")
    if len(raw.encode("utf-8", errors="surrogatepass")) > MAX_MESSAGE_BYTES:
        raise MessageError("oversized", f"more than {MAX_MESSAGE_BYTES} bytes")
    try:
        data = json.loads(raw, parse_constant=_reject_constant)
    except MessageError:
        raise
    except ValueError as error:
        raise MessageError("not_json", str(error)) from None
    if not isinstance(data, dict):
        raise MessageError("bad_field", "a message must be a JSON object")
    if set(data) != set(FIELDS):
        missing, extra = sorted(set(FIELDS) - set(data)), sorted(set(data) - set(FIELDS))
        raise MessageError("bad_field", f"fields missing {missing}, unexpected {extra}")
    quat = _numbers(data["quat"], "quat", 4)
    if abs(math.sqrt(sum(q * q for q in quat)) - 1.0) > 1e-3:
        raise MessageError("bad_field", "quat is not a unit quaternion")
    grip = _number(data["grip"], "grip")
    if not 0.0 <= grip <= 1.0:
        raise MessageError("bad_field", f"grip must be in [0, 1], got {grip}")
    buttons = data["buttons"]
    if not isinstance(buttons, list) or not all(isinstance(b, str) and b in BUTTONS for b in buttons):
        raise MessageError("bad_field", f"buttons must be a list of names from {BUTTONS}, got {str(buttons)[:60]}")
    return TeleopMessage(_number(data["t"], "t"), _numbers(data["pos"], "pos", 3), quat, grip, frozenset(buttons))


@dataclass
class MessageStats:
    """Messages accepted and dropped (by reason) in one session; the page and the terminal show them."""

    accepted: int = 0
    rejected: Counter = field(default_factory=Counter)
    last_error: str = ""

    def parse(self, raw: str | bytes) -> TeleopMessage | None:
        """The parsed message, or None (counted) when it was dropped."""
        try:
            message = parse_message(raw)
        except MessageError as error:
            self.rejected[error.reason] += 1
            self.last_error = str(error)
            return None
        self.accepted += 1
        return message

    def as_dict(self) -> dict:
        return {"accepted": self.accepted, "rejected": dict(self.rejected), "last_error": self.last_error}
