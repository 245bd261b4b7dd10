"""A rig (robot, wrist camera, calibration, operator), the hardware env on it, and policy episodes on that env.

Built from plain arguments, so that ``scripts/collect_hardware.py`` only maps its
Hydra config onto these calls and any other caller (``scripts/evaluate.py --sim
twin``, hardware/twin_transfer.py) builds the same thing without Hydra:

- ``open_real_rig``, ``open_franky_sim_twin``, ``open_mujoco_twin``: a ``Rig``
  whose parts are closed when the caller's ``ExitStack`` unwinds;
- ``make_hardware_env``: the ``FrankaHardwareEnv`` on a rig;
- ``run_policy_episodes``: the deterministic policy through the Collector used
  in training, until the env parks, and what each episode did;
- ``gripper_action_scale``: the scale a policy acts for (a training run's own).
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf
from torchrl.collectors import Collector
from torchrl.envs.utils import ExplorationType

from torchrl_demoaug.hardware.camera import CameraSource
from torchrl_demoaug.hardware.env import FrankaHardwareEnv, HardwareEnvConfig, sim_start_ee_position
from torchrl_demoaug.hardware.goals import FixedGoals, GoalTag
from torchrl_demoaug.hardware.interrupt import OperatorInterrupt
from torchrl_demoaug.hardware.operator import ConsoleOperator, Operator
from torchrl_demoaug.hardware.recording import EpisodeRecorder
from torchrl_demoaug.hardware.robot_driver import RobotDriver
from torchrl_demoaug.perception.calibration import CameraCalibration
from torchrl_demoaug.perception.cube_tags import TagLayout
from torchrl_demoaug.tasks import Task


@dataclass
class Rig:
    """What stands at the other end of the env: a robot, a wrist camera, its calibration, a person."""

    driver: RobotDriver
    camera: CameraSource
    calibration: CameraCalibration | None  # None: not calibrated yet (mode=calibrate makes one)
    operator: Operator
    true_calibration: CameraCalibration | None = None  # a twin's ground truth, to check a calibration against
    true_block_positions: Callable[[], np.ndarray] | None = None  # a twin's physics, to score episodes by


def survey_pose(task: Task, start_ee_position=None, survey_lift: float | None = 0.2) -> np.ndarray:
    """Where the camera looks at the table from (world frame): ``survey_lift`` above the start pose
    (the sim's start pose unless ``start_ee_position`` is given)."""
    start = sim_start_ee_position(task) if start_ee_position is None else np.asarray(start_ee_position, float)
    return start + np.array([0.0, 0.0, survey_lift or 0.0])


def open_real_rig(
    stack: ExitStack,
    robot_ip: str,
    *,
    relative_dynamics_factor: float,
    realtime: bool,
    grasp_force: float,
    camera_width: int,
    camera_height: int,
    camera_fps: int,
    camera_serial: str | None = None,
    calibration_file: str | Path | None = None,
) -> Rig:
    """The Franka at ``robot_ip`` and its wrist RealSense; uncalibrated without ``calibration_file``."""
    from torchrl_demoaug.hardware.franky_driver import FrankyDriver
    from torchrl_demoaug.hardware.realsense_camera import RealSenseCamera

    driver = FrankyDriver(
        robot_ip, relative_dynamics_factor=relative_dynamics_factor, realtime=realtime, grasp_force=grasp_force
    )
    stack.callback(driver.close)
    camera = RealSenseCamera(camera_width, camera_height, camera_fps, camera_serial)
    stack.callback(camera.close)
    calibration = CameraCalibration.load(calibration_file) if calibration_file else None
    return Rig(driver, camera, calibration, ConsoleOperator())


def open_franky_sim_twin(
    stack: ExitStack,
    task: Task,
    survey_ee: np.ndarray,
    *,
    base_in_world: tuple[float, float, float],
    goal_tag_id: int | None,
    seed: int | None,
    hostname: str | None = None,
    relative_dynamics_factor: float = 0.5,
    calibration_tag: tuple[int, float, np.ndarray] | None = None,
) -> Rig:
    """The real franky client against a franky-sim server started here (on a free loopback address
    unless ``hostname``); ``calibration_tag`` ``(id, size, world_from_tag)`` lies on its table too."""
    from torchrl_demoaug.hardware.franky_driver import FrankyDriver
    from torchrl_demoaug.hardware.franky_sim_server import FrankySimServer
    from torchrl_demoaug.hardware.twins import FrankySimTwin

    server = stack.enter_context(FrankySimServer(hostname))
    driver = FrankyDriver(server.hostname, relative_dynamics_factor=relative_dynamics_factor)
    stack.callback(driver.close)
    twin = FrankySimTwin(
        task,
        driver,
        survey_ee,
        base_in_world=base_in_world,
        goal_tag_id=goal_tag_id,
        seed=seed,
        calibration_tag=calibration_tag,
    )
    stack.callback(twin.close)
    return Rig(driver, twin.camera, twin.calibration, twin.operator, true_calibration=twin.calibration)


def open_mujoco_twin(
    stack: ExitStack, task: Task, survey_ee: np.ndarray, *, goal_tag_id: int | None, seed: int | None
) -> Rig:
    """The project's sim as the robot and the world, scored by its physics (``true_block_positions``)."""
    from torchrl_demoaug.hardware.twins import MujocoTwin

    twin = MujocoTwin(task, survey_ee, goal_tag_id=goal_tag_id, seed=seed)
    stack.callback(twin.close)
    return Rig(
        twin.driver,
        twin.camera,
        twin.calibration,
        twin.operator,
        true_calibration=twin.calibration,
        true_block_positions=twin.block_positions,
    )


def make_hardware_env(
    task: Task,
    rig: Rig,
    goals: FixedGoals | GoalTag,
    layout: TagLayout,
    config: HardwareEnvConfig,
    recorder: EpisodeRecorder | None = None,
    interrupt: OperatorInterrupt | None = None,
) -> FrankaHardwareEnv:
    """The hardware env on ``rig``; a twin's episodes are scored by its physics as well."""
    if rig.calibration is None:
        raise ValueError("no camera calibration: run mode=calibrate and set hardware.calibration_file")
    return FrankaHardwareEnv(
        task, rig.driver, rig.camera, rig.calibration, goals, rig.operator, layout, config, recorder, interrupt,
        ground_truth=rig.true_block_positions,
    )


def _trained_setting(policy_path: str | Path | None, key: str, chosen, default):
    """The run's own ``env.<key>`` when ``policy_path`` is a training run, so the arm acts as it did in
    training; else ``chosen``; else ``default``. A ``chosen`` value other than the run's is refused."""
    trained = None
    if policy_path is not None and Path(policy_path).is_dir():
        trained = OmegaConf.load(Path(policy_path) / "train_config.yaml").env.get(key, default)
    if chosen is not None and trained is not None and chosen != trained:
        raise ValueError(f"env.{key}={chosen} but the policy in {policy_path} was trained with {trained}: "
                         "leave it null to use the run's")
    return chosen if chosen is not None else trained if trained is not None else default


def gripper_action_scale(policy_path: str | Path | None, chosen: float | None) -> float:
    """What a unit gripper action does, x 0.2 m: the run's own scale, else ``chosen``, else 1 (panda-gym's)."""
    return float(_trained_setting(policy_path, "gripper_action_scale", chosen, 1.0))


def episode_clock(policy_path: str | Path | None, chosen: bool | None) -> bool:
    """Whether the observation ends with the episode clock (``env.clock``): the run's own, else ``chosen``,
    else none (a bare policy module trained without it)."""
    return bool(_trained_setting(policy_path, "clock", chosen, False))


def run_policy_episodes(env: FrankaHardwareEnv, policy) -> dict:
    """Deterministic episodes of ``policy`` until the env parks (its ``max_episodes`` done, or a stop).

    Returns ``{"episodes": [summary dicts], "success_rate": by perception, "stopped_because": ...}``,
    with ``"true_success_rate"`` too on a twin (by its physics). Needs the env's recorder: the
    summaries are its.
    """
    if env.recorder is None:
        raise ValueError("the env has no recorder: its episode summaries are what is reported")
    collector = Collector(
        env,
        policy,
        frames_per_batch=env.max_episode_steps,
        total_frames=-1,
        exploration_type=ExplorationType.DETERMINISTIC,
        auto_register_policy_transforms=False,  # the policy needs nothing but the env's own keys
    )
    try:
        for _ in collector:
            # The env parks after the last episode (or on a stop), so the Collector's
            # automatic reset after it moves nothing.
            if env.parked:
                break
    finally:
        collector.shutdown()
    summaries = env.recorder.summaries
    report = {
        "episodes": [s.__dict__ for s in summaries],
        "success_rate": float(np.mean([s.success for s in summaries])) if summaries else float("nan"),
        "stopped_because": env.park_reason,
    }
    scored = [s.true_success for s in summaries if s.true_success is not None]
    if scored:
        report["true_success_rate"] = float(np.mean(scored))
    return report
