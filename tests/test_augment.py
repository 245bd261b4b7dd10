"""The augmentation: eq. 1-3 per segment, bounds, time stretch, OU noise, tracking, generation, storage, conversion."""

import numpy as np
import pytest
import torch

from torchrl_demoaug.demos.augment import (
    MAX_SCALE,
    DemoAugmenter,
    DemoFollower,
    augmenter_for,
    axis_maps,
    first_step_of_each_block,
    generate,
    load_demo_buffer,
    rescale,
    save_demo_buffer,
)
from torchrl_demoaug.demos.convert import episode_to_demonstration
from torchrl_demoaug.demos.format import Demonstration
from torchrl_demoaug.demos.generated import GeneratedSuccesses
from torchrl_demoaug.demos.noise import NoiseRanges, OUNoise
from torchrl_demoaug.demos.oculus import load_shipped
from torchrl_demoaug.demos.tracking import GRIPPER_DELAY_STEPS, Tracking, track
from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.envs.layout import block_position
from torchrl_demoaug.tasks import make_task

RNG = np.random.default_rng(1)


def task_draws(task: str, n: int, seed: int = 0):
    spec, rng = make_task(task), np.random.default_rng(seed)
    draws = [spec.sample(rng) for _ in range(n)]
    return np.stack([s for s, _ in draws]), np.stack([g for _, g in draws])


# -- eq. 1-3 ------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["push_pickup", "pick_and_place", "stack"])
def test_maps_send_recorded_start_and_goal_to_new_ones_exactly(name):
    demo = load_shipped(name)
    starts, goals = task_draws(demo.task, 200)
    a, b = axis_maps(demo, starts, goals)
    assert np.abs(a).max() <= MAX_SCALE  # the task's draws never need the bound
    np.testing.assert_allclose(a * demo.object_starts + b, starts, atol=1e-12)
    np.testing.assert_allclose(a * demo.goals + b, goals, atol=1e-12)


def segment_demo(task: str) -> Demonstration:
    """A demo whose frames 0..F-1 map 1:1 on 20 steps and visit each block's recorded start and goal."""
    # Recorded spans wide enough that no draw of the task needs the |a| bound.
    if task == "stack":
        starts, goals = (
            np.array([[0.1, -0.15, 0.02], [0.1, 0.15, 0.02]]),
            np.array([[-0.1, 0.0, 0.02], [-0.1, 0.0, 0.06]]),
        )
    else:
        starts, goals = np.array([[0.1, 0.1, 0.02]]), np.array([[-0.1, -0.1, 0.12]])
    starts[:, :2] += RNG.uniform(-0.005, 0.005, (len(starts), 2))
    waypoints = RNG.uniform(-0.2, 0.2, (20, 4))
    waypoints[3, :3], waypoints[9, :3] = starts[0], goals[0]
    segments = {"push": {}, "pick_and_place": {"z_start": 6}, "stack": {"switch": 10}}[task]
    if task == "stack":
        waypoints[12, :3], waypoints[18, :3] = starts[1], goals[1]
    return Demonstration(task, waypoints, starts, goals, segments)


@pytest.mark.parametrize("task", ["push", "pick_and_place", "stack"])
def test_rescaled_path_hits_new_start_and_goal_per_segment(task):
    demo = segment_demo(task)
    starts, goals = task_draws(task, 50, seed=2)
    targets = rescale(demo, starts, goals, n_steps=20)  # 20 frames on 20 steps: step k is frame k
    np.testing.assert_allclose(targets[:, 3, :2], starts[:, 0, :2], atol=1e-12)
    np.testing.assert_allclose(targets[:, 9, :2], goals[:, 0, :2], atol=1e-12)
    if task == "stack":  # block 1's own map from the switch on
        np.testing.assert_allclose(targets[:, 12, :2], starts[:, 1, :2], atol=1e-12)
        np.testing.assert_allclose(targets[:, 18, :2], goals[:, 1, :2], atol=1e-12)
    if task == "pick_and_place":  # z as recorded before z_start, rescaled after it
        np.testing.assert_array_equal(targets[:, 3, 2], demo.waypoints[3, 2])
        np.testing.assert_allclose(targets[:, 9, 2], goals[:, 0, 2], atol=1e-12)
    else:  # push and stack keep z as recorded
        np.testing.assert_array_equal(targets[:, :, 2], np.broadcast_to(demo.waypoints[:, 2], (50, 20)))


def test_stack_switch_changes_the_map():
    demo = segment_demo("stack")
    starts, goals = task_draws("stack", 1, seed=3)
    a, b = axis_maps(demo, starts, goals)
    targets = rescale(demo, starts, goals, n_steps=20)
    np.testing.assert_allclose(targets[0, 9, :2], a[0, 0, :2] * demo.waypoints[9, :2] + b[0, 0, :2])
    np.testing.assert_allclose(targets[0, 10, :2], a[0, 1, :2] * demo.waypoints[10, :2] + b[0, 1, :2])


def test_coincident_axis_is_translated():
    demo = segment_demo("push")
    demo.goals[0, 0] = demo.object_starts[0, 0]  # recorded start and goal share x
    starts, goals = task_draws("push", 10, seed=4)
    a, _ = axis_maps(demo, starts, goals)
    np.testing.assert_array_equal(a[:, 0, 0], 1.0)
    targets = rescale(demo, starts, goals, n_steps=20)
    shift = starts[:, 0, 0] - demo.object_starts[0, 0]
    np.testing.assert_allclose(targets[:, :, 0], demo.waypoints[None, :, 0] + shift[:, None], atol=1e-12)


def test_near_coincident_axis_is_bounded():
    demo = segment_demo("push")
    demo.goals[0, 1] = demo.object_starts[0, 1] + 1e-4  # 0.1 mm recorded span on y
    starts, goals = task_draws("push", 100, seed=5)
    a, b = axis_maps(demo, starts, goals)
    assert np.abs(a[:, 0, 1]).max() == MAX_SCALE
    np.testing.assert_allclose(a * demo.object_starts + b, starts, atol=1e-12)  # the start stays exact
    targets = rescale(demo, starts, goals, n_steps=20)
    reach = MAX_SCALE * np.abs(demo.waypoints[:, 1] - demo.object_starts[0, 1]).max()
    assert np.abs(targets[:, :, 1] - starts[:, 0, 1:2]).max() <= reach + 1e-12


def test_time_stretch_and_gripper_delay():
    demo = load_shipped("pick_and_place")
    starts, goals = task_draws("pick_and_place", 3)
    targets = rescale(demo, starts, goals, n_steps=50, gripper_delay=0)
    a, b = axis_maps(demo, starts, goals)
    np.testing.assert_allclose(targets[:, 0, :2], a[:, 0, :2] * demo.waypoints[0, :2] + b[:, 0, :2])
    np.testing.assert_allclose(targets[:, -1, :2], a[:, 0, :2] * demo.waypoints[-1, :2] + b[:, 0, :2])
    # 383 recorded frames over 50 steps: step k targets frame 382 k / 49, rounded; worked out by hand
    # for a few steps (7.80 -> 8, 15.59 -> 16, 163.71 -> 164, 374.2 -> 374).
    assert demo.n_frames == 383
    for step, frame in [(0, 0), (1, 8), (2, 16), (21, 164), (48, 374), (49, 382)]:
        assert targets[0, step, 3] == demo.waypoints[frame, 3], (step, frame)
    # The recording is in whole centimetres, so most neighbouring frames coincide; at step 21 the
    # hand's recorded position differs from both neighbours' (163, 165): only frame 164 matches.
    mapped = lambda frame: a[0, 0] * demo.waypoints[frame, :3] + b[0, 0]
    assert np.allclose(targets[0, 21, :2], mapped(164)[:2])
    assert not np.allclose(targets[0, 21, :2], mapped(163)[:2]) and not np.allclose(targets[0, 21, :2], mapped(165)[:2])
    delayed = rescale(demo, starts, goals, n_steps=50)
    np.testing.assert_array_equal(delayed[:, GRIPPER_DELAY_STEPS:, 3], targets[:, :-GRIPPER_DELAY_STEPS, 3])
    np.testing.assert_array_equal(delayed[:, :, :3], targets[:, :, :3])


