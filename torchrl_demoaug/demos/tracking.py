"""How a rescaled path becomes actions (the paper's eq. 4) and the choices around it.

``Tracking`` holds every choice of the follower that is not the path's rescale
itself (eq. 1-3) or the noise: the P gains, the gripper's delay, and this
project's options that keep more augmented attempts (off in the paper presets;
docs/DEMOS.md, "Tracking", says what each buys). Configs name it
``demo.tracking`` and ``preplay.tracking``; a buffer records it in its metadata.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

import numpy as np

from torchrl_demoaug.demos.drag import MAX_DRAG_HEIGHT, REST_ON_TOP
from torchrl_demoaug.envs.layout import ee_position_and_width

# The P-controlled arm reaches a target a few steps after it is set while the
# gripper follows within a step; the width target is delayed so that the
# fingers close when the hand has arrived (docs/DEMOS.md, "Tracking").
GRIPPER_DELAY_STEPS = 2
# The authors' gripper gain: 0.7 on the width error, which gives no grip in this gripper.
AUTHORS_GRIPPER_GAIN = 0.7
# A field's annotation -> the values it accepts, and how an error names them.
KINDS = {
    "float": ((int, float, np.integer, np.floating), "a number"),
    "int": ((int, np.integer), "a whole number"),
    "bool": ((bool, np.bool_), "true or false"),
}


@dataclass(frozen=True)
class Tracking:
    """The follower's settings; the defaults are the paper presets'.

    - ``position_gain``, ``gripper_gain``: eq. 4's gains on (target - [ee x, y, z]) and on the
      width error;
    - ``gripper_delay``: steps the width target lags the position target;
    - ``clearance`` (m): stack's drag of the bottom block bent this far around the top block
      (``augment.detour``; 0: the paper's straight drag);
    - ``contact_radius`` (m): within this of a block's recorded start or goal the hand's path is
      moved with the block, not rescaled (``augment.keep_contact``; 0: rescaled throughout);
    - ``retarget``: the path to a later block (stack's top block) is rescaled from where that
      block lies when the path turns to it, not where it was drawn;
    - ``arrive_tolerance`` (m): the path waits (at most ``augment.MAX_WAIT`` steps an episode)
      while the fingers would close with the hand farther than this from where they close
      (0: never waits);
    - ``steer_push``: a push from behind (demos/behind.py) puts the hand behind where the block is
      now, on its line to the goal, instead of along the planned line (``behind.steered``);
    - ``steer_drag``: a drag (demos/drag.py) puts the hand on the block where it is now, led a fixed
      command's worth ahead of it on its line to the goal, instead of along the planned path from
      the contact on (``drag.steered_drag``);
    - ``drag_height`` (m): the steered drag's fingertip target over the block's top (negative:
      pressed into it). Lighter keeps more attempts here; pressed in, the demos ask for the
      downward push an arm needs where the fingers slide over a lightly touched block (panda-gym's);
    - ``path_share``: the recording is played over this share of the episode's steps and its last
      waypoint held over the rest (1: the paper's, the recording stretched over the whole episode).
      A demonstration that arrives early shows the block held at its goal for the steps left: a
      policy cloned from it has steps to spare for an arm slower than this one;
    - ``land_from_above``: where the path comes down to the block, the hand is held over the block's
      top until it is above its target (``augment.DemoFollower._hold_until_over``);
    - ``open_at_once``: wherever the path's width is wider than the fingers, the gripper is
      commanded fully open (action 1) instead of by ``gripper_gain`` on the error. The cloned
      policy then opens closed fingers in a step or two, as eq. 4's gain on a small error does not
      (``augment.DemoFollower.act``); closing is left to the gain;
    - ``max_action``: the demos' displacement command is clipped to this per axis (1: eq. 4's clip
      alone). A slower demonstration hits the block slower, and a policy cloned from it drives an
      arm that carries on after a full step (panda-gym's) less far past where it meant to stop.
    """

    position_gain: float = 10.0
    gripper_gain: float = 10.0
    gripper_delay: int = GRIPPER_DELAY_STEPS
    clearance: float = 0.0
    contact_radius: float = 0.0
    retarget: bool = False
    arrive_tolerance: float = 0.0
    steer_push: bool = False
    steer_drag: bool = False
    drag_height: float = REST_ON_TOP
    path_share: float = 1.0
    land_from_above: bool = False
    open_at_once: bool = False
    max_action: float = 1.0

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            wanted, kind = KINDS[f.type]
            if not isinstance(value, wanted) or (f.type != "bool" and isinstance(value, bool | np.bool_)):
                raise ValueError(f"tracking.{f.name} must be {kind}, got {value!r}")
            if f.type == "float":  # 20 from a config and 20.0 are the same setting
                object.__setattr__(self, f.name, float(value))
        for name in ("position_gain", "gripper_gain"):
            if not getattr(self, name) > 0:
                raise ValueError(f"tracking.{name} must be > 0, got {getattr(self, name)}")
        if self.gripper_delay < 0:
            raise ValueError(f"tracking.gripper_delay must be >= 0 steps, got {self.gripper_delay}")
        if not 0 < self.max_action <= 1:
            raise ValueError(f"tracking.max_action must be in (0, 1], a share of the full displacement command, got {self.max_action}")
        if not 0 < self.path_share <= 1:
            raise ValueError(f"tracking.path_share must be in (0, 1], a share of the episode's steps, got {self.path_share}")
        if not abs(self.drag_height) <= MAX_DRAG_HEIGHT:
            raise ValueError(f"tracking.drag_height must be within {MAX_DRAG_HEIGHT} m of the block's top "
                             f"(half the block's height), got {self.drag_height}")
        for name in ("clearance", "contact_radius", "arrive_tolerance"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"tracking.{name} must be >= 0 metres, got {getattr(self, name)}")

    @property
    def gains(self) -> np.ndarray:
        """``[4]``: the gains on (target - [ee x, y, z, width])."""
        return np.array([self.position_gain] * 3 + [self.gripper_gain])

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_config(cls, cfg) -> Tracking:
        """From a ``tracking`` config node (keys left out keep their defaults; unknown keys are refused)."""
        values = dict(cfg or {})
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown tracking option(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
        return cls(**values)


PAPER_TRACKING = Tracking()  # the paper presets' follower (eq. 4 at the gains above, no option on)


def track(targets: np.ndarray, observation: np.ndarray, noise: np.ndarray, gains: np.ndarray) -> np.ndarray:
    """Actions ``[N, 4]`` = clip(gains * (target - [ee, width]) + noise, -1, 1); ``targets [N, 4]``."""
    current = ee_position_and_width(observation)
    return np.clip(gains * (targets - current) + noise, -1.0, 1.0)

