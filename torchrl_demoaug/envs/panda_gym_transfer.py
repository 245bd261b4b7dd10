"""A trained policy in panda-gym's PyBullet tasks: the same task in a second simulator, zero-shot.

panda-gym 3 defines the tasks this project models (docs/ENVIRONMENTS.md): the same
workspace, goal ranges, action semantics (``action[:3] * 0.05`` m of end-effector
target, ``action[3] * 0.2`` m of finger width) and observation layout (end effector,
fingers' width, then per block position, Euler angles, linear and angular velocity).
What is mapped, as the project's env would do it:

- the gripper action is multiplied by the run's ``env.gripper_action_scale`` (0.3 for
  runs made as the paper's code made them), as the project's robot multiplies it;
- panda-gym's push blocks the gripper (a 3-D action, no width in the observation):
  the policy sees its fingers closed (width 0) and its gripper action is dropped;
- an episode lasts the project's task's steps (stack 100, where panda-gym stops at 50),
  and success is the project's rule (every block within its task's distance of its goal);
- the start: panda-gym resets its fingers closed, the project's env (and the hardware's reset
  procedure) open, 8 cm apart. ``open_start`` opens panda-gym's fingers at the reset, before the
  first observation, as the project's env starts; without it the policy starts as panda-gym does.
  A gripper panda-gym blocks (push) stays closed either way.

Needs the ``transfer`` extra: ``pip install -e '.[transfer]'``.
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict
from torchrl.envs.utils import ExplorationType, set_exploration_type

from torchrl_demoaug.envs.layout import GRIPPER_WIDTH, with_clock
from torchrl_demoaug.robot import MAX_GRIPPER_WIDTH
from torchrl_demoaug.tasks import Task

PANDA_GYM_IDS = {"push": "PandaPush-v3", "pick_and_place": "PandaPickAndPlace-v3", "stack": "PandaStack-v3"}
BLOCKED_GRIPPER = frozenset({"push"})  # the tasks whose fingers panda-gym blocks closed
CLOSED_WIDTH = 0.0  # what a policy sees of panda-gym push's blocked fingers


def make_panda_gym_env(task: Task):
    """panda-gym's env of ``task``, its episodes as long as the project's."""
    try:
        import gymnasium as gym
        import panda_gym  # noqa: F401  (registers the Panda*-v3 ids)
    except ImportError as error:
        raise RuntimeError(f"panda-gym is not installed ({error}): pip install -e '.[transfer]'") from None
    if task.name not in PANDA_GYM_IDS:
        raise ValueError(f"panda-gym has no task like {task.name!r}; it has {', '.join(PANDA_GYM_IDS)}")
    return gym.make(PANDA_GYM_IDS[task.name], max_episode_steps=task.max_episode_steps)


def project_observation(panda_gym_observation: np.ndarray, blocked_gripper: bool) -> np.ndarray:
    """panda-gym's observation in the project's layout (envs/layout.py): with a blocked gripper
    panda-gym leaves out the fingers' width, which is inserted, closed."""
    if not blocked_gripper:
        return panda_gym_observation
    at = GRIPPER_WIDTH.start
    return np.concatenate([panda_gym_observation[:at], [CLOSED_WIDTH], panda_gym_observation[at:]])


def panda_gym_action(action: np.ndarray, blocked_gripper: bool, gripper_action_scale: float) -> np.ndarray:
    """The project's 4-D action as panda-gym's env takes it (3-D with a blocked gripper)."""
    if blocked_gripper:
        return action[:3]
    return np.concatenate([action[:3], action[3:] * gripper_action_scale])


def open_fingers(env) -> dict:
    """panda-gym's fingers set as the project's reset sets its own (``MAX_GRIPPER_WIDTH`` apart, each
    finger joint half of it); the observation then."""
    robot = env.unwrapped.robot
    robot.sim.set_joint_angles(robot.body_name, joints=robot.fingers_indices, angles=np.full(2, MAX_GRIPPER_WIDTH / 2))
    return env.unwrapped._get_obs()


@torch.no_grad()
def panda_gym_episode(env, policy, task: Task, seed: int, gripper_action_scale: float, clock: bool = False,
                      open_start: bool = False) -> dict:
    """One episode of the deterministic ``policy`` in panda-gym's ``env``; its last observation.
    ``clock``: the policy reads the episode clock (``env.clock``) after the observation; ``open_start``:
    the fingers open at the reset, as the project's env starts (a blocked gripper stays closed)."""
    blocked = bool(env.unwrapped.robot.block_gripper)
    observation, _ = env.reset(seed=seed)
    if open_start and not blocked:
        observation = open_fingers(env)
    for step in range(task.max_episode_steps):
        projected = project_observation(observation["observation"], blocked)
        if clock:
            projected = with_clock(projected, step, task.max_episode_steps)
        td = TensorDict({
            "observation": torch.as_tensor(projected, dtype=torch.float32)[None],
            "desired_goal": torch.as_tensor(observation["desired_goal"], dtype=torch.float32)[None],
        }, [1])
        with set_exploration_type(ExplorationType.DETERMINISTIC):
            action = policy(td)["action"][0].numpy()
        observation, *_ = env.step(panda_gym_action(action, blocked, gripper_action_scale))
    return observation


def panda_gym_success(policy, task: Task, episodes: int, seed: int, gripper_action_scale: float,
                      clock: bool = False, open_start: bool = False) -> float:
    """The deterministic ``policy``'s success share over ``episodes`` panda-gym episodes
    (episode k reset with seed ``seed + k``), by the project's success rule."""
    env = make_panda_gym_env(task)
    try:
        last = [panda_gym_episode(env, policy, task, seed + k, gripper_action_scale, clock, open_start)
                for k in range(episodes)]
    finally:
        env.close()
    return sum(bool(task.is_success(o["achieved_goal"], o["desired_goal"])) for o in last) / episodes
