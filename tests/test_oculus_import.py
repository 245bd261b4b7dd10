"""The VR importer: the shipped recordings, the axis mapping and trims, round trips, malformed files, the automatic cut."""

import hashlib
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from torchrl_demoaug.demos.auto_cut import auto_cut
from torchrl_demoaug.demos.format import DemoFormatError, load
from torchrl_demoaug.demos.oculus import import_oculus, load_shipped
from torchrl_demoaug.demos.recordings import SHIPPED_DEMOS, SHIPPED_DIR
from torchrl_demoaug.demos.vr_reader import read_vr_frames, vr_to_sim

UNSEEN_DIR = Path(__file__).parent / "data" / "oculus_unseen"

# The published recordings, byte for byte (demos/README.md).
SHA256 = {
    "test56.txt": "53879967f0d98f0969ad39e1360971e858f703d5a24f7ec8f6c7a8caebe1ff74",
    "test57.txt": "02fcf7a3b3ea413429cf5637b0f9e2b7e88c3943d7174826d85298cb90f7206e",
    "test59.txt": "414335ed6c2b49242d693e7540222f9dba242ebc3c1958772b7d00d55610c081",
    "test69.txt": "53d085653bd789cf16dc0cfba4f4d4beb88bb634fbe7e24f6cd8ed1927a7a50c",
}


def raw_line(file_name: str, frame: int) -> tuple[list[float], float]:
    index, position, finger = (SHIPPED_DIR / file_name).read_text().splitlines()[frame].split("\t")
    assert int(index) == frame
    return [float(v) for v in position.strip("()").split(",")], float(finger)


@pytest.mark.parametrize("file_name", sorted(SHA256))
def test_shipped_files_are_the_published_ones(file_name):
    assert hashlib.sha256((SHIPPED_DIR / file_name).read_bytes()).hexdigest() == SHA256[file_name]


def test_axis_mapping():
    np.testing.assert_array_equal(vr_to_sim(np.array([[1.0, 2.0, 3.0]])), [[3.0, -1.0, 2.0]])


