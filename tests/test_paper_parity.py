"""The options that make runs match the paper's code, and the run hygiene the results rest on:
the gripper action scale, redrawn solved starts, the authors' noise process, whole episodes
only in the buffer, a random stream per collection worker, resumable generated successes."""

from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir

from torchrl_demoaug.demos.augment import DemoAugmenter, save_demo_buffer
from torchrl_demoaug.demos.generated import GeneratedSuccesses
from torchrl_demoaug.demos.noise import NoiseRanges, OUNoise
from torchrl_demoaug.demos.oculus import load_shipped
from torchrl_demoaug.envs import TaskSimulation, layout
from torchrl_demoaug.learner.demo_sources import initial_demo_episodes
from torchrl_demoaug.learner.factories import make_collector, make_simulation, make_train_env
from torchrl_demoaug.learner.replay import whole_episodes
from torchrl_demoaug.robot import MAX_GRIPPER_WIDTH
from torchrl_demoaug.tasks import make_task

CONF = str(Path(__file__).resolve().parents[1] / "conf")


def _config(*overrides: str):
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        return compose("train", overrides=list(overrides))


@pytest.mark.parametrize("scale", [1.0, 0.3])
def test_a_unit_gripper_action_moves_the_width_target_by_the_scaled_step(scale):
    sim = TaskSimulation(make_task("pick_and_place"), num_worlds=1, seed=0, gripper_action_scale=scale)
    width = layout.gripper_width(sim.observe().observation)[0]
    sim.step(np.array([[0.0, 0.0, 0.0, -0.25]]))  # a small close: the target stays inside [0, 8 cm]
    target = sim.worlds.datas[0].ctrl[sim.robot.gripper_actuator]
    assert target == pytest.approx(width - 0.25 * 0.2 * scale, abs=1e-6)
    assert width == pytest.approx(MAX_GRIPPER_WIDTH, abs=1e-3)
    sim.close()


def test_the_paper_presets_use_the_paper_codes_action_scale_and_redraws():
    cfg = _config("+exp=pick_and_place_human")
    assert cfg.env.gripper_action_scale == 0.3 and cfg.env.redraw_solved_starts
    assert cfg.demo.noise.process == "authors" and cfg.demo.n_episodes == 5000
    env = make_train_env(cfg, num_worlds=2)
    assert env.sim.robot.gripper_step == pytest.approx(0.06)
    env.close()


@pytest.mark.parametrize("task", ["push", "pick_and_place", "stack"])
def test_redrawn_starts_are_never_already_solved(task):
    rng = np.random.default_rng(0)
    plain, redrawn = make_task(task), make_task(task, redraw_solved_starts=True)

    def solved(spec):
        return np.mean([spec.is_success(*(x.reshape(-1) for x in spec.draw_episode(rng))) for _ in range(3000)])

    assert solved(redrawn) == 0.0
    if task != "stack":  # two blocks on their goals by chance: about 1 in 500 draws
        assert solved(plain) > 0.01  # push 7%, pick-and-place 3% (benchmarks/parity_checks.py)


def test_the_authors_noise_is_at_its_stationary_spread_from_the_first_step():
    sigma, theta = 0.3, 0.2
    noise = OUNoise(20_000, 1, NoiseRanges((sigma, sigma), (theta, theta), process="authors"), np.random.default_rng(0))
    first = noise.sample()[:, 0]
    expected = sigma * (1 - theta) / np.sqrt(3 * (1 - (1 - theta) ** 2))
    assert first.std() == pytest.approx(expected, rel=0.03)
    later = np.stack([noise.sample()[:, 0] for _ in range(40)])
    assert later[-1].std() == pytest.approx(expected, rel=0.03)
    # One step keeps (1 - theta) of the deviation: lag-one autocorrelation 1 - theta.
    assert np.corrcoef(later[:-1].ravel(), later[1:].ravel())[0, 1] == pytest.approx(1 - theta, abs=0.02)
    # The Euler process starts at zero instead.
    euler = OUNoise(100, 1, NoiseRanges((sigma, sigma), (theta, theta)), np.random.default_rng(0))
    assert np.abs(euler.state).max() == 0.0


def test_noise_process_names_and_ranges_are_checked():
    with pytest.raises(ValueError, match="noise process must be one of euler, authors"):
        NoiseRanges(process="pink")
    with pytest.raises(ValueError, match="theta <= 1"):
        NoiseRanges(theta=(0.1, 1.5), dt=0.5, process="authors")


def test_a_demo_buffer_made_for_another_gripper_scale_is_refused(tmp_path):
    sim = TaskSimulation(make_task("pick_and_place"), num_worlds=8, seed=0)  # scale 1
    augmenter = DemoAugmenter(sim, load_shipped("pick_and_place"), seed=0)
    save_demo_buffer(augmenter.collect(2), tmp_path / "buffer", augmenter.metadata())
    sim.close()
    cfg = _config("+exp=pick_and_place_human", f"demo.buffer={tmp_path / 'buffer'}")
    with pytest.raises(ValueError, match="made with gripper_action_scale 1.0, this run's env uses 0.3"):
        initial_demo_episodes(cfg.demo, cfg.env, lambda n, s: make_simulation(cfg, n, s), 0)


