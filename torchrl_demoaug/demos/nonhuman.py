"""Demonstrations made by a policy instead of a person (the paper's "non-human demo" ablation).

The policy (the scripted oracle here, or a trained agent's deterministic actor:
the paper's non-human buffer was "created by trained agent"; the learner opens
the run, learner/demo_sources.py ``agent_demonstration``) runs one episode in
the scene the VR recordings were made in, so the
converted demonstration has the same well-conditioned start-goal spans as
the human one (a start and goal that nearly coincide on an axis would leave
the augmentation nothing to scale).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from tensordict import TensorDict

from torchrl_demoaug.demos.augment import stack_episodes
from torchrl_demoaug.demos.convert import episode_to_demonstration
from torchrl_demoaug.demos.format import Demonstration
from torchrl_demoaug.demos.recordings import RECORDING_SCENES
from torchrl_demoaug.envs.core import Observation, TaskSimulation
from torchrl_demoaug.oracles import ScriptedPolicy
from torchrl_demoaug.tasks import make_task
from torchrl_demoaug.tasks.base import CUBE_HALF_SIZE

Policy = Callable[[Observation], np.ndarray]  # batched observation of one world -> action [1, 4]


def recording_scene(task: str) -> tuple[np.ndarray, np.ndarray]:
    """``(object_starts, goals) [n_obj, 3]`` of the VR recordings, with blocks placed as the task places them.

    Stack's top block starts 4 cm up and drops, as in every stack episode.
    """
    starts, goals = (np.array(v, dtype=np.float64) for v in RECORDING_SCENES[task])
    if task == "stack":
        starts[1, 2] = 3 * CUBE_HALF_SIZE
    return starts, goals


def record_episode(sim: TaskSimulation, policy: Policy) -> TensorDict:
    """Run ``policy`` for one full episode from the current (just reset) state of ``sim``'s single world.

    Returns the episode ``[T]`` in the collector layout.
    """
    if sim.num_worlds != 1:
        raise ValueError(f"record_episode needs a one-world simulation, got {sim.num_worlds} worlds")
    obs = sim.observe()
    observations, actions, rewards = [obs], [], []
    for _ in range(sim.task.max_episode_steps):
        action = np.clip(np.asarray(policy(obs), dtype=np.float32).reshape(1, -1), -1.0, 1.0)
        result = sim.step(action)
        obs = result.obs
        observations.append(obs)
        actions.append(action)
        rewards.append(result.reward)
    return stack_episodes(observations, np.stack(actions), np.stack(rewards))[0]


def policy_demonstration(
    task: str, make_policy: Callable[[TaskSimulation], Policy], source: dict, gripper_action_scale: float = 1.0,
    clock: bool = False,
) -> Demonstration:
    """One successful episode in the recording scene, as a Demonstration.

    ``make_policy(sim)`` is called once the world is placed (a scripted
    policy plans there) and returns the policy; the world steps at
    ``gripper_action_scale``, the one the policy acts for, its observation ending with the episode
    clock if ``clock`` (the policy's ``env.clock``). Raises RuntimeError
    if the episode does not end in success.
    """
    sim = TaskSimulation(make_task(task), num_worlds=1, seed=0, gripper_action_scale=gripper_action_scale, clock=clock)
    try:
        sim.reset_world(0, *recording_scene(task))
        episode = record_episode(sim, make_policy(sim))
        gripper_step = sim.robot.gripper_step
    finally:
        sim.close()
    if not bool(episode["next", "is_success"][-1]):
        raise RuntimeError(f"the {source.get('kind', 'policy')} episode of {task!r} did not end in success")
    return episode_to_demonstration(episode, task, source, gripper_step=gripper_step)


def _scripted(sim: TaskSimulation) -> Policy:
    oracle = ScriptedPolicy(sim)
    oracle.reset()
    return oracle.act


def oracle_demonstration(task: str) -> Demonstration:
    """The scripted oracle's episode in the recording scene, as a Demonstration."""
    return policy_demonstration(task, _scripted, {"kind": "scripted_oracle"})
