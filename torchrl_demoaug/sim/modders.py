"""Domain randomisation applied: what one episode's ``WorldDraw`` (sim/randomization.py) does to a world.

Three appliers, after robosuite's modders (save the nominal values, apply a draw, restore by
applying the nominal draw), each told of a world's new episode and holding what it needs per world:

- ``PhysicsModder`` writes a world's physics draw into that world's own ``MjModel`` (frictions,
  cube size and mass, the arm servos' gains, the table height) from the nominal values it saved,
  and moves the blocks' starts onto the drawn table with the drawn cube size;
- ``ActionPerturbation`` turns the actions given into the ones that take effect: latency (the
  action of a few control steps ago), momentum (a share of the last displacement command carried
  over) and reach (the displacement scaled per axis);
- ``BlockSensing`` turns the true block read-out into the observed one: Gaussian noise on
  positions and Euler angles, dropped blocks held at their last reported entries. It owns the
  per-step sensing stream, whose state goes into checkpoints.

``TaskSimulation`` (envs/core.py) draws each world's parameters per episode and hands the draw to
these in ``reset_world``, calls the perturbation in ``step`` and the sensing in ``observe``. They
know nothing of the robot or the observation layout: the arm's actuators and the block entries'
slices are given to them.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from torchrl_demoaug.sim.mjcf import ROBOT_PREFIX
from torchrl_demoaug.sim.randomization import Randomization, WorldDraw

FINGER_PADS = ("left_pad", "right_pad")


class PhysicsModder:
    """Writes physics draws into per-world models (``worlds.use_own_models()`` gives each world its
    copy). ``model`` is the nominal model the task was built as; ``objects`` the blocks' names."""

    def __init__(self, model: mujoco.MjModel, objects: Sequence[str], arm_actuators: np.ndarray):
        self.table_geom = model.geom("table").id
        self.cube_geoms = np.array([model.geom(f"{name}/geom").id for name in objects], dtype=int)
        self.cube_bodies = np.array([model.body(f"{name}/cube").id for name in objects], dtype=int)
        self.pad_geoms = np.array([model.geom(ROBOT_PREFIX + p).id for p in FINGER_PADS])
        self.arm_actuators = arm = arm_actuators
        # What every draw scales or offsets (the frictions are the draw's own values, not scales):
        # a draw at the nominal point writes these back.
        self.nominal = {
            "table_pos": model.geom_pos[self.table_geom].copy(),
            "cube_size": model.geom_size[self.cube_geoms].copy(),
            "cube_rbound": model.geom_rbound[self.cube_geoms].copy(),
            "cube_aabb": model.geom_aabb[self.cube_geoms].copy(),
            "cube_mass": model.body_mass[self.cube_bodies].copy(),
            "cube_inertia": model.body_inertia[self.cube_bodies].copy(),
            "kp": model.actuator_gainprm[arm, 0].copy(),
            "bias_kp": model.actuator_biasprm[arm, 1].copy(),
            "bias_kv": model.actuator_biasprm[arm, 2].copy(),
        }

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData, d: WorldDraw, object_starts: np.ndarray) -> np.ndarray:
        """Write draw ``d`` into one world's ``model`` (``data`` is that world's, for the derived
        constants); returns the block starts ``[n_obj, 3]`` moved onto the drawn table with the
        drawn cube size."""
        m, nom = model, self.nominal
        m.geom_friction[self.table_geom, 0] = d.cube_table_friction
        m.geom_friction[self.cube_geoms, 0] = d.cube_table_friction
        m.geom_friction[self.pad_geoms, 0] = d.finger_cube_friction
        s = d.cube_size_scale
        m.geom_size[self.cube_geoms] = nom["cube_size"] * s
        m.geom_rbound[self.cube_geoms] = nom["cube_rbound"] * s
        m.geom_aabb[self.cube_geoms] = nom["cube_aabb"] * s
        mass = nom["cube_mass"] * d.cube_mass_scale
        m.body_mass[self.cube_bodies] = mass
        m.body_inertia[self.cube_bodies] = nom["cube_inertia"] * (d.cube_mass_scale * s**2)[:, None]
        arm = self.arm_actuators
        m.actuator_gainprm[arm, 0] = nom["kp"] * d.actuator_gain_scale
        m.actuator_biasprm[arm, 1] = nom["bias_kp"] * d.actuator_gain_scale
        m.actuator_biasprm[arm, 2] = nom["bias_kv"] * d.actuator_damping_scale
        m.geom_pos[self.table_geom] = nom["table_pos"] + (0.0, 0.0, d.table_height_offset)
        if len(self.cube_bodies):
            # Masses changed: refresh the derived constants (subtree masses, inverse weights).
            mujoco.mj_setConst(m, data)
        object_starts = np.array(object_starts, dtype=np.float64)
        object_starts[:, 2] = object_starts[:, 2] * s + d.table_height_offset
        return object_starts


