"""Domain randomisation: ranges of physics and sensing parameters, drawn per episode and per world.

``Randomization`` holds one closed range ``(min, max)`` per factor; a factor
whose range is its nominal point (``(1, 1)`` for a scale, ``(0, 0)`` for an
offset, noise or latency, ``None`` for a friction) is left alone. The preset
``none`` leaves everything alone, and then the simulation is bit-identical to
one built without randomisation.

``TaskSimulation(..., randomization=...)`` (envs/core.py) draws it and sim/modders.py applies it:

- physics, at each episode start of a world, drawn uniformly from the world's
  own stream (one per world, spawned from the seed; independent of the task's
  start and goal draws, which are unchanged by randomisation): the world then
  steps its own copy of the MjModel;
- action latency, drawn per episode: the action applied is the one given that
  many control steps earlier (zero actions before the episode had that many);
- the controller's reach, drawn per episode and axis: the end-effector
  displacement of a unit action is scaled (another arm, servo or simulator moves
  a different distance for the same action), and the fingers' opening at the
  episode start (a reset that leaves them closed);
- observation noise and dropout: noise standard deviations and the dropout
  probability are drawn per episode; each control step adds Gaussian noise to
  every block's observed position and Euler angles, and with the dropout
  probability a block's observed entries are held at their last reported
  values (a block the camera lost). Only the ``observation`` vector is
  affected: ``achieved_goal``, the reward and success stay true.

The presets and where each range comes from are documented next to them, and
in docs/ENVIRONMENTS.md.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace

import numpy as np

Range = tuple[float, float]

# Nominal values of the MJCF (mjcf/scene.xml, mjcf/cube.xml, mjcf/panda.xml); a draw of a factor left
# alone writes these back, so they must be the MJCF's (tests/test_randomization.py checks). Cube-table
# 0.25: PyBullet's combined cube-table friction in panda-gym (mjcf/scene.xml, docs/ENVIRONMENTS.md).
NOMINAL_CUBE_TABLE_FRICTION = 0.25
NOMINAL_FINGER_CUBE_FRICTION = 1.0
MAX_LATENCY_STEPS = 10
MAX_START_GRIPPER_WIDTH = 0.08  # the Franka Hand's stroke (robot.MAX_GRIPPER_WIDTH; sim sits below robot)


@dataclass(frozen=True)
class Randomization:
    """Ranges ``(min, max)`` of each randomised factor (see the module docstring)."""

    # Sliding friction of cube-table contacts (and cube-cube ones): the table's and the cubes' geoms
    # get the draw. None: the MJCF's 0.25.
    cube_table_friction: Range | None = None
    # Sliding friction of the finger pads. MuJoCo takes the larger of two geoms' frictions, so a
    # finger-cube contact has max(this draw, the cube-table draw): keep this range above that one.
    # None: the MJCF's 1.0.
    finger_cube_friction: Range | None = None
    cube_mass_scale: Range = (1.0, 1.0)  # factor on each cube's mass (and inertia); one draw per cube
    cube_size_scale: Range = (1.0, 1.0)  # factor on the cubes' edge (one draw per world, all its cubes)
    actuator_gain_scale: Range = (1.0, 1.0)  # factor on the arm servos' kp (mjcf/panda.xml)
    actuator_damping_scale: Range = (1.0, 1.0)  # factor on the arm servos' kv
    action_latency: tuple[int, int] = (0, 0)  # control steps (40 ms each) between an action and its effect
    obs_position_noise: Range = (0.0, 0.0)  # m, standard deviation of the block position noise
    obs_angle_noise: Range = (0.0, 0.0)  # rad, standard deviation of the block Euler-angle noise
    obs_dropout: Range = (0.0, 0.0)  # probability per step and block that its entries are held
    table_height_offset: Range = (0.0, 0.0)  # m, table top (and the blocks' starts) shifted up
    action_gain_scale: Range = (1.0, 1.0)  # factor on the end-effector displacement per unit action, one draw per axis
    # Share of the last step's displacement command carried into this one, per axis: an arm that keeps
    # moving after a zero action and turns late (panda-gym's). 0: none.
    action_momentum: Range = (0.0, 0.0)
    # m, the fingers' opening at the episode start. None: the robot's neutral pose (open, 8 cm).
    start_gripper_width: Range | None = None

    def __post_init__(self) -> None:
        def fail(name: str, what: str) -> None:
            raise ValueError(f"Randomization.{name}={getattr(self, name)!r}: {what}")

        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and (f.name.endswith("friction") or f.name == "start_gripper_width"):
                continue
            try:
                lo, hi = (float(v) for v in value)
            except (TypeError, ValueError):
                fail(f.name, "must be a pair (min, max) of numbers")
            object.__setattr__(self, f.name, (int(lo), int(hi)) if f.name == "action_latency" else (lo, hi))
            if not (math.isfinite(lo) and math.isfinite(hi)):
                fail(f.name, "min and max must be finite")
            if lo > hi:
                fail(f.name, f"min {lo} > max {hi}")
            if f.name.endswith("friction") and lo < 0:
                fail(f.name, f"a friction cannot be negative (min {lo})")
            if f.name.endswith("scale") and lo <= 0:
                fail(f.name, f"a scale must be > 0 (min {lo})")
            if f.name.startswith("obs_") and lo < 0:
                fail(f.name, f"must be >= 0 (min {lo})")
            if f.name == "obs_dropout" and hi >= 1:
                fail(f.name, f"a dropout probability must be < 1 (max {hi})")
            if f.name == "action_latency" and (lo != int(lo) or hi != int(hi) or lo < 0 or hi > MAX_LATENCY_STEPS):
                fail(f.name, f"must be whole control steps in [0, {MAX_LATENCY_STEPS}]")
            if f.name == "cube_size_scale" and not (0.5 <= lo and hi <= 1.5):
                fail(f.name, "a cube size scale must lie in [0.5, 1.5]")
            if f.name == "table_height_offset" and not (-0.05 <= lo and hi <= 0.05):
                fail(f.name, "a table height offset must lie in [-0.05, 0.05] m")
            if f.name == "action_momentum" and not (0.0 <= lo and hi < 1.0):
                fail(f.name, "a share of the last command must lie in [0, 1)")
            if f.name == "start_gripper_width" and not (0.0 <= lo and hi <= MAX_START_GRIPPER_WIDTH):
                fail(f.name, f"the Panda's fingers open from 0 to {MAX_START_GRIPPER_WIDTH} m")

    # -- which parts are active --------------------------------------------------------
    @property
    def physics(self) -> bool:
        """Whether any physical parameter is randomised (the worlds then need models of their own)."""
        return (
            self.cube_table_friction is not None
            or self.finger_cube_friction is not None
            or any(
                r != (1.0, 1.0)
                for r in (self.cube_mass_scale, self.cube_size_scale, self.actuator_gain_scale, self.actuator_damping_scale)
            )
            or self.table_height_offset != (0.0, 0.0)
        )

    @property
    def latency(self) -> bool:
        return self.action_latency != (0, 0)

    @property
    def control(self) -> bool:
        """Whether the controller's reach or the fingers' start is randomised."""
        return (self.action_gain_scale != (1.0, 1.0) or self.action_momentum != (0.0, 0.0)
                or self.start_gripper_width is not None)

    @property
    def sensing(self) -> bool:
        return any(r != (0.0, 0.0) for r in (self.obs_position_noise, self.obs_angle_noise, self.obs_dropout))

    @property
    def is_none(self) -> bool:
        return not (self.physics or self.latency or self.control or self.sensing)

    def active_factors(self) -> list[str]:
        """The names of the factors this randomisation changes (for robustness grids)."""
        nominal = Randomization()
        return [f.name for f in fields(self) if getattr(self, f.name) != getattr(nominal, f.name)]

    def only(self, *names: str) -> Randomization:
        """This randomisation with every factor but ``names`` back at its nominal point."""
        unknown = set(names) - {f.name for f in fields(self)}
        if unknown:
            raise ValueError(f"unknown randomisation factor(s) {sorted(unknown)}; known: {', '.join(FACTORS)}")
        nominal = Randomization()
        return replace(nominal, **{n: getattr(self, n) for n in names})

    # -- construction from configs --------------------------------------------------------
    @classmethod
    def from_config(cls, value) -> Randomization:
        """A preset's name (``none``, ``light``, ``paper_hardware``; ``-`` may stand for ``_``), a
        ``Randomization``, or a mapping of ranges, optionally on top of a ``preset`` key:
        ``{preset: light, action_latency: [0, 2]}``."""
        if value is None:
            return PRESETS["none"]
        if isinstance(value, Randomization):
            return value
        if isinstance(value, str):
            return preset(value)
        if isinstance(value, Mapping) or hasattr(value, "items"):
            ranges = {str(k): v for k, v in dict(value.items()).items()}
            base = preset(ranges.pop("preset", "none"))
            unknown = sorted(set(ranges) - set(FACTORS))
            if unknown:
                raise ValueError(f"unknown randomisation factor(s) {unknown}; known: {', '.join(FACTORS)}")
            ranges = {k: (None if v is None else tuple(v)) for k, v in ranges.items()}
            return replace(base, **ranges)
        raise TypeError(f"randomization must be a preset name or a mapping of ranges, got {type(value).__name__}")


FACTORS = tuple(f.name for f in fields(Randomization))

PRESETS: dict[str, Randomization] = {
    "none": Randomization(),
    # Small spreads around the twin: half of paper_hardware's, latency at most one step; cube-table
    # friction +-20 % around the MJCF's 0.25.
    "light": Randomization(
        cube_table_friction=(0.2, 0.3),
        finger_cube_friction=(0.85, 1.15),
        cube_mass_scale=(0.95, 1.05),
        cube_size_scale=(0.9938, 1.0062),
        actuator_gain_scale=(0.95, 1.05),
        actuator_damping_scale=(0.9, 1.1),
        action_latency=(0, 1),
        obs_position_noise=(0.0, 0.0005),
        obs_angle_noise=(0.0, math.radians(0.25)),
        obs_dropout=(0.0, 0.02),
        table_height_offset=(-0.002, 0.002),
    ),
    # What a real cell as docs/HARDWARE.md describes it may differ from the twin by.
    "paper_hardware": Randomization(
        # Not measured on the cell: sliding friction of printed or wooden blocks on a laminate
        # table lies around 0.3-0.7 in engineering tables; the MJCF has 0.25 (what panda-gym's
        # PyBullet scene has), below this range: a real table holds a dragged block harder.
        cube_table_friction=(0.3, 0.7),
        # Not measured: the Franka Hand's fingertips on the block; kept above the cube-table range
        # (see the field's comment); the MJCF's rubber pads have 1.0.
        finger_cube_friction=(0.7, 1.3),
        # Blocks are weighed, not guessed: +-10 % covers a kitchen scale and infill differences.
        cube_mass_scale=(0.9, 1.1),
        # 4 cm blocks to +-0.5 mm (typical tolerance of a 3D print or a cut wooden block).
        cube_size_scale=(0.9875, 1.0125),
        # The Franka's own joint impedance controller is not MuJoCo's servo: the MJCF gains are
        # tuned to the twin, not identified; +-15 % on kp and +-30 % on kv, as dynamics
        # randomisation commonly spreads gains (Peng et al. 2018, OpenAI et al. 2018).
        actuator_gain_scale=(0.85, 1.15),
        actuator_damping_scale=(0.7, 1.3),
        # The D415's latency of one to two frames at 30 fps (33-67 ms, docs/HARDWARE.md) against
        # 40 ms control steps: 0-2 steps.
        action_latency=(0, 2),
        # docs/BENCHMARKS.md (perception, the twin): centre error p95 1.30 mm and max 2.22 mm from
        # the survey pose, yaw error max 0.22 deg, on rendered images; a real camera does worse, so
        # up to 2 mm and 1 deg (the perception bar) of standard deviation.
        obs_position_noise=(0.0, 0.002),
        obs_angle_noise=(0.0, math.radians(1.0)),
        # The twin found every top face (50 / 50), but the wrist camera cannot see a block between
        # or right under the fingers (docs/HARDWARE.md): up to 10 % of steps with a block unseen.
        obs_dropout=(0.0, 0.1),
        # The table top measured against the robot base to +-5 mm (a tape and the calibration tag).
        table_height_offset=(-0.005, 0.005),
    ),
    # What another simulator does differently with the same action (measured side by side:
    # benchmarks/compare_arm_response.py, docs/ENVIRONMENTS.md): panda-gym's arm moves 0.8x this one's
    # distance along x and 1.5x along z for a unit action and keeps moving a step after a zero
    # action (4.5 cm along z, and two more steps down after the command turned up), and its fingers
    # start closed. Reach per action 0.7-1.5x per axis (the servos saturate near 3.5 cm a step, 1.2x),
    # softer or stiffer servos and a step of latency for the lag and the overshoot, any finger opening at the start, friction from panda-gym's 0.25 towards a real
    # table's. Not the hardware env's speed cap (1 cm a step, 0.35x): a 50-step episode at that reach
    # leaves no time for a far goal.
    "transfer": Randomization(
        cube_table_friction=(0.2, 0.5),
        finger_cube_friction=(0.8, 1.2),
        actuator_gain_scale=(0.8, 1.2),
        actuator_damping_scale=(0.6, 1.4),
        action_latency=(0, 1),
        action_gain_scale=(0.7, 1.5),
        start_gripper_width=(0.0, 0.08),
    ),
}


def preset(name: str) -> Randomization:
    """The preset called ``name`` (``paper-hardware`` and ``paper_hardware`` are the same)."""
    key = str(name).strip().replace("-", "_")
    if key not in PRESETS:
        raise ValueError(f"unknown randomization preset {name!r}; known presets: {', '.join(PRESETS)}")
    return PRESETS[key]


@dataclass
class WorldDraw:
    """One world's parameters for one episode."""

    cube_table_friction: float
    finger_cube_friction: float
    cube_mass_scale: np.ndarray  # [n_obj]
    cube_size_scale: float
    actuator_gain_scale: float
    actuator_damping_scale: float
    action_latency: int
    obs_position_noise: float
    obs_angle_noise: float
    obs_dropout: float
    table_height_offset: float
    action_gain_scale: np.ndarray  # [3], per axis
    action_momentum: np.ndarray  # [3], per axis
    start_gripper_width: float | None  # None: the robot's neutral opening


