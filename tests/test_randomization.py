from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf

from torchrl_demoaug.envs import PandaEnv, TaskSimulation
from torchrl_demoaug.envs.layout import block_entries, block_position
from torchrl_demoaug.learner.factories import randomization_of
from torchrl_demoaug.robot import EE_STEP
from torchrl_demoaug.sim.randomization import (
    NOMINAL_CUBE_TABLE_FRICTION,
    NOMINAL_FINGER_CUBE_FRICTION,
    PRESETS,
    Randomization,
    preset,
)
from torchrl_demoaug.tasks import make_task


def rollout(sim, steps, seed=1):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(steps):
        out.append(sim.step(rng.uniform(-1, 1, (sim.num_worlds, 4))).obs.observation)
    return np.stack(out)


@pytest.mark.parametrize("task", ["push", "stack"])
def test_none_is_bit_identical_to_a_plain_sim(task):
    plain = TaskSimulation(make_task(task), 3, seed=0)
    none = TaskSimulation(make_task(task), 3, seed=0, randomization="none")
    assert all(m is none.model for m in none.worlds.models)
    assert np.array_equal(rollout(plain, 20), rollout(none, 20))


def test_draws_are_reproducible_and_differ_between_worlds():
    a = TaskSimulation(make_task("push"), 4, seed=7, randomization="paper_hardware")
    b = TaskSimulation(make_task("push"), 4, seed=7, randomization="paper_hardware")
    c = TaskSimulation(make_task("push"), 4, seed=8, randomization="paper_hardware")
    frictions = [d.cube_table_friction for d in a.draws]
    assert frictions == [d.cube_table_friction for d in b.draws]
    assert frictions != [d.cube_table_friction for d in c.draws]
    assert len(set(frictions)) == 4
    assert np.array_equal(rollout(a, 10), rollout(b, 10))
    # The task's starts and goals do not depend on the randomisation.
    plain = TaskSimulation(make_task("push"), 4, seed=7)
    assert np.array_equal(plain.goals, a.goals)
    # A new episode draws anew.
    first = a.draws[0].cube_table_friction
    a.reset(np.array([True, False, False, False]))
    assert a.draws[0].cube_table_friction != first and a.draws[1].cube_table_friction == frictions[1]


def test_nominal_frictions_are_the_mjcfs():
    # A randomisation that leaves friction alone writes these values into every world's model.
    model = TaskSimulation(make_task("stack"), 1, seed=0).model
    assert model.geom("table").friction[0] == NOMINAL_CUBE_TABLE_FRICTION
    assert all(model.geom(f"object{k}/geom").friction[0] == NOMINAL_CUBE_TABLE_FRICTION for k in (0, 1))
    assert model.geom("panda/left_pad").friction[0] == NOMINAL_FINGER_CUBE_FRICTION
    sim = TaskSimulation(make_task("push"), 1, seed=0, randomization={"cube_mass_scale": (0.9, 1.1)})
    sim.reset()
    assert sim.worlds.models[0].geom("table").friction[0] == NOMINAL_CUBE_TABLE_FRICTION