def test_path_share_plays_the_recording_early_and_holds_its_end():
    # path_share 0.6 of 50 steps: the whole recording over the first 30 steps (as a 30-step episode
    # plays it), then its last waypoint held for the 20 left.
    demo = load_shipped("pick_and_place")
    starts, goals = task_draws("pick_and_place", 3)
    early = rescale(demo, starts, goals, n_steps=50, gripper_delay=0, path_share=0.6)
    np.testing.assert_array_equal(early[:, :30], rescale(demo, starts, goals, n_steps=30, gripper_delay=0))
    np.testing.assert_array_equal(early[:, 30:], np.broadcast_to(early[:, 29:30], (3, 20, 4)))
    np.testing.assert_array_equal(rescale(demo, starts, goals, 50, path_share=1.0), rescale(demo, starts, goals, 50))
    stack = load_shipped("stack")
    assert first_step_of_each_block(stack, 100, 0.5)[1] == first_step_of_each_block(stack, 50)[1]
    for share in (0.0, 1.2, -0.5):
        with pytest.raises(ValueError, match=r"tracking.path_share must be in \(0, 1\]"):
            Tracking(path_share=share)


# -- OU noise ---------------------------------------------------------------------------------
def test_ou_mean_reversion_and_step_variance():
    n, sigma, theta, dt = 40_000, 0.2, 0.3, 0.5
    noise = OUNoise(n, 1, NoiseRanges((sigma, sigma), (theta, theta), dt), np.random.default_rng(0))
    noise.state[:] = 1.0
    x = noise.sample()[:, 0]
    assert abs(x.mean() - (1 - theta * dt)) < 0.005  # E[x'] = (1 - theta dt) x
    assert abs(x.std() - sigma * np.sqrt(dt)) < 0.003
    for _ in range(60):
        x = noise.sample()[:, 0]
    stationary = sigma**2 * dt / (1 - (1 - theta * dt) ** 2)
    assert abs(x.mean()) < 0.01 and abs(x.var() / stationary - 1) < 0.05


def test_ou_lag_one_autocorrelation_is_one_minus_theta_dt():
    noise = OUNoise(20_000, 1, NoiseRanges((0.3, 0.3), (0.4, 0.4), 1.0), np.random.default_rng(1))
    for _ in range(40):
        noise.sample()
    x0, x1 = noise.sample()[:, 0], noise.sample()[:, 0]
    assert abs(np.corrcoef(x0, x1)[0, 1] - 0.6) < 0.02


def test_ou_parameters_are_drawn_per_episode():
    ranges = NoiseRanges((0.0, 0.3), (0.1, 0.5))
    noise = OUNoise(500, 4, ranges, np.random.default_rng(2))
    assert 0.0 <= noise.sigma.min() and noise.sigma.max() <= 0.3 and noise.sigma.std() > 0.05
    assert 0.1 <= noise.theta.min() and noise.theta.max() <= 0.5 and noise.theta.std() > 0.05
    noise.sample()
    sigma, theta, state = noise.sigma.copy(), noise.theta.copy(), noise.state.copy()
    mask = np.zeros(500, dtype=bool)
    mask[:100] = True
    noise.reset(mask)
    assert (noise.sigma[:100] != sigma[:100]).all() and (noise.theta[:100] != theta[:100]).all()
    np.testing.assert_array_equal(noise.sigma[100:], sigma[100:])
    np.testing.assert_array_equal(noise.state[:100], 0.0)
    np.testing.assert_array_equal(noise.state[100:], state[100:])
    # Episode-wide: sigma and theta do not change between resets.
    noise.sample()
    np.testing.assert_array_equal(noise.sigma[100:], sigma[100:])


def test_ou_per_world_generators_make_worlds_independent_of_batch_size():
    ranges = NoiseRanges()

    def world_noise(n_worlds):
        rngs = [np.random.default_rng(seed) for seed in range(n_worlds)]
        noise = OUNoise(n_worlds, 4, ranges, rngs)
        return np.stack([noise.sample() for _ in range(5)])[:, :3]

    np.testing.assert_array_equal(world_noise(3), world_noise(7)[:, :3])


def test_noise_ranges_are_validated():
    with pytest.raises(ValueError):
        NoiseRanges((0.3, 0.1))
    with pytest.raises(ValueError):
        NoiseRanges(theta=(0.1, 0.5), dt=3.0)


# -- eq. 4 ------------------------------------------------------------------------------------
def test_track_is_a_clipped_p_controller():
    observation = np.zeros((3, 19))
    observation[:, 0:3] = [0.0, 0.1, 0.2]
    observation[:, 6] = 0.05
    targets = np.array([[0.01, 0.1, 0.2, 0.05], [0.5, 0.1, 0.2, 0.0], [0.0, 0.1, 0.2, 0.05]])
    noise = np.array([[0.0] * 4, [0.0] * 4, [0.0, 2.0, -0.05, 0.0]])
    gains = np.array([10.0, 10.0, 10.0, 10.0])
    actions = track(targets, observation, noise, gains)
    np.testing.assert_allclose(actions, [[0.1, 0, 0, 0], [1.0, 0, 0, -0.5], [0, 1.0, -0.05, 0]], atol=1e-12)


def test_follower_uses_each_worlds_own_step():
    demo = load_shipped("push_pickup")
    starts, goals = task_draws("push", 2)
    follower = DemoFollower(demo, 2, 50, NoiseRanges((0.0, 0.0)), np.random.default_rng(0))
    follower.reset(None, starts, goals)
    observation = np.zeros((2, 19))
    actions = follower.act(observation, np.array([0, 30]))
    expected = np.clip(follower.gains * (follower.targets[[0, 1], [0, 30]] - 0.0), -1, 1)
    np.testing.assert_allclose(actions, expected)
    # Past its last step a world holds the last target.
    np.testing.assert_array_equal(follower.act(observation, np.array([53, 0])), follower.act(observation, np.array([49, 0])))


# -- generation -------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def generated():
    demo = load_shipped("pick_and_place")
    sim = TaskSimulation(make_task("pick_and_place"), num_worlds=8, seed=3)
    augmenter = DemoAugmenter(sim, demo, NoiseRanges(), seed=3)
    episodes = augmenter.collect(6)
    yield demo, augmenter, episodes
    sim.close()


def test_generated_layout(generated):
    _, augmenter, episodes = generated
    assert list(episodes.batch_size) == [6, 50]
    for key, shape, dtype in [
        ("observation", [19], torch.float32),
        ("action", [4], torch.float32),
        ("achieved_goal", [3], torch.float32),
        (("next", "reward"), [1], torch.float32),
        (("next", "is_success"), [1], torch.bool),
        (("next", "done"), [1], torch.bool),
        (("next", "terminated"), [1], torch.bool),
        (("next", "truncated"), [1], torch.bool),
        ("episode", [], torch.int64),
    ]:
        assert list(episodes[key].shape) == [6, 50, *shape] and episodes[key].dtype == dtype, key
    np.testing.assert_array_equal(episodes["episode"][:, 0].numpy(), np.arange(6))
    assert episodes["next", "truncated"][:, -1].all() and not episodes["next", "truncated"][:, :-1].any()
    assert not episodes["next", "terminated"].any()
    # Consecutive steps chain: the next observation of step t is the observation of step t + 1.
    torch.testing.assert_close(episodes["next", "observation"][:, :-1], episodes["observation"][:, 1:])
    assert augmenter.successes >= 6 and augmenter.attempts >= 8


def test_generated_episodes_recheck_as_successes(generated):
    _, _, episodes = generated
    spec = make_task("pick_and_place")
    final = spec.is_success(episodes["next", "achieved_goal"][:, -1], episodes["next", "desired_goal"][:, -1])
    assert final.all() and episodes["next", "is_success"][:, -1].all()
    reward = spec.compute_reward(episodes["next", "achieved_goal"], episodes["next", "desired_goal"])
    torch.testing.assert_close(episodes["next", "reward"][..., 0], reward)
    assert episodes["action"].abs().max() <= 1.0


def test_stored_actions_replay_to_the_same_outcome(generated):
    _, _, episodes = generated
    n = episodes.batch_size[0]
    sim = TaskSimulation(make_task("pick_and_place"), num_worlds=n, seed=99)
    starts = episodes["achieved_goal"][:, 0].double().numpy().reshape(n, 1, 3)
    goals = episodes["desired_goal"][:, 0].double().numpy().reshape(n, 1, 3)
    for i in range(n):
        sim.reset_world(i, starts[i], goals[i])
    np.testing.assert_array_equal(sim.observe().observation, episodes["observation"][:, 0].numpy())
    for t in range(50):
        result = sim.step(episodes["action"][:, t].numpy())
    sim.close()
    np.testing.assert_array_equal(result.obs.observation, episodes["next", "observation"][:, -1].numpy())
    assert result.obs.is_success.all()


