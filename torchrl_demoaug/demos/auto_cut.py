"""The automatic cut: trim start and end, z offset and segment frames found from a Quest recording itself.

``auto_cut`` reads the recording against the task's recorded scene
(``RECORDING_SCENES``): it finds the first contact with block 0 (a grasp,
a drag's contact, or where a push from behind starts), which sets the z offset and the trim start, then the
task's own events after it (``_push_pickup``, ``_push_drag``,
``_push_behind``, ``_pick_and_place``, ``_stack``), which set the segments and when the task
is done, and last the trim end. Each event finder is a function of its own;
each refusal names the file and what the recording lacks. See docs/DEMOS.md,
"The automatic cut".
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from torchrl_demoaug.demos.format import DemoFormatError
from torchrl_demoaug.demos.recordings import RECORDING_SCENES
from torchrl_demoaug.demos.vr_reader import MAX_FINGER, vr_to_sim
from torchrl_demoaug.robot import MAX_GRIPPER_WIDTH
from torchrl_demoaug.tasks import make_task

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
# A push from behind (demos/behind.py): the hand pushes the block ahead of it at the block's height, the
# frames within PUSH_HEIGHT_BAND of the hand's lowest (the recordings' 1 cm rounding and a hand that
# rises a little while it pushes), and ends short of the goal by the block's half width and a finger's
# thickness (4-5 cm in the authors' test53, test73, test75, test77); up to BEHIND_REACH is still a push.
# Where the push starts, the hand must be behind the block's recorded start as it is behind the goal at
# the end, to BEHIND_CONTACT_TOLERANCE: the block is 4 cm wide and turns while it is pushed (test77: 3.2 cm).
PUSH_HEIGHT_BAND = 0.02
BEHIND_REACH = 0.08
BEHIND_CONTACT_TOLERANCE = 0.04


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


@dataclass(frozen=True, eq=False)
class _Frames:
    """One recording as the cut reads it, with the scene it was recorded in.

    ``hand``: the hand's position in the sim frame, before any z offset;
    ``closing`` / ``opening``: the frames where the gripper closes and opens
    (``_crossings``); ``goal_tolerance``: the task's success distance.
    """

    path: Path
    task: str
    hand: np.ndarray
    closing: np.ndarray
    opening: np.ndarray
    starts: np.ndarray
    goals: np.ndarray
    goal_tolerance: float

    @property
    def last(self) -> int:
        return len(self.hand) - 1

    def refuse(self, what: str) -> DemoFormatError:
        return DemoFormatError(self.path, f"not a {self.task} recording the importer can cut: {what}")

    def xy_distance(self, frames: np.ndarray, k: int) -> np.ndarray:
        """The hand's distance in x, y from block ``k``'s recorded start at ``frames``."""
        return np.linalg.norm(self.hand[frames, :2] - self.starts[k, :2], axis=-1)


class _TaskEvents(NamedTuple):
    """What a task's events after the first contact decide, with the events and reasons found.

    ``done``: the frame the task is done; ``latest_end``: the last frame the
    cut may keep; ``segment_frames``: the segment markers (file frames).
    """

    done: int
    latest_end: int
    segment_frames: dict[str, int]
    events: dict[str, int]
    reasons: list[str]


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
    """The first frame from ``after`` on at which the hand has stopped (moves <= REST_DISTANCE over REST_WINDOW
    frames)."""
    for t in range(after, len(position) - REST_WINDOW):
        span = position[t : t + REST_WINDOW + 1]
        if np.linalg.norm(span - span[0], axis=1).max() <= REST_DISTANCE:
            return t
    return len(position) - 1


def _fmt(xyz) -> str:
    return "(" + ", ".join(f"{v:.2f}" for v in xyz) + ")"


# -- the event finders ----------------------------------------------------------------


def _grasp_after(frames: _Frames, k: int, after: int) -> int:
    """The first grasp of block ``k`` after frame ``after`` (-1: from the start): the gripper closes within
    GRASP_XY_TOLERANCE (x, y) of the block's recorded start."""
    candidates = frames.closing[frames.closing > after]
    if not len(candidates):
        where = "" if after < 0 else f" after frame {after}"
        raise frames.refuse(
            f"no grasp of block {k}: the gripper never closes{where} (width never falls to {HALF_OPEN} m)"
        )
    near = candidates[frames.xy_distance(candidates, k) <= GRASP_XY_TOLERANCE]
    if not len(near):
        closest = candidates[np.argmin(frames.xy_distance(candidates, k))]
        raise frames.refuse(
            f"no grasp of block {k}: the gripper closes at frames {', '.join(map(str, candidates[:6]))}, "
            f"never within {GRASP_XY_TOLERANCE} m (x, y) of the block's recorded start {_fmt(frames.starts[k])} "
            f"(closest {frames.xy_distance(np.array([closest]), k)[0]:.3f} m, frame {closest})"
        )
    return int(near[0])


