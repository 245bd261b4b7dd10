import numpy as np
import pytest
import torch
from tensordict import TensorDict
from torchrl.collectors import Collector
from torchrl.envs.utils import check_env_specs

from torchrl_demoaug.demos.oculus import load_shipped
from torchrl_demoaug.demos.tracking import Tracking
from torchrl_demoaug.envs import PandaEnv
from torchrl_demoaug.learner.preplay import PrePlay, PrePlayEnv, ReverseCurriculum

POLICY_ACTION = 0.123


def _policy(td):
    return td.set("action", torch.full(td["observation"].shape[:-1] + (4,), POLICY_ACTION))


def _preplay_env(task, demo, n=6, share=1.0, seed=0):
    env = PandaEnv(task, num_worlds=n, seed=seed)
    return PrePlayEnv(env, PrePlay(load_shipped(demo), n, env.task.max_episode_steps, share=share, seed=seed))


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
    env = _preplay_env("push", "push_pickup", n=400, share=1.0)
    env.reset()
    assert env.transform.preplay_steps.min() == 0 and env.transform.preplay_steps.max() == 49  # n ~ U{0..T-1}


def test_a_partial_reset_starts_over_only_the_worlds_it_resets():
    """The collector resets the worlds whose episode ended; the others go on with their pre-play
    (its length, its step, its path and its noise) as if nothing happened."""
    env = _preplay_env("stack", "stack", n=6, share=1.0)
    td = env.reset()
    for _ in range(5):
        td = env.step(_policy(td))["next"]
    preplay, follower = env.transform, env.transform.follower
    before = {"n": preplay.preplay_steps.copy(), "targets": follower.targets.copy(),
              "sigma": follower.noise.sigma.copy(), "noise": follower.noise.state.copy()}
    reset = np.array([False, True, False, False, True, False])
    env.reset(TensorDict({"_reset": torch.as_tensor(reset).reshape(6, 1)}, batch_size=[6]))
    kept = ~reset
    assert (preplay.elapsed[kept] == 5).all() and (preplay.elapsed[reset] == 0).all()
    np.testing.assert_array_equal(preplay.preplay_steps[kept], before["n"][kept])
    np.testing.assert_array_equal(follower.targets[kept], before["targets"][kept])
    np.testing.assert_array_equal(follower.noise.sigma[kept], before["sigma"][kept])
    np.testing.assert_array_equal(follower.noise.state[kept], before["noise"][kept])
    assert not np.array_equal(follower.targets[reset], before["targets"][reset])  # new starts, new paths
    assert not np.array_equal(follower.noise.sigma[reset], before["sigma"][reset])  # new noise draws
    env.close()


def test_the_draws_follow_the_seed_and_the_options_reach_the_follower():
    demo = load_shipped("push_pickup")
    assert PrePlay(demo, 1, 50).share == 0.5  # the paper's half of the episodes
    firmer = Tracking(position_gain=20.0, retarget=True)
    assert PrePlay(demo, 1, 50, tracking=firmer).follower.tracking == firmer

    def draws(seed):
        env = _preplay_env("push", "push_pickup", n=64, share=0.5, seed=seed)
        env.reset()
        return env.transform.preplay_steps.copy()

    np.testing.assert_array_equal(draws(3), draws(3))
    assert not np.array_equal(draws(3), draws(4))


def test_bad_share_is_refused():
    with pytest.raises(ValueError, match=r"share must be in \[0, 1\]"):
        PrePlay(load_shipped("stack"), 1, 100, share=2.0)


def test_pre_play_draws_no_shorter_than_its_floor():
    env = _preplay_env("push", "push_pickup", n=200, share=1.0)
    env.transform.min_steps = 40
    env.reset()
    assert env.transform.preplay_steps.min() >= 40 and env.transform.preplay_steps.max() <= 49


def test_pre_play_draws_within_its_floor_and_ceiling():
    env = _preplay_env("push", "push_pickup", n=200, share=1.0)
    env.transform.min_steps, env.transform.max_steps = 20, 24
    env.reset()
    assert set(env.transform.preplay_steps) == {20, 21, 22, 23, 24}


def _curriculum(monkeypatch, success_by_floor: dict, **kwargs):
    """A curriculum whose judge's evaluation is a table: floor -> the policy's success from there."""
    from torchrl_demoaug.learner import preplay as preplay_module

    judged, ceilings, policies = [], [], []

    def evaluate(env, policy):
        policies.append(policy)
        judged.append(env.transform.min_steps)
        ceilings.append(env.transform.max_steps)
        return success_by_floor[env.transform.min_steps]

    monkeypatch.setattr(preplay_module, "evaluate", evaluate)
    preplay = PrePlay(load_shipped("stack"), 8, 100, share=0.5, seed=0)
    judge = PrePlayEnv(PandaEnv("stack", num_worlds=2, seed=1), PrePlay(load_shipped("stack"), 2, 100, share=0.5))
    args = {"start": 0.8, "step": 0.1, "success": 0.5, **kwargs}
    curriculum = ReverseCurriculum(preplay, judge, **args)
    curriculum.ceilings = ceilings  # the judge's longest pre-play at each evaluation
    curriculum.policies = policies  # the policy each evaluation judged
    return curriculum, preplay, judged


