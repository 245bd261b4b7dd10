"""The digital twin with the real franky client: FrankaHardwareEnv over franky-sim and the simulated camera.

Each server is started by the tests on a free loopback address and stopped
with SIGTERM; without franky-sim or franky-control installed they skip.
"""

import os
import signal

import numpy as np
import pytest
import torch
from torchrl.collectors import Collector
from torchrl.envs.utils import ExplorationType, check_env_specs

pytest.importorskip("franky", reason="franky-control is not installed (pip install franky-control)")
from torchrl_demoaug.hardware.franky_sim_server import FrankySimServer, franky_sim_available

if not franky_sim_available():
    pytest.skip("franky-sim is not installed (pip install franky-sim)", allow_module_level=True)

from torchrl_demoaug.envs import PandaEnv
from torchrl_demoaug.hardware import (
    EpisodeRecorder,
    FrankaHardwareEnv,
    GoalTag,
    HardwareEnvConfig,
    OperatorInterrupt,
    SafetyLimits,
    load_episode,
    load_policy,
)
from torchrl_demoaug.hardware.calibration_procedure import calibrate_hand_eye, viewpoints_above
from torchrl_demoaug.hardware.env import sim_start_ee_position
from torchrl_demoaug.hardware.franky_driver import FrankyDriver
from torchrl_demoaug.hardware.tag_scene import tag_lying_on_table
from torchrl_demoaug.hardware.twins import FrankySimTwin
from torchrl_demoaug.perception.transforms import invert_transform, rotation_angle
from torchrl_demoaug.tasks import make_task

TASK = make_task("push")
START = sim_start_ee_position(TASK)
GOAL_TAG, CALIBRATION_TAG = 24, 30
CALIBRATION_TAG_POSE = tag_lying_on_table(0.12, -0.1)
PERIOD = 0.04
TASK_OBS_DIM = 7 + 12 * len(TASK.objects)


@pytest.fixture(scope="module")
def rig():
    """One franky-sim server and one connection for the module; each test places its own blocks."""
    with FrankySimServer() as server:
        driver = FrankyDriver(server.hostname, relative_dynamics_factor=0.5)
        # No survey pose (it costs a long reset motion per test): blocks are placed where the start pose sees them.
        twin = FrankySimTwin(
            TASK,
            driver,
            START,
            goal_tag_id=GOAL_TAG,
            seed=0,
            calibration_tag=(CALIBRATION_TAG, 0.032, CALIBRATION_TAG_POSE),
        )
        yield server, driver, twin
        twin.close()
        driver.close()


def make_env(rig, tmp_path=None, interrupt=None, **config) -> FrankaHardwareEnv:
    _, driver, twin = rig
    config.setdefault("survey_lift", None)
    recorder = EpisodeRecorder(tmp_path / "episodes", len(TASK.objects), image_every=5) if tmp_path else None
    return FrankaHardwareEnv(
        TASK,
        driver,
        twin.camera,
        twin.calibration,
        GoalTag(TASK, GOAL_TAG, twin.layout.half_size),
        twin.operator,
        layout=twin.layout,
        config=HardwareEnvConfig(**config),
        recorder=recorder,
        interrupt=interrupt,
    )


def run_steps(env, td, actions):
    """Step ``env`` with each action in turn; the tensordicts after each step."""
    outputs = []
    for action in actions:
        td["action"] = torch.as_tensor(action, dtype=torch.float32).reshape(1, 4)
        td = env.step(td)["next"]
        outputs.append(td)
        if td["done"].item():
            break
    return outputs


class LinearGoalPolicy(torch.nn.Module):
    def __init__(self, obs_dim: int, goal_dim: int):
        super().__init__()
        self.layer = torch.nn.Linear(obs_dim + goal_dim, 4)

    def forward(self, observation, desired_goal):
        return torch.tanh(self.layer(torch.cat([observation, desired_goal], dim=-1)))


def test_specs_equal_the_sim_tasks_and_pass_check_env_specs(rig):
    env = make_env(rig)
    sim_env = PandaEnv(TASK, num_worlds=1)
    try:
        assert env.observation_spec == sim_env.observation_spec and env.action_spec == sim_env.action_spec
        assert env.reward_spec == sim_env.reward_spec and env.done_spec == sim_env.done_spec
        check_env_specs(env)
    finally:
        sim_env.close()
        env.close()


def test_observation_holds_the_measured_arm_and_the_placed_blocks(rig):
    _, driver, twin = rig
    env = make_env(rig)
    td = env.reset()
    observation = td["observation"][0].numpy()
    state = driver.read_state()
    assert np.allclose(observation[:3], state.ee_position + env.base_in_world, atol=1e-4)
    assert np.linalg.norm(observation[:3] - START) < 0.003  # the reset reached the sim's start pose
    assert observation[6] > 0.075  # gripper open
    block = twin.world_from_blocks[0]
    assert np.linalg.norm(observation[7:10] - block[:3, 3]) < 0.003
    yaw_error = (observation[12] - np.arctan2(block[1, 0], block[0, 0]) + np.pi) % (2 * np.pi) - np.pi
    assert abs(np.degrees(yaw_error)) < 1.0
    assert np.linalg.norm(td["desired_goal"][0].numpy() - twin.goals[0]) < 0.003
    env.close()


