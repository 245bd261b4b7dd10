"""FrankaHardwareEnv over the MuJoCo twin (the sim is the robot, perception closes the loop): no franky needed."""

import numpy as np
import pytest
import torch
from torchrl.envs.utils import check_env_specs

from torchrl_demoaug.envs import PandaEnv
from torchrl_demoaug.hardware import FrankaHardwareEnv, GoalTag, HardwareEnvConfig, SafetyLimits
from torchrl_demoaug.hardware.env import sim_start_ee_position
from torchrl_demoaug.hardware.twins import MujocoTwin
from torchrl_demoaug.tasks import make_task

GOAL_TAG = 24


def make_twin_env(task_name: str, seed: int = 1, recorder=None, **config) -> tuple[FrankaHardwareEnv, MujocoTwin]:
    task = make_task(task_name)
    survey = sim_start_ee_position(task) + [0.0, 0.0, 0.2]
    twin = MujocoTwin(task, survey, goal_tag_id=GOAL_TAG, seed=seed)
    env = FrankaHardwareEnv(
        task,
        twin.driver,
        twin.camera,
        twin.calibration,
        GoalTag(task, GOAL_TAG, twin.layout.half_size),
        twin.operator,
        layout=twin.layout,
        config=HardwareEnvConfig(base_in_world=tuple(twin.base_in_world), **config),
        recorder=recorder,
        ground_truth=twin.block_positions,
    )
    return env, twin


@pytest.mark.parametrize("task_name", ["push", "pick_and_place", "stack"])
def test_specs_are_the_sim_tasks(task_name):
    env, twin = make_twin_env(task_name)
    sim_env = PandaEnv(task_name, num_worlds=1)
    try:
        for name in ("observation_spec", "action_spec", "reward_spec", "done_spec"):
            assert getattr(env, name) == getattr(sim_env, name), name
        if task_name == "stack":  # the two-block layout, end to end
            check_env_specs(env)
    finally:
        sim_env.close()
        env.close()
        twin.close()


def test_the_twin_counts_the_episode_clock_as_the_sim_does():
    env, twin = make_twin_env("push", clock=True)
    sim_env = PandaEnv("push", num_worlds=1, clock=True)
    try:
        assert env.observation_spec == sim_env.observation_spec
        td = env.reset()
        clocks = [float(td["observation"][0, -1])]
        for _ in range(3):
            td["action"] = torch.zeros(1, 4)
            td = env.step(td)["next"]
            clocks.append(float(td["observation"][0, -1]))
        assert clocks == np.float32([0.0, 0.02, 0.04, 0.06]).tolist()  # of push's 50 steps, as the sim's float32
    finally:
        sim_env.close()
        env.close()
        twin.close()


def test_observation_layout_matches_the_sim_ground_truth():
    """Every slot of the perceived observation holds what the sim's own observation holds there."""
    env, twin = make_twin_env("push")
    try:
        td = env.reset()
        truth = twin.sim.observe()
        observed = td["observation"][0].numpy()
        assert np.allclose(observed[:7], truth.observation[0, :7], atol=1e-5)  # EE, its velocity, gripper
        assert np.linalg.norm(observed[7:10] - truth.observation[0, 7:10]) < 0.003  # block position
        assert np.allclose(observed[10:13], truth.observation[0, 10:13], atol=np.radians(1.5))  # Euler angles
        assert np.linalg.norm(td["desired_goal"][0].numpy() - truth.desired_goal[0]) < 0.003  # from the goal tag
        for _ in range(5):
            td["action"] = torch.tensor([[0.0, 0.0, -1.0, 0.0]])
            td = env.step(td)["next"]
        truth = twin.sim.observe()
        assert np.allclose(td["observation"][0, :7].numpy(), truth.observation[0, :7], atol=1e-5)
        assert np.linalg.norm(td["achieved_goal"][0].numpy() - truth.achieved_goal[0]) < 0.003
    finally:
        env.close()
        twin.close()


def test_a_perceiving_policy_pushes_a_block_in_the_twin():
    """Closing the loop through perception: drive at the perceived block, and it really moves in the physics.

    The wrist camera cannot see a block right under the fingers at table height
    (it is 7 cm above and 6 cm ahead of the grasp point), so this episode allows
    the block out of sight while the hand pushes it, and looks again from above.
    """
    safety = SafetyLimits(max_ee_speed=0.5, max_frames_unseen=60)
    env, twin = make_twin_env("push", max_episode_steps=60, safety=safety)
    block_start, goal = np.array([[0.1, 0.0, 0.02]]), np.array([[0.0, 0.1, 0.02]])
    twin.operator.rearrange = lambda: twin.sim.reset_world(0, block_start, goal)
    try:
        td = env.reset()
        seen_block = td["observation"][0, 7:10].numpy()
        for step in range(60):
            ee = td["observation"][0, :3].numpy()
            if step < 25:
                target = seen_block - [0.06, 0.0, 0.0]  # down, behind the block
            elif step < 40:
                target = seen_block + [0.0, 0.0, 0.0]  # push it 6 cm along +x
            else:
                target = seen_block + [0.0, 0.0, 0.2]  # and rise to look at it again
            td["action"] = torch.tensor([[*np.clip(20 * (target - ee), -1, 1), -1.0]], dtype=torch.float32)
            td = env.step(td)["next"]
        truth = twin.sim.object_positions()[0, 0]
        assert truth[0] - block_start[0, 0] > 0.02
        assert env.tracker.frames_unseen[0] == 0  # seen again from above ...
        assert np.linalg.norm(td["achieved_goal"][0].numpy() - truth) < 0.003  # ... where the physics has it
    finally:
        env.close()
        twin.close()