def lowest_over(hand: np.ndarray, start: np.ndarray, band: float = 1e-9) -> int | None:
    """A drag's contact: the first frame at which ``hand [F, 3]`` is within GRASP_XY_TOLERANCE (x, y) of the
    block's ``start`` and within ``band`` of the lowest it gets there; None if it never comes that near."""
    near = np.flatnonzero(np.linalg.norm(hand[:, :2] - start[:2], axis=1) <= GRASP_XY_TOLERANCE)
    if not len(near):
        return None
    return int(near[np.flatnonzero(hand[near, 2] <= hand[near, 2].min() + band)[0]])


def _drag_contact(frames: _Frames) -> tuple[int, float]:
    """A drag's contact with block 0 and the hand's height there."""
    contact = lowest_over(frames.hand, frames.starts[0])
    if contact is None:
        closest = np.linalg.norm(frames.hand[:, :2] - frames.starts[0, :2], axis=1).min()
        raise frames.refuse(
            f"the hand never comes within {GRASP_XY_TOLERANCE} m (x, y) of the block's recorded start "
            f"{_fmt(frames.starts[0])} (closest {closest:.3f} m)"
        )
    return contact, frames.hand[contact, 2]


def _trim_start(position: np.ndarray, contact: int, start: np.ndarray) -> tuple[int, float]:
    """The first frame of the final approach to the block at ``start`` and the hand's distance from it there."""
    distance = np.linalg.norm(position[: contact + 1] - start, axis=1)
    outside = np.flatnonzero(distance > APPROACH_RADIUS)
    trim_start = int(outside[-1]) + 1 if len(outside) else 0
    trim_start = min(trim_start, contact)
    return trim_start, distance[trim_start]


def _arrival(frames: _Frames, position: np.ndarray, k: int, after: int, before: int, what: str) -> int:
    """The frame from which block ``k`` is at its goal, carried by the hand between frames ``after`` and
    ``before``; ``what`` says in the refusal which stretch that is."""
    d = np.linalg.norm(position[after : before + 1] - frames.goals[k], axis=1)
    inside = np.flatnonzero(d < frames.goal_tolerance)
    if not len(inside):
        best = after + int(np.argmin(d))
        raise frames.refuse(
            f"block {k} never reaches its goal: {what} the hand never comes within "
            f"{frames.goal_tolerance} m of the recorded goal {_fmt(frames.goals[k])} "
            f"(closest {d.min():.3f} m, frame {best})"
        )
    # Done where the hand is as close to the goal as it gets (within the 1 cm rounding), not
    # where it first enters the tolerance: the user's final placing is part of the task.
    return after + int(np.flatnonzero(d <= d.min() + 0.01)[0])


def _first_opening(frames: _Frames, after: int) -> int | None:
    """The first frame after ``after`` where the gripper opens, None if it never does."""
    later = frames.opening[frames.opening > after]
    return int(later[0]) if len(later) else None


def _trim_end(position: np.ndarray, done: int, latest_end: int, last_marker: int) -> tuple[int, int]:
    """The trim end and the frame the hand has stopped at: END_HOLD_FRAMES after the hand stopped once the task was
    done (``done``), no later than ``latest_end``, but never before ``done`` nor at or before ``last_marker`` (the
    last segment marker, or the trim start)."""
    rest = _rest_frame(position, done)
    trim_end = min(rest + END_HOLD_FRAMES, latest_end, len(position) - 1)
    return max(trim_end, done, last_marker + 1), rest


