"""Run franky-sim, a libfranka-protocol simulator of one FR3, as a child process.

``franky-sim -s mujoco --hostname HOST`` (the ``-s mujoco`` is required: the
default backend crashes) serves the robot on TCP 1337 and the gripper on 1338
of HOST. It binds its UDP state socket on all interfaces, so it is only ever
run on a loopback address; any 127.x.y.z works on Linux, which lets several
servers (tests of several people on one machine) run side by side. It ignores
SIGINT when started in the background: it is stopped with SIGTERM.
"""

from __future__ import annotations

import os
import random
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from typing_extensions import Self

ROBOT_PORT, GRIPPER_PORT = 1337, 1338
_PROC_TCP = Path("/proc/net/tcp")
_TCP_LISTEN = "0A"


def franky_sim_available() -> bool:
    return shutil.which("franky-sim") is not None


def _listening(hostname: str) -> set[int]:
    """TCP ports in LISTEN state on ``hostname`` (an IPv4 address), from the kernel's table."""
    address = "".join(f"{int(part):02X}" for part in reversed(hostname.split(".")))
    ports = set()
    for line in _PROC_TCP.read_text().splitlines()[1:]:
        local, state = line.split()[1], line.split()[3]
        host, port = local.split(":")
        if state == _TCP_LISTEN and host in (address, "00000000"):
            ports.add(int(port, 16))
    return ports


def free_loopback_address(rng: random.Random | None = None) -> str:
    """A 127.x.y.z address whose robot and gripper ports nobody listens on."""
    rng = rng or random.Random()
    for _ in range(100):
        hostname = f"127.{rng.randint(1, 254)}.{rng.randint(0, 255)}.{rng.randint(1, 254)}"
        if not {ROBOT_PORT, GRIPPER_PORT} & _listening(hostname):
            return hostname
    raise RuntimeError("no loopback address with free franky-sim ports")


class FrankySimServer:
    """``with FrankySimServer() as server: FrankyDriver(server.hostname)``; stopped (SIGTERM) on exit."""

    def __init__(self, hostname: str | None = None, startup_timeout: float = 30.0):
        if not franky_sim_available():
            raise FileNotFoundError("franky-sim is not installed (pip install franky-sim)")
        self.hostname = hostname or free_loopback_address()
        self.startup_timeout = startup_timeout
        self.process: subprocess.Popen | None = None
        self._log_path: Path | None = None

    @property
    def log_text(self) -> str:
        return self._log_path.read_text(errors="replace") if self._log_path is not None else ""

    def start(self) -> Self:
        descriptor, name = tempfile.mkstemp(prefix="franky-sim-", suffix=".log")
        self._log_path = Path(name)
        with os.fdopen(descriptor, "wb") as log:  # the child keeps its own copy of the descriptor
            self.process = subprocess.Popen(
                ["franky-sim", "-s", "mujoco", "--hostname", self.hostname],
                stdout=log,
                stderr=subprocess.STDOUT,
                env={**os.environ, "PYTHONUNBUFFERED": "1"},
                start_new_session=True,  # a Ctrl-C in the terminal is for us, not for the server
            )
        deadline = time.monotonic() + self.startup_timeout
        while not {ROBOT_PORT, GRIPPER_PORT} <= _listening(self.hostname):
            if self.process.poll() is not None or time.monotonic() > deadline:
                log = self.log_text
                self.stop()
                raise RuntimeError(f"franky-sim did not start on {self.hostname}:\n{log[-2000:]}")
            time.sleep(0.05)
        return self

    def stop(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.process = None
        if self._log_path is not None:
            self._log_path.unlink(missing_ok=True)
            self._log_path = None

    def __enter__(self) -> Self:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()
