"""The VR importer: the shipped recordings, the axis mapping and trims, round trips, malformed files."""

import hashlib

import numpy as np
import pytest

from torchrl_demoaug.demos.format import DemoFormatError, load
from torchrl_demoaug.demos.oculus import SHIPPED_DEMOS, SHIPPED_DIR, import_oculus, load_shipped, vr_to_sim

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
        ("test56.txt", "stack", None, "segment 'switch' at frame 340 is outside"),
    ],
)
def test_recording_of_another_task_is_refused(file_name, task, style, message):
    with pytest.raises(DemoFormatError, match=rf"{file_name}: {message}"):
        import_oculus(SHIPPED_DIR / file_name, task, style)


def test_unknown_style_and_name():
    with pytest.raises(ValueError, match="no recording style"):
        import_oculus(SHIPPED_DIR / "test57.txt", "push", "juggle")
    with pytest.raises(ValueError, match="more than one recording style"):
        import_oculus(SHIPPED_DIR / "test57.txt", "push")
    with pytest.raises(ValueError, match="unknown shipped demo"):
        load_shipped("push")
