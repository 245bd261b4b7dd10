import gymnasium as gym
import mujoco
import numpy as np
import pytest
import torch
from torchrl.collectors import Collector
from torchrl.envs.utils import check_env_specs

import torchrl_demoaug  # noqa: F401  (registers the Gymnasium ids)
from torchrl_demoaug.envs import PandaEnv, TaskSimulation, layout, make_env
from torchrl_demoaug.envs.core import CONTROL_PERIOD, control_substeps
from torchrl_demoaug.envs.gym_env import GYM_IDS
from torchrl_demoaug.robot import EE_SITE, FINGER_JOINTS
from torchrl_demoaug.sim.addressing import as_index
from torchrl_demoaug.sim.mjcf import ROBOT_PREFIX
from torchrl_demoaug.sim.rotations import quat_to_euler
from torchrl_demoaug.tasks import make_task

TASKS = ["reach", "push", "pick_and_place", "stack"]
DIMS = {"reach": (7, 3), "push": (19, 3), "pick_and_place": (19, 3), "stack": (31, 6)}


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("num_worlds", [1, 16])
def test_specs(task, num_worlds):
    env = make_env(task, num_worlds, seed=0)
    check_env_specs(env)
    obs_dim, goal_dim = DIMS[task]
    assert env.observation_spec["observation"].shape == (num_worlds, obs_dim)
    assert env.observation_spec["desired_goal"].shape == (num_worlds, goal_dim)
    assert env.action_spec.shape == (num_worlds, 4)
    env.close()


def _random_rollout(task, seed, steps=30, num_worlds=3, num_threads=None):
    env = PandaEnv(task, num_worlds=num_worlds, seed=seed, num_threads=num_threads)
    actions = torch.Generator().manual_seed(123)
    td = env.reset()
    out = []
    for _ in range(steps):
        td["action"] = torch.rand(num_worlds, 4, generator=actions) * 2 - 1
        td = env.step(td)
        out.append(torch.cat([td["next", "observation"], td["next", "desired_goal"]], -1))
        td = td["next"]
    env.close()
    return torch.stack(out)


@pytest.mark.parametrize("task", TASKS)
def test_same_seed_same_rollout(task):
    a = _random_rollout(task, seed=7)
    b = _random_rollout(task, seed=7, num_threads=1)  # threading must not change results
    assert torch.equal(a, b)
    c = _random_rollout(task, seed=8)
    assert not torch.equal(a, c)


def test_worlds_of_a_batch_get_their_own_streams():
    sim = TaskSimulation(make_task("pick_and_place"), num_worlds=8, seed=0)
    obs = sim.reset()
    starts = obs.achieved_goal
    assert len({tuple(np.round(s, 6)) for s in starts}) == 8
    sim.close()