def test_the_noiseless_pick_and_place_recording_succeeds_from_nearly_every_draw():
    """A guard on the contact physics itself: with MuJoCo 4.2.0 grasps slip and this share falls
    to about 0.4 (1.0 with 4.0.1 and 4.1.0), which would silently halve every demo buffer."""
    sim = TaskSimulation(make_task("pick_and_place"), num_worlds=24, seed=0)
    augmenter = DemoAugmenter(sim, load_shipped("pick_and_place"), NoiseRanges(sigma=(0.0, 0.0)), seed=0)
    _, success = augmenter.run_batch()
    sim.close()
    assert success.mean() >= 0.9, f"{success.sum()} of {success.size} noiseless attempts succeeded"


def test_generate_raises_when_attempts_run_out():
    demo = load_shipped("pick_and_place")
    # Never closes the gripper. Even so, unseeded attempts succeeded now and then (a CI run failed
    # on it), so the draws are seeded: seed 0's two attempts both fail.
    demo.waypoints[:, 3] = 0.08
    sim = TaskSimulation(make_task("pick_and_place"), num_worlds=2, seed=0)
    with pytest.raises(RuntimeError, match="only 0 of 1 successful episodes after 2 attempts"):
        generate(sim, demo, 1, max_attempts=2, seed=0)
    sim.close()


def test_attempt_runs_whole_batches_and_draws_as_the_loop_over_run_batch_does():
    demo = load_shipped("push_pickup")
    batches = []
    with augmenter_for(demo, num_worlds=4, seed=5, gripper_action_scale=0.3, noise=NoiseRanges(process="authors"),
                       redraw_solved_starts=True) as augmenter:
        with pytest.raises(ZeroDivisionError, match="no augmentation attempt"):
            _ = augmenter.success_share
        with pytest.raises(ValueError, match="n must be >= 1"):
            augmenter.attempt(0)
        share = augmenter.attempt(6, lambda episodes, success: batches.append((episodes["action"], success)))
        assert augmenter.attempts == 8 and len(batches) == 2  # whole batches of 4 until at least 6
        assert share == augmenter.success_share == augmenter.successes / augmenter.attempts
        assert augmenter.successes == sum(int(success.sum()) for _, success in batches)
        assert augmenter.attempt(8) == share and augmenter.attempts == 8  # already made: no batch
        assert augmenter.sim.task.redraw_solved_starts and augmenter.sim.robot.gripper_action_scale == 0.3
    # The same settings built by hand and run by the loop draw the same episodes.
    sim = TaskSimulation(make_task(demo.task, redraw_solved_starts=True), 4, 5, gripper_action_scale=0.3)
    looped = DemoAugmenter(sim, demo, NoiseRanges(process="authors"), seed=5)
    for actions, success in batches:
        episodes, again = looped.run_batch()
        torch.testing.assert_close(episodes["action"], actions, rtol=0, atol=0)
        np.testing.assert_array_equal(again, success)
    sim.close()
    assert (looped.attempts, looped.successes) == (augmenter.attempts, augmenter.successes)


def test_a_failed_draw_is_tried_again_with_new_noise_and_a_kept_or_spent_one_is_drawn_anew():
    demo = load_shipped("stack")  # the paper's tracking keeps about half of its attempts: both kinds in a batch
    starts_of = lambda episodes: episodes["observation"][:, 0, block_position(0)].numpy()
    with augmenter_for(demo, num_worlds=8, seed=3, gripper_action_scale=0.3, redraw_solved_starts=True,
                       retries=1) as augmenter:
        first, kept_first = augmenter.run_batch()
        second, kept_second = augmenter.run_batch()
        third, _ = augmenter.run_batch()
        assert kept_first.any() and not kept_first.all()
        same = (starts_of(first) == starts_of(second)).all(-1)
        np.testing.assert_array_equal(same, ~kept_first)  # failed: the same starts; kept: a new draw
        assert not torch.equal(first["action"][~torch.from_numpy(kept_first)], second["action"][~torch.from_numpy(kept_first)])
        # After one retry a draw is spent, kept or not; a new draw that failed is tried once more.
        again = kept_first & ~kept_second
        assert again.any()
        np.testing.assert_array_equal((starts_of(second) == starts_of(third)).all(-1), again)
        assert augmenter.draws == 8 + int(kept_first.sum()) + int((~again).sum()) and augmenter.attempts == 24
        assert augmenter.draws_solved == augmenter.successes
        assert augmenter.metadata()["retries"] == 1
    for bad in (-1, 1.5, True):
        with pytest.raises(ValueError, match="retries must be a whole number >= 0"):
            DemoAugmenter(TaskSimulation(make_task("stack"), 1, 0), demo, retries=bad)


def test_wrong_task_demo_is_refused():
    sim = TaskSimulation(make_task("push"), num_worlds=1, seed=0)
    with pytest.raises(ValueError, match="cannot drive"):
        DemoAugmenter(sim, load_shipped("stack"))
    sim.close()


def test_buffer_round_trip_is_memory_mapped_and_atomic(tmp_path, generated):
    _, augmenter, episodes = generated
    path = tmp_path / "buffer"
    save_demo_buffer(episodes, path, augmenter.metadata())
    save_demo_buffer(episodes[:2], path, augmenter.metadata())  # replaces the first one
    loaded, metadata = load_demo_buffer(path)
    assert list(loaded.batch_size) == [2, 50] and metadata["n_episodes"] == 2
    assert metadata["task"] == "pick_and_place" and metadata["noise"]["sigma"] == [0.0, 0.3]
    assert metadata["attempts"] == augmenter.attempts and metadata["demo_source"]["file"] == "test59.txt"
    assert (path / "action.memmap").is_file() and (path / "next" / "observation.memmap").is_file()
    assert (loaded == episodes[:2]).all()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["buffer"]  # no staging or retired directory left


def test_demo_episodes_made_with_the_clock_carry_it_and_a_buffer_without_it_is_refused(tmp_path):
    from omegaconf import OmegaConf

    from torchrl_demoaug.learner.demo_sources import initial_demo_episodes

    sim = TaskSimulation(make_task("pick_and_place"), num_worlds=4, seed=0, clock=True)
    augmenter = DemoAugmenter(sim, load_shipped("pick_and_place"), NoiseRanges(sigma=(0.0, 0.0)), seed=0)
    episodes = augmenter.collect(2, max_attempts=8)
    sim.close()
    steps = episodes.shape[1]
    assert torch.equal(episodes["observation"][..., -1], (torch.arange(steps) / steps).expand(2, -1))
    assert torch.equal(episodes["next", "observation"][..., -1], (torch.arange(1, steps + 1) / steps).expand(2, -1))
    assert augmenter.metadata()["clock"] is True
    save_demo_buffer(episodes, tmp_path / "buffer", augmenter.metadata())
    demo = OmegaConf.create({"source": "human", "buffer": str(tmp_path / "buffer"), "tracking": {}})
    env = {"task": "pick_and_place", "gripper_action_scale": 1.0}
    loaded = initial_demo_episodes(demo, OmegaConf.create({**env, "clock": True}), None, 0)
    assert loaded.shape == episodes.shape
    with pytest.raises(ValueError, match="made with clock=True, this run's env.clock is False"):
        initial_demo_episodes(demo, OmegaConf.create(env), None, 0)


def test_buffer_refuses_to_replace_other_directories(tmp_path, generated):
    _, augmenter, episodes = generated
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "keep.txt").write_text("precious")
    with pytest.raises(FileExistsError):
        save_demo_buffer(episodes, tmp_path / "data", augmenter.metadata())
    assert (tmp_path / "data" / "keep.txt").read_text() == "precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data"]
    assert sorted(p.name for p in (tmp_path / "data").iterdir()) == ["keep.txt"]


