import json

import pytest
import torch
from tensordict import TensorDict

from torchrl_demoaug.learner.replay import make_replay_buffer, whole_episodes
from torchrl_demoaug.tasks import make_task

T, GOAL = 10, 3


def _episodes(n, offset, seed=0):
    """Synthetic episodes whose achieved goals encode (episode, step), so rows can be traced."""
    g = torch.Generator().manual_seed(seed)
    ep = torch.arange(n, dtype=torch.float32)[:, None, None] + offset
    t = torch.arange(T, dtype=torch.float32)[None, :, None]
    achieved = torch.cat([ep.expand(n, T, 1), t.expand(n, T, 1) / 100, torch.zeros(n, T, 1)], -1)
    next_achieved = achieved + torch.tensor([0.0, 0.01, 0.0])
    desired = torch.rand(n, 1, GOAL, generator=g).expand(n, T, GOAL).clone()
    task = make_task("push")
    last = torch.zeros(n, T, 1, dtype=torch.bool)
    last[:, -1] = True  # fixed-length episodes, truncated at their last step
    return TensorDict(
        {
            "observation": torch.randn(n, T, 19, generator=g),
            "achieved_goal": achieved,
            "desired_goal": desired,
            "action": torch.rand(n, T, 4, generator=g) * 2 - 1,
            "next": {
                "observation": torch.randn(n, T, 19, generator=g),
                "achieved_goal": next_achieved,
                "desired_goal": desired,
                "reward": task.compute_reward(next_achieved, desired).unsqueeze(-1),
                "done": last.clone(),
                "terminated": torch.zeros(n, T, 1, dtype=torch.bool),
                "truncated": last.clone(),
                "unstable": torch.zeros(n, T, 1, dtype=torch.bool),
            },
        },
        [n, T],
    )


def _buffer(demo_share=0.25, her=True, batch_size=256, seed=0):
    rb = make_replay_buffer(
        make_task("push").compute_reward,
        max_agent_episodes=50,
        max_demo_episodes=20,
        batch_size=batch_size,
        demo_share=demo_share,
        her=her,
        seed=seed,
    )
    rb.extend(whole_episodes(_episodes(8, offset=0)))
    rb.storage.add_demos(whole_episodes(_episodes(5, offset=100, seed=1)))
    return rb


@pytest.mark.parametrize("share,batch,expected", [(0.25, 256, 64), (0.25, 100, 25), (0.0, 64, 0), (1.0, 32, 32), (0.3, 10, 3)])
def test_exact_demo_share_in_every_batch(share, batch, expected):
    rb = _buffer(demo_share=share, batch_size=batch)
    for _ in range(5):
        sample = rb.sample()
        assert sample.shape == (batch,)
        assert int(sample["from_demo"].sum()) == expected
        # demo rows really come from the demo storage (episode ids >= 100), agent rows from the agent's
        assert (sample["achieved_goal"][sample["from_demo"], 0] >= 100).all()
        assert (sample["achieved_goal"][~sample["from_demo"], 0] < 100).all()


def test_demo_rows_are_never_relabelled():
    rb = _buffer(demo_share=0.5)
    sample = rb.sample()
    demo = sample[sample["from_demo"]]
    assert not demo["relabel"].any()
    # their goals are the demo episodes' own (constant over each episode)
    storage = rb.storage.demo
    episode_ids = (demo["achieved_goal"][:, 0] - 100).long()
    assert torch.equal(demo["desired_goal"], storage.get(episode_ids)["desired_goal"][:, 0])