def test_observation_layout_names_the_mujoco_state_it_holds():
    """Every named field of envs/layout.py, read from a stack observation, against MuJoCo's own state."""
    assert layout.obs_dim(2) == 31
    covered = np.zeros(layout.obs_dim(2), dtype=int)  # the fields tile the vector: no gap, no overlap
    for field in (layout.EE_POSITION, layout.EE_VELOCITY, layout.GRIPPER_WIDTH):
        covered[field] += 1
    for k in range(2):
        row = np.arange(layout.obs_dim(2))[layout.block_entries(k)]
        for field in (
            layout.BLOCK_POSITION, layout.BLOCK_EULER, layout.BLOCK_LINEAR_VELOCITY, layout.BLOCK_ANGULAR_VELOCITY
        ):
            covered[row[field]] += 1
        assert np.array_equal(row[layout.BLOCK_POSITION], np.arange(layout.obs_dim(2))[layout.block_position(k)])
    assert (covered == 1).all()

    sim = TaskSimulation(make_task("stack"), num_worlds=2, seed=3)
    model = sim.model
    moving = False
    for _ in range(3):  # the arm moves, the gripper closes, the top block falls onto the bottom one
        obs = sim.step(np.tile([0.6, -0.4, -0.5, -1.0], (2, 1))).obs.observation
        assert obs.shape == (2, sim.obs_dim) == (2, 31)
        for i in range(2):
            truth = mujoco.MjData(model)  # MuJoCo's own read-out of world i's state, computed afresh
            truth.qpos[:], truth.qvel[:] = sim.worlds.datas[i].qpos, sim.worlds.datas[i].qvel
            truth.mocap_pos[:] = sim.worlds.datas[i].mocap_pos
            mujoco.mj_forward(model, truth)
            site = model.site(EE_SITE).id
            velocity = np.zeros(6)  # [angular, linear], world frame
            mujoco.mj_objectVelocity(model, truth, mujoco.mjtObj.mjOBJ_SITE, site, velocity, 0)
            o = obs[i].astype(np.float64)
            np.testing.assert_allclose(layout.ee_position(o), truth.site_xpos[site], atol=1e-6)
            np.testing.assert_allclose(layout.ee_velocity(o), velocity[3:], atol=1e-5)
            width = sum(truth.joint(ROBOT_PREFIX + name).qpos[0] for name in FINGER_JOINTS)
            np.testing.assert_allclose(layout.gripper_width(o), width, atol=1e-6)
            np.testing.assert_allclose(layout.ee_position_and_width(o), [*truth.site_xpos[site], width], atol=1e-6)
            in_documented_order = [truth.site_xpos[site], velocity[3:], [width]]  # docs/ENVIRONMENTS.md
            for k, spec in enumerate(sim.task.objects):
                joint = model.joint(f"{spec.name}/joint")
                qpos, qvel = truth.joint(joint.id).qpos, truth.joint(joint.id).qvel
                body_velocity = np.zeros(6)
                mujoco.mj_objectVelocity(model, truth, mujoco.mjtObj.mjOBJ_BODY, joint.bodyid[0], body_velocity, 0)
                block = o[layout.block_entries(k)]
                np.testing.assert_allclose(o[layout.block_position(k)], qpos[:3], atol=1e-6)
                np.testing.assert_allclose(block[layout.BLOCK_POSITION], truth.xpos[joint.bodyid[0]], atol=1e-6)
                np.testing.assert_allclose(block[layout.BLOCK_EULER], quat_to_euler(qpos[3:7]), atol=1e-6)
                np.testing.assert_allclose(block[layout.BLOCK_LINEAR_VELOCITY], qvel[:3], atol=1e-5)
                np.testing.assert_allclose(block[layout.BLOCK_ANGULAR_VELOCITY], body_velocity[:3], atol=1e-5)
                in_documented_order += [qpos[:3], quat_to_euler(qpos[3:7]), qvel[:3], body_velocity[:3]]
                moving |= np.abs(qvel[:3]).max() > 0.05
            np.testing.assert_allclose(o, np.concatenate(in_documented_order), atol=1e-5)
            assert np.abs(velocity[3:]).max() > 0.01  # the fields hold values that tell them apart
    assert moving
    sim.close()


def _placed(task_name, starts, goals):
    sim = TaskSimulation(make_task(task_name), num_worlds=1, seed=0)
    sim.reset_world(0, np.array(starts, dtype=float), np.array(goals, dtype=float))
    obs = sim.observe()
    reward = sim.task.compute_reward(obs.achieved_goal, obs.desired_goal)
    sim.close()
    return bool(obs.is_success[0]), float(reward[0])


def test_cube_on_goal_is_success():
    assert _placed("push", [[0.1, 0.1, 0.02]], [[0.1, 0.1, 0.02]]) == (True, 0.0)
    assert _placed("push", [[0.1, 0.1, 0.02]], [[0.1, 0.151, 0.02]]) == (False, -1.0)
    assert _placed("pick_and_place", [[0.0, 0.0, 0.02]], [[0.0, 0.0, 0.06]]) == (True, 0.0)


