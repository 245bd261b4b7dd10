"""The WebXR page in headless Chromium (its mouse/keyboard fallback), against the real server and recorder."""

import io
import json
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect

from torchrl_demoaug.demos import format as demo_format
from torchrl_demoaug.teleop import MAX_MESSAGE_BYTES, DemoRecorder, Mapping, TeleopLog, TeleopMessage
from torchrl_demoaug.teleop.headless import HeadlessChromium
from torchrl_demoaug.teleop.session import run_live
from torchrl_demoaug.teleop.tls import needs_tls
from torchrl_demoaug.teleop.webxr import MAX_FRAME_BYTES, WebXRServer

REPO = Path(__file__).resolve().parents[1]
TABLE_RGB = np.array([0.55, 0.5, 0.45])
PANEL_WIDTH = 400  # pixels of the page's left edge that the panel (white text) may cover


@pytest.fixture
def live_session(tmp_path):
    recorder = DemoRecorder("pick_and_place", Mapping.for_device("webxr"), seed=0, device="webxr")
    server = WebXRServer(recorder.hello(), host="127.0.0.1", port=0).start()
    log = TeleopLog(tmp_path / "log.jsonl", recorder)
    session = threading.Thread(target=run_live, args=(recorder, server, log), kwargs={"max_seconds": 50}, daemon=True)
    session.start()
    try:
        yield recorder, server, session
    finally:
        if session.is_alive():  # end the session the way a user does: the finish button
            with connect(f"ws://127.0.0.1:{server.port}/ws?token={server.token}", open_timeout=10) as socket:
                socket.send(TeleopMessage(0.0, (0.0, 0.0, 0.0), buttons=frozenset({"finish"})).to_json())
            session.join(timeout=10)
        server.close()


def test_the_page_connects_draws_the_streamed_scene_and_drives_the_recorder(live_session):
    recorder, server, session = live_session
    with HeadlessChromium(server.url) as page:
        page.wait_for("window.teleopStatus && teleopStatus.connected && teleopStatus.scenesReceived > 5")
        status = page.evaluate("({webgl: teleopStatus.webgl, error: teleopStatus.error})")
        assert status == {"webgl": True, "error": ""}, "WebGL must work in headless Chromium (SwiftShader)"
        page.wait_for("teleopStatus.framesDrawn > 5")
        drawn = page.evaluate("({geoms: teleopStatus.geomsDrawn, error: teleopStatus.error})")
        assert drawn == {"geoms": len(recorder.hello()["geoms"]), "error": ""}  # every geom of the model, no JS error
        assert recorder.stats.accepted > 0 and not recorder.recording  # poses arrive; clutch released: not yet

        start = np.array(recorder.scene()["ee"])
        page.press("KeyC", "c")  # clutch on
        # The page's hand is the sim's, streamed back: hold each key until it has gone far enough there.
        # Each axis is checked after its own key: on a loaded machine the streamed scene lags the
        # key, the hand rises past the bar, and near the top of its reach it gives back some x.
        page.hold_until("KeyW", "w", f"teleopStatus.scene.ee[0] > {start[0] + 0.09}")  # forward: +x in the sim
        forward = np.array(recorder.scene()["ee"]) - start
        assert forward[0] > 0.08 and abs(forward[1]) < 0.02 and abs(forward[2]) < 0.02, forward
        page.hold_until("KeyR", "r", f"teleopStatus.scene.ee[2] > {start[2] + 0.04}")  # up: +z
        page.press("Space", " ")  # close the gripper
        page.wait_for("teleopStatus.scene && teleopStatus.scene.width < 0.03")
        moved = np.array(recorder.scene()["ee"]) - start
        assert moved[2] - forward[2] > 0.03 and abs(moved[1]) < 0.02, moved
        # The page draws what the server streams back: the end effector it shows is the sim's.
        shown = np.array(page.evaluate("teleopStatus.scene.ee"))
        assert np.linalg.norm(shown - start) > 0.08

        # Table pixels: the table's colour times a shading factor (0.4 ambient + 0.6 diffuse), the same on R, G, B.
        screenshot = iio.imread(io.BytesIO(page.screenshot()))[..., :3] / 255.0
        shading = screenshot / TABLE_RGB
        table_pixels = (np.ptp(shading, axis=-1) < 0.05) & (shading.mean(-1) > 0.4)
        assert table_pixels.mean() > 0.05, "no table in the screenshot"
        # The Panda's white links (rgba 0.95): equal on R, G, B and, where the light falls on them, brighter than
        # anything else in the scene.
        scene_part = screenshot[:, PANEL_WIDTH:]
        robot_pixels = (np.ptp(scene_part, axis=-1) < 0.02) & (scene_part.mean(-1) > 0.85)
        assert robot_pixels.mean() > 0.005, "no lit robot link in the screenshot"
        assert page.evaluate("teleopStatus.error") == ""

        page.press("KeyM", "m")
        page.press("Enter", "Enter")  # finish
        session.join(timeout=10)
    assert recorder.finished and recorder.segments.get("z_start", -1) > 0
    demo = recorder.demonstration()
    assert demo.waypoints[-1, 0] - demo.waypoints[0, 0] > 0.08
    assert sum(recorder.stats.rejected.values()) == 0