# -- conversion -------------------------------------------------------------------------------
def test_episode_converts_with_commanded_width_and_lift_start(generated):
    _, _, episodes = generated
    episode = episodes[int(np.flatnonzero(episodes["desired_goal"][:, 0, 2].numpy() > 0.05)[0])]  # a goal in the air
    demo = episode_to_demonstration(episode, "pick_and_place")
    assert demo.n_frames == 51 and demo.source["kind"] == "episode"
    np.testing.assert_array_equal(demo.waypoints[:50, :3], episode["observation"][:, :3].numpy())
    np.testing.assert_array_equal(demo.object_starts[0], episode["achieved_goal"][0].numpy())
    commanded = np.clip(
        episode["observation"][:, 6].double().numpy() + 0.2 * episode["action"][:, 3].double().numpy(), 0, 0.08
    )
    np.testing.assert_allclose(demo.waypoints[:50, 3], commanded)
    block_z = np.append(episode["achieved_goal"][:, 2].numpy(), episode["next", "achieved_goal"][-1, 2].numpy())
    z_start = demo.segments["z_start"]
    assert block_z[z_start] <= block_z[0] + 0.005 < block_z[z_start + 1]


def test_stack_switch_is_inferred_at_the_release():
    frames = 30
    bottom = np.linspace([0.1, -0.1, 0.02], [-0.1, 0.0, 0.02], 12)
    bottom = np.concatenate([bottom, np.repeat(bottom[-1:], frames - 12, axis=0)])
    top = np.tile([0.1, 0.1, 0.02], (frames, 1))
    width = np.full(frames, 0.0)
    width[15:] = 0.08  # the hand opens at frame 14 -> 15
    observation = np.zeros((frames, 31))
    observation[:, 6] = width
    demo = episode_to_demonstration(
        {
            "observation": observation,
            "achieved_goal": np.hstack([bottom, top]),
            "desired_goal": [-0.1, 0, 0.02, -0.1, 0, 0.06],
        },
        "stack",
    )
    assert demo.segments == {"switch": 14}


def test_generated_successes_source(generated):
    _, _, episodes = generated
    sim = TaskSimulation(make_task("pick_and_place"), num_worlds=8, seed=4)
    source = GeneratedSuccesses(sim, seed=0, max_sources=3)
    assert source.generate(2) is None  # nothing to augment yet
    failed = episodes[:2].clone()
    failed["next", "is_success"][:] = False
    assert source.add_episodes(failed) == 0
    assert source.add_episodes(episodes) == 6 and len(source.sources) == 3
    new = source.generate(2, max_attempts=16)
    sim.close()
    assert source.attempts >= 8 and new.batch_size[0] == min(2, source.successes)
    assert new["next", "is_success"][:, -1].all()


# -- command line -------------------------------------------------------------------------------
def test_cli_writes_buffer_and_preview(tmp_path):
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    overrides = ["task=push", "demo.name=push_pickup", "n_episodes=3", "num_worlds=4", f"out_dir={tmp_path}"]
    overrides += ["preview.paths=3", "preview.video_episodes=1", "preview.width=64", "preview.height=48"]
    overrides += [f"hydra.run.dir={tmp_path / 'hydra'}"]
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    result = subprocess.run([sys.executable, str(root / "scripts" / "augment_demo.py"), *overrides], cwd=tmp_path,
                            env=env, capture_output=True, text=True, timeout=600, check=False)
    assert result.returncode == 0, result.stderr[-4000:]
    printed = result.stdout
    assert "attempts (share" in printed and "successful episodes/s" in printed
    episodes, metadata = load_demo_buffer(tmp_path / "buffer")
    assert list(episodes.batch_size) == [3, 50] and metadata["successes"] >= 3
    assert (tmp_path / "preview_paths.png").stat().st_size > 0 and (tmp_path / "preview.mp4").stat().st_size > 0


def test_the_stack_drag_bends_around_a_top_block_on_its_line():
    from torchrl_demoaug.demos.augment import rescale
    from torchrl_demoaug.demos.oculus import load_shipped

    demo = load_shipped("stack")
    # The top block right on the bottom block's straight line to its goal, and one well off it.
    starts = np.array([[[0.1, -0.1, 0.02], [0.0, -0.05, 0.06]], [[0.1, -0.1, 0.02], [0.1, 0.1, 0.06]]])
    goals = np.array([[[-0.1, 0.0, 0.02], [-0.1, 0.0, 0.06]]] * 2)
    straight = rescale(demo, starts, goals, 100)
    bent = rescale(demo, starts, goals, 100, clearance=0.07)
    drag = slice(15, 35)  # the steps the hand drags the bottom block (frames ~150-300 of 877)
    top = starts[0, 1, :2]
    assert np.linalg.norm(straight[0, drag, :2] - top, axis=-1).min() < 0.02  # straight: through the top block
    assert np.linalg.norm(bent[0, drag, :2] - top, axis=-1).min() > 0.06      # bent: round it
    assert np.array_equal(bent[1], straight[1])  # a top block off the line: the path as rescaled
    assert np.allclose(bent[0, [0, -1]], straight[0, [0, -1]]) and np.array_equal(bent[0, 40:], straight[0, 40:])
    assert np.array_equal(bent[..., 2:], straight[..., 2:])  # heights and widths untouched


@pytest.mark.parametrize("start", [(0.1, 0.1), (0.14, 0.07)])  # the recorded start, and one moved by (4, -3) cm
def test_near_a_block_the_path_moves_with_it_instead_of_being_rescaled(start):
    demo = load_shipped("pick_and_place")
    # A new goal three times as far on y from the start as recorded: the rescale triples the hand's
    # offset from the block.
    starts = np.array([[[*start, 0.02]]])
    goals = starts + np.array([[[-0.2, -0.6, 0.10]]])
    a, _ = axis_maps(demo, starts, goals)
    assert np.isclose(abs(a[0, 0, 1]), 3.0)
    plain = rescale(demo, starts, goals, 50)
    kept = rescale(demo, starts, goals, 50, contact_radius=0.03)
    assert np.array_equal(rescale(demo, starts, goals, 50, contact_radius=0.0), plain)  # 0: the paper's path
    frames = np.floor(np.arange(50) * (demo.n_frames - 1) / 49 + 0.5).astype(int)
    recorded = demo.waypoints[frames, :3]
    offset = np.linalg.norm(recorded[:, :2] - demo.object_starts[0, :2], axis=-1)
    near = offset < 0.03  # the approach and grasp, within the radius of the block's start
    # There the hand keeps the person's offset from the block, moved to the new start: the rescale
    # is off that path by up to centimetres, the kept path only by what the falling weight leaves.
    shifted = recorded + (starts[0, 0] - demo.object_starts[0])
    off_plain = np.linalg.norm(plain[0, near, :2] - shifted[near, :2], axis=-1)
    off_kept = np.linalg.norm(kept[0, near, :2] - shifted[near, :2], axis=-1)
    assert off_plain.max() > 0.01
    np.testing.assert_allclose(off_kept, off_plain * offset[near] / 0.03, atol=1e-12)
    # ... while far from both ends the path is the rescaled one, and widths never change.
    far = (offset > 0.03) & (np.linalg.norm(recorded[:, :2] - demo.goals[0, :2], axis=-1) > 0.03)
    np.testing.assert_array_equal(kept[0, far], plain[0, far])
    np.testing.assert_array_equal(kept[..., 3], plain[..., 3])


def test_retarget_aims_the_top_blocks_path_where_it_lies_at_the_turn():
    from torchrl_demoaug.demos.augment import first_step_of_each_block
    from torchrl_demoaug.envs.layout import block_position

    demo = load_shipped("stack")
    starts = np.array([[[0.1, -0.1, 0.02], [0.1, 0.1, 0.06]]] * 2)
    goals = np.array([[[-0.1, 0.0, 0.02], [-0.1, 0.0, 0.06]]] * 2)
    followers = [DemoFollower(demo, 2, 100, NoiseRanges((0.0, 0.0)), np.random.default_rng(0), Tracking(retarget=r))
                 for r in (False, True)]
    turn = first_step_of_each_block(demo, 100)[1]
    observation = np.zeros((2, 31))
    observation[:, block_position(0)] = starts[:, 0]
    observation[:, block_position(1)] = starts[:, 1]
    observation[1, block_position(1)] = [0.0, 0.15, 0.02]  # world 1's top block fell beside where it was drawn
    for follower in followers:
        follower.reset(None, starts, goals)
        before = follower.targets.copy()
        follower.act(observation, np.array([turn - 1, turn - 1]))
        np.testing.assert_array_equal(follower.targets, before)  # nothing changes before the turn
        follower.act(observation, np.array([turn, turn]))
    fixed, moved = followers
    np.testing.assert_array_equal(moved.targets[0], fixed.targets[0])  # world 0's block is where it was drawn
    np.testing.assert_array_equal(moved.targets[1, :turn], fixed.targets[1, :turn])  # the past is kept
    expected = rescale(demo, np.array([[starts[1, 0], [0.0, 0.15, 0.02]]]), goals[1:], 100)[0]
    np.testing.assert_allclose(moved.targets[1, turn:], expected[turn:])
    assert not np.allclose(moved.targets[1, turn:], fixed.targets[1, turn:])