@pytest.mark.parametrize(
    "name, n_frames, segments",
    [
        ("push_pickup", 211, {}),
        ("push_drag", 186, {}),
        ("pick_and_place", 383, {"z_start": 55}),
        ("stack", 877, {"switch": 340}),
    ],
)
def test_shipped_demos_apply_trim_offset_and_segments(name, n_frames, segments):
    recording = SHIPPED_DEMOS[name]
    demo = load_shipped(name)
    assert demo.task == recording.task and demo.n_frames == n_frames and demo.segments == segments
    for k in (0, n_frames // 2, n_frames - 1):
        (x, y, z), finger = raw_line(recording.file, recording.trim_start + k)
        np.testing.assert_allclose(demo.waypoints[k], [z, -x, y + recording.z_offset, 2 * finger], atol=1e-12)
    assert demo.source["sha256"] == SHA256[recording.file] and demo.source["trim_start"] == recording.trim_start


def test_grasps_happen_at_block_height():
    """Where the recorded gripper closes on a block, the hand is within 1.5 cm of the block's centre height."""
    for name in ("push_pickup", "pick_and_place", "stack"):
        demo = load_shipped(name)
        width = demo.waypoints[:, 3]
        closing = np.flatnonzero((width[:-1] > 0.04) & (width[1:] <= 0.04))  # passes half-open while closing
        assert len(closing) == len(demo.object_starts), name
        for k, frame in enumerate(closing):
            assert abs(demo.waypoints[frame, 2] - demo.object_starts[k, 2]) <= 0.015, (name, k)


def test_round_trip_through_the_project_format(tmp_path):
    for name in SHIPPED_DEMOS:
        demo = load_shipped(name)
        loaded = load(demo.save(tmp_path / f"{name}.jsonl"), task=demo.task)
        np.testing.assert_array_equal(loaded.waypoints, demo.waypoints)
        np.testing.assert_array_equal(loaded.object_starts, demo.object_starts)
        assert loaded.segments == demo.segments and loaded.source == demo.source


def test_overrides_for_a_new_recording(tmp_path):
    demo = import_oculus(SHIPPED_DEMOS["push_pickup"].path, "push", "pickup", trim_start=170, z_offset=0.005)
    assert demo.n_frames == 201 and demo.source["z_offset"] == 0.005
    (x, y, z), _ = raw_line("test57.txt", 170)
    np.testing.assert_allclose(demo.waypoints[0, :3], [z, -x, y + 0.005])


def write(tmp_path, lines, name="rec.txt"):
    path = tmp_path / name
    path.write_text("".join(line + "\n" for line in lines))
    return path


def shipped_lines(file_name="test57.txt"):
    return (SHIPPED_DIR / file_name).read_text().splitlines()


@pytest.mark.parametrize(
    "line_no, replacement, message",
    [
        (10, "9\t(0.01, 0.02)\t0.04", "expected"),  # a coordinate missing
        (11, "10\t(0.01, 0.02, 0.03)", "expected"),  # the finger missing
        (12, "11\t(0.01, nan, 0.03)\t0.04", "non-finite"),
        (13, "12\t(0.01, 0.02, abc)\t0.04", "not a number"),
        (14, "14\t(0.01, 0.02, 0.03)\t0.04", "frame number 14, expected 13"),
        (15, "14\t(0.01, 0.02, 0.03)\t0.5", r"finger 0.5 outside"),
        (16, "", "expected"),
    ],
)
def test_malformed_recording_names_file_and_line(tmp_path, line_no, replacement, message):
    lines = shipped_lines()
    lines[line_no - 1] = replacement
    with pytest.raises(DemoFormatError, match=rf"rec\.txt, line {line_no}: .*{message}"):
        import_oculus(write(tmp_path, lines), "push", "pickup")


def test_empty_recording(tmp_path):
    with pytest.raises(DemoFormatError, match=r"rec\.txt, line 1: the recording is empty"):
        import_oculus(write(tmp_path, []), "push", "pickup")


@pytest.mark.parametrize(
    "file_name, task, style, message",
    [
        ("test59.txt", "push", "pickup", "not a push recording"),  # a carry in the air is no push
        ("test57.txt", "pick_and_place", None, "not a pick_and_place recording"),
        ("test57.txt", "stack", None, "not a stack recording"),
        ("test56.txt", "stack", None, "not a stack recording"),
    ],
)
def test_recording_of_another_task_is_refused(file_name, task, style, message):
    with pytest.raises(DemoFormatError, match=rf"{file_name}: {message}"):
        import_oculus(SHIPPED_DIR / file_name, task, style)


def test_authors_cut_of_another_recording_checks_its_segments():
    with pytest.raises(DemoFormatError, match=r"test56\.txt: segment 'switch' at frame 340 is outside"):
        import_oculus(SHIPPED_DIR / "test56.txt", "stack", cut="authors")


def test_unknown_style_and_name(tmp_path):
    with pytest.raises(ValueError, match="no recording style"):
        import_oculus(SHIPPED_DIR / "test57.txt", "push", "juggle")
    # The authors' cut of a new push recording needs its style (a shipped file has its own).
    with pytest.raises(ValueError, match="more than one recording style"):
        import_oculus(write(tmp_path, shipped_lines()[:-1]), "push", cut="authors")
    with pytest.raises(ValueError, match="cut must be"):
        import_oculus(SHIPPED_DIR / "test57.txt", "push", cut="magic")
    with pytest.raises(ValueError, match="unknown shipped demo"):
        load_shipped("push")


# -- the automatic cut ----------------------------------------------------------------------
# Tolerances against the authors' frames. Segment markers: exact, +-2 frames allowed; they
# are the same event (the width passing half open) the authors marked. Trim start:
# +-20 frames (under 0.2 s of the ~90 Hz recording; the hand moves 0.2-0.5 cm a frame
# there, so 20 frames are at most the last 4-10 cm of the approach, the range of
# distances from the block at which the authors cut, 6-9 cm); stack's authors' trim is
# frame 0 with 60 frames of hover before the descent, which the automatic cut drops
# (its first frame within 9 cm of the block is 58), hence its own bound. Trim end: the
# authors kept every recording to its last frame; the automatic cut may drop a
# still tail, never more than 60 frames of it. z offset: within 1 cm, the
# recordings' rounding.
AUTHORS_TRIM_TOLERANCE = {"push_pickup": 20, "push_drag": 20, "pick_and_place": 20, "stack": 60}


@pytest.mark.parametrize("name", sorted(SHIPPED_DEMOS))
def test_auto_cut_lands_near_the_authors_frames(name):
    recording = SHIPPED_DEMOS[name]
    cut = auto_cut(recording.path, read_vr_frames(recording.path), recording.task)
    n = len(read_vr_frames(recording.path))
    assert cut.style == recording.style
    assert abs(cut.trim_start - recording.trim_start) <= AUTHORS_TRIM_TOLERANCE[name], cut.reasons
    assert n - 1 - 60 <= cut.trim_end <= n - 1, cut.reasons
    assert cut.segment_frames.keys() == recording.segment_frames.keys()
    for key, frame in recording.segment_frames.items():
        assert abs(cut.segment_frames[key] - frame) <= 2, cut.reasons
    assert abs(cut.z_offset - recording.z_offset) <= 0.01 + 1e-9, cut.reasons


def test_auto_cut_is_the_default_for_a_new_file_and_is_recorded(tmp_path):
    copy = write(tmp_path, shipped_lines("test59.txt")[:-1], "my_recording.txt")  # not the shipped bytes
    demo = import_oculus(copy, "pick_and_place")
    source = demo.source
    assert source["cut"] == "auto" and source["overridden"] == []
    assert source["segment_frames"] == {"z_start": 260} and demo.segments == {"z_start": 260 - source["trim_start"]}
    assert demo.n_frames == source["trim_end"] - source["trim_start"] + 1
    assert source["cut_events"]["grasp_0"] == 260 and "rest" in source["cut_events"]
    # The shipped file itself keeps the authors' cut unless asked.
    shipped = import_oculus(SHIPPED_DIR / "test59.txt", "pick_and_place")
    assert shipped.source["cut"] == "authors" and shipped.source["trim_start"] == 205
    assert import_oculus(SHIPPED_DIR / "test59.txt", "pick_and_place", cut="auto").source["cut"] == "auto"


def test_explicit_values_override_the_auto_cut(tmp_path):
    copy = write(tmp_path, shipped_lines("test69.txt")[:-1])
    auto = import_oculus(copy, "stack")
    demo = import_oculus(copy, "stack", trim_start=10, trim_end=800, z_offset=-0.02, segment_frames={"switch": 345})
    s = demo.source
    assert (s["trim_start"], s["trim_end"], s["z_offset"], s["segment_frames"]) == (10, 800, -0.02, {"switch": 345})
    assert s["overridden"] == ["segment_frames", "trim_end", "trim_start", "z_offset"]
    assert demo.n_frames == 791 and demo.segments == {"switch": 335}
    (x, y, z), _ = raw_line("test69.txt", 10)
    np.testing.assert_allclose(demo.waypoints[0, :3], [z, -x, y - 0.02])
    partial = import_oculus(copy, "stack", trim_end=800)  # the rest stays automatic
    assert partial.source["trim_start"] == auto.source["trim_start"] and partial.source["trim_end"] == 800


def test_auto_cut_of_an_unseen_recording():
    """test68 (the authors' other stack recording): both grasps, the release at the goal, the offset."""
    demo = import_oculus(UNSEEN_DIR / "test68.txt", "stack")
    s = demo.source
    assert s["cut"] == "auto" and s["segment_frames"] == {"switch": 361} and s["z_offset"] == pytest.approx(-0.01)
    assert s["cut_events"]["grasp_1"] == 577 and s["cut_events"]["release_1"] == 855
    drag = import_oculus(UNSEEN_DIR / "test55.txt", "push")
    assert drag.source["style"] == "drag" and drag.source["z_offset"] == pytest.approx(-0.02)


def test_a_recording_that_never_grasps_names_what_is_missing(tmp_path):
    lines = [line.rsplit("\t", 1)[0] + "\t0" for line in shipped_lines("test59.txt")]  # fingers never move
    path = write(tmp_path, lines, "no_grasp.txt")
    with pytest.raises(DemoFormatError, match=r"no_grasp\.txt: not a pick_and_place recording.*no grasp of block 0: the gripper never closes"):
        import_oculus(path, "pick_and_place")
    with pytest.raises(DemoFormatError, match=r"test76\.txt: not a stack recording.*no grasp of block 0"):
        import_oculus(UNSEEN_DIR / "test76.txt", "stack")
    with pytest.raises(DemoFormatError, match=r"test76\.txt: not a push recording.*never comes within 0\.03 m"):
        import_oculus(UNSEEN_DIR / "test76.txt", "push")


def test_a_recording_that_never_reaches_the_goal_names_it(tmp_path):
    lines = shipped_lines("test59.txt")[:330]  # grasped and lifted, then stopped
    with pytest.raises(DemoFormatError, match=r"short\.txt: not a pick_and_place recording.*block 0 never reaches its goal.*closest"):
        import_oculus(write(tmp_path, lines, "short.txt"), "pick_and_place")


def test_a_pick_and_place_cut_ends_before_a_release(tmp_path):
    """Opening the hand at the goal would drop the block: the path must end holding it."""
    lines = shipped_lines("test59.txt")
    for k in range(560, len(lines)):
        frame, position, _ = lines[k].split("\t")
        lines[k] = f"{frame}\t{position}\t0.04"  # fully open from frame 560
    demo = import_oculus(write(tmp_path, lines), "pick_and_place")
    assert demo.source["cut_events"]["release_0"] == 560 and demo.source["trim_end"] == 559
    assert demo.waypoints[-1, 3] < 0.04


def test_import_recording_says_why_attempts_fail_and_what_they_cover(tmp_path):
    """The importer's command on an unseen push: the cut, the share with its reasons, the coverage
    maps and the figure of kept and failed attempts."""
    import re

    script = Path(__file__).resolve().parents[1] / "scripts" / "import_recording.py"
    done = subprocess.run([sys.executable, str(script), str(UNSEEN_DIR / "test55.txt"), "task=push", "attempts=128",
                           f"out_dir={tmp_path}", "tracking.position_gain=20", "retries=1"],
                          check=False, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    out = done.stdout
    succeeded, attempts = (int(n) for n in re.search(r"(\d+) of (\d+) attempts succeeded", out).groups())
    share = float(out.split("share ")[1].split(",")[0])
    solved, draws = (int(n) for n in re.search(r"(\d+) of (\d+) draws of starts and goals \(1 retries each\)", out).groups())
    from torchrl_demoaug.demos.failures import REASONS

    assert attempts == 128 and share == round(succeeded / attempts, 3)
    assert solved == succeeded and succeeded < draws < attempts  # a failed draw was tried again, and not every one
    assert 0.3 < share < 1.0  # measured 0.70: some attempts fail, and each gets a reason
    failed = out.split("failed: ")[1].splitlines()[0]
    assert failed and all(re.match(r"([a-z ]+) \d+", part).group(1) in REASONS for part in failed.split(", "))
    coverage = [line for line in out.splitlines() if line.strip().startswith("coverage, block 0")]
    assert len(coverage) == 2  # the block's start and its goal
    for line in coverage:
        hit, reached = (int(n) for n in re.search(r"in (\d+) of the (\d+)", line).groups())
        assert 0 < hit < reached <= 128
    assert (tmp_path / "test55_attempts.png").stat().st_size > 0 and (tmp_path / "test55_cut.png").stat().st_size > 0
    assert "a push from behind" not in out  # a drag: no word of the steered push


def test_import_recording_points_a_push_from_behind_on_the_paper_path_to_the_steered_push(tmp_path):
    """The steered push is on by default (conf/tracking/every_option.yaml); a user on the paper's path is told of it."""
    script = Path(__file__).resolve().parents[1] / "scripts" / "import_recording.py"
    said = {}
    for tracking in ("every_option", "paper"):
        done = subprocess.run([sys.executable, str(script), str(UNSEEN_DIR / "test77.txt"), "task=push", "attempts=0",
                               f"out_dir={tmp_path}", f"tracking={tracking}"], check=False, capture_output=True, text=True,
                              timeout=600)
        assert done.returncode == 0, done.stderr[-2000:]
        assert "style behind" in done.stdout
        said[tracking] = "a push from behind: the steered push is off; tracking.steer_push=true" in done.stdout
    assert said == {"every_option": False, "paper": True}


def test_import_recording_refuses_an_unknown_key_in_one_line():
    script = Path(__file__).resolve().parents[1] / "scripts" / "import_recording.py"
    done = subprocess.run([sys.executable, str(script), str(UNSEEN_DIR / "test77.txt"), "task=push", "atempts=0"],
                          check=False, capture_output=True, text=True, timeout=600)
    assert done.returncode == 2 and "atempts" in done.stderr and len(done.stderr.strip().splitlines()) == 1


def test_import_recording_help_prints_its_usage():
    script = Path(__file__).resolve().parents[1] / "scripts" / "import_recording.py"
    shown = subprocess.run([sys.executable, str(script), "--help"], capture_output=True, text=True, check=False)
    assert shown.returncode == 0 and "python scripts/import_recording.py my_recording.txt" in shown.stdout


@pytest.mark.parametrize(("file_name", "short"), [("test53.txt", 0.050), ("test73.txt", 0.045), ("test77.txt", 0.040)])
def test_a_push_from_behind_is_imported_with_where_the_push_starts_and_ends(file_name, short):
    """The authors' pushes with the hand behind the block end 4-5 cm short of the goal: they were refused
    ("the path never comes within 0.03 m of block 0's recorded goal"); now each is a push from behind, its
    pushed point (the hand plus the offset, demos/behind.py) at the block's start and at the goal."""
    from torchrl_demoaug.demos.behind import pushed_offsets

    demo = import_oculus(UNSEEN_DIR / file_name, "push")
    s = demo.source
    assert s["cut"] == "auto" and s["style"] == "behind" and set(demo.segments) == {"push_start", "push_end"}
    start, end = demo.segments["push_start"], demo.segments["push_end"]
    assert 0 < start < end < demo.n_frames
    pushed = demo.waypoints[:, :2] + pushed_offsets(demo)
    np.testing.assert_allclose(pushed[start], demo.object_starts[0, :2], atol=1e-9)
    np.testing.assert_allclose(pushed[end], demo.goals[0, :2], atol=1e-9)
    assert np.linalg.norm(demo.goals[0, :2] - demo.waypoints[end, :2]) == pytest.approx(short, abs=0.005)
    assert abs(demo.waypoints[start, 2] - demo.object_starts[0, 2]) < 1e-9  # pushed at the block's centre height
    assert any(reason.startswith("style behind") for reason in auto_cut(UNSEEN_DIR / file_name,
               read_vr_frames(UNSEEN_DIR / file_name), "push").reasons)


def test_a_drag_is_judged_in_x_y_at_the_goal():
    """test54 drags the block to the goal and rises 3 cm while it gets there: the hand's height over the
    goal does not move a block that slides on the table (it was refused, closest 0.030 m in x, y, z)."""
    demo = import_oculus(UNSEEN_DIR / "test54.txt", "push")
    assert demo.source["style"] == "drag" and demo.segments == {}


def test_a_push_from_behind_refuses_what_is_no_push(tmp_path):
    lines = (UNSEEN_DIR / "test77.txt").read_text().splitlines()[:400]  # stopped half way to the goal
    with pytest.raises(DemoFormatError, match=r"half\.txt: not a push recording.*block 0 never reaches its goal"):
        import_oculus(write(tmp_path, lines, "half.txt"), "push", "behind")
