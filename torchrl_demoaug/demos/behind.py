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
"""

from __future__ import annotations

import numpy as np

from torchrl_demoaug.demos.format import Demonstration

PUSH_SEGMENTS = ("push_start", "push_end")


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