def test_physical_parameters_land_in_each_worlds_model():
    sim = TaskSimulation(make_task("stack"), 3, seed=0, randomization="paper_hardware")
    nominal = sim.model
    table, cubes = nominal.geom("table").id, [nominal.geom(f"{o.name}/geom").id for o in sim.task.objects]
    pad = nominal.geom("panda/left_pad").id
    bodies = [nominal.body(f"{o.name}/cube").id for o in sim.task.objects]
    arm = sim.robot.arm_actuators
    for k, (m, d) in enumerate(zip(sim.worlds.models, sim.draws)):
        assert m is not nominal
        assert m.geom_friction[table, 0] == d.cube_table_friction
        assert all(m.geom_friction[g, 0] == d.cube_table_friction for g in cubes)
        assert m.geom_friction[pad, 0] == d.finger_cube_friction
        np.testing.assert_allclose(m.body_mass[bodies], nominal.body_mass[bodies] * d.cube_mass_scale)
        np.testing.assert_allclose(m.geom_size[cubes], nominal.geom_size[cubes] * d.cube_size_scale)
        np.testing.assert_allclose(m.actuator_gainprm[arm, 0], nominal.actuator_gainprm[arm, 0] * d.actuator_gain_scale)
        np.testing.assert_allclose(m.actuator_biasprm[arm, 1], -m.actuator_gainprm[arm, 0])
        np.testing.assert_allclose(m.actuator_biasprm[arm, 2], nominal.actuator_biasprm[arm, 2] * d.actuator_damping_scale)
        assert m.geom_pos[table, 2] == pytest.approx(nominal.geom_pos[table, 2] + d.table_height_offset)
        # The blocks start resting on the moved table with their drawn size.
        z = sim.worlds.qpos[k, sim.obj_qpos_adr[0] + 2]
        assert z == pytest.approx(0.02 * d.cube_size_scale + d.table_height_offset)
    assert sim.worlds.models[0].geom_friction[table, 0] != sim.worlds.models[1].geom_friction[table, 0]
    # Physics draws change the dynamics, and the worlds stay stable.
    result = sim.step(np.tile([0.0, 0.0, -1.0, 0.0], (3, 1)))
    assert not result.unstable.any()


@pytest.mark.parametrize("latency", [1, 2])
def test_latency_delays_the_actions_effect(latency):
    r = Randomization(action_latency=(latency, latency))
    plain = TaskSimulation(make_task("reach"), 1, seed=0)
    late = TaskSimulation(make_task("reach"), 1, seed=0, randomization=r)
    up = np.array([[0.0, 0.0, 1.0, 0.0]])
    z0 = plain.worlds.site_pos[0, 2]
    plain_z = [plain.step(up).obs.observation[0, 2] for _ in range(6)]
    late_z = [late.step(up).obs.observation[0, 2] for _ in range(6)]
    # Nothing moves (beyond the hold's drift) for `latency` steps; then the same motion, shifted.
    for t in range(latency):
        assert abs(late_z[t] - z0) < 0.1 * EE_STEP
    np.testing.assert_allclose(late_z[latency:], plain_z[: 6 - latency], atol=2e-3)


def test_reach_scale_scales_each_axis_of_the_displacement():
    # At half scale the arm moves about half as far along x and y for the same action (the first
    # step up is held back by the servos more than by the target).
    r = Randomization(action_gain_scale=(0.5, 0.5))
    for move in ([1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]):
        plain = TaskSimulation(make_task("reach"), 1, seed=0)
        slow = TaskSimulation(make_task("reach"), 1, seed=0, randomization=r)
        np.testing.assert_array_equal(slow.draws[0].action_gain_scale, [0.5, 0.5, 0.5])
        axis = int(np.argmax(move))
        start = plain.worlds.site_pos[0, axis]
        plain_step = plain.step(np.array([move])).obs.observation[0, axis] - start
        slow_step = slow.step(np.array([move])).obs.observation[0, axis] - start
        assert plain_step > 0.015 and 0.4 < slow_step / plain_step < 0.75
    wide = TaskSimulation(make_task("reach"), 64, seed=0, randomization=Randomization(action_gain_scale=(0.35, 1.7)))
    gains = np.stack([d.action_gain_scale for d in wide.draws])
    assert gains.shape == (64, 3) and 0.35 <= gains.min() and gains.max() <= 1.7
    assert np.std(gains[:, 0] - gains[:, 2]) > 0.1  # the axes are drawn apart


def test_momentum_carries_the_last_command_into_the_next_step():
    # With half the last command carried over, a zero action after three full steps along x still
    # moves the hand on (half, then a quarter of a step's command), where the plain arm stops.
    plain = TaskSimulation(make_task("reach"), 1, seed=0)
    carried = TaskSimulation(make_task("reach"), 1, seed=0, randomization=Randomization(action_momentum=(0.5, 0.5)))
    actions = [[1.0, 0.0, 0.0, 0.0]] * 3 + [[0.0, 0.0, 0.0, 0.0]] * 2

    def x_steps(sim):
        x = [sim.observe().observation[0, 0]]
        x += [sim.step(np.array([a])).obs.observation[0, 0] for a in actions]
        return np.diff(x)

    plain_steps, carried_steps = x_steps(plain), x_steps(carried)
    assert abs(plain_steps[3]) < 0.005 and carried_steps[3] > 0.01 and carried_steps[4] > 0.005
    assert carried_steps[0] < 0.7 * plain_steps[0]  # it also starts late
    with pytest.raises(ValueError, match="Randomization.action_momentum="):
        Randomization(action_momentum=(0.0, 1.0))


