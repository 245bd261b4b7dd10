import numpy as np
import pytest
import torch
from torchrl.collectors import Collector
from torchrl.envs import TransformedEnv
from torchrl.envs.utils import check_env_specs

from torchrl_demoaug.demos.oculus import load_shipped
from torchrl_demoaug.envs import PandaEnv
from torchrl_demoaug.learner.preplay import PrePlay, ReverseCurriculum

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


def test_pre_play_draws_no_shorter_than_its_floor():
    env = _preplay_env("push", "push_pickup", n=200, share=1.0)
    env.transform.min_steps = 40
    env.reset()
    assert env.transform.preplay_steps.min() >= 40 and env.transform.preplay_steps.max() <= 49


def _curriculum(**kwargs):
    preplay = PrePlay(load_shipped("stack"), 8, 100, share=0.5, seed=0)
    args = {"start": 0.8, "step": 0.1, "success": 0.5, "window": 10, **kwargs}
    return ReverseCurriculum(preplay, **args), preplay


def _episodes(n_steps, solved):
    return torch.tensor(n_steps), torch.tensor(solved)


def test_the_curriculum_hands_over_earlier_as_pre_played_episodes_succeed():
    curriculum, preplay = _curriculum()
    assert curriculum.floor == preplay.min_steps == 80
    # Not pre-played episodes (n = 0) never count; pre-played ones below the bar hold the floor.
    curriculum.observe(*_episodes([0] * 10 + [85] * 10, [True] * 10 + [False] * 6 + [True] * 4))
    assert curriculum.floor == 80
    # That window was spent: the next one is judged on its own (5 of 10 meet the bar of 0.5).
    curriculum.observe(*_episodes([90] * 10, [True] * 5 + [False] * 5))
    assert curriculum.floor == preplay.min_steps == 70
    for _ in range(7):
        curriculum.observe(*_episodes([99] * 10, [True] * 10))
    assert curriculum.floor == 0  # the paper's n ~ U{0..T-1} from here on; nothing moves it again
    curriculum.observe(*_episodes([0] * 10, [False] * 10))
    assert curriculum.floor == 0


def test_the_curriculum_state_survives_a_resume():
    curriculum, _ = _curriculum()
    curriculum.observe(*_episodes([90] * 10, [True] * 10))
    curriculum.observe(*_episodes([75] * 4, [True] * 4))
    restored, preplay = _curriculum()
    restored.load_state_dict(curriculum.state_dict())
    assert (restored.floor, restored.seen, restored.solved) == (70, 4, 4) and preplay.min_steps == 70


@pytest.mark.parametrize("bad", [{"start": 1.0}, {"step": 0.0}, {"success": 1.5}, {"window": 0}])
def test_a_bad_curriculum_is_refused(bad):
    with pytest.raises(ValueError, match="pre-play curriculum"):
        _curriculum(**bad)


def test_the_collector_steps_the_env_whose_floor_the_curriculum_moves():
    env = _preplay_env("push", "push_pickup", n=8, share=0.5)
    curriculum = ReverseCurriculum(env.transform, start=0.8, step=0.1, success=0.0, window=1)
    collector = Collector(env, _policy, frames_per_batch=8 * 50, total_frames=3 * 8 * 50, reset_at_each_iter=True)
    floors = []
    for batch in collector:
        steps = batch["next", "preplay"].reshape(8, 50).sum(-1)
        assert ((steps == 0) | (steps >= curriculum.floor)).all() and (steps > 0).any()
        floors.append(curriculum.floor)
        curriculum.observe(steps, batch["next", "is_success"][:, -1].reshape(-1))
    collector.shutdown()
    assert floors == [40, 35, 30]  # 0.8 and 0.1 of push's 50 steps; success 0 lets every window move it
