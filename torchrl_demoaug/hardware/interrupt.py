"""Ctrl-C on a robot: the first press asks the env to stop and hold; the second aborts at once.

A plain KeyboardInterrupt could land in the middle of a network call to the
robot and leave a motion running; instead the first SIGINT only sets a flag
that the env checks before every command (and while it waits for a motion),
so the episode ends with the robot holding still.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager


class OperatorInterrupt:
    def __init__(self):
        self._requested = threading.Event()
        self.reason = ""

    @property
    def requested(self) -> bool:
        return self._requested.is_set()

    def request(self, reason: str) -> None:
        self.reason = reason
        self._requested.set()

    def _on_sigint(self, signum, frame) -> None:
        if self.requested:
            raise KeyboardInterrupt
        print("\nStopping: the robot holds at the next control step (Ctrl-C again to abort now).", flush=True)
        self.request("Ctrl-C")

    @contextmanager
    def installed(self):
        """Route SIGINT to this object while the block runs (main thread only)."""
        previous = signal.signal(signal.SIGINT, self._on_sigint)
        try:
            yield self
        finally:
            signal.signal(signal.SIGINT, previous)