def test_start_gripper_width_opens_the_fingers_at_each_episode_start():
    r = Randomization(start_gripper_width=(0.0, 0.08))
    sim = TaskSimulation(make_task("pick_and_place"), 16, seed=0, randomization=r)
    widths = sim.observe().observation[:, 6]
    np.testing.assert_allclose(widths, [d.start_gripper_width for d in sim.draws], atol=1e-9)
    assert widths.min() < 0.02 and widths.max() > 0.06
    # Held, not sprung back to the neutral 8 cm, by a zero gripper action.
    held = sim.step(np.zeros((16, 4))).obs.observation[:, 6]
    np.testing.assert_allclose(held, widths, atol=2e-3)
    assert TaskSimulation(make_task("pick_and_place"), 1, seed=0).draws[0] is None  # none: no draws at all
    assert PRESETS["light"].start_gripper_width is None  # the older presets keep the neutral opening


def test_observation_noise_and_dropout_touch_only_the_observed_blocks():
    r = Randomization(obs_position_noise=(0.002, 0.002), obs_dropout=(0.5, 0.5))
    plain = TaskSimulation(make_task("push"), 8, seed=0)
    noisy = TaskSimulation(make_task("push"), 8, seed=0, randomization=r)
    zero = np.zeros((8, 4))
    a, b = plain.step(zero), noisy.step(zero)
    np.testing.assert_array_equal(a.obs.achieved_goal, b.obs.achieved_goal)  # reward and success stay true
    np.testing.assert_array_equal(a.obs.observation[:, :7], b.obs.observation[:, :7])
    error = b.obs.observation[:, block_position(0)] - a.obs.observation[:, block_position(0)]
    assert 0 < np.abs(error).max() < 0.02
    before = b.obs.observation[:, block_entries(0)]
    after = noisy.step(zero).obs.observation[:, block_entries(0)]
    held = (before == after).all(axis=1)
    assert 0 < held.sum() < 8  # some blocks dropped (their last report held), others seen anew


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"cube_table_friction": (-0.1, 0.5)}, "cube_table_friction"),
        ({"finger_cube_friction": (1.2, 0.8)}, "finger_cube_friction"),
        ({"cube_mass_scale": (0.0, 1.0)}, "cube_mass_scale"),
        ({"action_latency": (0, 1.5)}, "action_latency"),
        ({"obs_dropout": (0.0, 1.0)}, "obs_dropout"),
        ({"obs_position_noise": (float("nan"), 0.0)}, "obs_position_noise"),
        ({"action_gain_scale": (0.0, 1.0)}, "action_gain_scale"),
        ({"start_gripper_width": (0.0, 0.1)}, "start_gripper_width"),
    ],
)
def test_bad_ranges_are_refused_naming_the_field(kwargs, field):
    with pytest.raises(ValueError, match=f"Randomization.{field}="):
        Randomization(**kwargs)


def test_min_above_max_says_so():
    with pytest.raises(ValueError, match=r"cube_mass_scale=.*min 1.2 > max 0.8"):
        Randomization.from_config({"cube_mass_scale": [1.2, 0.8]})


def test_unknown_preset_lists_the_known_ones():
    with pytest.raises(ValueError, match="known presets: none, light, paper_hardware, transfer"):
        preset("heavy")
    with pytest.raises(ValueError, match="unknown randomisation factor"):
        Randomization.from_config({"friction": [0, 1]})