def test_every_collection_worker_and_every_reseed_draws_its_own_preplay_and_starts():
    cfg = _config("+exp=stack_preplay")
    envs = [make_train_env(cfg, num_worlds=8, worker=k) for k in (0, 1)]

    def draws(env):
        reset = env.reset()
        return reset["desired_goal"].clone(), env.transform.preplay_steps.copy()

    (goals_0, pre_0), (goals_1, pre_1) = draws(envs[0]), draws(envs[1])
    assert not torch.equal(goals_0, goals_1) and not np.array_equal(pre_0, pre_1)
    envs[0].set_seed(123)
    _, reseeded = draws(envs[0])
    envs[1].set_seed(123)
    _, same_seed = draws(envs[1])
    assert np.array_equal(reseeded, same_seed)  # pre-play follows the env's seed, not the build-time one
    for env in envs:
        env.close()


def test_a_world_reset_mid_episode_does_not_misalign_the_next_batch(monkeypatch):
    cfg = _config("env=push", "scale=tiny")
    env = make_train_env(cfg)
    worlds, calls = env.sim.worlds, {"n": 0}
    real_step = worlds.step

    def step_with_one_blow_up(ctrl):
        calls["n"] += 1
        unstable = real_step(ctrl)
        if calls["n"] == 5:  # world 1 blows up at step 5 of the first batch
            worlds.unstable[1] = unstable[1] = True
        return unstable

    monkeypatch.setattr(worlds, "step", step_with_one_blow_up)
    collector = make_collector(cfg, env, policy=None)
    batches = iter(collector)
    steps = env.task.max_episode_steps
    first = whole_episodes(next(batches).reshape(-1, steps))
    assert first.shape[0] == cfg.scale.num_worlds - 1  # the row with the blow-up is dropped
    second = whole_episodes(next(batches).reshape(-1, steps))  # raises if world 1 is out of step
    assert second.shape[0] == cfg.scale.num_worlds
    collector.shutdown()


def _generated_successes(randomization: str = "none") -> GeneratedSuccesses:
    sim = TaskSimulation(make_task("pick_and_place"), num_worlds=8, seed=0, randomization=randomization)
    return GeneratedSuccesses(sim, seed=1)


def _offer_follower_successes(source: GeneratedSuccesses) -> int:
    episodes, success = DemoAugmenter(source.sim, load_shipped("pick_and_place"), seed=0).run_batch()
    return source.add_episodes(episodes[torch.from_numpy(success)])


@pytest.mark.parametrize("randomization", ["none", "light"])
def test_generated_successes_resume_with_their_sources_and_streams(randomization):
    source = _generated_successes(randomization)
    assert _offer_follower_successes(source) > 0
    source.generate(2)
    restored = _generated_successes(randomization)
    restored.load_state_dict(source.state_dict())
    a, b = source.generate(4), restored.generate(4)
    assert torch.equal(a["action"], b["action"]) and torch.equal(a["observation"], b["observation"])
    assert restored.attempts == source.attempts


def test_generated_successes_load_a_checkpoint_that_kept_only_the_world_streams():
    source = _generated_successes()
    _offer_follower_successes(source)
    legacy = source.state_dict()
    legacy["sim_rngs"] = legacy.pop("sim_streams")["worlds"]  # the layout written before the change
    restored = _generated_successes()
    restored.load_state_dict(legacy)
    assert torch.equal(source.generate(4)["action"], restored.generate(4)["action"])


def test_the_configured_tracking_gain_drives_every_follower_of_a_run(monkeypatch):
    from torchrl_demoaug.learner import demo_sources
    from torchrl_demoaug.learner.factories import make_generated_successes

    cfg = _config("+exp=stack_curriculum", "demo.n_episodes=1", "demo.num_worlds=4")
    assert cfg.demo.tracking.position_gain == cfg.preplay.tracking.position_gain == 20.0
    env = make_train_env(cfg, num_worlds=2)
    assert env.transform.follower.gains.tolist() == [20.0, 20.0, 20.0, 10.0]  # the gripper's gain stays
    env.close()
    used = []

    class RecordingAugmenter(DemoAugmenter):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            used.append(self.follower.gains.tolist())

    monkeypatch.setattr(demo_sources, "DemoAugmenter", RecordingAugmenter)
    initial_demo_episodes(cfg.demo, cfg.env, lambda n, s: make_simulation(cfg, n, s), 0)
    assert used == [[20.0, 20.0, 20.0, 10.0]]
    generated = make_generated_successes(_config("+exp=pick_and_place_generated_successes", "demo.tracking.position_gain=15"))
    assert generated.tracking.gains.tolist() == [15.0, 15.0, 15.0, 10.0]
    generated.sim.close()
    # A preset without the option (and a config saved before it) tracks as before.
    assert make_train_env(_config("+exp=stack_preplay"), num_worlds=2).transform.follower.gains.tolist() == [10.0] * 4


def test_a_demo_buffer_tracked_with_another_gain_is_refused(tmp_path):
    sim = TaskSimulation(make_task("pick_and_place"), num_worlds=8, seed=0, gripper_action_scale=0.3)
    augmenter = DemoAugmenter(sim, load_shipped("pick_and_place"), seed=0)  # the default gain, 10
    save_demo_buffer(augmenter.collect(2), tmp_path / "buffer", augmenter.metadata())
    sim.close()
    cfg = _config("+exp=pick_and_place_human", f"demo.buffer={tmp_path / 'buffer'}", "demo.tracking.position_gain=20")
    with pytest.raises(ValueError, match=r"tracked with other settings than this run's demo.tracking \(position_gain: buffer 10.0, run 20.0\)"):
        initial_demo_episodes(cfg.demo, cfg.env, lambda n, s: make_simulation(cfg, n, s), 0)
    cfg = _config("+exp=pick_and_place_human", f"demo.buffer={tmp_path / 'buffer'}")
    assert initial_demo_episodes(cfg.demo, cfg.env, lambda n, s: make_simulation(cfg, n, s), 0).shape[0] == 2
