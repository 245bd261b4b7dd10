"""Import the paper's Meta Quest 2 recordings, exactly as the authors published them.

``import_oculus`` reads a recording (``vr_reader``), maps it into the sim
world frame (``sim = [z, -x, y]``), doubles ``finger`` into a width,
applies the recording's cut (trim start and end, z offset, segment
frames), converts the segment frames into waypoint indices, and attaches
the scene the recording was made in (``recordings.RECORDING_SCENES``:
where the blocks and goals were). The cut is the authors' for the four
shipped recordings (``recordings.SHIPPED_DEMOS``) and, for any other file,
found from the recording itself (``auto_cut``). A path that never visits
its task's blocks and goals is refused. See docs/DEMOS.md.
"""

from __future__ import annotations

import hashlib
import itertools
import math
import os
from pathlib import Path

import numpy as np

from torchrl_demoaug.demos.auto_cut import AutoCut, auto_cut
from torchrl_demoaug.demos.behind import pushed_offsets, pushes_from_behind
from torchrl_demoaug.demos.format import DemoFormatError, Demonstration
from torchrl_demoaug.demos.recordings import RECORDING_SCENES, SHIPPED_DEMOS, find_recording, shipped_for
from torchrl_demoaug.demos.vr_reader import MAX_FINGER, read_vr_frames, vr_to_sim
from torchrl_demoaug.robot import MAX_GRIPPER_WIDTH

# A VR recording must pass this close to where each block was and where it had
# to go; a recording of another task does not (docs/DEMOS.md, "Importer").
SCENE_TOLERANCE = 0.03


def _check_scene(path: Path, demo: Demonstration) -> None:
    """Refuse a recording that never visits its blocks' starts (gripper closed) and goals: another task's file.

    What visits them is the block's carrier: the hand, or for a push from behind the point ahead of the
    hand where the block is (demos/behind.py), whatever the fingers do. A pushed block slides on the table,
    so for push only x, y count: the hand's height over the goal does not move the block."""
    # One block per segment: stack's "switch" splits the path between its two blocks.
    bounds = [0, demo.segments["switch"], demo.n_frames] if len(demo.goals) == 2 else [0, demo.n_frames]
    axes = 2 if demo.task == "push" else 3
    behind = pushes_from_behind(demo)
    carrier = demo.waypoints[:, :3].copy()
    if behind:
        carrier[:, :2] += pushed_offsets(demo)
    for k, (first, last) in enumerate(itertools.pairwise(bounds)):
        part = demo.waypoints[first:last]
        carried = carrier[first:last, :axes]
        held = carried if behind else carried[part[:, 3] < MAX_GRIPPER_WIDTH / 2]
        to_start = np.linalg.norm(held - demo.object_starts[k, :axes], axis=1).min() if len(held) else math.inf
        to_goal = np.linalg.norm(carried - demo.goals[k, :axes], axis=1).min()
        start = "start" if behind else "start (with the gripper closed)"
        for what, distance in ((start, to_start), ("goal", to_goal)):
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
    cut: str | None = None,
    trim_start: int | None = None,
    trim_end: int | None = None,
    z_offset: float | None = None,
    segment_frames: dict[str, int] | None = None,
) -> Demonstration:
    """Import a VR recording of ``task`` as a Demonstration in the sim world frame.

    ``cut``: where the values of the cut (trim start, trim end, z offset,
    segment frames) come from. "authors": the shipped recording of the same
    task and ``style`` (push: "pickup" or "drag"), as the authors cut it;
    ``style`` "behind" (push, the hand pushing the block ahead of it) has no
    shipped recording and is cut automatically.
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
        cut = "authors" if shipped_for(path, task, style) is not None else "auto"
    if cut == "authors":
        recording = shipped_for(path, task, style) or find_recording(task, style)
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
        if style is not None and task == "push" and style not in ("pickup", "drag", "behind"):
            find_recording(task, style)  # raises: unknown style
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