def test_the_curriculum_hands_over_earlier_as_the_policy_succeeds_from_the_floor(monkeypatch):
    table = {80: 0.6, 70: 0.5, 60: 0.3}
    curriculum, preplay, judged = _curriculum(monkeypatch, table)
    assert curriculum.floor == preplay.min_steps == 80
    assert curriculum.judge.transform.share == 1.0  # every judged episode is pre-played
    assert curriculum.advance(policy=None) == 0.3  # passes at 80 and 70 (0.5 is the bar), not at 60
    assert judged == [80, 70, 60] and curriculum.floor == preplay.min_steps == 60
    table.update({60: 0.1})
    assert curriculum.advance(policy=None) == 0.1 and curriculum.floor == 60  # not yet
    table.update({60: 0.9, 50: 0.7, 40: 0.6, 30: 0.5, 20: 0.5, 10: 0.8})
    assert curriculum.advance(policy=None) == 0.8
    assert curriculum.floor == 0 and judged[-1] == 10
    judged.clear()
    assert np.isnan(curriculum.advance(policy=None)) and judged == []  # the paper's draw from here on


def test_the_curriculum_judges_the_policy_it_is_given(monkeypatch):
    curriculum, _, _ = _curriculum(monkeypatch, {80: 0.6, 70: 0.1})
    policy = object()
    curriculum.advance(policy)
    assert curriculum.policies == [policy, policy]


def test_a_banded_curriculum_is_judged_on_the_hand_overs_just_above_its_floor(monkeypatch):
    curriculum, _, judged = _curriculum(monkeypatch, {80: 0.6, 70: 0.5, 60: 0.3}, band=0.15)
    curriculum.advance(policy=None)
    assert judged == [80, 70, 60] and curriculum.ceilings == [94, 84, 74]  # floor .. floor + 14
    unbanded, _, _ = _curriculum(monkeypatch, {80: 0.0})
    unbanded.advance(policy=None)
    assert unbanded.ceilings == [99]  # the rest of the episode


def test_the_curriculum_floor_survives_a_resume(monkeypatch):
    curriculum, _, _ = _curriculum(monkeypatch, {80: 1.0, 70: 0.0})
    curriculum.advance(policy=None)
    restored, preplay, _ = _curriculum(monkeypatch, {})
    restored.load_state_dict(curriculum.state_dict())
    assert restored.floor == preplay.min_steps == 70
    # The judge's pre-play draws were seeded from the OS: they agree only once restored.
    assert restored.judge.random_state() == curriculum.judge.random_state()


def test_the_curriculum_accepts_its_edges(monkeypatch):
    for edge in ({"start": 0.0}, {"step": 1.0}, {"success": 0.0}, {"success": 1.0}, {"band": 1.0}):
        _curriculum(monkeypatch, {}, **edge)
    tiny, preplay, _ = _curriculum(monkeypatch, {}, start=0.999, step=0.001, band=0.001)
    assert tiny.step == 1 and tiny.band == 1  # at least one step
    assert preplay.min_steps == 99  # the floor stays within the 100-step episode


@pytest.mark.parametrize("bad", [{"start": 1.0}, {"step": 0.0}, {"step": 1.5}, {"success": 1.5}, {"band": 0.0},
                                 {"band": 1.2}])
def test_a_bad_curriculum_is_refused(monkeypatch, bad):
    with pytest.raises(ValueError, match=r"pre-play curriculum .*: need 0 <= start < 1, 0 < step <= 1"):
        _curriculum(monkeypatch, {}, **bad)


def test_the_collector_steps_the_env_whose_floor_the_curriculum_moves(monkeypatch):
    from torchrl_demoaug.learner import preplay as preplay_module

    env = _preplay_env("push", "push_pickup", n=8, share=1.0)
    judge = _preplay_env("push", "push_pickup", n=2, seed=1)
    curriculum = ReverseCurriculum(env.transform, judge, start=0.8, step=0.1, success=0.5)
    monkeypatch.setattr(preplay_module, "evaluate", lambda env, policy: {40: 1.0, 35: 1.0, 30: 0.0}[env.transform.min_steps])
    collector = Collector(env, _policy, frames_per_batch=8 * 50, total_frames=2 * 8 * 50, reset_at_each_iter=True)
    shortest = []
    for batch in collector:
        shortest.append(int(batch["next", "preplay"].reshape(8, 50).sum(-1).min()))
        curriculum.advance(policy=None)
    collector.shutdown()
    assert shortest[0] >= 40 and 30 <= shortest[1] < 40  # 0.8 and 0.1 of push's 50 steps