def test_the_path_waits_for_the_hand_before_the_fingers_close():
    from torchrl_demoaug.demos.augment import CLOSED_WIDTH, MAX_WAIT

    demo = load_shipped("pick_and_place")
    starts, goals = np.array([[[0.1, 0.1, 0.02]]] * 2), np.array([[[-0.1, -0.1, 0.12]]] * 2)
    follower = DemoFollower(demo, 2, 50, NoiseRanges((0.0, 0.0)), np.random.default_rng(0),
                            Tracking(arrive_tolerance=0.005))
    follower.reset(None, starts, goals)
    width = follower.targets[0, :, 3]
    close = int(np.flatnonzero((width < CLOSED_WIDTH) & (np.roll(width, 1) >= CLOSED_WIDTH))[0])
    observation = np.zeros((2, 19))
    observation[0, :3] = follower.targets[0, close, :3]  # world 0's hand is where the fingers close
    observation[1, :3] = follower.targets[1, close, :3] + [0.0, 0.0, 0.03]  # world 1's is 3 cm above
    for t in range(close, close + MAX_WAIT + 2):
        actions = follower.act(observation, np.array([t, t]))
        assert actions[0, 3] == np.clip(10 * (follower.targets[0, t, 3] - 0.0), -1, 1)  # world 0 goes on
        # World 1 is held at the step before the fingers close, then goes on from where it was held.
        held = close - 1 if t < close + MAX_WAIT else t - MAX_WAIT
        expected = track(follower.targets[[1], held], observation[[1]], np.zeros((1, 4)), follower.gains)
        np.testing.assert_array_equal(actions[[1]], expected, err_msg=f"step {t}")
    assert follower.waited.tolist() == [0, MAX_WAIT]  # world 1 waited, but never more than MAX_WAIT steps
    follower.reset(np.array([False, True]), starts, goals)
    assert follower.waited.tolist() == [0, 0]


def test_tracking_settings_are_checked_and_named():
    from torchrl_demoaug.demos.tracking import Tracking

    assert Tracking.from_config({"position_gain": 20}) == Tracking(position_gain=20.0)
    for bad, message in [({"position_gain": 0}, "position_gain must be > 0"),
                         ({"retarget": 1}, "retarget must be true or false"),
                         ({"clearance": -0.1}, "clearance must be >= 0 metres"),
                         ({"gripper_delay": 1.5}, "gripper_delay must be a whole number"),
                         ({"clearence": 0.07}, "unknown tracking option.s. clearence")]:
        with pytest.raises(ValueError, match=message):
            Tracking.from_config(bad)


def test_a_push_from_behind_maps_the_pushed_block_and_keeps_the_hand_behind_it():
    """The pushed point (hand plus offset) lands on the new start where the push starts and on the new goal
    where it ends; the hand stays the recorded distance behind it, turned with the new push's direction."""
    from pathlib import Path

    from torchrl_demoaug.demos.behind import pushed_offsets
    from torchrl_demoaug.demos.oculus import import_oculus

    demo = import_oculus(Path(__file__).parent / "data" / "oculus_unseen" / "test77.txt", "push")
    steps = demo.n_frames  # one step per frame: the segment frames are steps
    starts = np.array([[[0.05, -0.1, 0.02]], [[-0.1, 0.1, 0.02]]])
    goals = np.array([[[0.05, 0.1, 0.02]], [[0.1, 0.1, 0.02]]])  # pushed along +y, and along +x
    path = rescale(demo, starts, goals, steps, gripper_delay=0)
    offsets = pushed_offsets(demo)
    start, end = demo.segments["push_start"], demo.segments["push_end"]
    recorded_angle = np.arctan2(*(demo.goals[0, :2] - demo.object_starts[0, :2])[::-1])
    for world in range(2):
        span = goals[world, 0, :2] - starts[world, 0, :2]
        turn = np.arctan2(span[1], span[0]) - recorded_angle
        rotation = np.array([[np.cos(turn), -np.sin(turn)], [np.sin(turn), np.cos(turn)]])
        pushed = path[world, :, :2] + offsets @ rotation.T
        np.testing.assert_allclose(pushed[start], starts[world, 0, :2], atol=1e-9)
        np.testing.assert_allclose(pushed[end], goals[world, 0, :2], atol=1e-9)
        behind = goals[world, 0, :2] - path[world, end, :2]
        assert np.linalg.norm(behind) == pytest.approx(np.linalg.norm(offsets[end]))
        assert np.dot(behind, span) > 0  # the hand ends behind the block, on the push's side


def test_a_push_from_behind_augments():
    """test77 at the paper presets' settings: 0.48 of 128 attempts kept (docs/BENCHMARKS.md); every one
    of the authors' recordings refused before the push from behind."""
    from pathlib import Path

    from torchrl_demoaug.demos.noise import AUTHORS_NOISE
    from torchrl_demoaug.demos.oculus import import_oculus

    demo = import_oculus(Path(__file__).parent / "data" / "oculus_unseen" / "test77.txt", "push")
    sim = TaskSimulation(make_task("push", redraw_solved_starts=True), num_worlds=64, seed=0, gripper_action_scale=0.3)
    augmenter = DemoAugmenter(sim, demo, AUTHORS_NOISE, seed=0)
    _, success = augmenter.run_batch()
    sim.close()
    assert success.mean() >= 0.24, f"{success.sum()} of {success.size} attempts succeeded"