def test_her_goals_are_future_achieved_goals_and_rewards_recomputed():
    rb = _buffer(demo_share=0.0, batch_size=2000)
    sample = rb.sample()
    relabelled = sample[sample["relabel"]]
    # k = 4: 80% of agent rows; the bar is +-3.5 binomial standard deviations (0.009 at n = 2000), measured 0.812.
    assert 0.769 < sample["relabel"].float().mean() < 0.831
    # hindsight goal = next achieved goal of the same episode at a step >= t (states t+1..T)
    assert torch.equal(relabelled["desired_goal"][:, 0], relabelled["achieved_goal"][:, 0])
    goal_step = (relabelled["desired_goal"][:, 1] * 100).round() - 1
    step = (relabelled["achieved_goal"][:, 1] * 100).round()
    assert (goal_step >= step).all() and (goal_step <= T - 1).all()
    # ... the next state of step 0 included: 200 rows at step 0 x 0.8 x 1/10 = 16 expected (>= 4: -3 SD)
    assert int((goal_step[step == 0] == 0).sum()) >= 4
    assert torch.equal(relabelled["next", "desired_goal"], relabelled["desired_goal"])  # the bootstrap's goal too
    # "future": the goal step uniform over t..T-1, so the last step and the row's own step each
    # come with probability 1/(T-t), 0.293 averaged over t (a "final" or "next" strategy: 1.0).
    # Bars +-3.5 standard deviations (0.011 at n ~ 1,600); measured 0.315 and 0.289.
    expected = sum(1 / (T - t) for t in range(T)) / T
    for share in ((goal_step == T - 1).float().mean(), (goal_step == step).float().mean()):
        assert abs(share - expected) < 0.04, share
    expected = make_task("push").compute_reward(relabelled["next", "achieved_goal"], relabelled["desired_goal"])
    assert torch.equal(relabelled["next", "reward"].squeeze(-1), expected)
    assert (relabelled["next", "reward"] == 0).any()  # some relabelled goals are reached at once


def test_no_her_keeps_every_goal():
    rb = _buffer(demo_share=0.0, her=False)
    assert not rb.sample()["relabel"].any()
    default = make_replay_buffer(make_task("push").compute_reward, max_agent_episodes=8, max_demo_episodes=1,
                                 batch_size=500, demo_share=0.0, seed=0)
    default.extend(whole_episodes(_episodes(8, offset=0)))
    assert default.sample()["relabel"].any()  # HER unless asked otherwise


def test_rows_come_from_every_episode_and_a_seed_repeats_them():
    rb, again = _buffer(demo_share=0.5, seed=4), _buffer(demo_share=0.5, seed=4)
    sample = rb.sample()
    agent_episodes = sample["achieved_goal"][~sample["from_demo"], 0].unique()
    demo_episodes = sample["achieved_goal"][sample["from_demo"], 0].unique()
    assert len(agent_episodes) == 8 and len(demo_episodes) == 5  # all 8 agent and 5 demo episodes drawn
    assert torch.equal(sample["observation"], again.sample()["observation"])


def test_sampling_before_any_episode_says_so():
    rb = make_replay_buffer(make_task("push").compute_reward, max_agent_episodes=8, max_demo_episodes=4,
                            batch_size=64, demo_share=0.25, seed=0)
    with pytest.raises(RuntimeError, match="^the agent storage is empty: collect episodes before sampling$"):
        rb.sample()


def test_without_demo_episodes_every_row_is_the_agents():
    rb = make_replay_buffer(make_task("push").compute_reward, max_agent_episodes=8, max_demo_episodes=4,
                            batch_size=64, demo_share=0.25, seed=0)
    rb.extend(whole_episodes(_episodes(8, offset=0)))
    sample = rb.sample()
    assert sample.shape == (64,) and not sample["from_demo"].any()


def test_the_demo_storage_fills_round_robin_once_full():
    rb = make_replay_buffer(make_task("push").compute_reward, max_agent_episodes=8, max_demo_episodes=6,
                            batch_size=8, demo_share=1.0, seed=0)
    for first, count in ((0, 4), (10, 4), (20, 5)):  # 4, then 4 wrapping round by 2, then 5 more
        rb.storage.add_demos(whole_episodes(_episodes(count, offset=first)))
    stored = rb.storage.demo.get(torch.arange(6))["achieved_goal"][:, 0, 0].tolist()
    # slots 0-5 after 0-3; then 10, 11 in 4, 5 and 12, 13 in 0, 1; then 20-23 in 2-5 and 24 in 0
    assert stored == [24, 13, 20, 21, 22, 23]
    assert rb.storage.num_demo_episodes() == 6


