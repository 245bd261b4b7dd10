"""Why an augmented attempt failed: one reason per failed episode, so that a user sees what
makes a recording weak and what to record differently (docs/DEMOS.md, "Failed attempts").

Reasons, the first that applies, from the episode's block positions:

- ``physics unstable``: the simulation had to reset the world mid-episode;
- ``other block hit``: a block that the path reaches only later (stack: the top block,
  before the hand turns to it) was moved more than ``MOVED`` across the table while
  another was carried;
- ``block never moved``: a block that had to move to its goal was never moved more than
  ``MOVED`` across the table (the fingers or the push missed it);
- ``block tipped over``: a block that ends away from its goal leaned more than 45 degrees at
  some step (a drag or a push rolled it over instead of sliding it);
- ``block never lifted``: a block whose goal is off the table was moved but never lifted
  (the fingers missed it and pushed it instead);
- ``block dropped``: a block lifted more than ``LIFTED`` off the table (after resting on
  it) ends back on it, away from its goal;
- ``goal missed``: the blocks were moved but one ends farther than the task's distance
  from its goal (by how much is summed apart).

Stack's hard draws are told by where the top block starts (``top_block_places``): in the way of
the bottom block's carry (within IN_THE_WAY of its straight path), beside its goal or its start
(within NEAR_END), on the path between, or away from it.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from torchrl_demoaug.tasks.base import CUBE_HALF_SIZE

MOVED = 0.02  # metres moved across the table that count as "moved" (across: stack's top block drops 4 cm as it starts)
LIFTED = 0.02  # metres above resting on the table that count as "lifted"
REASONS = ("physics unstable", "other block hit", "block never moved", "block tipped over", "block never lifted",
           "block dropped", "goal missed")
TIPPED = np.pi / 4  # radians a block's up axis leans at most before it counts as tipped over
# Stack: the top block is in the bottom block's way within IN_THE_WAY (m) of its straight carry path
# (a cube and a finger's reach), and beside the path's end within NEAR_END (m) of its goal or its start:
# on the goal no path places the bottom block before the top one is moved; beside the start the closing
# fingers meet the top block.
IN_THE_WAY = 0.06
NEAR_END = 0.05
TOP_BLOCK_PLACES = ("away from the carry path", "beside the bottom block's goal", "beside its start", "on the path between")


@dataclass
class FailureReport:
    """Counts of failed attempts by reason, and by how much the goal was missed."""

    counts: Counter = field(default_factory=Counter)
    missed_by: list[float] = field(default_factory=list)  # metres beyond the goal, per "goal missed"

    def add(self, reasons: list[str], missed_by: np.ndarray) -> None:
        self.counts.update(reasons)
        self.missed_by += [float(d) for d, r in zip(missed_by, reasons, strict=True) if r == "goal missed"]

    def summary(self) -> str:
        """E.g. ``other block hit 40, goal missed 12 (median 2.1 cm beyond)``; "" when none failed."""
        parts = []
        for reason in REASONS:
            if self.counts[reason]:
                text = f"{reason} {self.counts[reason]}"
                if reason == "goal missed":
                    text += f" (median {100 * float(np.median(self.missed_by)):.1f} cm beyond)"
                parts.append(text)
        return ", ".join(parts)

    def as_dict(self) -> dict:
        return {reason: self.counts[reason] for reason in REASONS if self.counts[reason]}


def failure_reasons(positions: np.ndarray, goals: np.ndarray, success: np.ndarray, unstable: np.ndarray,
                    threshold: float, later_blocks_from: np.ndarray | None = None,
                    tilts: np.ndarray | None = None) -> tuple[list[str], np.ndarray]:
    """The reason of every failed episode, and how far beyond ``threshold`` its worst block ended.

    ``positions [N, T+1, n_obj, 3]``: the blocks over the episode; ``goals [N, n_obj, 3]``;
    ``success``, ``unstable [N]``; ``later_blocks_from [n_obj]``: per block, the first step at
    which the path turns to it (0 for blocks handled from the start; None: all 0); ``tilts
    [N, T+1, n_obj]``: each block's lean in radians (``envs.layout.block_tilt``; None: never tipped)."""
    n, steps, n_obj = positions.shape[0], positions.shape[1], positions.shape[2]
    later = np.zeros(n_obj, dtype=np.int64) if later_blocks_from is None else np.asarray(later_blocks_from)
    start = positions[:, 0]
    displacement = np.linalg.norm(positions[..., :2] - start[:, None, :, :2], axis=-1)  # across the table: [N, T+1, n_obj]
    final_distance = np.linalg.norm(positions[:, -1] - goals, axis=-1)  # [N, n_obj]
    needs_moving = np.linalg.norm(start - goals, axis=-1) >= threshold
    # Lifted: raised off the table after resting on it (stack's top block starts 4 cm up and
    # falls, or lands on the bottom block: neither is a lift).
    on_table = positions[..., 2] < CUBE_HALF_SIZE + LIFTED / 2  # [N, T+1, n_obj]
    rested = np.cumsum(on_table, axis=1) > 0
    lifted = (rested & (positions[..., 2] > CUBE_HALF_SIZE + LIFTED)).any(1)
    back_on_table = on_table[:, -1]
    must_lift = goals[..., 2] > CUBE_HALF_SIZE + LIFTED  # [N, n_obj]
    tipped = np.zeros((n, n_obj), dtype=bool) if tilts is None else (tilts > TIPPED).any(1)
    reasons, missed_by = [], np.zeros(n)
    for i in range(n):
        if success[i]:
            continue
        early_moved = [k for k in range(n_obj) if later[k] > 0 and (displacement[i, : min(later[k], steps), k] > MOVED).any()]
        away = final_distance[i] >= threshold
        if unstable[i]:
            reason = "physics unstable"
        elif early_moved:
            reason = "other block hit"
        elif (needs_moving[i] & away & (displacement[i].max(0) <= MOVED)).any():
            reason = "block never moved"
        elif (tipped[i] & away).any():
            reason = "block tipped over"
        elif (must_lift[i] & away & ~lifted[i]).any():
            reason = "block never lifted"
        elif (lifted[i] & back_on_table[i] & away).any():
            reason = "block dropped"
        else:
            reason = "goal missed"
        missed_by[i] = max(0.0, float(final_distance[i].max()) - threshold)
        reasons.append(reason)
    return reasons, missed_by[~success]