def test_the_steered_push_puts_the_hand_behind_where_the_block_is_now():
    """Five worlds pushing along +x (standoff 0.04, push height 0.015): pressed in by the block's lag
    (at most MAX_PRESS, halved at twice the gain); held where it is within SETTLE_RADIUS of the goal; a hand
    in front of the block goes round over it, a little farther back, rising first where it is low;
    on the way to the push the hand stays over the block's top until it is above its place, and is
    left alone once there."""
    from torchrl_demoaug.demos import behind
    from torchrl_demoaug.demos.behind import PushSchedule, steered

    schedule = PushSchedule(approaching=np.array([True, False]),
                            progress=np.array([0.0, 1.0]), standoff=np.array([0.04, 0.04]), height=0.015)
    step = np.array([1, 1, 1, 0, 0])
    block = np.array([[0.0, 0.0], [0.165, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    hand = np.array([[-0.04, 0.0, 0.015], [0.17, 0.02, 0.03], [0.05, 0.0, 0.1],
                     [0.3, 0.2, 0.2], [-0.045, 0.001, 0.1]])
    starts, goals = np.zeros((5, 2)), np.tile([0.2, 0.0], (5, 1))
    targets = np.tile([-0.05, 0.0, 0.015, 0.0], (5, 1))
    out = steered(targets, step, hand, block, starts, goals, schedule)
    np.testing.assert_allclose(out[0], [behind.MAX_PRESS - 0.04, 0.0, 0.015, 0.0])  # 0.2 behind plan: pressed
    np.testing.assert_allclose(out[1], [0.17, 0.02, 0.03, 0.0])  # 3.5 cm from the goal, the hand in front: holds
    np.testing.assert_allclose(out[2], [-0.04 - behind.CLEARANCE, 0.0, behind.OVER_BLOCK, 0.0])  # in front: round
    np.testing.assert_allclose(out[3], [-0.05, 0.0, behind.OVER_BLOCK, 0.0])  # far: over the block's top
    np.testing.assert_allclose(out[4], targets[4])  # above its place: comes down as planned
    low = hand.copy()
    low[2] = [0.05, 0.0, 0.02]  # in front of the block and low: rises where it is before it goes round
    np.testing.assert_allclose(steered(targets, step, low, block, starts, goals, schedule)[2],
                               [0.05, 0.0, behind.OVER_BLOCK, 0.0])
    stiffer = steered(targets, step, hand, block, starts, goals, schedule, position_gain=20.0)
    np.testing.assert_allclose(stiffer[0, 0], behind.MAX_PRESS / 2 - 0.04)  # the same action at twice the gain
    open_hand = targets.copy()
    open_hand[:, 3] = 0.08  # a push recorded with the fingers open is steered with them closed
    np.testing.assert_array_equal(steered(open_hand, step, hand, block, starts, goals, schedule)[:, 3], 0.0)


def test_an_open_hand_push_from_behind_is_steered_closed_and_keeps_as_many_attempts():
    """test73 with its fingers open throughout (tests/data/open_hand/): imported as a push from
    behind, and at the paper presets' settings with every path option one batch of 64 worlds keeps
    at least 0.75, within 0.1 of the closed-hand original (11 of 128 before its fingers were closed)."""
    from pathlib import Path

    from omegaconf import OmegaConf

    from torchrl_demoaug.demos.behind import pushes_from_behind
    from torchrl_demoaug.demos.oculus import import_oculus

    root = Path(__file__).parents[1]
    every = Tracking(**OmegaConf.to_container(OmegaConf.load(root / "conf" / "tracking" / "every_option.yaml")))
    shares = {}
    for name, path in (("open", root / "tests/data/open_hand/test73_open_hand.txt"),
                       ("closed", root / "tests/data/oculus_unseen/test73.txt")):
        demo = import_oculus(path, "push")
        assert pushes_from_behind(demo)
        shares[name] = batch_share(demo, every)
    assert shares["open"] >= 0.75 and abs(shares["open"] - shares["closed"]) <= 0.1, shares


def test_a_push_recorded_low_is_steered_at_the_blocks_centre_height():
    """test73 is recorded pushing with the hand 1 cm over the table: the steered push holds it at
    MIN_PUSH_HEIGHT (the block's centre), where the fingertips do not stick to the table; test77,
    recorded at 2 cm, keeps its own height."""
    from pathlib import Path

    from torchrl_demoaug.demos.augment import _frames_for_steps
    from torchrl_demoaug.demos.behind import MIN_PUSH_HEIGHT, PUSH_SEGMENTS, push_schedule
    from torchrl_demoaug.demos.oculus import import_oculus

    heights = {}
    for name in ("test73", "test77"):
        demo = import_oculus(Path(__file__).parent / "data" / "oculus_unseen" / f"{name}.txt", "push")
        start, end = (demo.segments[s] for s in PUSH_SEGMENTS)
        recorded = float(np.median(demo.waypoints[start:end + 1, 2]))
        heights[name] = (recorded, push_schedule(demo, _frames_for_steps(demo.n_frames, 50)).height)
    assert heights["test73"][0] < MIN_PUSH_HEIGHT - 0.005 and heights["test73"][1] == MIN_PUSH_HEIGHT, heights
    assert heights["test77"][0] >= MIN_PUSH_HEIGHT and heights["test77"][1] == heights["test77"][0], heights


def batch_share(demo, tracking) -> float:
    """The share of one batch of 64 augmentation attempts at the paper presets' settings (gripper scale
    0.3, redrawn solved starts, the authors' noise) that succeed."""
    from torchrl_demoaug.demos.noise import AUTHORS_NOISE

    sim = TaskSimulation(make_task(demo.task, redraw_solved_starts=True), num_worlds=64, seed=0, gripper_action_scale=0.3)
    try:
        return float(DemoAugmenter(sim, demo, AUTHORS_NOISE, seed=0, tracking=tracking).run_batch()[1].mean())
    finally:
        sim.close()


def assert_option_leaves_alone(demo, option: str) -> None:
    """Three noiseless worlds of ``demo`` get the same actions with the tracking ``option`` on as off."""
    starts, goals = task_draws(demo.task, 3)
    observation = np.random.default_rng(0).normal(size=(3, 19))
    actions = []
    for on in (False, True):
        follower = DemoFollower(demo, 3, 50, NoiseRanges((0.0, 0.0)), np.random.default_rng(0), Tracking(**{option: on}))
        follower.reset(None, starts, goals)
        actions.append(follower.act(observation, np.array([5, 20, 40])))
    np.testing.assert_array_equal(actions[0], actions[1])


def test_steering_a_push_from_behind_keeps_more_attempts_and_leaves_other_demos_alone():
    """test73 at the paper presets' settings, one batch of 64 worlds each way: the steered push keeps
    at least 0.2 more of them (0.19 -> 0.72 over 512, docs/BENCHMARKS.md). A drag (no push segments)
    gets the same actions with the option on as off."""
    from pathlib import Path

    from torchrl_demoaug.demos.oculus import import_oculus

    demo = import_oculus(Path(__file__).parent / "data" / "oculus_unseen" / "test73.txt", "push")
    shares = [batch_share(demo, Tracking(steer_push=steer)) for steer in (False, True)]
    assert shares[1] >= shares[0] + 0.2, shares
    assert_option_leaves_alone(load_shipped("push_drag"), "steer_push")


def test_generate_returns_exactly_the_successes_asked_for_seeded_and_with_its_noise():
    demo = load_shipped("push_pickup")

    def actions(**options):
        sim = TaskSimulation(make_task("push"), num_worlds=4, seed=0)
        episodes = generate(sim, demo, 2, seed=3, **options)
        sim.close()
        assert episodes.batch_size[0] == 2  # exactly n_success, not an error at the count
        return episodes["action"]

    assert torch.equal(actions(), actions())  # the seed reaches the augmenter
    assert not torch.equal(actions(), actions(ou_dt=0.05))  # the Euler step's dt reaches the noise ...
    silent = actions(sigma_range=(0.0, 0.0))
    assert torch.equal(silent, actions(sigma_range=(0.0, 0.0), ou_dt=0.05))  # ... and sigma 0 silences it at any dt


def test_attempt_and_collect_refuse_a_count_below_one_and_run_one_batch_for_one():
    sim = TaskSimulation(make_task("push"), num_worlds=2, seed=0)
    augmenter = DemoAugmenter(sim, load_shipped("push_pickup"), NoiseRanges(), seed=0)
    with pytest.raises(ValueError, match="^n must be >= 1, got 0$"):
        augmenter.attempt(0)
    with pytest.raises(ValueError, match="^n_success must be >= 1, got 0$"):
        augmenter.collect(0)
    augmenter.attempt(1)
    sim.close()
    assert augmenter.attempts == 2  # one whole batch of both worlds


def test_collect_gathers_its_count_over_batches_and_counts_its_own_attempts_against_the_cap():
    sim = TaskSimulation(make_task("push"), num_worlds=2, seed=0)
    augmenter = DemoAugmenter(sim, load_shipped("push_pickup"), NoiseRanges(), seed=0)
    assert augmenter.collect(5).batch_size[0] == 5  # at most 2 a batch: three batches or more, exactly 5 kept
    before = augmenter.attempts
    augmenter.collect(100, max_attempts=4)  # a cap on this call's attempts, not the augmenter's
    sim.close()
    assert augmenter.attempts == before + 4


# -- what the follower and the augmenter keep (each test below written for a surviving mutant) ---
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_the_stack_drag_bends_away_from_a_top_block_on_either_side_and_by_at_most_the_clearance(side):
    demo = load_shipped("stack")
    bottom, goal = np.array([0.1, -0.1]), np.array([-0.1, 0.0])
    along = (goal - bottom) / np.linalg.norm(goal - bottom)
    normal = np.array([-along[1], along[0]])
    top = (bottom + goal) / 2 + side * 0.02 * normal  # 2 cm beside the bottom block's line
    starts = np.array([[[*bottom, 0.02], [*top, 0.06]]])
    goals = np.array([[[*goal, 0.02], [*goal, 0.06]]])
    straight = rescale(demo, starts, goals, 100)
    bent = rescale(demo, starts, goals, 100, clearance=0.07)
    drag = slice(15, 35)
    gap = lambda path: np.linalg.norm(path[0, drag, :2] - top, axis=-1).min()
    assert gap(straight) < 0.04 and gap(bent) > 0.06  # pushed away from the block, on whichever side
    moved = bent[0, :, :2] - straight[0, :, :2]
    assert np.abs(moved).max() > 0.02 and np.linalg.norm(moved, axis=-1).max() <= 0.07 + 1e-9
    assert (moved[drag] @ normal * side <= 1e-12).all()  # away from the top block's side of the line


def test_the_top_block_is_served_from_the_first_step_whose_frame_is_at_the_switch():
    from torchrl_demoaug.demos.augment import first_step_of_each_block

    demo = load_shipped("stack")
    frames = np.floor(np.arange(100) * (demo.n_frames - 1) / 99 + 0.5).astype(int)
    switch = int(np.flatnonzero(frames >= demo.segments["switch"])[0])
    assert first_step_of_each_block(demo, 100).tolist() == [0, switch]
    assert first_step_of_each_block(load_shipped("pick_and_place"), 50).tolist() == [0]


def test_the_width_lags_from_the_first_frame():
    import dataclasses

    demo = load_shipped("pick_and_place")
    counted = dataclasses.replace(demo, waypoints=np.concatenate(
        [demo.waypoints[:, :3], np.arange(demo.n_frames, dtype=float)[:, None] * 1e-4], axis=1))  # every frame's width its own
    starts, goals = task_draws("pick_and_place", 1)
    width = rescale(counted, starts, goals, n_steps=50, gripper_delay=2)[0, :, 3]
    frames = np.floor(np.arange(50) * (demo.n_frames - 1) / 49 + 0.5).astype(int)
    np.testing.assert_allclose(width[:3], 0.0)  # steps 0-2 hold frame 0's width
    np.testing.assert_allclose(width[3:], frames[1:-2] * 1e-4)


def test_the_follower_builds_its_path_with_every_setting_of_its_tracking():
    from torchrl_demoaug.demos.tracking import Tracking

    demo = load_shipped("pick_and_place")
    starts, goals = task_draws("pick_and_place", 2)
    tracking = Tracking(gripper_delay=0, contact_radius=0.03)
    follower = DemoFollower(demo, 2, 50, NoiseRanges((0.0, 0.0)), np.random.default_rng(0), tracking)
    follower.reset(None, starts, goals)
    np.testing.assert_array_equal(follower.targets, rescale(demo, starts, goals, 50, gripper_delay=0, contact_radius=0.03))
    assert not np.array_equal(follower.targets, rescale(demo, starts, goals, 50))


def test_a_partial_reset_leaves_the_other_worlds_noise_and_retargets_only_a_later_block():
    from torchrl_demoaug.demos.tracking import Tracking

    demo = load_shipped("stack")
    starts, goals = task_draws("stack", 2)
    follower = DemoFollower(demo, 2, 100, NoiseRanges(), np.random.default_rng(0), Tracking(retarget=True))
    follower.reset(None, starts, goals)
    sigma, theta = follower.noise.sigma.copy(), follower.noise.theta.copy()
    follower.reset(np.array([True, False]), starts, goals)
    assert follower.noise.sigma[1] == sigma[1] and follower.noise.theta[1] == theta[1]
    assert follower.noise.sigma[0] != sigma[0]
    # At step 0 the bottom block, served from the start, is not retargeted to where it is seen.
    path = follower.targets.copy()
    observation = np.zeros((2, 7 + 12 * 2))
    observation[:, block_position(0)] = starts[:, 0] + [0.05, 0.0, 0.0]
    observation[:, block_position(1)] = starts[:, 1]
    follower.act(observation, np.array([0, 0]))
    np.testing.assert_array_equal(follower.targets, path)


def test_a_world_that_blew_up_is_a_failure_whatever_its_end(monkeypatch):
    demo = load_shipped("pick_and_place")
    sim = TaskSimulation(make_task("pick_and_place"), num_worlds=4, seed=3)
    augmenter = DemoAugmenter(sim, demo, NoiseRanges((0.0, 0.0)), seed=3)
    _, clean = augmenter.run_batch()
    assert clean.all()  # the noiseless recording succeeds from these draws
    step, calls = sim.step, []

    def blow_up_world_0_once(action):
        result = step(action)
        calls.append(1)
        if len(calls) == 3:
            result.unstable[0] = True
        return result

    monkeypatch.setattr(sim, "step", blow_up_world_0_once)
    _, success = augmenter.run_batch()
    assert success.tolist() == [False, True, True, True]
    assert augmenter.batch_reasons[0] == "physics unstable"
    sim.close()


def test_each_failed_world_gets_the_whole_reason_of_its_own_episode():
    from torchrl_demoaug.demos.failures import REASONS, failure_reasons

    demo = load_shipped("pick_and_place")
    sim = TaskSimulation(make_task("pick_and_place"), num_worlds=8, seed=4)
    augmenter = DemoAugmenter(sim, demo, NoiseRanges((0.6, 0.6)), seed=4)  # strong noise: some fail
    episodes, success = augmenter.run_batch()
    assert (~success).sum() >= 2
    positions = torch.cat([episodes["achieved_goal"], episodes["next", "achieved_goal"][:, -1:]], 1).numpy()
    tilts = np.zeros(positions.shape[:2] + (1,))
    expected, _ = failure_reasons(positions.reshape(8, 51, -1, 3), sim.goals, success, np.zeros(8, bool),
                                  sim.task.distance_threshold, np.array([0]), tilts)
    assert all(reason in REASONS for reason in augmenter.batch_reasons[~success])
    same_where_not_tilted = [r for r, e in zip(augmenter.batch_reasons[~success], expected) if r != "block tipped over"]
    assert same_where_not_tilted == [e for r, e in zip(augmenter.batch_reasons[~success], expected) if r != "block tipped over"]
    assert (augmenter.batch_reasons[success] == "").all()
    sim.close()


def test_the_metadata_names_what_made_the_buffer_and_counts_draws_and_failures(generated):
    from torchrl_demoaug.demos.tracking import PAPER_TRACKING

    demo, augmenter, _ = generated
    meta = augmenter.metadata()
    assert meta == {
        "task": "pick_and_place", "gripper_action_scale": augmenter.sim.robot.gripper_action_scale,
        "redraw_solved_starts": augmenter.sim.task.redraw_solved_starts, "clock": False, "demo_source": demo.source,
        "noise": NoiseRanges().as_dict(), "tracking": PAPER_TRACKING.as_dict(), "randomization": [],
        "max_scale": MAX_SCALE, "attempts": augmenter.attempts, "successes": augmenter.successes, "retries": 0,
        "draws": augmenter.draws, "draws_solved": augmenter.draws_solved, "failures": augmenter.failures.as_dict(),
    }
    assert meta["successes"] >= 6 and meta["attempts"] >= meta["successes"]


def test_generate_draws_theta_from_its_range():
    demo = load_shipped("push_pickup")
    runs = []
    for theta in ((0.05, 0.05), (0.9, 0.9)):
        sim = TaskSimulation(make_task("push"), num_worlds=4, seed=0)
        runs.append(generate(sim, demo, 1, sigma_range=(0.3, 0.3), theta_range=theta, seed=0)["action"])
        sim.close()
    assert not torch.equal(*runs)


def test_the_hand_lands_from_above_where_the_path_comes_down():
    # World 0's hand is over its target when the path comes down, world 1's 5 cm beside it: world 1
    # is held a step back and over the block's top until it is above its target (or MAX_WAIT ran out).
    from torchrl_demoaug.demos.augment import MAX_WAIT
    from torchrl_demoaug.demos.behind import OVER_BLOCK

    demo = load_shipped("push_drag")
    starts, goals = np.array([[[0.1, 0.1, 0.02]]] * 2), np.array([[[-0.1, -0.1, 0.02]]] * 2)
    follower = DemoFollower(demo, 2, 50, NoiseRanges((0.0, 0.0)), np.random.default_rng(0), Tracking(land_from_above=True))
    follower.reset(None, starts, goals)
    descent = int(np.flatnonzero(follower.targets[0, :, 2] < OVER_BLOCK)[0])
    observation = np.zeros((2, 19))
    for t in range(descent, descent + MAX_WAIT + 1):
        observation[0, :3] = follower.targets[0, t, :3]
        observation[1, :3] = follower.targets[1, descent, :3] + [0.05, 0.0, 0.0]
        actions = follower.act(observation, np.array([t, t]))
        np.testing.assert_array_equal(actions[0, :3], 0.0)  # world 0 is where its path is
        held = descent - 1 if t < descent + MAX_WAIT else t - MAX_WAIT
        target = follower.targets[1, held].copy()
        if t < descent + MAX_WAIT:
            target[2] = max(target[2], OVER_BLOCK)
        expected = track(target[None], observation[[1]], np.zeros((1, 4)), follower.gains)
        np.testing.assert_allclose(actions[[1]], expected, err_msg=f"step {t}")
    assert follower.landed.tolist() == [True, True] and follower.waited.tolist() == [0, MAX_WAIT]
    follower.reset(None, starts, goals)
    assert follower.landed.tolist() == [False, False]


def test_open_at_once_opens_the_fingers_fully_and_leaves_closing_to_the_gain():
    # Three worlds on the same path step: fingers closed under an open path (opened at once), at the
    # path's width (left to the gain), and wider than the path (closing, left to the gain).
    from torchrl_demoaug.demos.augment import OPENING

    demo = load_shipped("pick_and_place")
    starts, goals = np.array([[[0.1, 0.1, 0.02]]] * 3), np.array([[[-0.1, -0.1, 0.1]]] * 3)
    quiet = NoiseRanges((0.0, 0.0))
    actions = {}
    for at_once in (False, True):
        follower = DemoFollower(demo, 3, 50, quiet, np.random.default_rng(0), Tracking(open_at_once=at_once))
        follower.reset(None, starts, goals)
        width = follower.targets[0, 0, 3]
        assert width > 0.05  # the recording starts open
        observation = np.zeros((3, 19))
        observation[:, :3] = follower.targets[:, 0, :3]
        observation[:, 6] = [0.0, width - OPENING / 2, width + 0.01]
        actions[at_once] = follower.act(observation, np.zeros(3, dtype=int))
    by_gain = follower.gains[3] * (width - observation[:, 6])
    np.testing.assert_allclose(actions[False][:, 3], np.clip(by_gain, -1, 1))
    assert actions[False][0, 3] < 1.0  # the gain alone does not open closed fingers in one step...
    np.testing.assert_allclose(actions[True][:, 3], [1.0, by_gain[1], by_gain[2]])  # ...at once it does
    np.testing.assert_array_equal(actions[True][:, :3], actions[False][:, :3])


def test_max_action_clips_the_displacement_and_leaves_the_gripper():
    demo = load_shipped("push_drag")
    starts, goals = np.array([[[0.1, 0.1, 0.02]]]), np.array([[[-0.1, -0.1, 0.02]]])
    quiet = NoiseRanges((0.0, 0.0))
    actions = {}
    for limit in (1.0, 0.5):
        follower = DemoFollower(demo, 1, 50, quiet, np.random.default_rng(0), Tracking(max_action=limit))
        follower.reset(None, starts, goals)
        observation = np.zeros((1, 19))
        observation[0, :3] = follower.targets[0, 0, :3] + [0.2, -0.01, 0.0]  # 20 cm off along x, 1 cm along y
        observation[0, 6] = 0.05
        actions[limit] = follower.act(observation, np.zeros(1, dtype=int))[0]
    assert actions[1.0][0] == -1.0 and actions[0.5][0] == -0.5  # the saturated axis is capped...
    assert actions[1.0][1] == actions[0.5][1] and abs(actions[0.5][1]) < 0.5  # ...a small command is not
    assert actions[1.0][3] == actions[0.5][3]  # nor is the gripper


@pytest.mark.parametrize("limit", [0.0, -0.5, 1.5])
def test_max_action_outside_zero_to_one_is_refused(limit):
    with pytest.raises(ValueError, match="tracking.max_action must be in"):
        Tracking(max_action=limit)


def test_a_drag_is_told_from_a_pick_up_and_a_push_from_behind_and_steered_from_its_contact():
    from pathlib import Path

    from torchrl_demoaug.demos.augment import _frames_for_steps
    from torchrl_demoaug.demos.drag import drag_steps, drags
    from torchrl_demoaug.demos.oculus import import_oculus

    behind = import_oculus(Path(__file__).parent / "data" / "oculus_unseen" / "test73.txt", "push")
    assert drags(load_shipped("push_drag"))
    assert not drags(load_shipped("push_pickup")) and not drags(behind) and not drags(load_shipped("pick_and_place"))
    drag = load_shipped("push_drag")
    frames = _frames_for_steps(drag.n_frames, 50)
    dragging = drag_steps(drag, frames)
    first = int(np.flatnonzero(dragging)[0])
    assert 0 < first < 25 and dragging[first:].all() and not dragging[:first].any()
    # The contact frame is the hand's lowest over the block's start (within CONTACT_BAND).
    hand = drag.waypoints[frames[first], :3]
    assert np.linalg.norm(hand[:2] - drag.object_starts[0, :2]) <= 0.03
    assert hand[2] <= drag.waypoints[:, 2].min() + 0.005


def test_the_steered_drag_leads_the_fingers_on_the_block_and_sets_fingers_that_slid_off_on_it_again():
    from torchrl_demoaug.demos.behind import OVER_BLOCK, SETTLE_RADIUS
    from torchrl_demoaug.demos.drag import DRAG_ACTION, REST_ON_TOP, steered_drag

    block = np.array([[0.0, 0.0, 0.02]] * 5)
    goals = np.array([[0.2, 0.0], [0.2, 0.0], [0.2, 0.0], [0.02, 0.0], [0.2, 0.0]])
    hand = np.array([[0.005, 0.0, 0.047],   # on the block's top: led towards the goal
                     [0.0, 0.05, 0.03],     # slid off and low beside it: up first, where it is
                     [0.0, 0.05, 0.08],     # off it and high: across, over its centre
                     [0.005, 0.0, 0.047],   # the block within SETTLE_RADIUS of its goal: held
                     [0.005, 0.0, 0.047]])  # not dragging yet: the path's target kept
    targets = np.full((5, 4), 0.5)
    dragging = np.array([True, True, True, True, False])
    out = steered_drag(targets, dragging, hand, block, goals, position_gain=20.0)
    np.testing.assert_allclose(out[0, :3], [DRAG_ACTION / 20.0, 0.0, 0.04 + REST_ON_TOP])
    np.testing.assert_allclose(out[1, :3], [0.0, 0.05, OVER_BLOCK])
    np.testing.assert_allclose(out[2, :3], [0.0, 0.0, OVER_BLOCK])
    assert np.linalg.norm(goals[3] - block[3, :2]) < SETTLE_RADIUS
    np.testing.assert_allclose(out[3, :3], hand[3])
    np.testing.assert_array_equal(out[4], targets[4])
    np.testing.assert_array_equal(out[:, 3], targets[:, 3])  # the fingers are the path's
    # The lead asks for the same command at any gain; a taller block's top is its centre's height twice.
    tall = block.copy()
    tall[:, 2] = 0.023
    hand_tall = hand.copy()
    hand_tall[0, 2] = 0.053
    out10 = steered_drag(targets, dragging, hand_tall, tall, goals, position_gain=10.0)
    np.testing.assert_allclose(out10[0, :3], [DRAG_ACTION / 10.0, 0.0, 0.046 + REST_ON_TOP])
    pressed = steered_drag(targets, dragging, hand, block, goals, position_gain=20.0, height=-0.005)
    np.testing.assert_allclose(pressed[0, :3], [DRAG_ACTION / 20.0, 0.0, 0.035])
    np.testing.assert_allclose(pressed[1:], out[1:])  # only the fingertips on the block press


@pytest.mark.parametrize("height", [0.021, -0.03, float("nan")])
def test_a_drag_height_beyond_half_the_blocks_height_is_refused(height):
    with pytest.raises(ValueError, match="tracking.drag_height must be within 0.02 m of the block's top"):
        Tracking(drag_height=height)


def test_steering_a_drag_keeps_more_attempts_of_a_two_stroke_drag_and_leaves_other_demos_alone():
    """test54 lifts the hand between two strokes, the second over the block: at the paper presets'
    settings with every other path option, one batch of 64 worlds each way, steering keeps at least
    0.1 more (0.73 -> 0.92 over 512, docs/BENCHMARKS.md). A pick-up gets the same actions either way."""
    import dataclasses
    from pathlib import Path

    from omegaconf import OmegaConf

    from torchrl_demoaug.demos.oculus import import_oculus

    root = Path(__file__).parents[1]
    every = Tracking(**OmegaConf.to_container(OmegaConf.load(root / "conf" / "tracking" / "every_option.yaml")))
    assert every.steer_drag
    demo = import_oculus(root / "tests" / "data" / "oculus_unseen" / "test54.txt", "push")
    shares = [batch_share(demo, dataclasses.replace(every, steer_drag=steer)) for steer in (False, True)]
    assert shares[1] >= shares[0] + 0.1, shares
    assert_option_leaves_alone(load_shipped("push_pickup"), "steer_drag")