@pytest.mark.parametrize("direction", [(1, 0, 0), (0, 1, 0), (0, 0, 1)])
def test_commanded_displacements_show_up_in_the_measured_pose(rig, direction):
    """World +x, +y, +z actions move the measured end effector along world +x, +y, +z (base-frame targets,
    not franky's end-effector-frame relative motions, which would mirror y and z)."""
    env = make_env(rig, max_episode_steps=200)
    td = env.reset()
    before = td["observation"][0, :3].numpy()
    # How fast the arm gets going depends on how fast franky-sim's 1 kHz loop runs on a loaded machine (8 to
    # 42 mm in 25 steps): step until it has gone 1 cm, whose direction does not depend on that.
    for _ in range(200):
        td = run_steps(env, td, [[*direction, 0.0]])[-1]
        moved = td["observation"][0, :3].numpy() - before
        if np.linalg.norm(moved) > 0.01:
            break
    along = float(moved @ np.array(direction, float))
    assert along > 0.008, moved
    assert np.linalg.norm(moved - along * np.array(direction, float)) < 0.2 * along
    env.close()


def test_targets_are_speed_capped_and_clipped_to_the_workspace_box(rig, tmp_path):
    # A box top 1 cm above the start: the first targets are only speed-capped, then clipped to the top once
    # the arm is within one capped step of it, however fast franky-sim's 1 kHz loop runs on a loaded machine.
    box_top = START[2] + 0.01
    safety = SafetyLimits(workspace_max=(0.25, 0.3, box_top), max_ee_speed=0.2)
    # One period a step: every target sent is one capped period's (a stretched step sends several).
    env = make_env(rig, tmp_path, safety=safety, max_episode_steps=100, capped_steps="shortened")
    td = env.reset()
    outputs = run_steps(env, td, [[0.0, 0.0, 1.0, 0.0]] * 100)  # straight up, far past the box
    steps, _, summary = load_episode(tmp_path / "episodes" / "episode_0000")
    targets = steps["telemetry", "ee_target"].numpy()
    sent_before = steps["telemetry", "ee_at_command"].numpy()
    assert (targets[:, 2] <= box_top + 1e-6).all()  # every target clipped to the box ...
    assert np.isclose(targets[-1, 2], box_top)  # ... the last ones onto its top ...
    assert steps["telemetry", "target_limited"].all(), summary["stop_reason"]
    inside = sent_before[:, 2] <= box_top
    steps_sent = np.linalg.norm(targets - sent_before, axis=1)
    assert (steps_sent[inside] <= 0.2 * PERIOD + 1e-6).all()  # ... and speed-capped (back into the box is not)
    # The arm follows them up. How far it overshoots the top while braking depends on franky-sim's speed
    # (in CI 12 mm past a top 3 cm up; on an idle machine it never got there in 25 steps): the MuJoCo
    # twin test checks the overshoot, in simulated time.
    assert outputs[-1]["observation"][0, 2].item() > START[2] + 0.003
    assert summary["stop_reason"] == "time limit" and summary["steps"] == 100
    env.close()


def test_a_lost_block_stops_the_episode_and_the_arm_holds(rig, tmp_path):
    _, driver, twin = rig
    # One period a step (1 cm): the lost block's place stays in the camera's view while its frames are
    # counted. Stretched 1.5 cm steps carry the camera past it first, and a block that is neither in
    # view nor near the hand is not counted as unseen.
    env = make_env(rig, tmp_path, capped_steps="shortened")
    td = env.reset()
    run_steps(env, td, [[0.0, 0.0, 0.0, 0.0]] * 3)
    twin.world_from_blocks[0] = twin.world_from_blocks[0].copy()
    twin.world_from_blocks[0][:3, 3] = (0.0, 0.0, -1.0)  # gone from the table, under the camera's eyes
    outputs = run_steps(env, td, [[0.3, 0.0, 0.0, 0.0]] * 30)
    limit = env.safety.max_frames_unseen
    assert len(outputs) == limit + 1 and outputs[-1]["done"].item()
    assert env.last_stop_reason == f"block 0 not seen for {limit + 1} frames"
    assert not driver.robot.is_in_control  # holding still
    held = driver.read_state().ee_position
    run_steps(env, outputs[-1], [[1.0, 1.0, 1.0, 1.0]])  # stepping a finished episode moves nothing
    assert np.allclose(driver.read_state().ee_position, held, atol=1e-4)
    _, _, summary = load_episode(tmp_path / "episodes" / "episode_0000")
    assert summary["stop_reason"] == env.last_stop_reason and not summary["success"]
    env.close()


