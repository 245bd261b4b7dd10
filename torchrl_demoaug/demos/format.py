"""The project's demonstration file: one demonstration of one task, versioned.

A file is JSON Lines (UTF-8), so every problem can be reported by line:

- line 1, the header: an object with ``format`` (always ``"torchrl_demoaug.demo"``),
  ``version``, ``task``, ``object_starts`` and ``goals`` (``[n_obj][3]``, sim
  world frame, metres), ``segments`` (name -> waypoint index), ``source``
  (free-form metadata: where the demonstration came from) and ``n_waypoints``;
- lines 2 .. n_waypoints + 1: one waypoint each, ``[x, y, z, width]``: the
  end-effector position in the sim world frame and the gripper width, in
  metres. Waypoints are evenly spaced in time.

The full description, with the meaning of each segment marker, is in
docs/DEMOS.md. Floats are written with ``repr`` precision, so a file loads
back to bit-identical arrays.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from torchrl_demoaug.tasks import TASKS, make_task

FORMAT_NAME = "torchrl_demoaug.demo"
FORMAT_VERSION = 1
HEADER_FIELDS = ("format", "version", "task", "object_starts", "goals", "segments", "source", "n_waypoints")
# The markers the augmentation needs for each task (docs/DEMOS.md, "Segments").
REQUIRED_SEGMENTS: dict[str, tuple[str, ...]] = {"push": (), "pick_and_place": ("z_start",), "stack": ("switch",)}


class DemoFormatError(ValueError):
    """A demonstration file (ours or a VR recording) that cannot be read; names the file and, where known, the line."""

    def __init__(self, path: str | os.PathLike, message: str, line: int | None = None):
        self.path = str(path)
        self.line = line
        where = f"{self.path}, line {line}" if line is not None else self.path
        super().__init__(f"{where}: {message}")


@dataclass
class Demonstration:
    """One demonstration: a waypoint path plus the scene it was recorded in.

    ``waypoints [F, 4]``: end-effector x, y, z (sim world frame) and gripper
    width per frame. ``object_starts`` and ``goals`` ``[n_obj, 3]``: where the
    blocks and their goals were. ``segments``: waypoint indices that split the
    path for the augmentation (``z_start`` for pick-and-place, ``switch`` for
    stack). ``source``: metadata (JSON-serialisable).
    """

    task: str
    waypoints: np.ndarray
    object_starts: np.ndarray
    goals: np.ndarray
    segments: dict[str, int] = field(default_factory=dict)
    source: dict = field(default_factory=dict)

    def __post_init__(self):
        self.waypoints = np.array(self.waypoints, dtype=np.float64)
        self.object_starts = np.array(self.object_starts, dtype=np.float64)
        self.goals = np.array(self.goals, dtype=np.float64)
        self.segments = {str(k): int(v) for k, v in self.segments.items()}
        self.source = dict(self.source)
        self.validate()

    @property
    def n_frames(self) -> int:
        return len(self.waypoints)

    def validate(self) -> None:
        """Raise ``ValueError`` on anything the augmentation could not use."""
        if self.task not in TASKS:
            raise ValueError(f"unknown task {self.task!r}; known tasks: {', '.join(sorted(TASKS))}")
        if self.waypoints.ndim != 2 or self.waypoints.shape[1] != 4 or len(self.waypoints) < 2:
            raise ValueError(f"waypoints must have shape [F >= 2, 4], got {list(self.waypoints.shape)}")
        n_obj = len(make_task(self.task).objects)
        for name in ("object_starts", "goals"):
            value = getattr(self, name)
            if value.shape != (n_obj, 3):
                raise ValueError(f"{name} must have shape [{n_obj}, 3] for task {self.task!r}, got {list(value.shape)}")
            if not np.isfinite(value).all():
                raise ValueError(f"{name} has a non-finite value")
        bad = np.argwhere(~np.isfinite(self.waypoints))
        if len(bad):
            raise ValueError(f"waypoint {bad[0, 0]} has a non-finite value")
        missing = [s for s in REQUIRED_SEGMENTS[self.task] if s not in self.segments]
        if missing:
            raise ValueError(f"task {self.task!r} needs the segment marker(s) {missing}")
        for name, index in self.segments.items():
            if not 0 <= index < self.n_frames:
                raise ValueError(f"segment {name!r} = {index} is outside the {self.n_frames} waypoints")
        try:
            json.dumps(self.source, allow_nan=False)
        except (TypeError, ValueError) as error:
            raise ValueError(f"source metadata is not JSON-serialisable: {error}") from None

    # -- files --------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> Path:
        """Write the file atomically: a temporary file beside ``path``, then a rename."""
        self.validate()  # fields may have been changed since construction
        path = Path(path)
        header = {
            "format": FORMAT_NAME,
            "version": FORMAT_VERSION,
            "task": self.task,
            "object_starts": self.object_starts.tolist(),
            "goals": self.goals.tolist(),
            "segments": self.segments,
            "source": self.source,
            "n_waypoints": self.n_frames,
        }
        lines = [json.dumps(header, allow_nan=False)]
        lines += [json.dumps(row, allow_nan=False) for row in self.waypoints.tolist()]
        atomic_write_text(path, "\n".join(lines) + "\n")
        return path


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` so that readers see either the old file or the complete new one."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def _reject_constant(name: str):
    raise ValueError(f"{name} is not a number")


def _parse_json_line(path: Path, line_no: int, text: str):
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except ValueError as error:  # json.JSONDecodeError is a ValueError
        raise DemoFormatError(path, f"not valid JSON ({error})", line_no) from None


def _parse_header(path: Path, text: str) -> dict:
    header = _parse_json_line(path, 1, text)
    if not isinstance(header, dict):
        raise DemoFormatError(path, "the header must be a JSON object", 1)
    if header.get("format") != FORMAT_NAME:
        raise DemoFormatError(
            path, f"not a demonstration file (format is {header.get('format')!r}, expected {FORMAT_NAME!r})", 1
        )
    if header.get("version") != FORMAT_VERSION:
        raise DemoFormatError(
            path, f"unsupported format version {header.get('version')!r} (this code reads {FORMAT_VERSION})", 1
        )
    missing = [f for f in HEADER_FIELDS if f not in header]
    if missing:
        raise DemoFormatError(path, f"header lacks the field(s) {missing}", 1)
    if not isinstance(header["n_waypoints"], int) or header["n_waypoints"] < 0:
        raise DemoFormatError(path, f"n_waypoints must be a non-negative integer, got {header['n_waypoints']!r}", 1)
    segment_values = header["segments"].values() if isinstance(header["segments"], dict) else [None]
    if not all(isinstance(v, int) and not isinstance(v, bool) for v in segment_values):
        raise DemoFormatError(path, "segments must map names to integer waypoint indices", 1)
    if not isinstance(header["source"], dict):
        raise DemoFormatError(path, "source must be a JSON object", 1)
    return header


def _parse_waypoint(path: Path, line_no: int, text: str) -> list[float]:
    row = _parse_json_line(path, line_no, text)
    if (
        not isinstance(row, list)
        or len(row) != 4
        or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in row)
    ):
        raise DemoFormatError(
            path, f"a waypoint must be [x, y, z, width] (4 numbers), got {text.strip()[:80]!r}", line_no
        )
    if not all(math.isfinite(v) for v in row):
        raise DemoFormatError(path, "waypoint has a non-finite value", line_no)
    return row


def read_lines(path: Path) -> list[str]:
    """The lines of a text file, or a DemoFormatError naming it when it is not UTF-8."""
    try:
        return path.read_text(encoding="utf-8").splitlines()
    except UnicodeDecodeError as error:
        raise DemoFormatError(path, f"not UTF-8 text ({error})") from None


def load(path: str | os.PathLike, task: str | None = None) -> Demonstration:
    """Read a demonstration file; with ``task`` given, also check that it is a demonstration of that task."""
    path = Path(path)
    lines = read_lines(path)
    if not lines or not lines[0].strip():
        raise DemoFormatError(path, "the file is empty" if not lines else "line 1 must be the header", 1)
    header = _parse_header(path, lines[0])
    if task is not None and header["task"] != task:
        raise DemoFormatError(path, f"a demonstration of task {header['task']!r}, expected {task!r}", 1)
    body = lines[1:]
    # Trailing blank lines are tolerated (editors add them); anything else must be a waypoint.
    while body and not body[-1].strip():
        body.pop()
    if len(body) != header["n_waypoints"]:
        raise DemoFormatError(
            path, f"header announces {header['n_waypoints']} waypoints, the file has {len(body)} (truncated?)", 1
        )
    waypoints = [_parse_waypoint(path, k + 2, line) for k, line in enumerate(body)]
    try:
        return Demonstration(
            task=header["task"],
            waypoints=np.array(waypoints, dtype=np.float64).reshape(-1, 4),
            object_starts=header["object_starts"],
            goals=header["goals"],
            segments=header["segments"],
            source=header["source"],
        )
    except (ValueError, TypeError) as error:  # the header's values are wrong (shape, range, task)
        raise DemoFormatError(path, str(error), 1) from None
