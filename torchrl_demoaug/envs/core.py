"""The env proper, free of any RL framework: robot + task over N worlds, in numpy.

The TorchRL env and the Gymnasium env are thin front ends over this class,
so both see the same physics, observations, reward and reset logic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from torchrl_demoaug.envs.layout import OBJECT_OBS_DIM, obs_dim, pack_block, pack_observation
from torchrl_demoaug.robot import ACTION_DIM, EE_SITE, Panda
from torchrl_demoaug.sim import BatchedWorlds, build_model
from torchrl_demoaug.sim.rotations import quat_to_euler, rotate_by_quat
from torchrl_demoaug.tasks import Task

N_SUBSTEPS = 20  # 20 x 2 ms = one 40 ms control step (25 Hz), as panda-gym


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
    unit gripper action does (``robot.Panda``).
    """

    def __init__(
        self,
        task: Task,
        num_worlds: int = 1,
        seed: int | None = None,
        num_threads: int | None = None,
        gripper_action_scale: float = 1.0,
    ):
        self.task = task
        self.num_worlds = num_worlds
        model = build_model(task.objects, task.targets)
        self.model = model
        self.worlds = BatchedWorlds(model, num_worlds, EE_SITE, N_SUBSTEPS, num_threads)
        self.robot = Panda(model, gripper_action_scale)
        self.obj_qpos_adr = np.array([model.joint(f"{o.name}/joint").qposadr[0] for o in task.objects])
        self.obj_dof_adr = np.array([model.joint(f"{o.name}/joint").dofadr[0] for o in task.objects])
        self.target_mocap_ids = np.array([model.body(f"{t.name}_target/marker").mocapid[0] for t in task.targets])
        self.obs_dim = obs_dim(len(task.objects))
        self.goal_dim = task.goal_dim
        self.action_dim = ACTION_DIM
        self.goals = np.zeros((num_worlds, len(task.targets), 3))
        self.elapsed_steps = np.zeros(num_worlds, dtype=np.int64)
        self._ctrl = np.zeros((num_worlds, model.nu))
        self._template_qpos = model.qpos0.copy()
        self.robot.neutral_qpos(self._template_qpos)
        self._template_ctrl = np.zeros(model.nu)
        self.robot.neutral_ctrl(self._template_ctrl)
        self.seed(seed)
        self.reset()  # every world holds a valid episode from the start

    def seed(self, seed: int | None) -> None:
        """Give each world its own stream, all derived from ``seed``."""
        children = np.random.SeedSequence(seed).spawn(self.num_worlds)
        self.rngs = [np.random.default_rng(child) for child in children]

    # -- episodes ---------------------------------------------------------------
    def reset(self, mask: np.ndarray | None = None) -> Observation:
        """Start new episodes in the worlds selected by ``mask [N]`` (all if None)."""
        indices = range(self.num_worlds) if mask is None else np.flatnonzero(mask)
        for i in indices:
            self.reset_world(i, *self.task.draw_episode(self.rngs[i]))
        return self.observe()

    def reset_world(self, i: int, object_starts: np.ndarray, goals: np.ndarray) -> None:
        """Start world ``i`` with the robot in its neutral pose, blocks at ``object_starts [n_obj, 3]``
        and goals ``[n_targets, 3]``."""
        qpos = self._template_qpos.copy()
        for k, adr in enumerate(self.obj_qpos_adr):
            qpos[adr : adr + 3] = object_starts[k]
            qpos[adr + 3 : adr + 7] = (1.0, 0.0, 0.0, 0.0)
        mocap = self.worlds.datas[i].mocap_pos.copy()
        mocap[self.target_mocap_ids] = goals
        self.worlds.set_state(i, qpos, self._template_ctrl, mocap)
        self.goals[i] = goals
        self.elapsed_steps[i] = 0

    def step(self, action: np.ndarray) -> StepResult:
        """Advance all worlds one control step. ``action [N, 4]`` is clipped to [-1, 1]."""
        action = np.asarray(action, dtype=np.float64)
        if action.shape != (self.num_worlds, self.action_dim):
            raise ValueError(f"action must have shape {(self.num_worlds, self.action_dim)}, got {action.shape}")
        bad = ~np.isfinite(action)
        if bad.any():
            world, dim = np.argwhere(bad)[0]
            raise ValueError(
                f"non-finite action {action[world, dim]} in world {world}, dimension {dim} "
                f"({int(bad.any(axis=1).sum())} world(s) affected); no world was stepped"
            )
        action = np.clip(action, -1.0, 1.0)
        w = self.worlds
        self._ctrl[:] = self._template_ctrl
        self.robot.control(action, w.qpos, w.site_pos, w.site_mat, w.site_jac, self._ctrl)
        unstable = w.step(self._ctrl)
        self.elapsed_steps += 1
        if unstable.any():
            for i in np.flatnonzero(unstable):
                self.reset_world(i, *self.task.draw_episode(self.rngs[i]))
        obs = self.observe()
        reward = self.task.compute_reward(obs.achieved_goal, obs.desired_goal)
        truncated = (self.elapsed_steps >= self.task.max_episode_steps) | unstable
        return StepResult(obs, reward, truncated, unstable)

    # -- read-out ---------------------------------------------------------------
    def object_positions(self) -> np.ndarray:
        """Block positions ``[N, n_obj, 3]``."""
        qpos = self.worlds.qpos
        if not len(self.obj_qpos_adr):
            return np.zeros((self.num_worlds, 0, 3))
        return np.stack([qpos[:, a : a + 3] for a in self.obj_qpos_adr], axis=1)

    def observe(self) -> Observation:
        """The observation in envs/layout.py's layout, the goals and the success flags of every world."""
        w, robot = self.worlds, self.robot
        positions = self.object_positions()
        blocks = np.empty((self.num_worlds, len(self.obj_qpos_adr), OBJECT_OBS_DIM))
        for k, (qa, va) in enumerate(zip(self.obj_qpos_adr, self.obj_dof_adr)):
            quat = w.qpos[:, qa + 3 : qa + 7]
            # MuJoCo's free-joint angular velocity is in the body frame; report it in the world frame.
            ang_world = rotate_by_quat(quat, w.qvel[:, va + 3 : va + 6])
            blocks[:, k] = pack_block(positions[:, k], quat_to_euler(quat), w.qvel[:, va : va + 3], ang_world)
        observation = pack_observation(
            w.site_pos, robot.ee_velocity(w.site_jac, w.qvel), robot.gripper_width(w.qpos), blocks
        )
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
