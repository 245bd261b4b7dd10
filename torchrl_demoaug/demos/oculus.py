"""Import the paper's Meta Quest 2 recordings, exactly as the authors published them.

A recording is one line per VR frame, ``<frame>\\t(<x>, <y>, <z>)\\t<finger>``,
in the VR scene's frame (Unity, y up), where ``finger`` is half the gripper
opening. The importer maps it into the sim world frame
(``sim = [z, -x, y]``), doubles ``finger`` into a width, applies the
recording's cut (trim start and end, z offset, segment frames), converts the
segment frames into waypoint indices, and attaches the scene the recording
was made in (where the blocks and goals were). The cut is the authors' for
the four shipped recordings and, for any other file, found from the
recording itself (``auto_cut``). See docs/DEMOS.md.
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
from torchrl_demoaug.tasks import make_task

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


# -- the automatic cut ---------------------------------------------------------------
# A recording runs from the moment the user starts it to the moment they stop
# it: before the task there is the hand's trip from wherever the user stood,
# after it a rest. The augmentation stretches the kept frames over the whole
# episode and maps them block-relatively (eq. 1-3), so a long approach from
# far away both wastes the episode's steps and is mapped to a path far from
# the new block (|a| up to 3 times the recorded offset), through the block.
# The cut below keeps what the task needs; every threshold says why it is
# what it is. All distances are in the sim frame, metres.
HALF_OPEN = MAX_GRIPPER_WIDTH / 2
# The gripper "closes" (a grasp) where the width falls to half open, and
# "opens" (a release) where it rises to half open: the frames the authors
# chose as segment markers (test59 frame 260, test69 frame 340) are exactly these crossings.
# A grasp counts as a grasp of block k when the hand is this close to the
# block's recorded start in x, y: the block is 4 cm wide, so a hand more
# than 2 cm off centre closes beside it; 3 cm allows the 1 cm rounding of
# the recordings. (z is not checked: the z offset is what corrects it.)
GRASP_XY_TOLERANCE = 0.03
# The trim start: the first frame of the hand's final approach, the first frame from
# which, up to the first grasp (or contact), the hand stays within this distance of the
# block's start. The authors' trims lie 6-9 cm from the block (test57 7 cm,
# test56 8.5 cm, test59 6 cm, test69 9 cm at frame 0); 9 cm keeps a stretch of approach from
# above, short enough that the mapped approach stays near the new block.
APPROACH_RADIUS = 0.09
# The hand has stopped when it moves at most this far over REST_WINDOW
# frames (1 cm is the recordings' rounding step, so a still hand shows
# jumps of one step).
REST_DISTANCE = 0.0101
REST_WINDOW = 15
# Frames kept after the task is done and the hand has stopped: the tracking
# controller lags the path by a few steps, and the episode's success is
# judged at its last step, so the path ends holding the final pose a little.
END_HOLD_FRAMES = 30
# A drag recording (push, fingers closed throughout) presses the closed
# fingertips onto the block's top face: the hand's point must be 1 cm above
# the block's centre (the authors' -0.02 m offset puts test56's drag at
# this height; docs/DEMOS.md on why it must press).
DRAG_HEIGHT_ABOVE_CENTRE = 0.01
# A z offset larger than this is no headset drift: the "grasp" is not at the block.
MAX_Z_OFFSET = 0.05


@dataclass
class AutoCut:
    """A cut of one recording: frame numbers of the file, the z offset and why (``events``, ``reasons``)."""

    trim_start: int
    trim_end: int
    z_offset: float
    segment_frames: dict[str, int]
    style: str | None
    events: dict[str, int] = field(default_factory=dict)
    reasons: list[str] = field(default_factory=list)


def _crossings(width: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Frames where the width falls to half open (closings) and rises to half open (openings)."""
    closing = np.flatnonzero((width[:-1] > HALF_OPEN) & (width[1:] <= HALF_OPEN)) + 1
    opening = np.flatnonzero((width[:-1] < HALF_OPEN) & (width[1:] >= HALF_OPEN)) + 1
    return closing, opening


def _speed(position: np.ndarray, frame: int, window: int = 5) -> float:
    """Hand speed around ``frame`` in cm per frame (over +-window frames: the rounding makes single steps jumpy)."""
    lo, hi = max(frame - window, 0), min(frame + window, len(position) - 1)
    return float(np.linalg.norm(position[hi] - position[lo]) / max(hi - lo, 1) * 100)


def _rest_frame(position: np.ndarray, after: int) -> int:
    """The first frame from ``after`` on at which the hand has stopped (moves <= REST_DISTANCE over REST_WINDOW frames)."""
    for t in range(after, len(position) - REST_WINDOW):
        span = position[t : t + REST_WINDOW + 1]
        if np.linalg.norm(span - span[0], axis=1).max() <= REST_DISTANCE:
            return t
    return len(position) - 1


