"""Record a new demonstration by teleoperation, in the project's demo format (docs/DEMOS.md).

    python scripts/record_demo.py task=pick_and_place device=webxr       # Quest browser (or any browser)
    python scripts/record_demo.py task=stack device=spacemouse
    python scripts/record_demo.py task=push device=keyboard
    python scripts/record_demo.py task=push replay=demos/recorded/push.jsonl.teleop.jsonl   # no device

The sim runs live at its control rate, shown in the MuJoCo viewer where a
display exists and on the web page otherwise. Every raw message is logged
(JSONL) beside the demonstration, and the log replays into the same file.
At the end a short augmentation tells what share of the generated episodes
succeed with the new demo.
"""

from __future__ import annotations

import sys
from contextlib import ExitStack
from pathlib import Path

import hydra
from omegaconf import DictConfig

from torchrl_demoaug.errors import one_line_errors
from torchrl_demoaug.teleop.check import augmentation_success
from torchrl_demoaug.teleop.display import MujocoViewer, has_display
from torchrl_demoaug.teleop.keyboard import KEY_HELP, KeyboardDevice, terminal_keys
from torchrl_demoaug.teleop.log import TeleopLog, read_log, replay
from torchrl_demoaug.teleop.mapping import Mapping, Workspace
from torchrl_demoaug.teleop.recorder import DemoRecorder
from torchrl_demoaug.teleop.session import run_live
from torchrl_demoaug.teleop.spacemouse import SpaceMouseDevice
from torchrl_demoaug.teleop.tls import fingerprint
from torchrl_demoaug.teleop.webxr import WebXRServer

CONF_DIR = str(Path(__file__).resolve().parents[1] / "conf")
DEVICES = ("webxr", "spacemouse", "keyboard")
VIEWERS = ("auto", "mujoco", "web", "none")


def open_device(cfg: DictConfig, recorder: DemoRecorder, stack: ExitStack):
    if cfg.device == "keyboard":
        print(f"keyboard: {KEY_HELP}")
        return KeyboardDevice(stack.enter_context(terminal_keys()), cfg.keyboard.step)
    if cfg.device == "spacemouse":
        device = SpaceMouseDevice(cfg.spacemouse.speed)
        print("SpaceMouse: push the puck to move; left button: gripper, right: mark, both: finish")
    else:
        device = WebXRServer(recorder.hello(), cfg.host, cfg.port).start()
        announce(device, "open this in the headset's browser (or any browser)")
    stack.callback(device.close)
    return device


def open_displays(cfg: DictConfig, recorder: DemoRecorder, device, stack: ExitStack) -> list:
    viewer = ("mujoco" if has_display() else "web") if cfg.viewer == "auto" else cfg.viewer
    if viewer == "mujoco":
        display = MujocoViewer(recorder.sim)
    elif viewer == "web" and device.name != "webxr":  # the webxr device's page already shows the scene
        display = WebXRServer(recorder.hello(), cfg.host, cfg.port, accept_input=False).start()
        announce(display, "watch the sim at")
    else:
        return []
    stack.callback(display.close)
    return [display]


def announce(server: WebXRServer, what: str) -> None:
    print(f"{what}: {server.url}")
    if server.certificate is not None:
        print(f"  self-signed certificate {server.certificate}, SHA-256 fingerprint {fingerprint(server.certificate)}")


def progress(recorder: DemoRecorder) -> None:
    if recorder.ticks % 25 == 0 or recorder.finished:
        state = "recording" if recorder.recording else "waiting for the clutch"
        mark = f", next mark: {recorder.next_segment}" if recorder.next_segment else ""
        dropped = sum(recorder.stats.rejected.values())
        print(
            f"\r{state}: {len(recorder.waypoints)} waypoints{mark}, {dropped} message(s) dropped   ", end="", flush=True
        )


def record_live(cfg: DictConfig, log_path: Path) -> tuple[DemoRecorder, str]:
    workspace = Workspace(tuple(cfg.mapping.workspace.low), tuple(cfg.mapping.workspace.high))
    mapping = Mapping.for_device(cfg.device, cfg.mapping.scale, workspace)
    recorder = DemoRecorder(cfg.task, mapping, cfg.seed, cfg.device)
    log = TeleopLog(log_path, recorder)
    print(
        f"task {cfg.task}: blocks at {recorder.object_starts.round(3).tolist()}, "
        f"goals {recorder.goals.round(3).tolist()}"
    )
    if recorder.required_segments:
        print(f"mark during the recording: {', '.join(recorder.required_segments)} (docs/DEMOS.md, 'Segments')")
    with ExitStack() as stack:
        device = open_device(cfg, recorder, stack)
        displays = open_displays(cfg, recorder, device, stack)
        reason = run_live(recorder, device, log, displays, cfg.max_seconds, on_tick=progress)
    print(f"\nsession ended: {reason}; log: {log_path}")
    for server in (d for d in (device, *displays) if isinstance(d, WebXRServer)):
        stats = server.stats
        print(
            f"page connections: {stats.connections}, refused (wrong token): {stats.refused}, ignored: {stats.ignored}"
        )
    return recorder, log.header["started"]


@hydra.main(config_path=CONF_DIR, config_name="record_demo", version_base="1.3")
@one_line_errors
def main(cfg: DictConfig) -> None:
    if cfg.device not in DEVICES or cfg.viewer not in VIEWERS:
        raise ValueError(
            f"device must be one of {DEVICES} (got {cfg.device!r}), viewer one of {VIEWERS} (got {cfg.viewer!r})"
        )
    out = Path(cfg.out)
    live_log = Path(cfg.log) if cfg.log is not None else out.with_name(out.name + ".teleop.jsonl")
    # Checked before the session starts, so nobody records a demo that cannot be saved.
    existing = [p for p in (out, None if cfg.replay is not None else live_log) if p is not None and p.exists()]
    if existing and not cfg.overwrite:
        sys.exit(f"{', '.join(map(str, existing))} already exist(s): choose another out=, or overwrite=true to replace")
    if cfg.replay is not None:
        log_path = Path(cfg.replay)
        recorder = replay(log_path)
        started = read_log(log_path)[0]["started"]
        print(f"replayed {log_path}: {recorder.ticks} ticks, {recorder.stats.accepted} messages")
    else:
        log_path = live_log
        recorder, started = record_live(cfg, log_path)
    try:
        demo = recorder.demonstration({"log": str(log_path), "recorded": started})
    except ValueError as error:
        sys.exit(f"not saved: {error}. The session is in {log_path}.")
    demo.save(out)
    print(f"demonstration: {out} ({demo.n_frames} waypoints, segments {demo.segments})")
    if cfg.check.episodes > 0:
        checked = augmentation_success(demo, cfg.check.episodes, cfg.check.num_worlds, cfg.seed)
        print(f"augmentation check: {checked.successes} of {checked.attempts} generated episodes succeed "
              f"({checked.success_share:.0%})")


if __name__ == "__main__":
    main()