def test_a_wrong_or_missing_token_is_refused(live_session):
    _, server, _ = live_session
    base = f"http://127.0.0.1:{server.port}"
    for query in ("", "?token=wrong"):
        with pytest.raises(urllib.error.HTTPError) as refused:
            urllib.request.urlopen(base + "/" + query, timeout=10)
        assert refused.value.code == 403
        refused.value.close()
        with pytest.raises(InvalidStatus) as refused_socket:
            connect(f"ws://127.0.0.1:{server.port}/ws{query}", open_timeout=10)
        assert refused_socket.value.response.status_code == 403
    assert server.stats.refused == 4
    with urllib.request.urlopen(server.url, timeout=10) as page:
        assert b"Record a demonstration" in page.read()
    with connect(f"ws://127.0.0.1:{server.port}/ws?token={server.token}", open_timeout=10) as socket:
        assert json.loads(socket.recv(timeout=10))["type"] == "hello"


def test_a_lan_address_is_served_over_https_with_a_cached_self_signed_certificate(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert not needs_tls("127.0.0.1") and needs_tls("0.0.0.0") and needs_tls("192.168.1.20")
    server = WebXRServer({"type": "hello"}, host="0.0.0.0", port=0)
    assert server.url.startswith("https://") and server.certificate.is_file()
    key = server.certificate.with_name(server.certificate.name.replace("cert", "key"))
    assert key.stat().st_mode & 0o077 == 0  # the key is the user's alone
    first = server.certificate.read_bytes()
    assert WebXRServer({"type": "hello"}, host="0.0.0.0", port=0).certificate.read_bytes() == first  # generated once


def test_malformed_and_oversized_messages_over_the_socket_are_dropped_and_counted(live_session):
    recorder, server, session = live_session
    address = f"ws://127.0.0.1:{server.port}/ws?token={server.token}"
    good = TeleopMessage(0.0, (0.0, 1.0, -0.3)).to_json()
    with connect(address, open_timeout=10) as socket:
        socket.recv(timeout=10)  # hello
        for junk in ("{broken", b"\x00\xff", '{"t": 1}', json.dumps({"pad": "x" * (MAX_MESSAGE_BYTES + 10)}), good):
            socket.send(junk)
        deadline = time.monotonic() + 10
        while recorder.stats.accepted < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        with pytest.raises(ConnectionClosed):  # a frame above the WebSocket limit closes this connection ...
            socket.send("x" * (MAX_FRAME_BYTES + 1))
            while True:
                socket.recv(timeout=10)
    assert recorder.stats.rejected == {"not_json": 1, "binary": 1, "bad_field": 1, "oversized": 1}
    assert recorder.stats.accepted == 1 and session.is_alive()
    with connect(address, open_timeout=10) as socket:  # ... and the next one is served as before
        assert json.loads(socket.recv(timeout=10))["type"] == "hello"
        socket.send(good)
        assert json.loads(socket.recv(timeout=10))["type"] == "scene"


def test_a_view_only_server_streams_scenes_and_ignores_input():
    server = WebXRServer({"type": "hello"}, port=0, accept_input=False).start()
    try:
        with connect(f"ws://127.0.0.1:{server.port}/ws?token={server.token}", open_timeout=10) as socket:
            assert json.loads(socket.recv(timeout=10)) == {"type": "hello", "accept_input": False}
            socket.send(TeleopMessage(0.0, (0.0, 0.0, 0.0)).to_json())
            server.publish({"type": "scene", "tick": 1})
            assert json.loads(socket.recv(timeout=10)) == {"type": "scene", "tick": 1}
        # The scene can reach the client before the server's reader has taken the input: wait for it.
        deadline = time.monotonic() + 10
        while server.stats.ignored == 0 and time.monotonic() < deadline:
            time.sleep(0.01)
        assert server.poll() == [] and server.stats.ignored == 1
    finally:
        server.close()


def test_record_demo_script_records_from_the_page_and_checks_the_demo(tmp_path):
    out = tmp_path / "push.jsonl"
    overrides = [
        "task=push",
        "device=webxr",
        "port=0",
        "viewer=none",
        f"out={out}",
        "max_seconds=45",
        "check.episodes=4",
        "check.num_worlds=4",
        f"hydra.run.dir={tmp_path / 'hydra'}",
    ]
    script = subprocess.Popen(
        [sys.executable, "-u", str(REPO / "scripts" / "record_demo.py"), *overrides],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        cwd=tmp_path,
    )
    try:
        lines = []
        while not (url := next((line.split(": ", 1)[1].strip() for line in lines if "?token=" in line), None)):
            line = script.stdout.readline()
            assert line, "".join(lines)
            lines.append(line)
        with HeadlessChromium(url) as page:
            page.wait_for("window.teleopStatus && teleopStatus.connected && teleopStatus.scenesReceived > 3")
            page.press("KeyC", "c")
            start_y = page.evaluate("teleopStatus.scene.ee[1]")
            page.hold_until("KeyA", "a", f"teleopStatus.scene.ee[1] > {start_y + 0.06}")  # left: +y
            page.wait_for("teleopStatus.scene.waypoints > 10")
            page.press("Enter", "Enter")
            output = "".join(lines) + script.communicate(timeout=120)[0]
    finally:
        script.kill()
    assert script.returncode == 0, output[-3000:]
    assert "augmentation check:" in output and "page connections: 1, refused (wrong token): 0" in output
    demo = demo_format.load(out, task="push")
    assert demo.waypoints[-1, 1] - demo.waypoints[0, 1] > 0.05 and demo.source["device"] == "webxr"
    assert (tmp_path / "push.jsonl.teleop.jsonl").is_file()
