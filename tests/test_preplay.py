import numpy as np
import pytest
import torch
from torchrl.collectors import Collector
from torchrl.envs import TransformedEnv
from torchrl.envs.utils import check_env_specs

from torchrl_demoaug.demos.oculus import load_shipped
from torchrl_demoaug.envs import PandaEnv
from torchrl_demoaug.learner.preplay import PrePlay

POLICY_ACTION = 0.123


def _policy(td):
    return td.set("action", torch.full(td["observation"].shape[:-1] + (4,), POLICY_ACTION))


def _preplay_env(task, demo, n=6, share=1.0, seed=0):
    env = PandaEnv(task, num_worlds=n, seed=seed)
    return TransformedEnv(env, PrePlay(load_shipped(demo), n, env.task.max_episode_steps, share=share, seed=seed))


@pytest.mark.parametrize("task,demo", [("push", "push_pickup"), ("pick_and_place", "pick_and_place"), ("stack", "stack")])
def test_scripted_for_exactly_n_steps_then_the_policy(task, demo):
    env = _preplay_env(task, demo)
    check_env_specs(env)
    td = env.reset()
    n = env.transform.preplay_steps.copy()
    steps = env.base_env.task.max_episode_steps
    actions, flags = [], []
    for _ in range(steps):
        td = env.step(_policy(td))
        actions.append(td["action"].clone())
        flags.append(td["next", "preplay"].squeeze(-1).clone())
        td = td["next"]
    actions, flags = torch.stack(actions, 1), torch.stack(flags, 1)  # [N, T, ...]
    for world in range(len(n)):
        assert flags[world, : n[world]].all() and not flags[world, n[world] :].any()
        assert (actions[world, n[world] :] == POLICY_ACTION).all()
        assert not (actions[world, : n[world]] == POLICY_ACTION).all(-1).any()
    env.close()


def test_stored_actions_are_the_executed_ones():
    """Collected pre-play data replays to the same trajectory in a fresh env."""
    env = _preplay_env("pick_and_place", "pick_and_place", n=4)
    collector = Collector(env, _policy, frames_per_batch=4 * 50, total_frames=4 * 50)
    batch = next(iter(collector))
    collector.shutdown()
    assert batch["next", "preplay"].any()
    replay = PandaEnv("pick_and_place", num_worlds=4, seed=0)
    td = replay.reset()
    assert torch.equal(td["observation"], batch["observation"][:, 0])
    for t in range(50):
        td["action"] = batch["action"][:, t]
        td = replay.step(td)["next"]
        np.testing.assert_array_equal(td["observation"].numpy(), batch["next", "observation"][:, t].numpy())


def test_share_zero_never_scripts_and_share_half_about_half():
    env = _preplay_env("push", "push_pickup", n=64, share=0.0)
    env.reset()
    assert (env.transform.preplay_steps == 0).all()
    env = _preplay_env("push", "push_pickup", n=400, share=0.5)
    env.reset()
    active = env.transform.preplay_steps > 0
    assert 0.4 < active.mean() < 0.6  # n = 0 is possible for an active world, so slightly below 0.5
    assert env.transform.preplay_steps.max() <= 49


def test_bad_share_is_refused():
    with pytest.raises(ValueError, match=r"share must be in \[0, 1\]"):
        PrePlay(load_shipped("stack"), 1, 100, share=2.0)