def test_a_twin_episode_is_scored_by_its_physics_as_well_as_by_perception(tmp_path):
    from torchrl_demoaug.hardware.recording import EpisodeRecorder

    recorder = EpisodeRecorder(tmp_path, n_blocks=1)
    env, twin = make_twin_env("push", max_episode_steps=3, recorder=recorder)
    # The block starts in view, 4 cm from its goal (within the 5 cm rule; the goal tag beside it, not under it).
    block, goal = np.array([[0.08, 0.0, 0.02]]), np.array([[0.08, 0.04, 0.02]])
    twin.operator.rearrange = lambda: twin.sim.reset_world(0, block, goal)
    try:
        td = env.reset()
        assert np.allclose(twin.block_positions(), twin.sim.object_positions()[0])
        for _ in range(3):
            td["action"] = torch.zeros(1, 4)
            td = env.step(td)["next"]
        (summary,) = recorder.summaries
        assert summary.true_success is True and summary.success  # both the camera and the physics see it solved
    finally:
        env.close()
        twin.close()


def test_a_block_taken_away_stops_the_episode():
    env, twin = make_twin_env("push", max_episode_steps=30)
    in_view = np.array([[0.08, 0.0, 0.02]])  # the start pose's camera sees it
    twin.operator.rearrange = lambda: twin.sim.reset_world(0, in_view, np.array([[0.0, 0.1, 0.02]]))
    try:
        td = env.reset()
        zero = torch.zeros(1, 4)
        td["action"] = zero
        td = env.step(td)["next"]
        block = twin.sim.obj_qpos_adr[0]
        for step in range(1, 30):
            if step == 2:  # someone lifts the block off the table, right under the camera's eyes
                twin.sim.worlds.datas[0].qpos[block : block + 3] = (1.0, 1.0, 0.02)
            td["action"] = zero
            td = env.step(td)["next"]
            if td["done"].item():
                break
        assert env.last_stop_reason.startswith("block 0 not seen for")
        assert step == 2 + env.safety.max_frames_unseen
        assert td["truncated"].item() and not td["terminated"].item()
    finally:
        env.close()
        twin.close()


def test_nothing_moves_until_the_operator_confirms():
    env, twin = make_twin_env("push")
    try:
        twin.operator.confirm_start = lambda plan: False  # the person says no
        twin.driver.move_ee(twin.driver.read_state().ee_position + [0.0, 0.0, 0.05])  # pending, unsent motion
        before = twin.sim.worlds.qpos.copy()
        td = env.reset()
        assert env.parked and "did not confirm" in env.park_reason
        assert np.array_equal(twin.sim.worlds.qpos, before)
        td["action"] = torch.ones(1, 4)
        assert env.step(td)["next", "done"].item()
        assert np.array_equal(twin.sim.worlds.qpos, before)
    finally:
        env.close()
        twin.close()


def test_an_arm_driven_past_the_box_top_stops_at_it():
    """In simulated time (unlike franky-sim, whose 1 kHz loop slows down on a loaded machine) the arm's
    overshoot is repeatable: driven straight up, it stays within a few millimetres of the box top and
    settles on it, and never moves faster than the speed cap."""
    task = make_task("push")
    box_top = sim_start_ee_position(task)[2] + 0.03
    safety = SafetyLimits(workspace_max=(0.25, 0.3, box_top), max_ee_speed=0.2)
    # No survey pose above the box: the block and the goal are placed where the start pose sees them.
    env, twin = make_twin_env("push", max_episode_steps=60, safety=safety, survey_lift=None)
    twin.operator.rearrange = lambda: twin.sim.reset_world(0, np.array([[0.08, 0.0, 0.02]]), np.array([[0.1, 0.05, 0.02]]))
    try:
        td = env.reset()
        heights, speeds = [], []
        for _ in range(60):
            td["action"] = torch.tensor([[0.0, 0.0, 1.0, 0.0]])
            td = env.step(td)["next"]
            heights.append(td["observation"][0, 2].item())
            speeds.append(np.linalg.norm(td["observation"][0, 3:6].numpy()))
        assert max(heights) <= box_top + 0.003
        assert abs(heights[-1] - box_top) < 0.002 and speeds[-1] < 0.01
        assert max(speeds) < 0.2 * 1.1
    finally:
        env.close()
        twin.close()


@pytest.mark.parametrize(("capped_steps", "reach"), [("shortened", (0.006, 0.011)), ("stretched", (0.025, 0.05))])
def test_a_capped_step_is_shortened_or_stretched_over_the_periods_it_needs(capped_steps, reach):
    """A full action along x asks for 5 cm: shortened, the 0.25 m/s cap lets the target move 1 cm in its one
    period; stretched, the step takes the 5 periods the cap needs and the arm covers about as much as the
    sim's arm does in one step (3-4 cm, docs/ENVIRONMENTS.md), never faster than the cap."""
    env, twin = make_twin_env("push", capped_steps=capped_steps)
    try:
        td = env.reset()
        before = twin.sim.worlds.site_pos[0].copy()
        elapsed = twin.sim.worlds.datas[0].time
        td["action"] = torch.tensor([[1.0, 0.0, 0.0, 0.0]])
        td = env.step(td)["next"]
        moved = twin.sim.worlds.site_pos[0] - before
        periods = round((twin.sim.worlds.datas[0].time - elapsed) / env.config.control_period)
        assert reach[0] < moved[0] < reach[1], moved
        assert periods == (5 if capped_steps == "stretched" else 1)
        assert np.linalg.norm(td["observation"][0, 3:6].numpy()) < 0.25 * 1.1
    finally:
        env.close()
        twin.close()


def test_capped_steps_is_one_of_two_ways():
    with pytest.raises(ValueError, match="capped_steps='slow': one of shortened, stretched"):
        HardwareEnvConfig(capped_steps="slow")
