"""Run a policy on the Franka, or on a digital twin of it, through the Collector used in training.

Every step (observations, actions, the targets actually sent, tag detections,
camera frames at a low rate) is recorded to TensorDicts under the run's
output folder, and success is reported per episode. The same script records
a teleoperated demonstration in the project's demo format (mode=teleop), or
calibrates the wrist camera (mode=calibrate). Examples (docs/HARDWARE.md):

    python scripts/collect_hardware.py hardware=real hardware.calibration_file=cal.json policy.path=policy.pt
    python scripts/collect_hardware.py hardware=franky_sim policy.path=policy.pt episodes=2
    python scripts/collect_hardware.py hardware=real mode=teleop task=pick_and_place
    python scripts/collect_hardware.py hardware=real mode=calibrate
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco loads: the twins render offscreen

import json
from contextlib import ExitStack
from pathlib import Path

import hydra
import numpy as np
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf

from torchrl_demoaug.errors import one_line_errors
from torchrl_demoaug.hardware.calibration_procedure import calibrate_hand_eye, viewpoints_above
from torchrl_demoaug.hardware.env import FrankaHardwareEnv, HardwareEnvConfig
from torchrl_demoaug.hardware.goals import FixedGoals, GoalTag
from torchrl_demoaug.hardware.interrupt import OperatorInterrupt
from torchrl_demoaug.hardware.policy_loading import load_policy
from torchrl_demoaug.hardware.recording import EpisodeRecorder
from torchrl_demoaug.hardware.rig import (
    Rig,
    episode_clock,
    gripper_action_scale,
    make_hardware_env,
    open_franky_sim_twin,
    open_mujoco_twin,
    open_real_rig,
    run_policy_episodes,
    survey_pose,
)
from torchrl_demoaug.hardware.safety import SafetyLimits
from torchrl_demoaug.hardware.tag_scene import tag_lying_on_table
from torchrl_demoaug.perception.cube_tags import TagLayout
from torchrl_demoaug.perception.transforms import invert_transform, rotation_angle
from torchrl_demoaug.tasks import Task, make_task


def _layout(cfg: DictConfig, task: Task) -> TagLayout:
    goal_tag = cfg.goal.tag_id if cfg.goal.fixed is None else None
    return TagLayout.default(
        len(task.objects), goal_tag_id=goal_tag, tag_size=cfg.tags.tag_size, goal_tag_size=cfg.goal.tag_size
    )


def _calibration_tag_pose(cfg: DictConfig) -> np.ndarray:
    where = cfg.calibration.tag_on_table
    return tag_lying_on_table(where.x, where.y, where.yaw)


def open_rig(cfg: DictConfig, task: Task, stack: ExitStack) -> Rig:
    """The robot and camera that ``cfg.hardware`` names, closed when ``stack`` unwinds."""
    hardware = cfg.hardware
    survey = survey_pose(task, cfg.env.start_ee_position, cfg.env.survey_lift)
    if hardware.kind == "real":
        return open_real_rig(
            stack,
            hardware.robot_ip,
            relative_dynamics_factor=hardware.relative_dynamics_factor,
            realtime=hardware.realtime,
            grasp_force=hardware.grasp_force,
            camera_width=hardware.camera.width,
            camera_height=hardware.camera.height,
            camera_fps=hardware.camera.fps,
            camera_serial=hardware.camera.serial,
            calibration_file=hardware.calibration_file,
        )
    if hardware.kind == "franky_sim":
        calibration_tag = (cfg.calibration.tag_id, cfg.calibration.tag_size, _calibration_tag_pose(cfg))
        return open_franky_sim_twin(
            stack,
            task,
            survey,
            base_in_world=tuple(cfg.env.base_in_world),
            goal_tag_id=_layout(cfg, task).goal_tag_id,
            seed=hardware.seed,
            hostname=hardware.hostname,
            relative_dynamics_factor=hardware.relative_dynamics_factor,
            calibration_tag=calibration_tag if cfg.mode == "calibrate" else None,
        )
    if hardware.kind == "mujoco":
        return open_mujoco_twin(stack, task, survey, goal_tag_id=_layout(cfg, task).goal_tag_id, seed=hardware.seed)
    raise ValueError(f"unknown hardware kind {hardware.kind!r}: real, franky_sim or mujoco")


def make_env(
    cfg: DictConfig, task: Task, rig: Rig, interrupt: OperatorInterrupt, max_steps: int | None
) -> FrankaHardwareEnv:
    layout = _layout(cfg, task)
    if cfg.goal.fixed is not None:
        goals = FixedGoals(task, OmegaConf.to_container(cfg.goal.fixed))
    else:
        goals = GoalTag(task, cfg.goal.tag_id, layout.half_size, lift=cfg.goal.lift)
    config = HardwareEnvConfig(
        control_period=cfg.env.control_period,
        gripper_action_scale=gripper_action_scale(cfg.policy.path, cfg.env.gripper_action_scale),
        clock=episode_clock(cfg.policy.path, cfg.env.clock),
        max_episode_steps=max_steps,
        base_in_world=tuple(cfg.env.base_in_world),
        start_ee_position=None if cfg.env.start_ee_position is None else tuple(cfg.env.start_ee_position),
        survey_lift=cfg.env.survey_lift,
        reset_attempts=cfg.env.reset_attempts,
        max_episodes=cfg.episodes if cfg.mode == "evaluate" else 1,
        pose_smoothing=cfg.env.pose_smoothing,
        velocity_smoothing=cfg.env.velocity_smoothing,
        hidden_block_follow_radius=cfg.env.hidden_block_follow_radius,
        capped_steps=cfg.env.capped_steps,
        safety=SafetyLimits(**OmegaConf.to_container(cfg.safety)),
    )
    recorder = EpisodeRecorder(Path(cfg.output_dir) / "episodes", len(task.objects), cfg.recording.image_every)
    return make_hardware_env(task, rig, goals, layout, config, recorder, interrupt)


def make_policy(cfg: DictConfig):
    if cfg.policy.path is not None:
        return load_policy(cfg.policy.path, in_keys=list(cfg.policy.in_keys))
    if cfg.policy.factory is not None:
        return instantiate(cfg.policy.factory)
    raise ValueError("give policy.path (a training run directory or a saved policy module) or policy.factory (a Hydra _target_)")


def evaluate(env: FrankaHardwareEnv, policy) -> dict:
    report = run_policy_episodes(env, policy)
    for s in report["episodes"]:
        truth = "" if s["true_success"] is None else f"; by the physics: {'success' if s['true_success'] else 'failure'}"
        print(f"episode {s['index']}: {'success' if s['success'] else 'failure'} after {s['steps']} steps "
              f"({s['stop_reason']}{truth})")
    print(f"success rate {report['success_rate']:.2f} over {len(report['episodes'])} episode(s); "
          f"stopped: {report['stopped_because']}")
    if "true_success_rate" in report:  # a twin: what its physics says, beside what the camera saw
        print(f"success rate by the twin's physics {report['true_success_rate']:.2f}")
    return report


def teleoperate(cfg: DictConfig, env: FrankaHardwareEnv) -> dict:
    from torchrl_demoaug.hardware.teleop import KeyboardTeleop, record_demonstration

    path = Path(cfg.output_dir) / cfg.teleop.demo_file
    with KeyboardTeleop.from_terminal(cfg.teleop.speed) as teleop:
        demonstration = record_demonstration(env, teleop, path)
    print(f"demonstration of {demonstration.n_frames} waypoints written to {path}")
    return {"demonstration": str(path), "waypoints": demonstration.n_frames, "segments": demonstration.segments}


def calibrate(cfg: DictConfig, rig: Rig, interrupt: OperatorInterrupt) -> dict:
    world_from_tag = _calibration_tag_pose(cfg)
    calibration, _ = calibrate_hand_eye(
        rig.driver,
        rig.camera,
        rig.operator,
        world_from_tag,
        cfg.calibration.tag_id,
        cfg.calibration.tag_size,
        viewpoints_above(world_from_tag),
        base_in_world=tuple(cfg.env.base_in_world),
        safety=SafetyLimits(**OmegaConf.to_container(cfg.safety)),
        interrupt=interrupt,
        control_period=cfg.env.control_period,
    )
    path = calibration.save(Path(cfg.output_dir) / cfg.calibration.file)
    report = {"calibration": str(path), **calibration.source}
    if rig.true_calibration is not None:  # a twin: how far from the truth?
        error = invert_transform(rig.true_calibration.ee_from_camera) @ calibration.ee_from_camera
        report["error_vs_truth_mm"] = float(1000 * np.linalg.norm(error[:3, 3]))
        report["error_vs_truth_deg"] = float(np.degrees(rotation_angle(error[:3, :3])))
    print(json.dumps(report, indent=2))
    return report


@hydra.main(config_path="../conf", config_name="collect_hardware", version_base="1.3")
@one_line_errors
def main(cfg: DictConfig) -> None:
    task = make_task(cfg.task)
    interrupt = OperatorInterrupt()
    with ExitStack() as stack:
        rig = open_rig(cfg, task, stack)
        with interrupt.installed():
            if cfg.mode == "calibrate":
                report = calibrate(cfg, rig, interrupt)
            elif cfg.mode in ("evaluate", "teleop"):
                max_steps = cfg.teleop.max_steps if cfg.mode == "teleop" else cfg.max_episode_steps
                env = make_env(cfg, task, rig, interrupt, max_steps)
                stack.callback(env.close)
                report = (
                    evaluate(env, make_policy(cfg)) if cfg.mode == "evaluate" else teleoperate(cfg, env)
                )
            else:
                raise ValueError(f"unknown mode {cfg.mode!r}: evaluate, teleop or calibrate")
    (Path(cfg.output_dir) / "report.json").write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
