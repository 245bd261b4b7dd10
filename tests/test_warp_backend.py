"""The MuJoCo Warp backend against C MuJoCo, on the CPU (docs/ENVIRONMENTS.md, "Physics backends").

The quick tests check the selection and its errors without compiling anything. The slow tier
(``pytest -q -m slow tests/test_warp_backend.py``; the first run compiles Warp's kernels, about
two minutes on 2 cores, cached afterwards in ~/.cache/warp) steps both backends side by side on the
same MJCF, starts and actions, for every task over 64 worlds:

- the face: shapes, dtypes, and Warp's site pose, Jacobian and block orientations against C
  MuJoCo's own kinematics of Warp's configuration (float32 accuracy);
- trajectories over 50 control steps under the C oracle's actions and under random actions: MuJoCo
  Warp computes in float32 and its contacts differ in detail, so contact-rich worlds drift apart;
  bounded are the median world's and the 90th-percentile world's largest deviation (bounds below,
  each a few times what was measured);
- the scripted oracles' success over 64 episodes within 2 points (one episode) of C MuJoCo's;
- a pick-and-place grasp held through 100 steps of shaking (two amplitudes) as long as in C MuJoCo;
- per-world physics randomisation (light's ranges) in Warp's batched model fields, following C MuJoCo;
- a blown-up world flagged unstable and a reset clearing it, as in C MuJoCo.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import mujoco
import numpy as np
import pytest

from torchrl_demoaug.envs import make_env
from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.envs.layout import block_position, ee_position_and_width
from torchrl_demoaug.oracles import LOST_GRASP_DISTANCE, ScriptedPolicy
from torchrl_demoaug.robot import EE_SITE
from torchrl_demoaug.sim import check_backend
from torchrl_demoaug.tasks import make_task

CONF = str(Path(__file__).resolve().parents[1] / "conf")
NUM_WORLDS = 64
STEPS = 50
TASKS = ("reach", "push", "pick_and_place", "stack")
# Largest deviation of a world over the 50 steps (qpos entries: m and rad; observed positions and
# gripper width: m), as (median world, 90th-percentile world). Measured at N=64, seed 0 (median, 90%):
# oracle actions, qpos: reach 4.6e-6, 6.6e-5; push 1.2e-3, 2.6e-3; pick 2.4e-4, 2.6e-3; stack 2.4e-3, 2.8e-2.
ORACLE_BOUNDS = {"reach": (1e-4, 1e-3), "push": (5e-3, 1e-2), "pick_and_place": (2e-3, 1e-2), "stack": (1e-2, 0.1)}
# Random actions (median 5.9e-6 to 9.8e-5, 90% 6.8e-3 to 7.6e-2): the arm is thrown against the
# table and the blocks, so the tail is chaotic; the median world must still follow C MuJoCo.
RANDOM_BOUNDS = {"reach": (1e-3, 3e-2), "push": (1e-3, 0.2), "pick_and_place": (1e-3, 5e-2), "stack": (1e-3, 0.3)}
SUCCESS_POINTS = 0.02
needs_warp = pytest.mark.skipif(importlib.util.find_spec("mujoco_warp") is None, reason="pip install -e '.[warp]'")


# -- selection and its errors (no kernels compiled) ----------------------------------------------
def test_unknown_backend_is_refused_in_one_line():
    with pytest.raises(ValueError, match="backend='bullet' is not a physics backend; use one of mujoco, warp"):
        make_env("push", backend="bullet")


def test_missing_mujoco_warp_names_the_extra(monkeypatch):
    real_find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "mujoco_warp" else real_find_spec(name, *a))
    with pytest.raises(RuntimeError, match=r"pip install -e '\.\[warp\]'"):
        check_backend("warp")


@needs_warp
def test_a_missing_gpu_is_refused_in_one_line():
    import warp

    if warp.is_cuda_available():
        pytest.skip("this machine has a CUDA device")
    with pytest.raises(ValueError, match="warp device 'cuda' is not available here"):
        make_env("reach", backend="warp", physics_device="cuda")


def _train_config(**env):
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        return compose("train", overrides=["env=push", *(f"env.{key}={value}" for key, value in env.items())])


def test_config_selects_mujoco_by_default_and_refuses_an_unknown_backend():
    from torchrl_demoaug.learner.factories import backend_of, validate

    assert backend_of(_train_config()) == "mujoco"
    with pytest.raises(ValueError, match="is not a physics backend"):
        validate(_train_config(backend="physx"))


# -- equivalence with C MuJoCo (slow: Warp compiles its kernels on first use) --------------------
def _run(sim: TaskSimulation, actions=None, steps: int = STEPS, then=None):
    """One episode from seed 0's starts: the oracle's actions (``actions`` None) or the given ones;
    returns (qpos [T, N, nq], observation [T, N, D], actions, final success [N])."""
    sim.seed(0)
    obs = sim.reset()
    policy = ScriptedPolicy(sim)
    policy.reset()
    qpos, observations, taken = [], [], []
    for k in range(steps):
        action = policy.act(obs) if actions is None else actions[k]
        obs = sim.step(action).obs
        assert not sim.worlds.unstable.any(), f"a world went unstable at step {k} ({sim.backend})"
        qpos.append(sim.worlds.qpos.copy())
        observations.append(obs.observation.copy())
        taken.append(action)
    return np.array(qpos), np.array(observations), taken, obs.is_success


def _worst_per_world(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs(a - b).max(axis=2).max(axis=0)


def _positions(observation: np.ndarray, n_objects: int) -> np.ndarray:
    parts = [ee_position_and_width(observation)] + [observation[..., block_position(k)] for k in range(n_objects)]
    return np.concatenate(parts, axis=-1)


@pytest.fixture(scope="module", params=TASKS)
def pair(request):
    pytest.importorskip("mujoco_warp")
    task = make_task(request.param)
    sims = {b: TaskSimulation(task, num_worlds=NUM_WORLDS, seed=0, backend=b) for b in ("mujoco", "warp")}
    yield request.param, sims["mujoco"], sims["warp"]
    for sim in sims.values():
        sim.close()


def _assert_within(name: str, worst: np.ndarray, bounds: tuple[float, float]):
    median, tail = np.median(worst), np.quantile(worst, 0.9)
    assert median <= bounds[0] and tail <= bounds[1], (
        f"{name}: median world {median:.2e} (bound {bounds[0]:.0e}), 90% {tail:.2e} (bound {bounds[1]:.0e})"
    )


@pytest.mark.slow
def test_the_face_matches_batched_worlds_and_c_kinematics(pair):
    _, c_sim, warp_sim = pair
    c, w = c_sim.worlds, warp_sim.worlds
    rng = np.random.default_rng(3)
    for _ in range(5):
        warp_sim.step(rng.uniform(-1, 1, (NUM_WORLDS, 4)))
    for name in ("qpos", "qvel", "site_pos", "site_mat", "site_jac", "body_mat", "unstable"):
        assert getattr(w, name).shape == getattr(c, name).shape and getattr(w, name).dtype == getattr(c, name).dtype, name
    # C MuJoCo's kinematics of Warp's own configuration: the same frame, rows and orientation convention.
    model, data = c_sim.model, mujoco.MjData(c_sim.model)
    jac = np.zeros((6, model.nv))
    site = model.site(EE_SITE).id
    for i in range(0, NUM_WORLDS, 7):
        data.qpos[:] = w.qpos[i]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_jacSite(model, data, jac[:3], jac[3:], site)
        np.testing.assert_allclose(w.site_pos[i], data.site_xpos[site], atol=1e-5)
        np.testing.assert_allclose(w.site_mat[i], data.site_xmat[site].reshape(3, 3), atol=1e-5)
        np.testing.assert_allclose(w.site_jac[i], jac, atol=1e-5)
        np.testing.assert_allclose(w.body_mat[i], data.xmat[warp_sim.worlds._body_ids].reshape(-1, 3, 3), atol=1e-5)


@pytest.mark.slow
def test_trajectories_under_oracle_and_random_actions_follow_c_mujoco(pair):
    task, c_sim, warp_sim = pair
    n_objects = len(c_sim.task.objects)
    c_qpos, c_obs, oracle_actions, _ = _run(c_sim)
    w_qpos, w_obs, *_ = _run(warp_sim, oracle_actions)
    _assert_within(f"{task} oracle qpos", _worst_per_world(c_qpos, w_qpos), ORACLE_BOUNDS[task])
    _assert_within(f"{task} oracle observed positions",
                   _worst_per_world(_positions(c_obs, n_objects), _positions(w_obs, n_objects)), ORACLE_BOUNDS[task])
    rng = np.random.default_rng(1)
    random_actions = [rng.uniform(-1, 1, (NUM_WORLDS, 4)) for _ in range(STEPS)]
    c_qpos, c_obs, *_ = _run(c_sim, random_actions)
    w_qpos, w_obs, *_ = _run(warp_sim, random_actions)
    _assert_within(f"{task} random qpos", _worst_per_world(c_qpos, w_qpos), RANDOM_BOUNDS[task])
    _assert_within(f"{task} random observed positions",
                   _worst_per_world(_positions(c_obs, n_objects), _positions(w_obs, n_objects)), RANDOM_BOUNDS[task])


@pytest.mark.slow
def test_oracle_success_within_two_points_of_c_mujoco(pair):
    task, c_sim, warp_sim = pair
    steps = c_sim.task.max_episode_steps
    c_success = _run(c_sim, steps=steps)[3].mean()
    warp_success = _run(warp_sim, steps=steps)[3].mean()
    assert abs(warp_success - c_success) <= SUCCESS_POINTS + 1e-9, f"{task}: C {c_success:.3f}, warp {warp_success:.3f}"


def _hold_steps(sim: TaskSimulation, shaking: list[np.ndarray]) -> np.ndarray:
    """Steps each world keeps the block in the hand while ``shaking`` moves the closed hand, after
    the oracle picked it up (its pick-and-place plan ends holding the block at the goal)."""
    _run(sim, steps=sim.task.max_episode_steps)
    held = np.full(sim.num_worlds, len(shaking))
    for k, action in enumerate(shaking):
        sim.step(action)
        ee = sim.worlds.site_pos
        lost = np.linalg.norm(sim.object_positions()[:, 0] - ee, axis=1) > LOST_GRASP_DISTANCE
        held[lost & (held == len(shaking))] = k
    return held


@pytest.mark.slow
@pytest.mark.parametrize("amplitude", [0.5, 1.0])
def test_a_grasp_holds_as_long_as_in_c_mujoco(amplitude):
    # Measured (seed 0, 64 worlds): at amplitude 0.5 the block stays 97.2 steps in C MuJoCo, 98.5 in
    # Warp, held all 100 steps in 0.938 and 0.953 of the worlds; at full amplitude 71.4 and 70.3 steps.
    pytest.importorskip("mujoco_warp")
    rng = np.random.default_rng(2)
    closed = -np.ones((NUM_WORLDS, 1))
    shaking = [np.concatenate([amplitude * rng.uniform(-1, 1, (NUM_WORLDS, 3)), closed], axis=1) for _ in range(100)]
    held = {}
    for backend in ("mujoco", "warp"):
        sim = TaskSimulation(make_task("pick_and_place"), num_worlds=NUM_WORLDS, seed=0, backend=backend)
        held[backend] = _hold_steps(sim, shaking)
        sim.close()
    c, w = held["mujoco"], held["warp"]
    assert abs(w.mean() - c.mean()) <= 5.0, f"mean steps held: C {c.mean():.1f}, warp {w.mean():.1f}"
    if amplitude < 1.0:  # a grasp that holds in C MuJoCo holds in Warp (the violent case: only on average)
        assert abs((w == 100).mean() - (c == 100).mean()) <= 3 / NUM_WORLDS, (
            f"worlds holding all 100 steps: C {(c == 100).mean():.3f}, warp {(w == 100).mean():.3f}"
        )


@pytest.mark.slow
def test_randomised_physics_per_world_follows_c_mujoco():
    # Measured (pick_and_place, light's physics ranges, 64 worlds, seed 0): C MuJoCo's oracle actions
    # replayed in Warp stay within 1.9e-3 (median world) and 8.5e-3 (90%); both succeed in 1.000.
    pytest.importorskip("mujoco_warp")
    physics_only = {"preset": "light", "action_latency": [0, 0], "obs_position_noise": [0, 0],
                    "obs_angle_noise": [0, 0], "obs_dropout": [0, 0]}
    sims = {b: TaskSimulation(make_task("pick_and_place"), num_worlds=NUM_WORLDS, seed=0, backend=b,
                              randomization=physics_only) for b in ("mujoco", "warp")}
    c_qpos, _, oracle_actions, c_success = _run(sims["mujoco"])
    w_qpos, *_ = _run(sims["warp"], oracle_actions)
    warp_success = _run(sims["warp"])[3]
    _assert_within("randomised pick_and_place oracle qpos", _worst_per_world(c_qpos, w_qpos), (1e-2, 5e-2))
    assert abs(warp_success.mean() - c_success.mean()) <= SUCCESS_POINTS + 1e-9
    worlds = sims["warp"].worlds
    for name in ("geom_friction", "geom_size", "body_mass", "actuator_gainprm", "geom_pos"):
        rows = getattr(worlds._wmodel, name).numpy()
        assert np.ptp(rows, axis=0).max() > 0, f"{name}: every world has the same"
        np.testing.assert_allclose(rows[5].reshape(-1), getattr(worlds.models[5], name).reshape(-1), rtol=1e-6, atol=1e-7)
    for sim in sims.values():
        sim.close()


@pytest.mark.slow
@needs_warp
@pytest.mark.parametrize("backend", ["mujoco", "warp"])
def test_a_blown_up_world_is_flagged_and_a_reset_clears_it(backend):
    sim = TaskSimulation(make_task("push"), num_worlds=3, seed=0, backend=backend)
    worlds, ctrl = sim.worlds, np.tile(sim._template_ctrl, (3, 1))
    qpos = worlds.qpos[1].copy()
    # Beyond mjMAXVAL (1e10): C MuJoCo's bad position. (A NaN here crashes C MuJoCo's mj_forward.)
    qpos[sim.obj_qpos_adr[0]] = 1e11
    worlds.set_state(1, qpos, sim._template_ctrl)
    assert worlds.step(ctrl).tolist() == [False, True, False]
    worlds.set_state(1, sim._template_qpos, sim._template_ctrl)
    assert not worlds.step(ctrl).any()
    assert np.isfinite(worlds.qpos).all()
    if backend == "warp":  # refused in one line rather than crashing C MuJoCo's forward pass of the reset
        with pytest.raises(ValueError, match="non-finite entries"):
            worlds.set_state(0, np.full_like(qpos, np.nan), sim._template_ctrl)
    sim.close()