def test_a_share_of_relabelled_rows_is_a_probability():
    from torchrl_demoaug.learner.replay import DemoShareSampler

    assert DemoShareSampler().her_ratio == 0.8  # HER's k = 4 by default
    DemoShareSampler(her_ratio=1.0)  # every agent row relabelled: allowed
    with pytest.raises(ValueError, match=r"her_ratio must be in \[0, 1\], got 1.5"):
        DemoShareSampler(her_ratio=1.5)


def test_unstable_episodes_are_not_stored():
    episodes = _episodes(4, offset=0)
    episodes["next", "unstable"][2, 5] = True
    kept = whole_episodes(episodes)
    assert kept.shape == (3, T)
    assert 2.0 not in kept["achieved_goal"][:, 0, 0].tolist()


def test_a_row_that_is_not_one_whole_episode_is_refused():
    # A world reset mid-row (its episode ended at step 3): its rows no longer line up with episodes.
    episodes = _episodes(4, offset=0)
    episodes["next", "done"][1, 3] = True
    with pytest.raises(RuntimeError, match=r"row 1 ends at steps \[3, 9\], not only at 9\): each batch must start from a reset of every world$"):
        whole_episodes(episodes)


def test_normaliser_goals_are_relabelled_like_sampled_rows():
    rb = _buffer(her=True)
    episodes = _episodes(200, offset=0)
    goals = rb.sampler.goals_as_sampled(episodes)
    own = (goals == episodes["desired_goal"]).all(-1)
    assert 0.769 < 1 - own.float().mean().item() < 0.831  # her_k 4: 80% get a hindsight goal (+-3.5 SD; measured 0.8005)
    # A hindsight goal is achieved at a state after the step: the same episode, a later (or the next) step.
    relabelled = goals[~own]
    step = torch.arange(T).expand(200, T)[~own].float() / 100
    assert torch.equal(relabelled[:, 0], episodes["achieved_goal"][..., 0][~own])
    assert (relabelled[:, 1] >= step + 0.01 - 1e-6).all()
    assert not _buffer(her=False).sampler.goals_as_sampled(episodes).ne(episodes["desired_goal"]).any()


def test_a_hindsight_goal_can_be_the_state_right_after_the_first_step():
    # The goal step of a row at step t is drawn from t..T-1: at t = 0 it is 0 (the next state of
    # step 0, whose achieved goal's second coordinate is 0.01 in _episodes) about 0.8 / T of the time.
    rb = _buffer(her=True, seed=7)
    episodes = _episodes(400, offset=0)
    first_step_goals = rb.sampler.goals_as_sampled(episodes)[:, 0]
    next_of_step_0 = (first_step_goals[:, 1] - 0.01).abs() < 1e-6
    assert 15 <= int(next_of_step_0.sum()) <= 50  # 400 x 0.8 / 10 = 32 expected (+-3 SD)
    assert torch.equal(first_step_goals[next_of_step_0], episodes["next", "achieved_goal"][next_of_step_0, 0])


def test_the_storage_saves_into_a_new_nested_directory_and_over_its_last_save(tmp_path):
    rb = _buffer(seed=3)
    where = tmp_path / "run" / "checkpoint" / "storage"
    for _ in range(2):  # the parents made; then a checkpoint saved again over the last
        rb.storage.dumps(where)
        rb.sampler.dumps(where.parent / "sampler")
    restored = make_replay_buffer(make_task("push").compute_reward, max_agent_episodes=50, max_demo_episodes=20,
                                  batch_size=256, demo_share=0.25, seed=99)
    restored.storage.loads(where)
    restored.sampler.loads(where.parent / "sampler")
    assert len(restored) == len(rb) and restored.storage.num_demo_episodes() == 5
    assert torch.equal(restored.sample()["observation"], rb.sample()["observation"])  # the sampler's stream too


