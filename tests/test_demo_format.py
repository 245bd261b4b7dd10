"""The project's demonstration file: round trip, atomic writes, and every kind of malformed file."""

import json

import numpy as np
import pytest

from torchrl_demoaug.demos.format import FORMAT_NAME, FORMAT_VERSION, DemoFormatError, Demonstration, load


def make_demo(task="pick_and_place", n_frames=12) -> Demonstration:
    rng = np.random.default_rng(0)
    n_obj = 2 if task == "stack" else 1
    segments = {"pick_and_place": {"z_start": 4}, "stack": {"switch": 6}, "push": {}}[task]
    return Demonstration(
        task=task,
        waypoints=rng.uniform(-0.2, 0.2, size=(n_frames, 4)),
        object_starts=rng.uniform(-0.15, 0.15, size=(n_obj, 3)),
        goals=rng.uniform(-0.15, 0.15, size=(n_obj, 3)),
        segments=segments,
        source={"kind": "test", "note": "unit test"},
    )


def write_lines(path, lines):
    path.write_text("\n".join(lines) + "\n")
    return path


def demo_lines(tmp_path, task="pick_and_place"):
    path = make_demo(task).save(tmp_path / "demo.jsonl")
    return path.read_text().splitlines()


@pytest.mark.parametrize("task", ["push", "pick_and_place", "stack"])
def test_round_trip_is_bit_exact(tmp_path, task):
    demo = make_demo(task)
    loaded = load(demo.save(tmp_path / "d.jsonl"), task=task)
    for name in ("waypoints", "object_starts", "goals"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(demo, name))
    assert loaded.segments == demo.segments and loaded.source == demo.source and loaded.task == task


def test_header_is_versioned(tmp_path):
    header = json.loads(demo_lines(tmp_path)[0])
    assert header["format"] == FORMAT_NAME and header["version"] == FORMAT_VERSION
    assert header["n_waypoints"] == 12


def test_save_replaces_atomically_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "d.jsonl"
    make_demo().save(path)
    make_demo("push").save(path)
    assert load(path).task == "push"
    assert [p.name for p in tmp_path.iterdir()] == ["d.jsonl"]


def test_failed_save_keeps_the_old_file(tmp_path):
    path = make_demo().save(tmp_path / "d.jsonl")
    before = path.read_text()
    bad = make_demo()
    bad.waypoints[3, 1] = np.nan  # changed after construction; save must refuse before touching the file
    with pytest.raises(ValueError, match="waypoint 3 has a non-finite value"):
        bad.save(path)
    assert path.read_text() == before
    assert [p.name for p in tmp_path.iterdir()] == ["d.jsonl"]


def test_wrong_task_is_refused(tmp_path):
    path = make_demo("push").save(tmp_path / "d.jsonl")
    with pytest.raises(DemoFormatError, match=r"d\.jsonl, line 1: .*task 'push', expected 'stack'"):
        load(path, task="stack")


def test_empty_file(tmp_path):
    path = tmp_path / "empty.jsonl"
    path.write_text("")
    with pytest.raises(DemoFormatError, match=r"empty\.jsonl, line 1: the file is empty"):
        load(path)


@pytest.mark.parametrize(
    "line_no, replacement, message",
    [
        (4, "[0.1, 0.2, NaN, 0.04]", "not a number"),
        (5, "[0.1, 0.2, 0.3]", "4 numbers"),
        (6, "[0.1, 0.2, 0.3, 0.04", "not valid JSON"),
        (3, '[0.1, "x", 0.3, 0.04]', "4 numbers"),
        (7, "[1e999, 0.2, 0.3, 0.04]", "non-finite"),
    ],
)
def test_bad_waypoint_line_is_named(tmp_path, line_no, replacement, message):
    lines = demo_lines(tmp_path)
    lines[line_no - 1] = replacement
    path = write_lines(tmp_path / "bad.jsonl", lines)
    with pytest.raises(DemoFormatError, match=rf"bad\.jsonl, line {line_no}: .*{message}"):
        load(path)


@pytest.mark.parametrize("field", ["task", "goals", "segments", "n_waypoints"])
def test_missing_header_field(tmp_path, field):
    lines = demo_lines(tmp_path)
    header = json.loads(lines[0])
    del header[field]
    lines[0] = json.dumps(header)
    with pytest.raises(DemoFormatError, match=rf"line 1: header lacks the field\(s\) \['{field}'\]"):
        load(write_lines(tmp_path / "bad.jsonl", lines))


@pytest.mark.parametrize(
    "change, message",
    [
        ({"version": 99}, "unsupported format version 99"),
        ({"format": "something else"}, "not a demonstration file"),
        ({"task": "juggle"}, "unknown task 'juggle'"),
        ({"segments": {}}, r"needs the segment marker\(s\) \['z_start'\]"),
        ({"segments": {"z_start": 50}}, "outside the 12 waypoints"),
        ({"goals": [[0.0, 0.0]]}, r"goals must have shape \[1, 3\]"),
        ({"object_starts": [[0.0, 0.0, 0.0], [0.1, 0.1, 0.1]]}, r"object_starts must have shape \[1, 3\]"),
    ],
)
def test_bad_header_values(tmp_path, change, message):
    lines = demo_lines(tmp_path)
    lines[0] = json.dumps({**json.loads(lines[0]), **change})
    with pytest.raises(DemoFormatError, match=rf"bad\.jsonl, line 1: .*{message}"):
        load(write_lines(tmp_path / "bad.jsonl", lines))


def test_truncated_file_is_detected(tmp_path):
    lines = demo_lines(tmp_path)[:-3]
    with pytest.raises(DemoFormatError, match="announces 12 waypoints, the file has 9"):
        load(write_lines(tmp_path / "bad.jsonl", lines))


def test_invalid_demonstration_objects_are_refused():
    with pytest.raises(ValueError, match="non-finite"):
        Demonstration("push", np.full((3, 4), np.nan), np.zeros((1, 3)), np.zeros((1, 3)))
    with pytest.raises(ValueError, match=r"\[F >= 2, 4\]"):
        Demonstration("push", np.zeros((5, 3)), np.zeros((1, 3)), np.zeros((1, 3)))
