"""Drive the teleop page in headless Chromium over the DevTools protocol: its tests, README screenshot and benchmark.

Chromium runs with ``--headless --no-sandbox --disable-gpu
--disable-background-networking`` (WebGL then runs on SwiftShader, on the
CPU), a free remote-debugging port and a throw-away profile, plus whatever
``extra_flags`` a caller adds (the benchmark lifts the 60 Hz frame clock);
the page's mouse/keyboard fallback stands in for the headset.
"""

from __future__ import annotations

import base64
import itertools
import json
import shutil
import socket
import subprocess
import tempfile
import time
import urllib.request
from contextlib import ExitStack

from websockets.sync.client import connect

CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking")


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def chromium_binary() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if path := shutil.which(name):
            return path
    raise RuntimeError("no Chromium found: apt-get install chromium (scripts/setup.sh installs it)")


class HeadlessChromium:
    """One headless Chromium showing ``url``; a context manager that always kills it."""

    def __init__(
        self, url: str, width: int = 1280, height: int = 800, timeout: float = 30.0, extra_flags: tuple[str, ...] = ()
    ):
        self.profile = tempfile.mkdtemp(prefix="teleop-chromium-")
        port = free_port()
        self.process = subprocess.Popen(
            [
                chromium_binary(),
                *CHROMIUM_FLAGS,
                *extra_flags,
                f"--remote-debugging-port={port}",
                f"--user-data-dir={self.profile}",
                url,
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        self._ids = itertools.count(1)
        self._stack = ExitStack()
        try:
            self.socket = self._stack.enter_context(
                connect(self._page_socket(port, timeout), max_size=None, open_timeout=timeout)
            )
            self.call(
                "Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1, mobile=False
            )
        except BaseException:
            self.close()
            raise

    def _page_socket(self, port: int, timeout: float) -> str:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise RuntimeError(f"chromium exited with status {self.process.returncode}")
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=2) as response:
                    pages = [t for t in json.load(response) if t.get("type") == "page"]
                if pages:
                    return pages[0]["webSocketDebuggerUrl"]
            except OSError:
                pass
            time.sleep(0.2)
        raise RuntimeError(f"chromium's DevTools did not answer within {timeout} s")

    def call(self, method: str, **params) -> dict:
        """One DevTools command; its result (events that arrive meanwhile are skipped)."""
        message_id = next(self._ids)
        self.socket.send(json.dumps({"id": message_id, "method": method, "params": params}))
        while True:
            reply = json.loads(self.socket.recv(timeout=30))
            if reply.get("id") == message_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply["result"]

    def evaluate(self, expression: str):
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def wait_for(self, expression: str, timeout: float = 20.0):
        """Poll ``expression`` until it is truthy; its value, or TimeoutError."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if value := self.evaluate(expression):
                return value
            time.sleep(0.1)
        raise TimeoutError(f"{expression!r} still false after {timeout} s")

    def key(self, code: str, key: str, kind: str) -> None:
        """``kind``: "keyDown" or "keyUp"; ``code`` as in KeyboardEvent.code ("KeyW"), ``key`` as in .key ("w")."""
        virtual_key = 13 if key == "Enter" else 32 if key == " " else ord(key.upper())
        self.call("Input.dispatchKeyEvent", type=kind, code=code, key=key, windowsVirtualKeyCode=virtual_key)

    def press(self, code: str, key: str) -> None:
        self.key(code, key, "keyDown")
        self.key(code, key, "keyUp")

    def hold_until(self, code: str, key: str, expression: str, timeout: float = 20.0):
        """Hold a key down until ``expression`` is truthy in the page; its value, or TimeoutError.

        The page moves the hand by speed x frame time, with the frame time capped at 0.1 s, so a
        fixed hold moves it less on a loaded machine (fewer than 10 frames a second): hold for a
        distance, not for a time.
        """
        self.key(code, key, "keyDown")
        try:
            return self.wait_for(expression, timeout)
        finally:
            self.key(code, key, "keyUp")

    def screenshot(self) -> bytes:
        return base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])

    def close(self) -> None:
        self._stack.close()
        self.process.kill()
        self.process.wait(timeout=10)
        shutil.rmtree(self.profile, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()