def test_demo_of_another_length_is_refused():
    rb = _buffer()
    with pytest.raises(ValueError, match="demo episodes have 5 steps but stored episodes have 10: was the demo buffer generated for another task"):
        rb.storage.add_demos(whole_episodes(_episodes(2, offset=0))[:, :5])
    with pytest.raises(ValueError, match="agent episodes have 5 steps but stored episodes have 10"):
        rb.extend(whole_episodes(_episodes(2, offset=0))[:, :5])


def test_share_outside_unit_interval_is_refused():
    with pytest.raises(ValueError, match=r"demo_share must be in \[0, 1\]"):
        _buffer(demo_share=1.5)


def test_buffer_state_round_trip(tmp_path):
    rb = _buffer(seed=3)
    rb.dumps(tmp_path / "rb")
    restored = make_replay_buffer(
        make_task("push").compute_reward, max_agent_episodes=50, max_demo_episodes=20, batch_size=256,
        demo_share=0.25, seed=99,
    )
    restored.loads(tmp_path / "rb")
    assert len(restored) == len(rb) and restored.storage.num_demo_episodes() == 5
    a, b = rb.sample(), restored.sample()
    assert torch.equal(a["observation"], b["observation"]) and torch.equal(a["desired_goal"], b["desired_goal"])


def test_a_saved_buffer_holds_its_filled_rows_only_and_loads_back_whole(tmp_path):
    rb = _buffer(seed=3)
    rb.dumps(tmp_path / "rb")
    saved = TensorDict.load_memmap(tmp_path / "rb" / "storage" / "agent")
    assert saved.shape[:1] == (8,)  # 8 of the 50 episode rows were written, not the capacity
    restored = make_replay_buffer(make_task("push").compute_reward, max_agent_episodes=50, max_demo_episodes=20,
                                  batch_size=256, demo_share=0.25, seed=99)
    restored.loads(tmp_path / "rb")
    assert (restored.storage.agent._storage[:8] == rb.storage.agent._storage[:8]).all()
    assert (restored.storage.demo._storage[:5] == rb.storage.demo._storage[:5]).all()
    # The capacity is there again: the next episodes go after the loaded ones, as they would have.
    more = whole_episodes(_episodes(3, offset=500, seed=2))
    rb.extend(more)
    restored.extend(more)
    assert len(restored) == 11 and (restored.storage.agent._storage[:11] == rb.storage.agent._storage[:11]).all()


def test_a_buffer_larger_than_the_loading_one_is_refused(tmp_path):
    _buffer().dumps(tmp_path / "rb")
    small = make_replay_buffer(make_task("push").compute_reward, max_agent_episodes=4, max_demo_episodes=20,
                               batch_size=256, demo_share=0.25)
    with pytest.raises(ValueError, match=r"holds 8 agent episodes but this buffer keeps at most 4 \(buffer.max_agent_episodes\)"):
        small.loads(tmp_path / "rb")


def test_a_buffer_saved_in_torchrls_own_layout_still_loads(tmp_path):
    # Checkpoints written before only the filled rows were saved hold each storage as torchrl dumps it.
    rb = _buffer(seed=3)
    where = tmp_path / "storage"
    where.mkdir()
    rb.storage.agent.dumps(where / "agent")
    rb.storage.demo.dumps(where / "demo")
    (where / "cursor.json").write_text(json.dumps({"demo_cursor": 5, "horizon": 10}))
    restored = _buffer(seed=99)
    restored.storage.agent._empty()
    restored.storage.loads(where)
    assert len(restored) == 8 and restored.storage.num_demo_episodes() == 5
    assert (restored.storage.agent._storage[:8] == rb.storage.agent._storage[:8]).all()


def test_loading_a_buffer_written_by_something_else_names_the_problem(tmp_path):
    (tmp_path / "rb" / "agent").mkdir(parents=True)
    with pytest.raises(FileNotFoundError, match="no cursor.json"):
        _buffer().loads(tmp_path / "rb")
