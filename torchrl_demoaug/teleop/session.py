"""The live loop: poll the device, log, tick the recorder at the sim rate, show the scene."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Protocol

from torchrl_demoaug.teleop.log import TeleopLog
from torchrl_demoaug.teleop.recorder import DemoRecorder


class Device(Protocol):
    name: str

    def poll(self) -> list[str | bytes]:
        """The raw messages that arrived since the last poll, oldest first."""

    def publish(self, scene: dict) -> None:
        """Show the scene (the web page draws it; other devices ignore it)."""

    def close(self) -> None: ...


class Display(Protocol):
    def publish(self, scene: dict) -> None: ...

    @property
    def closed(self) -> bool:
        """The user closed the window: the session ends."""


def run_live(
    recorder: DemoRecorder,
    device: Device,
    log: TeleopLog,
    displays: Sequence[Display] = (),
    max_seconds: float = 600.0,
    clock: Callable[[], float] = time.monotonic,
    sleep: Callable[[float], None] = time.sleep,
    on_tick: Callable[[DemoRecorder], None] | None = None,
) -> str:
    """Run until the finish button, a closed display, ``max_seconds``, Ctrl-C or a device error; returns why it ended.

    The loop keeps the sim's pace (one tick per control period of wall time);
    when a tick runs late the next ones start at once until it has caught up.
    The log always gets its end line, so it replays whatever ended the session.
    """
    period = recorder.control_period
    start = clock()
    deadline = start + period
    reason = "time limit reached"
    try:
        while clock() - start < max_seconds:
            raws = device.poll()
            for raw in raws:
                log.message(recorder.ticks, clock() - start, raw)
            recorder.tick(raws)
            scene = recorder.scene()
            for display in (device, *displays):
                display.publish(scene)
            if on_tick is not None:
                on_tick(recorder)
            if recorder.finished:
                reason = "finished by the user"
                break
            if any(display.closed for display in displays):
                reason = "the viewer was closed"
                break
            sleep(max(0.0, deadline - clock()))
            deadline += period
    except KeyboardInterrupt:
        reason = "interrupted (Ctrl-C)"
    except OSError as error:  # the device went away (unplugged, its file closed): keep what was recorded
        reason = f"device error: {error}"
    finally:
        log.end(recorder.ticks, reason)
    return reason