def test_config_values():
    assert preset("paper-hardware") is PRESETS["paper_hardware"]
    cfg = OmegaConf.create({"env": {"randomization": {"preset": "light", "action_latency": [2, 2]}}})
    r = randomization_of(cfg)
    assert r.action_latency == (2, 2) and r.cube_mass_scale == PRESETS["light"].cube_mass_scale
    assert randomization_of(OmegaConf.create({"env": {"task": "push"}})).is_none
    assert PRESETS["light"].only("action_latency").active_factors() == ["action_latency"]


def test_panda_env_takes_the_option():
    env = PandaEnv("push", num_worlds=2, seed=0, randomization="light")
    td = env.rollout(3)
    assert td.batch_size == (2, 3)
    assert env.sim.randomization == PRESETS["light"]
    env.close()


def test_robustness_grid_rows_each_factor_alone_and_combined(tmp_path):
    from torchrl_demoaug.learner.robustness import COMBINED, NOMINAL, evaluate_grid, heat_map, parse_perturbation

    columns = dict(parse_perturbation(s) for s in ["light", 'late={"action_latency": [1, 2]}'])
    seen = []

    def success_of(r):
        seen.append(r)
        return 1.0 - 0.1 * len(r.active_factors())

    rows, table = evaluate_grid(columns, success_of)
    assert list(columns) == ["light", "late"]
    assert parse_perturbation('{"obs_dropout": [0, 0.1]}', 3)[0] == "custom3"
    assert rows[0] == NOMINAL and rows[-1] == COMBINED and "action_latency" in rows
    assert len(rows) == 2 + len(PRESETS["light"].active_factors())
    assert table[0].tolist() == [1.0, 1.0]  # nominal, evaluated once
    assert sum(r.is_none for r in seen) == 1
    lat = rows.index("action_latency")
    assert table[lat].tolist() == [0.9, 0.9]
    assert np.isnan(table[rows.index("obs_dropout"), 1])  # the second column leaves dropout alone
    assert table[-1, 0] == pytest.approx(1.0 - 0.1 * (len(rows) - 2))
    assert heat_map(rows, list(columns), table, tmp_path / "h.png").stat().st_size > 0
    with pytest.raises(ValueError, match="known presets"):
        parse_perturbation("medium")


def test_gymnasium_env_takes_the_option():
    import gymnasium as gym

    import torchrl_demoaug  # noqa: F401  (registers the ids)

    env = gym.make("torchrl_demoaug/PandaPush-v0", randomization="paper_hardware")
    env.reset(seed=0)
    env.step(env.action_space.sample())
    assert env.unwrapped.sim.draws[0] is not None
    env.close()


def _train_config(*overrides: str):
    from hydra import compose, initialize_config_dir

    conf = str(Path(__file__).resolve().parents[1] / "conf")
    with initialize_config_dir(config_dir=conf, version_base="1.3"):
        return compose("train", overrides=list(overrides))


def test_demos_augmented_under_the_runs_randomisation_open_closed_fingers():
    from torchrl_demoaug.learner.demo_sources import initial_demo_episodes
    from torchrl_demoaug.learner.factories import make_demo_simulation

    overrides = ("+exp=pick_and_place_quick_transfer", "demo.n_episodes=8", "demo.num_worlds=8")
    cfg = _train_config(*overrides)
    episodes = initial_demo_episodes(cfg.demo, cfg.env, lambda n, s: make_demo_simulation(cfg, n, s), 0)
    start_widths = episodes["observation"][:, 0, 6].numpy()
    assert start_widths.min() < 0.04  # some episodes start with the fingers (nearly) closed ...
    # ... and open them wider than the 4 cm block before the grasp.
    assert (episodes["observation"][:, :15, 6].max(dim=1).values.numpy() > 0.045).all()
    nominal = _train_config(*overrides, "demo.randomized=false")
    assert make_demo_simulation(nominal, 1, 0).randomization.is_none
    with pytest.raises(ValueError, match="demo.randomized=true augments under the run's randomisation"):
        initial_demo_episodes(_train_config(*overrides, "demo.buffer=/nonexistent").demo, cfg.env, None, 0)
