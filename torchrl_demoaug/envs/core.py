"""The env proper, free of any RL framework: robot + task over N worlds, in numpy.

The TorchRL env and the Gymnasium env are thin front ends over this class,
so both see the same physics, observations, reward and reset logic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from torchrl_demoaug.envs.layout import (
    BLOCK_EULER,
    BLOCK_POSITION,
    OBJECT_OBS_DIM,
    obs_dim,
    pack_block,
    pack_observation,
    with_clock,
)
from torchrl_demoaug.robot import ACTION_DIM, EE_SITE, Panda
from torchrl_demoaug.sim import build_model, make_worlds
from torchrl_demoaug.sim.addressing import as_index
from torchrl_demoaug.sim.modders import ActionPerturbation, BlockSensing, PhysicsModder
from torchrl_demoaug.sim.randomization import Randomization, WorldDraw, draw
from torchrl_demoaug.sim.rotations import mat_to_euler
from torchrl_demoaug.tasks import Task

CONTROL_PERIOD = 0.04  # seconds: one control step (25 Hz), as panda-gym


def control_substeps(timestep: float) -> int:
    """Physics steps per control step, from the MJCF's timestep (mjcf/scene.xml: 2 ms, 20 substeps).

    The control period stays 40 ms whatever the timestep, so a timestep that
    does not divide it is refused rather than silently changing the policy's rate.
    """
    substeps = round(CONTROL_PERIOD / timestep)
    if substeps < 1 or abs(substeps * timestep - CONTROL_PERIOD) > 1e-9:
        raise ValueError(
            f"the MJCF timestep {timestep} s does not divide the {CONTROL_PERIOD} s control period "
            "(<option timestep> in mjcf/scene.xml)"
        )
    return substeps


@dataclass
class Observation:
    """One batched read-out, every array with leading dimension N."""

    observation: np.ndarray  # float32 [N, ROBOT_OBS_DIM + OBJECT_OBS_DIM * n_obj], laid out as envs/layout.py says
    achieved_goal: np.ndarray  # float32 [N, 3 * n_obj]
    desired_goal: np.ndarray  # float32 [N, 3 * n_obj]
    is_success: np.ndarray  # bool [N]


@dataclass
class StepResult:
    obs: Observation
    reward: np.ndarray  # float32 [N]
    truncated: np.ndarray  # bool [N]: the episode reached its fixed length (or its world was reset, see unstable)
    unstable: np.ndarray  # bool [N]: the world blew up during this step and was reset


class TaskSimulation:
    """``num_worlds`` episodes of ``task`` run in lockstep.

    Every world has its own random stream (spawned from the seed), its own
    start and goal, and its own step counter: episodes have the task's fixed
    length and never end on success. ``gripper_action_scale`` scales what a
    unit gripper action does (``robot.Panda``). ``randomization`` (a preset's name, a mapping
    of ranges or a ``Randomization``; sim/randomization.py) randomises physics, action latency
    and sensing per world and episode; ``"none"`` (the default) changes nothing. ``backend`` steps the
    worlds with C MuJoCo (``"mujoco"``) or MuJoCo Warp (``"warp"``, on the Warp device ``physics_device``;
    sim/warp_worlds.py). ``clock`` appends the share of the episode elapsed to the observation
    (envs/layout.py ``with_clock``).
    """

    def __init__(
        self,
        task: Task,
        num_worlds: int = 1,
        seed: int | None = None,
        num_threads: int | None = None,
        gripper_action_scale: float = 1.0,
        randomization: Randomization | str | None = "none",
        backend: str = "mujoco",
        physics_device: str = "cpu",
        clock: bool = False,
    ):
        self.task = task
        self.clock = clock
        self.backend = backend
        self.randomization = Randomization.from_config(randomization)
        self._randomized = not self.randomization.is_none  # decided once: step and observe are the hot path
        self.num_worlds = num_worlds
        model = build_model(task.objects, task.targets)
        self.model = model
        block_bodies = [model.joint(f"{o.name}/joint").bodyid[0] for o in task.objects]
        substeps = control_substeps(model.opt.timestep)
        self.worlds = make_worlds(backend, model, num_worlds, EE_SITE, substeps, num_threads,
                                  tracked_bodies=block_bodies, device=physics_device)
        self.robot = Panda(model, gripper_action_scale)
        self.obj_qpos_adr = np.array([model.joint(f"{o.name}/joint").qposadr[0] for o in task.objects], dtype=int)
        self.obj_dof_adr = np.array([model.joint(f"{o.name}/joint").dofadr[0] for o in task.objects], dtype=int)
        # Every block's free joint holds 7 qpos (position, quaternion) and 6 qvel (linear, angular
        # velocity). build_model lays the blocks out back to back, so all of them read as one slice
        # of each, viewed as [N, n_obj, 7] and [N, n_obj, 6].
        self._block_qpos = as_index(self.obj_qpos_adr[:, None] + np.arange(7))
        self._block_qvel = as_index(self.obj_dof_adr[:, None] + np.arange(6))
        self.target_mocap_ids = np.array([model.body(f"{t.name}_target/marker").mocapid[0] for t in task.targets])
        self.obs_dim = obs_dim(len(task.objects), clock)
        self.goal_dim = task.goal_dim
        self.action_dim = ACTION_DIM
        self.goals = np.zeros((num_worlds, len(task.targets), 3))
        self.elapsed_steps = np.zeros(num_worlds, dtype=np.int64)
        self._ctrl = np.zeros((num_worlds, model.nu))
        self._template_qpos = model.qpos0.copy()
        self.robot.neutral_qpos(self._template_qpos)
        self._template_ctrl = np.zeros(model.nu)
        self.robot.neutral_ctrl(self._template_ctrl)
        self._setup_randomization()
        self.seed(seed)
        self.reset()  # every world holds a valid episode from the start

    def seed(self, seed: int | None) -> None:
        """Give each world its own stream, all derived from ``seed``."""
        root = np.random.SeedSequence(seed)
        children = root.spawn(self.num_worlds)
        self.rngs = [np.random.default_rng(child) for child in children]
        if self._randomized:
            # Streams of their own, so the task's start and goal draws are the same with and without
            # randomisation: per world for the episode parameters, one for the per-step sensing noise.
            self.randomization_rngs = [np.random.default_rng(child.spawn(1)[0]) for child in children]
            self.block_sensing.rng = np.random.default_rng(root.spawn(1)[0])

    def random_state(self) -> dict:
        """Where every random stream stands (NumPy bit-generator states), for a checkpoint."""
        state = {"worlds": [rng.bit_generator.state for rng in self.rngs]}
        if self._randomized:
            state["randomization"] = [rng.bit_generator.state for rng in self.randomization_rngs]
            state["sensing"] = self.block_sensing.random_state()
        return state

    def load_random_state(self, state: dict) -> None:
        """Continue every random stream from ``random_state()``'s ``state``."""
        if len(state["worlds"]) != self.num_worlds or ("randomization" in state) != self._randomized:
            raise ValueError(
                f"random state of {len(state['worlds'])} worlds, {'' if 'randomization' in state else 'not '}randomised; "
                f"this simulation has {self.num_worlds} worlds, {'' if self._randomized else 'not '}randomised"
            )
        for rng, saved in zip(self.rngs, state["worlds"]):
            rng.bit_generator.state = saved
        if self._randomized:
            for rng, saved in zip(self.randomization_rngs, state["randomization"]):
                rng.bit_generator.state = saved
            self.block_sensing.load_random_state(state["sensing"])

    # -- domain randomisation (applied by sim/modders.py) --------------------------------
    def _setup_randomization(self) -> None:
        """The appliers of the randomisation's active parts; None where it leaves them alone."""
        r, n = self.randomization, self.num_worlds
        self.draws: list[WorldDraw | None] = [None] * n
        self.physics_modder: PhysicsModder | None = None
        self.action_perturbation: ActionPerturbation | None = None
        self.block_sensing: BlockSensing | None = None
        if r.is_none:
            return
        if r.physics:
            self.worlds.use_own_models()
            self.physics_modder = PhysicsModder(self.model, [o.name for o in self.task.objects], self.robot.arm_actuators)
        if ActionPerturbation.changes_actions(r):
            self.action_perturbation = ActionPerturbation(r, n, ACTION_DIM)
        # Whatever the sensing ranges: it holds the sensing stream, part of every randomised random_state().
        self.block_sensing = BlockSensing(r, n, len(self.task.objects), OBJECT_OBS_DIM, BLOCK_POSITION, BLOCK_EULER)

    # -- episodes ---------------------------------------------------------------
    def reset(self, mask: np.ndarray | None = None) -> Observation:
        """Start new episodes in the worlds selected by ``mask [N]`` (all if None)."""
        indices = range(self.num_worlds) if mask is None else np.flatnonzero(mask)
        for i in indices:
            self.reset_world(i, *self.task.draw_episode(self.rngs[i]))
        return self.observe()

    def reset_world(self, i: int, object_starts: np.ndarray, goals: np.ndarray) -> None:
        """Start world ``i`` with the robot in its neutral pose, blocks at ``object_starts [n_obj, 3]``
        and goals ``[n_targets, 3]``. With randomisation the world's parameters are drawn anew and
        the blocks' heights follow the drawn table height and cube size."""
        if self._randomized:
            d = self.draws[i] = draw(self.randomization, self.randomization_rngs[i], len(self.task.objects))
            if self.physics_modder is not None:
                object_starts = self.physics_modder.apply(self.worlds.models[i], self.worlds.datas[i], d, object_starts)
            if self.action_perturbation is not None:
                self.action_perturbation.new_episode(i, d)
            self.block_sensing.new_episode(i, d)
        qpos, ctrl = self._template_qpos.copy(), self._template_ctrl
        if self._randomized and self.draws[i].start_gripper_width is not None:
            ctrl = ctrl.copy()
            self.robot.open_fingers(qpos, ctrl, self.draws[i].start_gripper_width)
        for k, adr in enumerate(self.obj_qpos_adr):
            qpos[adr : adr + 3] = object_starts[k]
            qpos[adr + 3 : adr + 7] = (1.0, 0.0, 0.0, 0.0)
        mocap = self.worlds.datas[i].mocap_pos.copy()
        mocap[self.target_mocap_ids] = goals
        self.worlds.set_state(i, qpos, ctrl, mocap)
        self.goals[i] = goals
        self.elapsed_steps[i] = 0

    def step(self, action: np.ndarray) -> StepResult:
        """Advance all worlds one control step. ``action [N, 4]`` is clipped to [-1, 1]."""
        action = np.asarray(action, dtype=np.float64)
        if action.shape != (self.num_worlds, self.action_dim):
            raise ValueError(f"action must have shape {(self.num_worlds, self.action_dim)}, got {action.shape}")
        # One reduction on the hot path (its sum is non-finite if any entry is); the search only then.
        if not np.isfinite(action.sum()) and not (finite := np.isfinite(action)).all():
            world, dim = np.argwhere(~finite)[0]
            raise ValueError(
                f"non-finite action {action[world, dim]} in world {world}, dimension {dim} "
                f"({int((~finite).any(axis=1).sum())} world(s) affected); no world was stepped"
            )
        # Clipped by hand: np.clip's dispatch costs more than the two ufuncs on a few rows.
        action = np.minimum(np.maximum(action, -1.0), 1.0)
        if self.action_perturbation is not None:
            action = self.action_perturbation(action)
        w = self.worlds
        self._ctrl[:] = self._template_ctrl
        self.robot.control(action, w.qpos, w.site_pos, w.site_mat, w.site_jac, self._ctrl)
        unstable = w.step(self._ctrl)
        self.elapsed_steps += 1
        if unstable.any():
            for i in np.flatnonzero(unstable):
                self.reset_world(i, *self.task.draw_episode(self.rngs[i]))
        obs = self.observe()
        reward = self.task.reward_of(obs.is_success)
        truncated = (self.elapsed_steps >= self.task.max_episode_steps) | unstable
        return StepResult(obs, reward, truncated, unstable)

    # -- read-out ---------------------------------------------------------------
    def _blocks_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Every block's free-joint ``qpos [N, n_obj, 7]`` and ``qvel [N, n_obj, 6]`` (views where the
        addresses are consecutive)."""
        n, k = self.num_worlds, len(self.obj_qpos_adr)
        w = self.worlds
        return w.qpos[:, self._block_qpos].reshape(n, k, 7), w.qvel[:, self._block_qvel].reshape(n, k, 6)

    def object_positions(self) -> np.ndarray:
        """Block positions ``[N, n_obj, 3]`` (a copy)."""
        return self._blocks_state()[0][..., :3].copy()

    def observe(self) -> Observation:
        """The observation in envs/layout.py's layout, the goals and the success flags of every world."""
        w, robot = self.worlds, self.robot
        block_qpos, block_qvel = self._blocks_state()
        positions = block_qpos[..., :3]
        # Orientation from MuJoCo's rotation matrices (already computed: one product and three
        # angles instead of quaternion algebra). The free joint's angular velocity is in the body
        # frame; reported in the world frame.
        orientation = w.body_mat  # the blocks' [N, n_obj, 3, 3]
        angular = (orientation @ block_qvel[..., 3:, None])[..., 0]
        blocks = pack_block(positions, mat_to_euler(orientation), block_qvel[..., :3], angular)
        if self.block_sensing is not None:
            blocks = self.block_sensing(blocks)
        observation = pack_observation(
            w.site_pos, robot.ee_velocity(w.site_jac, w.qvel), robot.gripper_width(w.qpos), blocks
        )
        if self.clock:
            observation = with_clock(observation, self.elapsed_steps, self.task.max_episode_steps)
        achieved = (w.site_pos if self.task.achieved_is_end_effector else positions.reshape(self.num_worlds, -1)).astype(
            np.float32
        )
        desired = self.goals.reshape(self.num_worlds, -1).astype(np.float32)
        return Observation(
            observation=observation,
            achieved_goal=achieved,
            desired_goal=desired,
            is_success=self.task.is_success(achieved, desired),
        )

    def render(self, world: int = 0, camera: str = "front", width: int = 480, height: int = 360) -> np.ndarray:
        return self.worlds.render(world, camera, width, height)

    def close(self) -> None:
        self.worlds.close()
