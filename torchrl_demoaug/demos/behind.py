"""A push from behind: the hand moves the block ahead of it along the table, never over it.

A drag (push_drag) presses the closed fingers onto the block's top face, so the hand's path
is the block's. A person who pushes the block from behind (fingers open or closed) keeps the
hand a block's half width and a finger's thickness short of it: the authors' recordings test53,
test73, test75 and test77 end 4-5 cm short of the goal. Such a demonstration marks where the
push starts and ends (the segments ``push_start`` and ``push_end``, waypoint indices); the block
is then where the hand is plus an offset, the block's recorded start minus the hand at
``push_start`` before the push and its recorded goal minus the hand at ``push_end`` after it,
blended by the frame between the two. The augmentation rescales that pushed point (eq. 1-3) and
puts the hand behind it again, with the offset turned as the new push is turned from the
recorded one (``augment.rescale``).

That path is open loop: a block pushed by the fingers turns and slides along them, and the hand
goes on along the planned line without it; coming down on the way, the hand can land on the
block. ``steered`` closes the loop (the tracking option ``steer_push``): the hand comes down only
once it is behind the block, and from the push's start on it is put behind where the block is
now, on the line from the block to its goal, pressed in by as far as the block lags its planned
progress.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from torchrl_demoaug.demos.format import Demonstration

PUSH_SEGMENTS = ("push_start", "push_end")
# The most the steered hand is pressed into the block (m) at the paper's position gain of 10: half
# the action's range. At another gain the press is scaled to ask for the same action (at 20 the
# unscaled press tipped the block over in 90 to 150 of 512 attempts, docs/BENCHMARKS.md).
MAX_PRESS = 0.05
PRESS_GAIN = 10.0
# Within this of its goal (m) the block is left where it is: the hand holds still. Pushing on, the
# hand overshot, or was sent round the block as its line to a goal that near swung with every
# millimetre it slid (test73's traced failures). The task's 5 cm less the centimetre or so a block
# slides on after the hand stops.
SETTLE_RADIUS = 0.04
# The hand pushes no lower than the block's centre (m): lower, the fingertips drag on the table and
# stick there (test73 is recorded pushing at 1 cm; docs/BENCHMARKS.md, "The steered push").
MIN_PUSH_HEIGHT = 0.02
# The hand is behind the block when the block is within this angle (rad) of the hand's push line.
MISALIGNED = np.pi / 6
# The hand comes down to push once within this (m, in x, y) of its place behind the block ...
ARRIVED = 0.015
# ... and until then is held this high (m): a block's top (0.04) and a finger's clearance.
OVER_BLOCK = 0.065
# The fingers' width target while steered: closed. A push recorded with the fingers open leaves the
# block (4 cm) room between fingers 8 cm apart: steered with its recorded width, an open-hand copy of
# test73 (tests/data/open_hand/) kept 11 of 128 attempts, closed 0.887 of 512, as many as test73
# (docs/DEMOS.md, "Path options").
PUSH_WIDTH = 0.0
# The hand presses only once it is down (within this of the push's height, m); coming down or
# going round, it keeps this much farther (m) from the block than it pushes from, so as not to
# land on its edge.
DOWN = 0.01
CLEARANCE = 0.01


def pushes_from_behind(demo: Demonstration) -> bool:
    return demo.task == "push" and all(name in demo.segments for name in PUSH_SEGMENTS)


def pushed_offsets(demo: Demonstration) -> np.ndarray:
    """``[n_frames, 2]``: for each waypoint, where the pushed block is relative to the hand (x, y)."""
    start, end = (demo.segments[name] for name in PUSH_SEGMENTS)
    before = demo.object_starts[0, :2] - demo.waypoints[start, :2]
    after = demo.goals[0, :2] - demo.waypoints[end, :2]
    progress = np.clip((np.arange(demo.n_frames) - start) / max(end - start, 1), 0.0, 1.0)[:, None]
    return (1.0 - progress) * before + progress * after


def turned(offsets: np.ndarray, recorded_span: np.ndarray, new_spans: np.ndarray) -> np.ndarray:
    """``offsets [S, 2]`` turned by the angle from ``recorded_span [2]`` (the recorded push, start to goal)
    to each of ``new_spans [N, 2]``: ``[N, S, 2]``. A new push of no length keeps the recorded direction."""
    angle = np.arctan2(new_spans[:, 1], new_spans[:, 0]) - np.arctan2(recorded_span[1], recorded_span[0])
    angle = np.where(np.linalg.norm(new_spans, axis=-1) > 1e-9, angle, 0.0)
    cos, sin = np.cos(angle)[:, None], np.sin(angle)[:, None]
    x, y = offsets[None, :, 0], offsets[None, :, 1]
    return np.stack([cos * x - sin * y, sin * x + cos * y], axis=-1)


@dataclass(frozen=True)
class PushSchedule:
    """Per episode step: ``approaching`` (before ``push_start``; every later step pushes, to the
    episode's end: a block that is late or off its line is pushed on until it arrives), the share
    of the push the block had made by then as recorded (``progress``) and how far behind it the hand
    was (``standoff``, m in x, y); and the hand's median height while it pushed (m)."""

    approaching: np.ndarray
    progress: np.ndarray
    standoff: np.ndarray
    height: float


def push_schedule(demo: Demonstration, frames: np.ndarray) -> PushSchedule:
    """The schedule of a push from behind over the episode steps that use ``frames`` of it; the push's
    height is the recorded one, at least ``MIN_PUSH_HEIGHT``."""
    start, end = (demo.segments[name] for name in PUSH_SEGMENTS)
    offsets = pushed_offsets(demo)[frames]
    span = demo.goals[0, :2] - demo.object_starts[0, :2]
    pushed = demo.waypoints[frames, :2] + offsets
    progress = np.clip((pushed - demo.object_starts[0, :2]) @ span / max(span @ span, 1e-12), 0.0, 1.0)
    height = max(float(np.median(demo.waypoints[start:end + 1, 2])), MIN_PUSH_HEIGHT)
    return PushSchedule(frames < start, progress, np.linalg.norm(offsets, axis=-1), height)


def steered(targets: np.ndarray, step: np.ndarray, hand: np.ndarray, block: np.ndarray, starts: np.ndarray,
            goals: np.ndarray, schedule: PushSchedule, position_gain: float = PRESS_GAIN) -> np.ndarray:
    """``targets [N, 4]`` of the worlds at ``step [N]``, closed on ``hand [N, 3]`` and ``block [N, 2]``
    (where they are now), the block pushed from ``starts [N, 2]`` to ``goals [N, 2]``:

    - on the way to the push and whenever the hand is not behind the block (more than
      ``MISALIGNED`` off the block's line to its goal), the hand goes to its place behind the block
      over the block's top (rising first where it is low beside it), and comes down only once it
      is there: coming down on the way, it lands on the block or knocks it the wrong way;
    - pushing, the hand is put behind the block on its line to the goal at the push's height,
      pressed in by as far as the block lags its planned place on the line (at most ``MAX_PRESS``),
      times ``PRESS_GAIN / position_gain``;
    - once the block is within ``SETTLE_RADIUS`` of its goal, the hand holds where it is;
    - throughout, the fingers are closed, whatever the recording's width.
    """
    out = targets.copy()
    to_goal = goals - block
    remaining = np.linalg.norm(to_goal, axis=-1)
    direction = to_goal / np.maximum(remaining, 1e-9)[:, None]
    to_block = block - hand[:, :2]
    aligned = (to_block * direction).sum(-1) > np.cos(MISALIGNED) * np.linalg.norm(to_block, axis=-1)
    pushing = ~schedule.approaching[step]
    planned_remaining = (1.0 - schedule.progress[step]) * np.linalg.norm(goals - starts, axis=-1)
    lag = np.clip(remaining - planned_remaining, 0.0, MAX_PRESS) * (PRESS_GAIN / position_gain)
    down = hand[:, 2] < schedule.height + DOWN
    # Pressed once down behind the block; kept a little farther back while coming down or going round.
    press = np.where(aligned & down, lag, -CLEARANCE)
    behind = block + direction * (press - schedule.standoff[step])[:, None]
    out[pushing, :2] = behind[pushing]
    out[pushing, 2] = schedule.height
    settled = pushing & (remaining < SETTLE_RADIUS)
    out[settled, :3] = hand[settled]
    out[:, 3] = PUSH_WIDTH
    placing = (~pushing | ~aligned) & ~settled
    away = np.linalg.norm(out[:, :2] - hand[:, :2], axis=-1) > ARRIVED
    lift = placing & away
    out[lift, 2] = np.maximum(out[lift, 2], OVER_BLOCK)
    rising = lift & (hand[:, 2] < OVER_BLOCK - DOWN)  # low beside the block: up first, then across
    out[rising, :2] = hand[rising, :2]
    return out
