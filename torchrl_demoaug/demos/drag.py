"""A drag: the closed fingers on the block's top face slide it along the table.

A drag recording (push_drag, the authors' test54 and test55) keeps the fingers closed throughout
and comes down on the block's top; the block goes where the fingertips take it, as far as friction
holds it. Followed open loop (eq. 1-4), the rescaled path goes on whether or not the block came
along: a block that slid out from under the fingers is left behind, one dragged at full speed
tips over its leading edge (test55), and a second stroke recorded after the hand was lifted and
brought back (test54) passes over the block, not on it.

``steered_drag`` closes the loop (the tracking option ``steer_drag``): from the recorded contact
on, the fingertips are set on the block where it is now and led ahead of it on its line to the
goal, a fixed command's worth, resting on its top rather than pressing into it; fingers that
slid off are lifted and set on it again; the recorded strokes and lifts are not followed.
"""

from __future__ import annotations

import numpy as np

from torchrl_demoaug.demos.auto_cut import GRASP_XY_TOLERANCE, HALF_OPEN, lowest_over
from torchrl_demoaug.demos.behind import DOWN, OVER_BLOCK, SETTLE_RADIUS, pushes_from_behind
from torchrl_demoaug.demos.format import Demonstration

# The recorded contact: the first frame over the block within this of the hand's lowest there (m).
CONTACT_BAND = 0.005
# The displacement command (a share of the full step) that leads the hand ahead of the block: with
# 0.6 the three drags keep 0.895-0.916 of their attempts (docs/BENCHMARKS.md, "Automatic cut");
# about half of it or less is drowned by the OU noise (sigma up to 0.3), and long drags run out of
# steps (scratch probes).
DRAG_ACTION = 0.6
# The fingertips' target over the block's top (m), ``tracking.drag_height``'s default. The hand reads
# 7 mm over the top when its fingertips rest on it; a target at the recorded depth (1 cm into the
# block) pressed it onto the table so hard that neither moved along x.
REST_ON_TOP = 0.004
# The most ``drag_height`` may be from the top (m): half the block's height either way.
MAX_DRAG_HEIGHT = 0.02
# The fingers are on the block while the hand is within this of its centre (m, in x, y): half the
# block's width; farther, they are on its edge or off it and are set on it again.
ON_BLOCK = 0.02


def drags(demo: Demonstration) -> bool:
    """A push whose fingers never open (and that is not a push from behind)."""
    return demo.task == "push" and not pushes_from_behind(demo) and bool((demo.waypoints[:, 3] < HALF_OPEN).all())


def drag_steps(demo: Demonstration, frames: np.ndarray) -> np.ndarray:
    """``[S]`` bool over the episode steps that use ``frames`` of ``demo``: dragging, from the frame of
    the recorded contact (the hand's lowest over the block's recorded start) to the episode's end."""
    start = demo.object_starts[0]
    contact = lowest_over(demo.waypoints[:, :3], start, CONTACT_BAND)
    if contact is None:
        raise ValueError(f"a drag must come within {GRASP_XY_TOLERANCE} m (x, y) of the block's recorded start "
                         f"{start.round(3).tolist()}; this demonstration never does")
    return frames >= contact


def steered_drag(targets: np.ndarray, dragging: np.ndarray, hand: np.ndarray, block: np.ndarray,
                 goals: np.ndarray, position_gain: float, height: float = REST_ON_TOP) -> np.ndarray:
    """``targets [N, 4]``, those of the worlds ``dragging [N]`` closed on ``hand [N, 3]`` and
    ``block [N, 3]`` (where they are now), the block dragged to ``goals [N, 2]``:

    - with the fingers on the block (within ``ON_BLOCK`` of its centre) and down on its top, the
      hand is led ahead of the block on its line to the goal by ``DRAG_ACTION / position_gain``, at
      ``height`` over the block's top (twice its centre's height; below it, pressing in);
    - coming down on it, the hand goes to its centre;
    - with the fingers off the block, the hand goes over the block's centre at ``OVER_BLOCK`` and
      comes down only once there (rising first where it is low beside it);
    - once the block is within ``SETTLE_RADIUS`` of its goal, the hand holds where it is.
    """
    out = targets.copy()
    to_goal = goals - block[:, :2]
    remaining = np.linalg.norm(to_goal, axis=-1)
    direction = to_goal / np.maximum(remaining, 1e-9)[:, None]
    top = 2.0 * block[:, 2]
    on_block = np.linalg.norm(hand[:, :2] - block[:, :2], axis=-1) <= ON_BLOCK
    leading = on_block & (hand[:, 2] < top + DOWN)
    lead = np.where(leading, DRAG_ACTION / position_gain, 0.0)[:, None]
    out[dragging, :2] = (block[:, :2] + direction * lead)[dragging]
    out[dragging, 2] = (top + height)[dragging]
    placing = dragging & ~on_block
    out[placing, 2] = OVER_BLOCK
    rising = placing & (hand[:, 2] < OVER_BLOCK - DOWN)  # beside the block: up first, then across
    out[rising, :2] = hand[rising, :2]
    settled = dragging & (remaining < SETTLE_RADIUS)
    out[settled, :3] = hand[settled]
    return out