def _distance_to_segment(point: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip(((point - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-12), 0.0, 1.0)
    return np.linalg.norm(point - (a + t[..., None] * ab), axis=-1)


def top_block_places(starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """Stack: per episode, the index in TOP_BLOCK_PLACES of where the top block started, from the
    blocks' ``starts [N, 2, >=2]`` and ``goals [N, 2, >=2]`` (block 0 the bottom one; x, y are used)."""
    top, bottom_start, bottom_goal = starts[:, 1, :2], starts[:, 0, :2], goals[:, 0, :2]
    on_goal = np.linalg.norm(top - bottom_goal, axis=-1) < NEAR_END
    at_start = ~on_goal & (np.linalg.norm(top - bottom_start, axis=-1) < NEAR_END)
    in_the_way = _distance_to_segment(top, bottom_start, bottom_goal) < IN_THE_WAY
    return np.select([~in_the_way, on_goal, at_start], [0, 1, 2], default=3)


def success_by_place(places: np.ndarray, success: np.ndarray) -> str:
    """E.g. ``away from the carry path 0.98 (148), ...``: the success share and episodes per place."""
    parts = []
    for k, name in enumerate(TOP_BLOCK_PLACES):
        inside = places == k
        if inside.any():
            parts.append(f"{name} {success[inside].mean():.3f} ({int(inside.sum())})")
    return ", ".join(parts)