def _fmt(xyz) -> str:
    return "(" + ", ".join(f"{v:.2f}" for v in xyz) + ")"


def auto_cut(path: str | os.PathLike, rows: np.ndarray, task: str, style: str | None = None) -> AutoCut:
    """Find the cut of a recording of ``task`` from its frames ``rows [F, 4]`` and the task's recorded scene.

    Raises DemoFormatError (naming ``path`` and what is missing) for a
    recording that never grasps a block, never gets it to its goal or
    drops it on the way.
    """
    path = Path(path)
    spec = make_task(task)
    starts, goals = (np.asarray(v, dtype=np.float64) for v in RECORDING_SCENES[task])
    raw = vr_to_sim(rows[:, :3])
    width = 2.0 * np.clip(rows[:, 3], 0.0, MAX_FINGER)
    closing, opening = _crossings(width)
    n = len(rows)
    reasons: list[str] = []
    events: dict[str, int] = {}

    def refuse(what: str) -> DemoFormatError:
        return DemoFormatError(path, f"not a {task} recording the importer can cut: {what}")

    def xy_distance(frames: np.ndarray, k: int) -> np.ndarray:
        return np.linalg.norm(raw[frames, :2] - starts[k, :2], axis=-1)

    def grasp_of(k: int, after: int) -> int:
        candidates = closing[closing > after]
        if not len(candidates):
            where = "" if after < 0 else f" after frame {after}"
            raise refuse(f"no grasp of block {k}: the gripper never closes{where} (width never falls to {HALF_OPEN} m)")
        near = candidates[xy_distance(candidates, k) <= GRASP_XY_TOLERANCE]
        if not len(near):
            closest = candidates[np.argmin(xy_distance(candidates, k))]
            raise refuse(
                f"no grasp of block {k}: the gripper closes at frames {', '.join(map(str, candidates[:6]))}, "
                f"never within {GRASP_XY_TOLERANCE} m (x, y) of the block's recorded start {_fmt(starts[k])} "
                f"(closest {xy_distance(np.array([closest]), k)[0]:.3f} m, frame {closest})"
            )
        return int(near[0])

    if task == "push" and style is None:
        style = "pickup" if (width > HALF_OPEN).any() else "drag"
        reasons.append(
            f"style {style}: the gripper {'opens' if style == 'pickup' else 'never opens'} "
            f"(width {'reaches' if style == 'pickup' else 'stays below'} {HALF_OPEN} m)"
        )

    # 1. The first contact with block 0 and the z offset.
    if style == "drag":
        near = np.flatnonzero(np.linalg.norm(raw[:, :2] - starts[0, :2], axis=1) <= GRASP_XY_TOLERANCE)
        if not len(near):
            closest = np.linalg.norm(raw[:, :2] - starts[0, :2], axis=1).min()
            raise refuse(
                f"the hand never comes within {GRASP_XY_TOLERANCE} m (x, y) of the block's recorded start "
                f"{_fmt(starts[0])} (closest {closest:.3f} m)"
            )
        # The drag's contact height: the lowest the hand gets over the block; contact is the first frame there.
        contact_z = raw[near, 2].min()
        contact = int(near[np.flatnonzero(raw[near, 2] <= contact_z + 1e-9)[0]])
        z_offset = starts[0, 2] + DRAG_HEIGHT_ABOVE_CENTRE - contact_z
        events["contact"] = contact
        reasons.append(
            f"contact at frame {contact}: the hand's lowest over the block, z {contact_z:.3f} m; "
            f"z offset {z_offset:+.3f} m puts it {DRAG_HEIGHT_ABOVE_CENTRE} m above the block's centre"
        )
    else:
        contact = grasp_of(0, -1)
        contact_z = raw[contact, 2]
        z_offset = starts[0, 2] - contact_z
        events["grasp_0"] = contact
        reasons.append(
            f"grasp of block 0 at frame {contact}: the width falls to {HALF_OPEN} m with the hand "
            f"{xy_distance(np.array([contact]), 0)[0]:.3f} m (x, y) from the block, at z {contact_z:.3f} m; "
            f"z offset {z_offset:+.3f} m puts the grasp at the block's centre height {starts[0, 2]:.3f} m"
        )
    z_offset = round(float(z_offset), 3)
    if abs(z_offset) > MAX_Z_OFFSET:
        raise refuse(
            f"the {'contact' if style == 'drag' else 'grasp'} at frame {contact} is at z {contact_z:.3f} m, "
            f"{abs(z_offset):.3f} m from the block's height (more than {MAX_Z_OFFSET} m: not at the block)"
        )
    position = raw + [0.0, 0.0, z_offset]

    # 2. The trim start: where the final approach to block 0 begins.
    distance = np.linalg.norm(position[: contact + 1] - starts[0], axis=1)
    outside = np.flatnonzero(distance > APPROACH_RADIUS)
    trim_start = int(outside[-1]) + 1 if len(outside) else 0
    trim_start = min(trim_start, contact)
    reasons.append(
        f"trim start {trim_start}: the hand is {distance[trim_start]:.3f} m from block 0 and stays within "
        f"{APPROACH_RADIUS} m of it until the {'contact' if style == 'drag' else 'grasp'} "
        f"(speed there {_speed(position, trim_start):.2f} cm/frame"
        + (", the recording's first frame" if trim_start == 0 else "")
        + ")"
    )

    # 3. The task's events after the first contact, the segments and when it is done.
    segment_frames: dict[str, int] = {}
    latest_end = n - 1

    def arrival(k: int, after: int, before: int, what: str) -> int:
        d = np.linalg.norm(position[after : before + 1] - goals[k], axis=1)
        inside = np.flatnonzero(d < spec.distance_threshold)
        if not len(inside):
            best = after + int(np.argmin(d))
            raise refuse(
                f"block {k} never reaches its goal: {what} the hand never comes within "
                f"{spec.distance_threshold} m of the recorded goal {_fmt(goals[k])} "
                f"(closest {d.min():.3f} m, frame {best})"
            )
        # Done where the hand is as close to the goal as it gets (within the 1 cm rounding), not
        # where it first enters the tolerance: the user's final placing is part of the task.
        return after + int(np.flatnonzero(d <= d.min() + 0.01)[0])

    def first_opening(after: int) -> int | None:
        later = opening[opening > after]
        return int(later[0]) if len(later) else None

    if task == "pick_and_place" or (task == "push" and style == "pickup"):
        release = first_opening(contact)
        carry_end = release if release is not None else n - 1
        done = arrival(0, contact, carry_end, "between the grasp and the release," if release else "after the grasp")
        events["at_goal_0"] = done
        if task == "pick_and_place":
            # The place is in the air: a release drops the block, so the path must end before it.
            segment_frames["z_start"] = contact
            reasons.append(
                f"z_start {contact}: the grasp (the lift starts there; z is rescaled from it on, so the "
                f"lift keeps the recorded grasp height and carries the block to the new goal's height)"
            )
            if release is not None:
                latest_end = release - 1
                events["release_0"] = release
        elif release is not None:
            events["release_0"] = release
        reasons.append(
            f"block 0 at its goal from frame {done} (hand within {spec.distance_threshold} m of {_fmt(goals[0])})"
            + (f"; released at frame {release}" if release is not None else "")
        )
    elif task == "push":  # drag
        done = arrival(0, contact, n - 1, "after the contact")
        events["at_goal_0"] = done
        reasons.append(f"block 0 at its goal from frame {done} (hand within {spec.distance_threshold} m of {_fmt(goals[0])})")
    else:  # stack: block 0 to its goal, released; block 1 grasped, onto block 0, released
        release_0 = first_opening(contact)
        if release_0 is None:
            raise refuse("block 0 is never released: the gripper never opens after its grasp")
        at_goal = arrival(0, contact, release_0, "before its release")
        d_release = np.linalg.norm(position[release_0] - goals[0])
        if d_release >= spec.distance_threshold:
            raise refuse(
                f"block 0 is released at frame {release_0} {d_release:.3f} m from its goal {_fmt(goals[0])} "
                f"(more than {spec.distance_threshold} m)"
            )
        grasp_1 = grasp_of(1, release_0)
        release_1 = first_opening(grasp_1)
        carry_end = release_1 if release_1 is not None else n - 1
        done = arrival(1, grasp_1, carry_end, "between its grasp and release,")
        segment_frames["switch"] = release_0
        events.update(grasp_0=contact, at_goal_0=at_goal, release_0=release_0, grasp_1=grasp_1, at_goal_1=done)
        if release_1 is not None:
            events["release_1"] = release_1
            done = max(done, release_1)
        reasons.append(
            f"switch {release_0}: block 0 released {d_release:.3f} m from its goal (the width rises to {HALF_OPEN} m); "
            f"block 1 grasped at {grasp_1}, at its goal from {events['at_goal_1']}"
            + (f", released at {release_1}" if release_1 is not None else " (never released)")
        )

    # 4. The trim end: the hand stopped after the task was done, plus a short hold.
    rest = _rest_frame(position, done)
    trim_end = min(rest + END_HOLD_FRAMES, latest_end, n - 1)
    trim_end = max(trim_end, done, max(segment_frames.values(), default=trim_start) + 1)
    events["rest"] = rest
    reasons.append(
        f"trim end {trim_end}: the task is done at frame {done}, the hand has stopped at {rest} "
        f"(moves <= {REST_DISTANCE * 100:.0f} cm over {REST_WINDOW} frames), {END_HOLD_FRAMES} frames of hold kept"
        + (f"; capped before the release at {latest_end + 1}" if latest_end < n - 1 and trim_end == latest_end else "")
        + f" ({n - 1 - trim_end} of {n} frames cut at the end)"
    )
    return AutoCut(trim_start, int(trim_end), z_offset, segment_frames, style, events, reasons)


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