def test_stack_needs_each_cube_within_4cm():
    goals = [[0.0, 0.0, 0.02], [0.0, 0.0, 0.06]]
    assert _placed("stack", [[0.0, 0.0, 0.02], [0.1, 0.1, 0.02]], goals)[0] is False
    # top cube 3.9 cm off its target: success; 4.1 cm off: failure (panda-gym's 6-D rule would accept both)
    assert _placed("stack", [[0.0, 0.0, 0.02], [0.039, 0.0, 0.06]], goals) == (True, 0.0)
    assert _placed("stack", [[0.0, 0.0, 0.02], [0.041, 0.0, 0.06]], goals) == (False, -1.0)
    task = make_task("stack")
    achieved = torch.tensor([[0.0, 0.0, 0.02, 0.041, 0.0, 0.06]])
    assert task.compute_reward(achieved, torch.tensor([goals]).reshape(1, 6)).item() == -1.0


def test_fixed_length_episodes_and_success_flag_every_step():
    env = make_env("push", 2, seed=0)
    td = env.rollout(50, break_when_any_done=False)
    done = td["next", "done"].squeeze(-1)
    assert not done[:, :-1].any() and done[:, -1].all()
    assert not td["next", "terminated"].any()
    assert td["next", "is_success"].shape == (2, 50, 1)
    env.close()


@pytest.mark.parametrize("task", ["push", "stack"])
def test_the_episode_clock_is_the_observations_last_entry(task):
    """With ``clock=True`` the observation gains t / T at its end and is otherwise the same."""
    plain, timed = make_env(task, 3, seed=4), make_env(task, 3, seed=4, clock=True)
    steps = plain.task.max_episode_steps
    assert timed.observation_spec["observation"].shape[-1] == plain.observation_spec["observation"].shape[-1] + 1
    check_env_specs(timed)
    actions = torch.rand(3, steps, 4, generator=torch.Generator().manual_seed(0)) * 2 - 1
    rollouts = []
    for env in (plain, timed):
        env.set_seed(4)
        td = env.reset()
        observations = [td["observation"]]
        for t in range(steps):
            td["action"] = actions[:, t]
            td = env.step(td)["next"]
            observations.append(td["observation"])
        rollouts.append(torch.stack(observations, 1))
        env.close()
    plain_obs, timed_obs = rollouts
    assert torch.equal(timed_obs[..., :-1], plain_obs)
    expected = (torch.arange(steps + 1, dtype=torch.float64) / steps).float().expand(3, -1)
    assert torch.equal(timed_obs[..., -1], expected)  # 0 at the reset, 1 after the last step


def test_out_of_range_actions_are_clipped():
    def step_with(value):
        sim = TaskSimulation(make_task("push"), num_worlds=1, seed=0)
        obs = sim.step(np.full((1, 4), value)).obs.observation
        sim.close()
        return obs

    np.testing.assert_array_equal(step_with(1.0), step_with(7.5))


def test_non_finite_action_raises_and_leaves_worlds_unchanged():
    sim = TaskSimulation(make_task("push"), num_worlds=3, seed=0)
    before = sim.worlds.qpos.copy()
    action = np.zeros((3, 4))
    action[1, 2] = np.nan
    with pytest.raises(ValueError, match="world 1, dimension 2"):
        sim.step(action)
    np.testing.assert_array_equal(sim.worlds.qpos, before)
    assert (sim.elapsed_steps == 0).all()
    sim.close()


def test_huge_finite_actions_are_clipped_not_refused():
    # Their sum overflows to inf, which only sends the finiteness check down its slow path.
    sim = TaskSimulation(make_task("push"), num_worlds=2, seed=0)
    result = sim.step(np.array([[1e308, 1e308, -1e308, 0.0], [0.0, 0.0, 0.0, 0.0]]))
    assert np.isfinite(result.obs.observation).all() and not result.unstable.any()
    sim.close()


def test_consecutive_addresses_become_slices():
    assert as_index([9, 10, 11, 16, 17, 18][:3]) == slice(9, 12)
    np.testing.assert_array_equal(as_index(np.array([[9, 10], [16, 17]])), [9, 10, 16, 17])
    assert len(as_index(np.zeros((0, 7), dtype=int))) == 0
    qpos = np.arange(20.0).reshape(2, 10)
    for addresses in ([2, 3, 4], [1, 5, 6]):  # a slice and a gather read the same numbers
        np.testing.assert_array_equal(qpos[:, as_index(addresses)], qpos[:, addresses])


