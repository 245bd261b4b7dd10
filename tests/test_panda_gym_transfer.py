"""The policy's view of panda-gym's tasks (envs/panda_gym_transfer.py): the mapped observation
holds each field where the project's layout puts it, and the mapped action moves the arm as
the project's does. A policy written against the project's layout must work there unchanged."""

import numpy as np
import pytest
import torch
from tensordict.nn import TensorDictModule

from torchrl_demoaug.envs.layout import EE_POSITION, GRIPPER_WIDTH, block_position
from torchrl_demoaug.envs.panda_gym_transfer import (
    BLOCKED_GRIPPER,
    make_panda_gym_env,
    panda_gym_action,
    panda_gym_episode,
    project_observation,
)
from torchrl_demoaug.tasks import make_task

pytest.importorskip("panda_gym")


def test_a_blocked_gripper_is_seen_closed_and_its_action_dropped():
    observation = np.arange(18.0)  # panda-gym push: ee (6), then the block (12)
    mapped = project_observation(observation, blocked_gripper=True)
    assert mapped.shape == (19,) and mapped[6] == 0.0
    assert np.array_equal(mapped[block_position(0)], observation[6:9])
    assert np.array_equal(project_observation(np.arange(19.0), blocked_gripper=False), np.arange(19.0))
    assert np.array_equal(panda_gym_action(np.array([0.1, 0.2, 0.3, 1.0]), True, 0.3), [0.1, 0.2, 0.3])
    assert np.allclose(panda_gym_action(np.array([0.1, 0.2, 0.3, 1.0]), False, 0.3), [0.1, 0.2, 0.3, 0.3])


class HoverOverBlock(torch.nn.Module):
    """Moves the end effector to 5 cm above block 0, read from the project's layout."""

    def forward(self, observation, desired_goal):
        error = observation[..., block_position(0)] + torch.tensor([0.0, 0.0, 0.05]) - observation[..., EE_POSITION]
        return torch.cat([(10 * error).clamp(-1, 1), torch.ones_like(error[..., :1])], -1)


def test_a_policy_trained_with_the_clock_reads_it_in_panda_gym():
    task = make_task("push")
    seen = []

    def still(observation, desired_goal):
        seen.append(observation[0, -1].item())
        return torch.zeros(1, 4)

    env = make_panda_gym_env(task)
    try:
        panda_gym_episode(env, TensorDictModule(still, ["observation", "desired_goal"], ["action"]), task, 0, 0.3,
                          clock=True)
    finally:
        env.close()
    assert seen == pytest.approx([t / 50 for t in range(50)])


@pytest.mark.parametrize("task_name", ["push", "pick_and_place"])
def test_a_policy_of_the_projects_layout_acts_in_panda_gym(task_name):
    task = make_task(task_name)
    policy = TensorDictModule(HoverOverBlock(), in_keys=["observation", "desired_goal"], out_keys=["action"])
    env = make_panda_gym_env(task)
    try:
        for seed in range(3):
            last = panda_gym_episode(env, policy, task, seed, gripper_action_scale=0.3)
            ee, block = last["observation"][:3], last["achieved_goal"]
            assert np.linalg.norm(ee - (block + [0.0, 0.0, 0.05])) < 0.01, (seed, ee, block)
    finally:
        env.close()


@pytest.mark.parametrize("task_name", ["push", "pick_and_place", "stack"])
def test_the_projects_start_opens_the_fingers_panda_gym_closes(task_name):
    """panda-gym resets its fingers closed; with ``open_start`` the policy's first observation shows
    them open as the project's reset leaves them (MAX_GRIPPER_WIDTH), where panda-gym does not block them."""
    from torchrl_demoaug.robot import MAX_GRIPPER_WIDTH

    task = make_task(task_name)
    first = {}
    env = make_panda_gym_env(task)
    try:
        for open_start in (False, True):
            seen = []

            def still(observation, desired_goal, seen=seen):
                seen.append(observation[0, GRIPPER_WIDTH.start].item())
                return torch.zeros(1, 4)

            panda_gym_episode(env, TensorDictModule(still, ["observation", "desired_goal"], ["action"]), task, 0, 0.3,
                              open_start=open_start)
            first[open_start] = seen[0]
    finally:
        env.close()
    assert first[False] == pytest.approx(0.0, abs=1e-3)
    expected = 0.0 if task_name in BLOCKED_GRIPPER else MAX_GRIPPER_WIDTH
    assert first[True] == pytest.approx(expected, abs=1e-3), first