def _shipped_for(path: Path, task: str, style: str | None) -> Recording | None:
    """The shipped recording ``path`` is (same bytes) if it is one of ``task`` (and ``style``), else None."""
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    for recording in SHIPPED_DEMOS.values():
        if (recording.task == task and style in (None, recording.style) and recording.path.exists()
                and hashlib.sha256(recording.path.read_bytes()).hexdigest() == digest):
            return recording
    return None


def import_oculus(
    path: str | os.PathLike,
    task: str,
    style: str | None = None,
    *,
    cut: str | None = None,
    trim_start: int | None = None,
    trim_end: int | None = None,
    z_offset: float | None = None,
    segment_frames: dict[str, int] | None = None,
) -> Demonstration:
    """Import a VR recording of ``task`` as a Demonstration in the sim world frame.

    ``cut``: where the values of the cut (trim start, trim end, z offset,
    segment frames) come from. "authors": the shipped recording of the same
    task and ``style`` (push: "pickup" or "drag"), as the authors cut it.
    "auto": found from this recording and the task's recorded scene
    (``auto_cut``; raises DemoFormatError naming what the recording lacks).
    None (default): "authors" for one of the four shipped files imported as
    its own task, "auto" for any other file. Keyword arguments override
    single values of either. ``trim_end`` is the last frame used
    (inclusive). The chosen cut is stored in ``source``.
    """
    path = Path(path)
    rows = read_vr_frames(path)
    if cut is None:
        cut = "authors" if _shipped_for(path, task, style) is not None else "auto"
    if cut == "authors":
        recording = _shipped_for(path, task, style) or _find_recording(task, style)
        style = recording.style
        chosen = AutoCut(
            trim_start=recording.trim_start,
            trim_end=len(rows) - 1,
            z_offset=recording.z_offset,
            segment_frames=dict(recording.segment_frames),
            style=recording.style,
        )
        authors_z_offset = recording.authors_z_offset
    elif cut == "auto":
        if task not in RECORDING_SCENES:
            raise ValueError(f"no recording scene for task {task!r}; known: {', '.join(RECORDING_SCENES)}")
        if style is not None and task == "push" and style not in ("pickup", "drag"):
            _find_recording(task, style)  # raises: unknown style
        chosen = auto_cut(path, rows, task, style)
        style = chosen.style
        authors_z_offset = None
    else:
        raise ValueError(f"cut must be 'auto', 'authors' or None, got {cut!r}")
    overridden = {
        name: value
        for name, value in (
            ("trim_start", trim_start),
            ("trim_end", trim_end),
            ("z_offset", z_offset),
            ("segment_frames", segment_frames),
        )
        if value is not None
    }
    trim_start = chosen.trim_start if trim_start is None else trim_start
    trim_end = chosen.trim_end if trim_end is None else trim_end
    z_offset = chosen.z_offset if z_offset is None else z_offset
    segment_frames = chosen.segment_frames if segment_frames is None else segment_frames

    if not 0 <= trim_start < len(rows) - 1:
        raise DemoFormatError(path, f"trim start {trim_start} leaves fewer than 2 of the {len(rows)} frames")
    if not trim_start < trim_end < len(rows):
        raise DemoFormatError(path, f"trim end {trim_end} is outside frames {trim_start + 1}..{len(rows) - 1}")
    segments = {}
    for name, frame in segment_frames.items():
        if not trim_start <= frame <= trim_end:
            raise DemoFormatError(
                path, f"segment {name!r} at frame {frame} is outside frames {trim_start}..{trim_end}"
            )
        segments[name] = frame - trim_start
    kept = rows[trim_start : trim_end + 1]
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
            "style": style,
            "n_frames_in_file": len(rows),
            "cut": cut,
            "trim_start": trim_start,
            "trim_end": trim_end,
            "z_offset": z_offset,
            "authors_z_offset": authors_z_offset,
            "segment_frames": dict(segment_frames),
            "overridden": sorted(overridden),
            "cut_events": dict(chosen.events),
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
    demo = import_oculus(recording.path, recording.task, recording.style, cut="authors")
    demo.source["shipped_name"] = name
    return demo