def _low_path_end(frames: _Frames) -> tuple[np.ndarray, int, np.ndarray]:
    """The frames of the hand's low path, the one of them nearest the goal (x, y) and how far short of the
    goal the hand is there (the vector to the goal, x, y)."""
    low = np.flatnonzero(frames.hand[:, 2] <= frames.hand[:, 2].min() + PUSH_HEIGHT_BAND)
    to_goal = np.linalg.norm(frames.hand[low, :2] - frames.goals[0, :2], axis=1)
    end = int(low[np.flatnonzero(to_goal <= to_goal.min() + 0.01)[0]])
    return low, end, frames.goals[0, :2] - frames.hand[end, :2]


def _push_from_behind(frames: _Frames) -> tuple[int, int, float]:
    """A push from behind: the frames the push starts and ends (``push_start``, ``push_end``) and how far
    short of the goal (x, y) the hand ends. The end is where the hand's low path comes closest to the
    goal; the start, the low frame before it where the hand is behind the block's start as it is behind
    the goal at the end."""
    low, end, short = _low_path_end(frames)
    if np.linalg.norm(short) > BEHIND_REACH:
        raise frames.refuse(
            f"block 0 never reaches its goal: the hand's low path (within {PUSH_HEIGHT_BAND} m of its lowest) "
            f"comes no nearer than {np.linalg.norm(short):.3f} m (x, y) to the recorded goal {_fmt(frames.goals[0])} "
            f"(frame {end}), farther than a push from behind leaves it ({BEHIND_REACH} m)"
        )
    before = low[low <= end]
    misfit = np.linalg.norm(frames.hand[before, :2] + short - frames.starts[0, :2], axis=1)
    if misfit.min() > BEHIND_CONTACT_TOLERANCE:
        raise frames.refuse(
            f"no push of block 0: the hand ends {_fmt(short)} m short of the goal, but before that it is never "
            f"as far behind the block's recorded start {_fmt(frames.starts[0])} (closest {misfit.min():.3f} m "
            f"off, more than {BEHIND_CONTACT_TOLERANCE} m)"
        )
    return int(before[np.argmin(misfit)]), end, float(np.linalg.norm(short))


def _push_style(frames: _Frames, width: np.ndarray) -> tuple[str, str]:
    """A push recording's style and why: ``pickup`` (the fingers open and close on the block), ``drag`` (never
    open, the hand's low path reaches the goal) or ``behind`` (the hand pushes the block ahead of it)."""
    if (width > HALF_OPEN).any():
        if (frames.xy_distance(frames.closing, 0) <= GRASP_XY_TOLERANCE).any():
            return "pickup", f"style pickup: the gripper opens (width reaches {HALF_OPEN} m)"
        return "behind", (f"style behind: the gripper opens but never closes within {GRASP_XY_TOLERANCE} m (x, y) "
                          f"of the block: the hand pushes it")
    short = float(np.linalg.norm(_low_path_end(frames)[2]))
    # Ending farther short than a push leaves it: no push from behind either; the drag's checks say what is missing.
    if short <= GRASP_XY_TOLERANCE or short > BEHIND_REACH:
        return "drag", f"style drag: the gripper never opens (width stays below {HALF_OPEN} m)"
    return "behind", (f"style behind: the gripper never opens and its low path ends {short:.3f} m short of the goal: "
                      f"the hand pushes the block ahead of it")


# -- each task's events after the first contact ----------------------------------------


def _carry_to_goal(frames: _Frames, position: np.ndarray, grasp: int) -> tuple[int, int | None]:
    """Block 0 carried from its grasp: the frame it is at its goal and the release (None: never released)."""
    release = _first_opening(frames, grasp)
    carry_end = release if release is not None else frames.last
    what = "between the grasp and the release," if release is not None else "after the grasp"
    return _arrival(frames, position, 0, grasp, carry_end, what), release


def _at_goal_reason(frames: _Frames, done: int, release: int | None = None) -> str:
    return (
        f"block 0 at its goal from frame {done} (hand within {frames.goal_tolerance} m of {_fmt(frames.goals[0])})"
        + (f"; released at frame {release}" if release is not None else "")
    )


def _push_pickup(frames: _Frames, position: np.ndarray, grasp: int) -> _TaskEvents:
    """Push, picked up: block 0 carried from its grasp to the goal, where it may be released."""
    done, release = _carry_to_goal(frames, position, grasp)
    events = {"at_goal_0": done}
    if release is not None:
        events["release_0"] = release
    return _TaskEvents(done, frames.last, {}, events, [_at_goal_reason(frames, done, release)])