class ActionPerturbation:
    """The actions ``[N, action_dim]`` (clipped, the first three the displacement command) that take
    effect: delayed by each world's latency, then carried over by its momentum, then scaled by its
    reach. Only the factors ``randomization`` changes are applied."""

    def __init__(self, randomization: Randomization, num_worlds: int, action_dim: int):
        r, n = randomization, num_worlds
        # Decided once: this is the hot path.
        self.delays, self.carries_motion, self.scales_reach = self.factors(r)
        self.latency = np.zeros(n, dtype=np.int64)  # control steps, per world
        self.reach_scale = np.ones((n, 3))
        self.momentum = np.zeros((n, 3))
        self.last_motion = np.zeros((n, 3))  # the displacement command that took effect last step
        self.history = np.zeros((r.action_latency[1] + 1, n, action_dim))  # [0]: this step's action
        self._worlds = np.arange(n)

    @staticmethod
    def factors(randomization: Randomization) -> tuple[bool, bool, bool]:
        """Whether ``randomization`` delays actions, carries motion over, scales the reach."""
        r = randomization
        return r.latency, r.action_momentum != (0.0, 0.0), r.action_gain_scale != (1.0, 1.0)

    @staticmethod
    def changes_actions(randomization: Randomization) -> bool:
        """Whether ``randomization`` perturbs actions at all (else no perturbation is needed)."""
        return any(ActionPerturbation.factors(randomization))

    def new_episode(self, i: int, d: WorldDraw) -> None:
        """World ``i`` starts an episode with draw ``d``: no earlier actions, no motion carried."""
        self.latency[i] = d.action_latency
        self.reach_scale[i] = d.action_gain_scale
        self.momentum[i] = d.action_momentum
        self.last_motion[i] = 0.0
        self.history[:, i] = 0.0

    def __call__(self, action: np.ndarray) -> np.ndarray:
        if self.delays:
            action = self.delay(action)
        if self.carries_motion:
            motion = self.momentum * self.last_motion + (1.0 - self.momentum) * action[:, :3]
            self.last_motion[:] = motion
            action = np.concatenate([motion, action[:, 3:]], axis=1)
        if self.scales_reach:
            action = np.concatenate([action[:, :3] * self.reach_scale, action[:, 3:]], axis=1)
        return action

    def delay(self, action: np.ndarray) -> np.ndarray:
        """The actions that take effect now: world i's from ``latency[i]`` steps ago (zero before its
        episode had that many)."""
        history = self.history
        history[1:] = history[:-1].copy()
        history[0] = action
        return history[self.latency, self._worlds]


class BlockSensing:
    """Observed blocks from true ones ``[N, n_obj, block_dim]``: ``position`` and ``euler`` are the
    slices of a block's entries that get noise. Draws from its own stream ``rng`` (seeded by the
    simulation, saved in its checkpoints), and nothing while ``randomization`` leaves sensing alone:
    a randomised simulation holds one whatever its ranges, so its checkpoints always have the stream."""

    def __init__(self, randomization: Randomization, num_worlds: int, n_objects: int, block_dim: int,
                 position: slice, euler: slice):
        n = num_worlds
        self.active = randomization.sensing
        self.rng: np.random.Generator | None = None  # the simulation's seed() gives it its stream
        self.position, self.euler = position, euler
        self.position_noise = np.zeros(n)
        self.angle_noise = np.zeros(n)
        self.dropout = np.zeros(n)
        self.reported = np.zeros((n, n_objects, block_dim))  # the entries each block was last observed with
        self.fresh = np.ones(n, dtype=bool)  # the episode just started: nothing reported to hold

    def new_episode(self, i: int, d: WorldDraw) -> None:
        self.position_noise[i] = d.obs_position_noise
        self.angle_noise[i] = d.obs_angle_noise
        self.dropout[i] = d.obs_dropout
        self.fresh[i] = True

    def __call__(self, blocks: np.ndarray) -> np.ndarray:
        """Noisy positions and angles, dropped blocks held (in place); ``blocks`` as is while inactive
        or without blocks."""
        if not self.active or not blocks.shape[1]:
            return blocks
        rng, n, k = self.rng, blocks.shape[0], blocks.shape[1]
        noise = rng.standard_normal((n, k, 6))
        blocks[..., self.position] += noise[..., :3] * self.position_noise[:, None, None]
        euler = blocks[..., self.euler] + noise[..., 3:] * self.angle_noise[:, None, None]
        blocks[..., self.euler] = (euler + np.pi) % (2 * np.pi) - np.pi
        dropped = (rng.random((n, k)) < self.dropout[:, None]) & ~self.fresh[:, None]
        blocks[dropped] = self.reported[dropped]
        self.reported[:] = blocks
        self.fresh[:] = False
        return blocks

    # -- checkpoints ------------------------------------------------------------------
    def random_state(self) -> dict:
        return self.rng.bit_generator.state

    def load_random_state(self, state: dict) -> None:
        self.rng.bit_generator.state = state
