"""Regenerate docs/figures/teleop_page.png: the teleop page in headless Chromium, mid-recording.

    python scripts/screenshot_teleop_page.py [output.png]

A pick-and-place session on 127.0.0.1 driven through the page's keyboard
fallback (clutch, forward, down), the way the tests drive it.
"""

from __future__ import annotations

import sys
import tempfile
import threading
import time
from pathlib import Path

from torchrl_demoaug.teleop import DemoRecorder, Mapping, TeleopLog
from torchrl_demoaug.teleop.headless import HeadlessChromium
from torchrl_demoaug.teleop.session import run_live
from torchrl_demoaug.teleop.webxr import WebXRServer

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "docs" / "figures" / "teleop_page.png"


def hold(page: HeadlessChromium, code: str, key: str, seconds: float) -> None:
    page.key(code, key, "keyDown")
    time.sleep(seconds)
    page.key(code, key, "keyUp")


def main(out: Path) -> None:
    recorder = DemoRecorder("pick_and_place", Mapping.for_device("webxr"), seed=0, device="webxr")
    server = WebXRServer(recorder.hello(), port=0).start()
    with tempfile.TemporaryDirectory() as scratch:
        log = TeleopLog(Path(scratch) / "log.jsonl", recorder)
        session = threading.Thread(target=run_live, args=(recorder, server, log), kwargs={"max_seconds": 60})
        session.start()
        try:
            with HeadlessChromium(server.url, width=1280, height=720) as page:
                page.wait_for("window.teleopStatus && teleopStatus.connected && teleopStatus.scenesReceived > 5")
                page.press("KeyC", "c")
                hold(page, "KeyW", "w", 0.35)
                hold(page, "KeyD", "d", 0.2)
                hold(page, "KeyF", "f", 0.5)
                time.sleep(1.0)  # let the arm arrive
                out.parent.mkdir(parents=True, exist_ok=True)
                out.write_bytes(page.screenshot())
                page.press("Enter", "Enter")
                session.join(timeout=10)
        finally:
            server.close()
    print(f"screenshot: {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_OUT)