def _push_drag(frames: _Frames, position: np.ndarray, contact: int) -> _TaskEvents:
    """Push, dragged: block 0 slid by the closed fingers from the contact to the goal."""
    done = _arrival(frames, position, 0, contact, frames.last, "after the contact")
    return _TaskEvents(done, frames.last, {}, {"at_goal_0": done}, [_at_goal_reason(frames, done)])


def _push_behind(frames: _Frames, position: np.ndarray, contact: int) -> _TaskEvents:
    """Push from behind: block 0 pushed ahead of the hand from ``push_start`` (``contact``) to the goal."""
    _, end, short = _push_from_behind(frames)
    reason = (f"block 0 at its goal from frame {end}: the hand's low path ends {short:.3f} m (x, y) short of "
              f"{_fmt(frames.goals[0])}, behind the block")
    return _TaskEvents(end, frames.last, {"push_start": contact, "push_end": end}, {"at_goal_0": end}, [reason])


def _pick_and_place(frames: _Frames, position: np.ndarray, grasp: int) -> _TaskEvents:
    """Pick-and-place: block 0 lifted from its grasp and carried to the goal in the air."""
    done, release = _carry_to_goal(frames, position, grasp)
    events = {"at_goal_0": done}
    z_start_reason = (
        f"z_start {grasp}: the grasp (the lift starts there; z is rescaled from it on, so the "
        f"lift keeps the recorded grasp height and carries the block to the new goal's height)"
    )
    # The place is in the air: a release drops the block, so the path must end before it.
    latest_end = frames.last
    if release is not None:
        latest_end = release - 1
        events["release_0"] = release
    reasons = [z_start_reason, _at_goal_reason(frames, done, release)]
    return _TaskEvents(done, latest_end, {"z_start": grasp}, events, reasons)


def _stack(frames: _Frames, position: np.ndarray, grasp_0: int) -> _TaskEvents:
    """Stack: block 0 to its goal, released; block 1 grasped, onto block 0, released."""
    release_0 = _first_opening(frames, grasp_0)
    if release_0 is None:
        raise frames.refuse("block 0 is never released: the gripper never opens after its grasp")
    at_goal_0 = _arrival(frames, position, 0, grasp_0, release_0, "before its release")
    d_release = np.linalg.norm(position[release_0] - frames.goals[0])
    if d_release >= frames.goal_tolerance:
        raise frames.refuse(
            f"block 0 is released at frame {release_0} {d_release:.3f} m from its goal {_fmt(frames.goals[0])} "
            f"(more than {frames.goal_tolerance} m)"
        )
    grasp_1 = _grasp_after(frames, 1, release_0)
    release_1 = _first_opening(frames, grasp_1)
    carry_end = release_1 if release_1 is not None else frames.last
    at_goal_1 = _arrival(frames, position, 1, grasp_1, carry_end, "between its grasp and release,")
    events = {"grasp_0": grasp_0, "at_goal_0": at_goal_0, "release_0": release_0, "grasp_1": grasp_1,
              "at_goal_1": at_goal_1}
    done = at_goal_1
    if release_1 is not None:
        events["release_1"] = release_1
        done = max(done, release_1)
    reason = (
        f"switch {release_0}: block 0 released {d_release:.3f} m from its goal (the width rises to {HALF_OPEN} m); "
        f"block 1 grasped at {grasp_1}, at its goal from {at_goal_1}"
        + (f", released at {release_1}" if release_1 is not None else " (never released)")
    )
    return _TaskEvents(done, frames.last, {"switch": release_0}, events, [reason])