def test_ctrl_c_ends_the_episode_with_the_arm_holding(rig):
    _, driver, _ = rig
    interrupt = OperatorInterrupt()
    env = make_env(rig, interrupt=interrupt)
    td = env.reset()
    with interrupt.installed():
        run_steps(env, td, [[0.5, 0.0, 0.0, 0.0]] * 3)
        os.kill(os.getpid(), signal.SIGINT)  # the operator's first Ctrl-C: a request, not an exception
        outputs = run_steps(env, td, [[0.5, 0.0, 0.0, 0.0]] * 10)
        with pytest.raises(KeyboardInterrupt):  # the second aborts
            os.kill(os.getpid(), signal.SIGINT)
    assert len(outputs) == 1 and outputs[0]["done"].item()
    assert env.last_stop_reason == "operator stop (Ctrl-C)"
    assert not driver.robot.is_in_control
    env.reset()
    assert env.parked  # no new episode starts after a Ctrl-C
    env.close()


def test_a_policy_from_a_checkpoint_runs_an_episode_through_the_collector(rig, tmp_path):
    torch.manual_seed(0)
    module = LinearGoalPolicy(TASK_OBS_DIM, TASK.goal_dim)
    path = tmp_path / "policy.pt2"
    torch.export.save(torch.export.export(module, (torch.zeros(1, TASK_OBS_DIM), torch.zeros(1, TASK.goal_dim))), path)
    policy = load_policy(path)
    steps = 20
    env = make_env(rig, tmp_path, max_episode_steps=steps, max_episodes=1)
    collector = Collector(
        env,
        policy,
        frames_per_batch=steps,
        total_frames=steps,
        exploration_type=ExplorationType.DETERMINISTIC,
        auto_register_policy_transforms=False,
    )
    batches = list(collector)
    collector.shutdown()
    (batch,) = batches
    assert batch.batch_size == torch.Size([1, steps]) and batch["next", "done"][0, -1].item()
    assert env.parked and env.episodes_done == 1  # the Collector's reset after the episode moved nothing
    expected = module(batch["observation"][0], batch["desired_goal"][0])
    assert torch.allclose(batch["action"][0], expected, atol=1e-5)
    recorded, images, summary = load_episode(tmp_path / "episodes" / "episode_0000")
    assert recorded.batch_size == torch.Size([steps]) and summary["steps"] == steps
    assert torch.equal(recorded["action"], batch["action"][0])
    assert images["pixels"].shape[1:] == (480, 640, 3) and images["step"].tolist() == [-1, 0, 5, 10, 15]
    # The arm went where the policy sent it: each step's measured displacement follows its (capped) target.
    targets = recorded["telemetry", "ee_target"].numpy()
    before = recorded["telemetry", "ee_at_command"].numpy()
    after = recorded["next", "observation"][:, :3].numpy()
    commanded, measured = (targets - before)[5:].sum(0), (after - before)[5:].sum(0)
    assert commanded @ measured / (np.linalg.norm(commanded) * np.linalg.norm(measured)) > 0.9
    env.close()


def test_hand_eye_calibration_recovers_the_twins_camera(rig):
    _, driver, twin = rig
    calibration, result = calibrate_hand_eye(
        driver,
        twin.camera,
        twin.operator,
        CALIBRATION_TAG_POSE,
        CALIBRATION_TAG,
        0.032,
        viewpoints_above(CALIBRATION_TAG_POSE),
    )
    error = invert_transform(twin.calibration.ee_from_camera) @ calibration.ee_from_camera
    assert np.linalg.norm(error[:3, 3]) < 0.001 and np.degrees(rotation_angle(error[:3, :3])) < 0.2
    assert result.reprojection_rms_px < 0.5 and calibration.source["views"] >= 6


def test_a_robot_error_ends_the_episode_cleanly(tmp_path):
    """The robot goes away mid-episode (here: its server dies): the step ends the episode, nothing raises."""
    with FrankySimServer() as server:
        driver = FrankyDriver(server.hostname, relative_dynamics_factor=0.5)
        twin = FrankySimTwin(TASK, driver, START, goal_tag_id=GOAL_TAG, seed=1)
        env = make_env((server, driver, twin), tmp_path)
        td = env.reset()
        assert not env.parked, env.park_reason
        outputs = run_steps(env, td, [[0.5, 0.0, 0.0, 0.0]] * 3)
        assert len(outputs) == 3 and not outputs[-1]["done"].item(), env.last_stop_reason
        server.stop()
        outputs = run_steps(env, outputs[-1], [[0.5, 0.0, 0.0, 0.0]] * 10)
        assert len(outputs) == 1 and outputs[0]["done"].item() and outputs[0]["truncated"].item()
        assert env.last_stop_reason.startswith("robot error:")
        env.reset()  # the operator agrees to recover, but the robot is gone: the env parks
        assert env.parked and "could not be recovered" in env.park_reason
        assert twin.operator.errors  # the operator was asked first
        _, _, summary = load_episode(tmp_path / "episodes" / "episode_0000")
        assert summary["stop_reason"] == env.last_stop_reason and summary["steps"] == 4
        twin.close()