def draw(randomization: Randomization, rng: np.random.Generator, n_objects: int) -> WorldDraw:
    """One episode's parameters of one world, from its stream ``rng``: always the same number of draws,
    so a world's later draws do not depend on which factors are active."""
    r = randomization

    def uniform(bounds, nominal, size=None):
        value = rng.uniform(0.0, 1.0, size)
        if bounds is None:
            return np.full(size, nominal) if size is not None else nominal
        lo, hi = bounds
        return lo + (hi - lo) * value

    return WorldDraw(
        cube_table_friction=float(uniform(r.cube_table_friction, NOMINAL_CUBE_TABLE_FRICTION)),
        finger_cube_friction=float(uniform(r.finger_cube_friction, NOMINAL_FINGER_CUBE_FRICTION)),
        cube_mass_scale=uniform(r.cube_mass_scale, 1.0, n_objects),
        cube_size_scale=float(uniform(r.cube_size_scale, 1.0)),
        actuator_gain_scale=float(uniform(r.actuator_gain_scale, 1.0)),
        actuator_damping_scale=float(uniform(r.actuator_damping_scale, 1.0)),
        action_latency=int(rng.integers(r.action_latency[0], r.action_latency[1] + 1)),
        obs_position_noise=float(uniform(r.obs_position_noise, 0.0)),
        obs_angle_noise=float(uniform(r.obs_angle_noise, 0.0)),
        obs_dropout=float(uniform(r.obs_dropout, 0.0)),
        table_height_offset=float(uniform(r.table_height_offset, 0.0)),
        action_gain_scale=uniform(r.action_gain_scale, 1.0, 3),
        action_momentum=uniform(r.action_momentum, 0.0, 3),
        start_gripper_width=uniform(r.start_gripper_width, None),  # None: the robot's neutral opening
    )
