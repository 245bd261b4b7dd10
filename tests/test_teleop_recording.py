"""The recorder, its log and its replay, and scripts/record_demo.py run from a log."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from torchrl_demoaug.demos import format as demo_format
from torchrl_demoaug.demos.format import DemoFormatError
from torchrl_demoaug.teleop import DemoRecorder, Mapping, TeleopLog, TeleopMessage, replay
from torchrl_demoaug.teleop.check import augmentation_success
from torchrl_demoaug.teleop.keyboard import KeyboardDevice
from torchrl_demoaug.teleop.session import run_live

REPO = Path(__file__).resolve().parents[1]


class ScriptedDevice:
    """Key strings, one per tick, through the real keyboard device, plus raw junk where asked."""

    name = "keyboard"

    def __init__(self, ticks: list[str | list]):
        self.ticks = iter(ticks)
        self.keyboard = KeyboardDevice(-1, step=0.01, clock=lambda: 0.0)

    def poll(self):
        entry = next(self.ticks, "")
        if isinstance(entry, list):  # raw messages, sent as they are
            return entry
        return [m.to_json() for m in self.keyboard.keys_to_messages(entry)]

    def publish(self, scene):
        pass

    def close(self):
        pass


# Pick-and-place by keys: wait, down 15 cm, junk, close, mark z_start, up, a big message, finish.
SCRIPT = [
    "",
    "",
    *["ff"] * 8,
    ["{broken", b"\x00"],
    *[""] * 5,
    " ",
    *[""] * 8,
    "m",
    *["rr"] * 4,
    ['{"t": 0, "pad": "' + "x" * 5000 + '"}'],
    *[""] * 3,
    "q",
]


def record(tmp_path, name="session"):
    recorder = DemoRecorder("pick_and_place", Mapping.for_device("keyboard"), seed=3, device="keyboard")
    log = TeleopLog(tmp_path / f"{name}.teleop.jsonl", recorder)
    reason = run_live(recorder, ScriptedDevice(SCRIPT), log, sleep=lambda s: None)
    return recorder, log, reason


def test_a_keyboard_session_records_the_path_the_keys_drove(tmp_path):
    recorder, _, reason = record(tmp_path)
    assert reason == "finished by the user" and recorder.finished
    demo = recorder.demonstration()
    z = demo.waypoints[:, 2]
    assert z[0] - z.min() > 0.1  # went down ~15 cm
    assert demo.waypoints[-1, 3] < 0.07 < demo.waypoints[0, 3]  # the gripper closed
    assert 0 < demo.segments["z_start"] < demo.n_frames
    assert z[-1] > z[demo.segments["z_start"]] + 0.03  # and went up after the mark
    assert demo.n_frames == recorder.ticks - 2  # recording started at the first key (third tick), one per tick
    again = DemoRecorder("pick_and_place", Mapping.for_device("keyboard"), seed=3)  # the seed fixes the scene
    assert np.array_equal(demo.object_starts, again.object_starts) and np.array_equal(demo.goals, again.goals)
    assert recorder.stats.rejected == {"not_json": 1, "binary": 1, "oversized": 1}
    assert recorder.stats.accepted > 10


def test_a_replayed_log_produces_the_same_demo_file_twice(tmp_path):
    recorder, log, _ = record(tmp_path)
    recorder.demonstration({"recorded": log.header["started"]}).save(tmp_path / "live.jsonl")
    for name in ("first", "second"):
        replayed = replay(log.path)
        replayed.demonstration({"recorded": log.header["started"]}).save(tmp_path / f"{name}.jsonl")
        assert replayed.stats.as_dict() == recorder.stats.as_dict()
    live = (tmp_path / "live.jsonl").read_bytes()
    assert (tmp_path / "first.jsonl").read_bytes() == (tmp_path / "second.jsonl").read_bytes() == live
    assert demo_format.load(tmp_path / "first.jsonl", task="pick_and_place").segments == recorder.segments


def test_a_demonstration_missing_its_segment_mark_is_refused_with_what_to_do(tmp_path):
    recorder = DemoRecorder("stack", Mapping.for_device("keyboard"), seed=0, device="keyboard")
    run_live(
        recorder, ScriptedDevice(["ff", "ff", "q"]), TeleopLog(tmp_path / "log.jsonl", recorder), sleep=lambda s: None
    )
    with pytest.raises(ValueError, match="needs the segment marker 'switch': press mark"):
        recorder.demonstration()
    empty = DemoRecorder("push", Mapping.for_device("keyboard"), seed=0)
    with pytest.raises(ValueError, match="hold the clutch and move"):
        empty.demonstration()
    with pytest.raises(ValueError, match="recorded for push, pick_and_place, stack; got task 'reach'"):
        DemoRecorder("reach", Mapping.for_device("keyboard"))


def test_a_broken_log_is_reported_with_its_line(tmp_path):
    path = tmp_path / "log.jsonl"
    path.write_text('{"format": "something else"}\n')
    with pytest.raises(DemoFormatError, match="line 1: not a teleop log"):
        replay(path)
    recorder = DemoRecorder("push", Mapping.for_device("keyboard"), seed=0)
    TeleopLog(path, recorder).file.close()
    with path.open("a") as f:
        f.write('{"tick": -1, "raw": "{}"}\n')
    with pytest.raises(DemoFormatError, match="line 2: a message line needs a non-negative integer 'tick'"):
        replay(path)


def test_record_demo_script_replays_a_log_saves_the_demo_and_runs_the_augmentation_check(tmp_path):
    _, log, _ = record(tmp_path)
    out = tmp_path / "demo.jsonl"
    overrides = ["task=pick_and_place", f"replay={log.path}", f"out={out}", "check.episodes=4", "check.num_worlds=4"]
    script = REPO / "scripts" / "record_demo.py"
    finished = subprocess.run(  # the package is installed (scripts/setup.sh: pip install -e)
        [sys.executable, str(script), *overrides, f"hydra.run.dir={tmp_path / 'hydra'}"],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
        cwd=tmp_path,
    )
    assert finished.returncode == 0, finished.stderr[-3000:]
    assert "augmentation check:" in finished.stdout and "of 4 generated episodes succeed" in finished.stdout
    demo = demo_format.load(out, task="pick_and_place")
    assert demo.source["log"] == str(log.path) and demo.source["recorded"] == log.header["started"]
    header = json.loads(out.read_text().splitlines()[0])
    assert header["source"]["messages"]["rejected"] == {"not_json": 1, "binary": 1, "oversized": 1}
    # A second run to the same out keeps the saved demonstration and says how to replace it.
    saved = out.read_bytes()
    again = subprocess.run(
        [sys.executable, str(script), *overrides, f"hydra.run.dir={tmp_path / 'hydra'}"],
        capture_output=True, text=True, timeout=300, check=False, cwd=tmp_path,
    )
    assert again.returncode != 0 and "already exist(s)" in again.stderr and "overwrite=true" in again.stderr
    assert out.read_bytes() == saved


def test_a_careful_recording_makes_augmented_episodes_succeed():
    recorder = DemoRecorder("pick_and_place", Mapping.for_device("keyboard"), seed=0, device="keyboard")
    origin = np.array(recorder.scene()["ee"])  # the keyboard frame is the sim frame; the clutch origin is here
    cube, goal = recorder.object_starts[0], recorder.goals[0]

    def hold(point, ticks, grip, *buttons):
        message = TeleopMessage(
            0.0, tuple(np.asarray(point) - origin), grip=grip, buttons=frozenset({"clutch", *buttons})
        )
        for _ in range(ticks):
            recorder.tick([message.to_json()])

    hold(origin, 1, 0.0)
    hold([cube[0], cube[1], 0.1], 25, 0.0)  # above the block
    hold([cube[0], cube[1], 0.02], 20, 0.0)  # down
    hold([cube[0], cube[1], 0.02], 12, 1.0)  # grasp
    hold([cube[0], cube[1], 0.02], 1, 1.0, "mark")  # z_start: the lift begins
    hold(goal, 30, 1.0)  # to the goal in the air
    hold(goal, 1, 1.0, "finish")
    assert recorder.finished and recorder.obs.is_success[0]
    checked = augmentation_success(recorder.demonstration(), episodes=32, num_worlds=32, seed=0)
    assert checked.attempts == 32 and checked.successes >= 9  # 13 of 32 with the authors' noise (seed 0); 9 lets through 1.5 binomial SD
