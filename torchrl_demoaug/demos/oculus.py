"""Import the paper's Meta Quest 2 recordings, exactly as the authors published them.

A recording is one line per VR frame, ``<frame>\\t(<x>, <y>, <z>)\\t<finger>``,
in the VR scene's frame (Unity, y up), where ``finger`` is half the gripper
opening. The importer maps it into the sim world frame
(``sim = [z, -x, y]``), doubles ``finger`` into a width, applies the
authors' trim and z offset for the recording, converts the authors' segment
indices (frame numbers) into waypoint indices, and attaches the scene the
recording was made in (where the blocks and goals were). See docs/DEMOS.md.
"""

from __future__ import annotations

import hashlib
import itertools
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from torchrl_demoaug.demos.format import DemoFormatError, Demonstration, read_lines
from torchrl_demoaug.robot import MAX_GRIPPER_WIDTH

SHIPPED_DIR = Path(__file__).resolve().parents[2] / "demos" / "oculus"
_LINE = re.compile(r"^(\d+)\t\(([^,()]+),([^,()]+),([^,()]+)\)\t(\S+)$")
MAX_FINGER = MAX_GRIPPER_WIDTH / 2
# A VR recording must pass this close to where each block was and where it had
# to go; a recording of another task does not (docs/DEMOS.md, "Importer").
SCENE_TOLERANCE = 0.03

# Where the blocks and goals were while recording (sim frame, metres; from
# the recordings' README). Stack's top block lay on the table, hence z 0.02.
RECORDING_SCENES: dict[str, tuple[list[list[float]], list[list[float]]]] = {
    "push": ([[0.1, 0.1, 0.02]], [[-0.1, -0.1, 0.02]]),
    "pick_and_place": ([[0.1, 0.1, 0.02]], [[-0.1, -0.1, 0.12]]),
    "stack": ([[0.1, -0.1, 0.02], [0.1, 0.1, 0.02]], [[-0.1, 0.0, 0.02], [-0.1, 0.0, 0.06]]),
}


@dataclass(frozen=True)
class Recording:
    """One recording style: its file and how it is cut.

    ``trim_start``: the first frame used (the authors'). ``z_offset``: metres
    added to every z in this project; ``authors_z_offset``: the authors'
    value, kept for the record (docs/DEMOS.md says where and why they
    differ). ``segment_frames``: segment markers as frame numbers of the file.
    """

    task: str
    style: str | None
    file: str
    trim_start: int
    z_offset: float = 0.0
    authors_z_offset: float = 0.0
    segment_frames: dict[str, int] = field(default_factory=dict)
    description: str = ""

    @property
    def path(self) -> Path:
        return SHIPPED_DIR / self.file


SHIPPED_DEMOS: dict[str, Recording] = {
    "push_pickup": Recording("push", "pickup", "test57.txt", 160, description="grasp, lift, set down at the goal"),
    "push_drag": Recording(
        "push",
        "drag",
        "test56.txt",
        110,
        z_offset=-0.02,
        authors_z_offset=-0.02,
        description="closed gripper drags the block",
    ),
    "pick_and_place": Recording(
        "pick_and_place", None, "test59.txt", 205, segment_frames={"z_start": 260}, description="grasp, lift, carry"
    ),
    # Stack: -0.01 rather than the authors' -0.02, which puts our fingertips on
    # the table while the 2 kg bottom block is carried low (docs/DEMOS.md).
    "stack": Recording(
        "stack",
        None,
        "test69.txt",
        0,
        z_offset=-0.01,
        authors_z_offset=-0.02,
        segment_frames={"switch": 340},
        description="block 1 to the goal, then block 2 on top",
    ),
}
DEFAULT_DEMO_FOR_TASK = {"push": "push_pickup", "pick_and_place": "pick_and_place", "stack": "stack"}


def read_vr_frames(path: str | os.PathLike) -> np.ndarray:
    """The raw rows ``[n_frames, 4]`` of a recording: VR x, y, z and finger, frame numbers checked."""
    path = Path(path)
    lines = read_lines(path)
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise DemoFormatError(path, "the recording is empty", 1)
    rows = []
    for line_no, line in enumerate(lines, start=1):
        match = _LINE.match(line.strip())
        if match is None:
            raise DemoFormatError(path, f"expected '<frame>\\t(<x>, <y>, <z>)\\t<finger>', got {line[:80]!r}", line_no)
        frame, *numbers = match.groups()
        if int(frame) != line_no - 1:
            raise DemoFormatError(
                path, f"frame number {frame}, expected {line_no - 1} (frames must be consecutive)", line_no
            )
        try:
            values = [float(v) for v in numbers]
        except ValueError:
            raise DemoFormatError(path, f"not a number in {line.strip()[:80]!r}", line_no) from None
        if not all(math.isfinite(v) for v in values):
            raise DemoFormatError(path, "non-finite value", line_no)
        if not -1e-6 <= values[3] <= MAX_FINGER + 1e-6:
            raise DemoFormatError(path, f"finger {values[3]} outside [0, {MAX_FINGER}]", line_no)
        rows.append(values)
    return np.array(rows)