def test_unstable_world_is_reset_and_flagged():
    sim = TaskSimulation(make_task("push"), num_worlds=2, seed=0)
    sim.step(np.zeros((2, 4)))
    sim.worlds.datas[1].qvel[:] = 1e12  # a physics blow-up in world 1 only
    result = sim.step(np.zeros((2, 4)))
    assert result.unstable.tolist() == [False, True]
    assert result.truncated.tolist() == [False, True]
    assert np.isfinite(result.obs.observation).all()
    assert sim.elapsed_steps.tolist() == [2, 0]
    sim.close()


def test_the_control_step_is_40_ms_whatever_the_timestep():
    sim = TaskSimulation(make_task("push"))
    assert sim.worlds.n_substeps * sim.model.opt.timestep == pytest.approx(CONTROL_PERIOD)
    assert sim.worlds.n_substeps == 20  # the MJCF's 2 ms
    assert control_substeps(0.004) == 10
    assert control_substeps(CONTROL_PERIOD / 12) == 12
    with pytest.raises(ValueError, match=r"timestep 0.003 s does not divide the 0.04 s control period"):
        control_substeps(0.003)
    with pytest.raises(ValueError, match="does not divide"):
        control_substeps(0.05)


def test_unknown_task_lists_known_ones():
    with pytest.raises(ValueError, match="known tasks: pick_and_place, push, reach, stack"):
        make_env("pushh")


def test_end_effector_follows_commands_with_orientation_locked():
    sim = TaskSimulation(make_task("push"), num_worlds=1, seed=0)
    start = sim.observe().observation[0, :3].copy()
    for _ in range(3):
        obs = sim.step(np.array([[0.0, 1.0, 0.0, 0.0]])).obs
    moved = obs.observation[0, :3] - start
    assert moved[1] > 0.06 and abs(moved[0]) < 0.01 and abs(moved[2]) < 0.01
    rotation = sim.worlds.site_mat[0]
    np.testing.assert_allclose(rotation, np.diag([1.0, -1.0, -1.0]), atol=0.02)
    sim.close()


def test_collector_resets_worlds_at_episode_end():
    env = make_env("pick_and_place", 4, seed=0)
    collector = Collector(env, policy=None, frames_per_batch=4 * 50, total_frames=4 * 100)
    firsts = []
    for batch in collector:
        assert batch.shape == (4, 50)
        assert batch["next", "truncated"][:, -1].all()
        firsts.append(batch["achieved_goal"][:, 0])
    collector.shutdown()
    assert not torch.allclose(firsts[0], firsts[1])  # a new episode, new cube starts


@pytest.mark.parametrize("task", TASKS)
def test_gymnasium_registration(task):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(GYM_IDS[task])
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=3)
    assert set(obs) == {"observation", "achieved_goal", "desired_goal"}
    obs2, reward, _terminated, _truncated, info = env.step(env.action_space.sample())
    assert reward == env.unwrapped.compute_reward(obs2["achieved_goal"], obs2["desired_goal"], info)
    env.close()


def test_render_and_video_recorder(tmp_path):
    from torchrl.envs import TransformedEnv
    from torchrl.record import VideoRecorder
    from torchrl.record.loggers import CSVLogger

    env = make_env("stack", 1, seed=0, from_pixels=True, pixels_shape=(48, 64))
    frame = env.render(width=64, height=48)
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8 and frame.std() > 10
    wrist = env.render(camera="panda/wrist_camera", width=64, height=48)
    assert wrist.std() > 5
    logger = CSVLogger("video", log_dir=str(tmp_path), video_format="pt")
    recorded = TransformedEnv(env, VideoRecorder(logger, tag="rollout", in_keys=["pixels"]))
    recorded.rollout(5)
    recorded.transform.dump()
    assert list(tmp_path.rglob("*.pt"))
    recorded.close()