def auto_cut(path: str | os.PathLike, rows: np.ndarray, task: str, style: str | None = None) -> AutoCut:
    """Find the cut of a recording of ``task`` from its frames ``rows [F, 4]`` and the task's recorded scene.

    Raises DemoFormatError (naming ``path`` and what is missing) for a
    recording that never grasps a block, never gets it to its goal or
    drops it on the way.
    """
    path = Path(path)
    goal_tolerance = make_task(task).distance_threshold
    starts, goals = (np.asarray(v, dtype=np.float64) for v in RECORDING_SCENES[task])
    hand = vr_to_sim(rows[:, :3])
    width = 2.0 * np.clip(rows[:, 3], 0.0, MAX_FINGER)
    frames = _Frames(path, task, hand, *_crossings(width), starts, goals, goal_tolerance)
    reasons: list[str] = []

    if task == "push" and style is None:
        style, why = _push_style(frames, width)
        reasons.append(why)

    # 1. The first contact with block 0 and the z offset.
    if style == "behind":
        contact, _, _ = _push_from_behind(frames)
        contact_z = hand[contact, 2]
        z_offset = starts[0, 2] - contact_z
        events = {"contact": contact}
        reasons.append(
            f"push from frame {contact}: the hand behind the block's start as it is behind the goal at the end, "
            f"at z {contact_z:.3f} m; z offset {z_offset:+.3f} m pushes at the block's centre height {starts[0, 2]:.3f} m"
        )
    elif style == "drag":
        contact, contact_z = _drag_contact(frames)
        z_offset = starts[0, 2] + DRAG_HEIGHT_ABOVE_CENTRE - contact_z
        events = {"contact": contact}
        reasons.append(
            f"contact at frame {contact}: the hand's lowest over the block, z {contact_z:.3f} m; "
            f"z offset {z_offset:+.3f} m puts it {DRAG_HEIGHT_ABOVE_CENTRE} m above the block's centre"
        )
    else:
        contact = _grasp_after(frames, 0, after=-1)
        contact_z = hand[contact, 2]
        z_offset = starts[0, 2] - contact_z
        events = {"grasp_0": contact}
        reasons.append(
            f"grasp of block 0 at frame {contact}: the width falls to {HALF_OPEN} m with the hand "
            f"{frames.xy_distance(np.array([contact]), 0)[0]:.3f} m (x, y) from the block, at z {contact_z:.3f} m; "
            f"z offset {z_offset:+.3f} m puts the grasp at the block's centre height {starts[0, 2]:.3f} m"
        )
    z_offset = round(float(z_offset), 3)
    if abs(z_offset) > MAX_Z_OFFSET:
        raise frames.refuse(
            f"the {'grasp' if 'grasp_0' in events else 'contact'} at frame {contact} is at z {contact_z:.3f} m, "
            f"{abs(z_offset):.3f} m from the block's height (more than {MAX_Z_OFFSET} m: not at the block)"
        )
    position = hand + [0.0, 0.0, z_offset]

    # 2. The trim start: where the final approach to block 0 begins.
    trim_start, distance = _trim_start(position, contact, starts[0])
    reasons.append(
        f"trim start {trim_start}: the hand is {distance:.3f} m from block 0 and stays within "
        f"{APPROACH_RADIUS} m of it until the {'grasp' if 'grasp_0' in events else 'contact'} "
        f"(speed there {_speed(position, trim_start):.2f} cm/frame"
        + (", the recording's first frame" if trim_start == 0 else "")
        + ")"
    )

    # 3. The task's events after the first contact, the segments and when it is done.
    if task == "push":
        after_contact = {"pickup": _push_pickup, "behind": _push_behind}.get(style, _push_drag)
    else:
        after_contact = _pick_and_place if task == "pick_and_place" else _stack
    done, latest_end, segment_frames, task_events, task_reasons = after_contact(frames, position, contact)
    events.update(task_events)
    reasons += task_reasons

    # 4. The trim end: the hand stopped after the task was done, plus a short hold.
    trim_end, rest = _trim_end(position, done, latest_end, max(segment_frames.values(), default=trim_start))
    events["rest"] = rest
    reasons.append(
        f"trim end {trim_end}: the task is done at frame {done}, the hand has stopped at {rest} "
        f"(moves <= {REST_DISTANCE * 100:.0f} cm over {REST_WINDOW} frames), {END_HOLD_FRAMES} frames of hold kept"
        + (
            f"; capped before the release at {latest_end + 1}"
            if latest_end < frames.last and trim_end == latest_end
            else ""
        )
        + f" ({frames.last - trim_end} of {len(rows)} frames cut at the end)"
    )
    return AutoCut(trim_start, int(trim_end), z_offset, segment_frames, style, events, reasons)