def vr_to_sim(vr_xyz: np.ndarray) -> np.ndarray:
    """VR scene (Unity, y up) to sim world (z up): ``sim = [z, -x, y]``."""
    x, y, z = np.moveaxis(np.asarray(vr_xyz, dtype=np.float64), -1, 0)
    return np.stack([z, -x, y], axis=-1)


def _find_recording(task: str, style: str | None) -> Recording:
    matches = [r for r in SHIPPED_DEMOS.values() if r.task == task and (style is None or r.style == style)]
    if len(matches) != 1:
        known = ", ".join(f"{r.task}/{r.style}" for r in SHIPPED_DEMOS.values())
        problem = "no" if not matches else "more than one"
        raise ValueError(f"{problem} recording style for task {task!r}, style {style!r}; known: {known}")
    return matches[0]


def _check_scene(path: Path, demo: Demonstration) -> None:
    """Refuse a recording that never visits its blocks' starts (gripper closed) and goals: another task's file."""
    # One block per segment: stack's "switch" splits the path between its two blocks.
    bounds = [0, demo.segments["switch"], demo.n_frames] if len(demo.goals) == 2 else [0, demo.n_frames]
    for k, (first, last) in enumerate(itertools.pairwise(bounds)):
        part = demo.waypoints[first:last]
        closed = part[part[:, 3] < MAX_GRIPPER_WIDTH / 2, :3]
        to_start = np.linalg.norm(closed - demo.object_starts[k], axis=1).min() if len(closed) else math.inf
        to_goal = np.linalg.norm(part[:, :3] - demo.goals[k], axis=1).min()
        for what, distance in (("start (with the gripper closed)", to_start), ("goal", to_goal)):
            if distance > SCENE_TOLERANCE:
                raise DemoFormatError(
                    path,
                    f"not a {demo.task} recording: the path never comes within {SCENE_TOLERANCE} m of block {k}'s "
                    f"recorded {what} (closest {distance:.3f} m)",
                )


def import_oculus(
    path: str | os.PathLike,
    task: str,
    style: str | None = None,
    *,
    trim_start: int | None = None,
    z_offset: float | None = None,
    segment_frames: dict[str, int] | None = None,
) -> Demonstration:
    """Import a VR recording of ``task`` as a Demonstration in the sim world frame.

    The cut (trim, z offset, segment frames) is that of the shipped recording
    of the same task and ``style`` (push: "pickup" or "drag"); keyword
    arguments override it for a new recording cut differently.
    """
    path = Path(path)
    recording = _find_recording(task, style)
    trim_start = recording.trim_start if trim_start is None else trim_start
    z_offset = recording.z_offset if z_offset is None else z_offset
    segment_frames = recording.segment_frames if segment_frames is None else segment_frames

    rows = read_vr_frames(path)
    if not 0 <= trim_start < len(rows) - 1:
        raise DemoFormatError(path, f"trim start {trim_start} leaves fewer than 2 of the {len(rows)} frames")
    segments = {}
    for name, frame in segment_frames.items():
        if not trim_start <= frame < len(rows):
            raise DemoFormatError(
                path, f"segment {name!r} at frame {frame} is outside frames {trim_start}..{len(rows) - 1}"
            )
        segments[name] = frame - trim_start
    kept = rows[trim_start:]
    position = vr_to_sim(kept[:, :3]) + [0.0, 0.0, z_offset]
    width = 2.0 * np.clip(kept[:, 3], 0.0, MAX_FINGER)
    starts, goals = RECORDING_SCENES[task]
    demo = Demonstration(
        task=task,
        waypoints=np.column_stack([position, width]),
        object_starts=starts,
        goals=goals,
        segments=segments,
        source={
            "kind": "oculus",
            "file": path.name,
            "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
            "style": recording.style,
            "n_frames_in_file": len(rows),
            "trim_start": trim_start,
            "z_offset": z_offset,
            "authors_z_offset": recording.authors_z_offset,
            "segment_frames": dict(segment_frames),
            "axis_mapping": "sim = [z_vr, -x_vr, y_vr]; width = 2 * finger",
        },
    )
    _check_scene(path, demo)
    return demo


def load_shipped(name: str) -> Demonstration:
    """One of the four recordings shipped in demos/oculus/, cut as the authors cut it."""
    try:
        recording = SHIPPED_DEMOS[name]
    except KeyError:
        raise ValueError(f"unknown shipped demo {name!r}; shipped: {', '.join(SHIPPED_DEMOS)}") from None
    demo = import_oculus(recording.path, recording.task, recording.style)
    demo.source["shipped_name"] = name
    return demo
