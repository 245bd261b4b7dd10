"""``FrankaHardwareEnv``: a task on a real robot (or a twin of one), as a TorchRL env with the sim's specs.

Its specs are copied from the sim task's ``PandaEnv`` with one world, so the
keys, shapes, dtypes and the observation layout are the sim's, and the same
Collector, policy and checkpoint run on either. The observation is assembled
from the robot's state (end-effector position and velocity, gripper width,
mapped from the robot's base frame into the sim's world frame by the fixed
offset ``base_in_world``) and from the tracked blocks (perception package).
``unstable`` is always False: there is no physics to blow up.

An episode:

- reset: nothing moves until the operator confirms the start; then the arm
  rises straight up, travels over the start position, looks at the table
  from the survey height (blocks, goal tag), opens the gripper, comes down to
  the sim's start pose and looks again. A block (or goal tag) not found makes
  the operator rearrange and confirm again.
- step: the action means what it means in sim (EE target = EE + 0.05 m *
  a[:3], gripper width target = width + 0.2 m * gripper_action_scale * a[3]); the target is
  speed-limited and clipped to the workspace box (safety.py), sent, and one
  control period later the state and a camera frame are read. A step the speed
  cap would shorten takes as many control periods as the cap needs instead (the
  default, ``capped_steps="stretched"``), the target moving at the cap from
  wherever the arm is, and the frame is read after the last: the arm moves as far
  per action as in training (about 3 cm where the default cap allows 1 cm), at the
  cap's speed, and an episode takes longer. ``capped_steps="shortened"`` keeps one
  period a step: the arm moves 1 cm where the policy asked for 3.
- the episode ends (``done`` and ``truncated``, the robot holding) at the
  task's episode length, on a robot error, when a block has not been seen for
  more than ``max_frames_unseen`` frames in which it should have been (it was
  in view, or near the hand), or on Ctrl-C.

The env "parks" (a reset moves nothing and the next step is done at once)
after ``max_episodes`` episodes, on Ctrl-C, when the operator declines, and
when the robot cannot be recovered or the blocks cannot be found; ``parked`` and ``park_reason`` tell a
script to stop collecting. This is what lets a Collector, which resets an env
as soon as an episode ends, run on a robot without starting an episode that
nobody asked for.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.envs import EnvBase

from torchrl_demoaug.envs.core import CONTROL_PERIOD, TaskSimulation
from torchrl_demoaug.envs.layout import BLOCK_POSITION, OBJECT_OBS_DIM, pack_observation, with_clock
from torchrl_demoaug.envs.torchrl_env import PandaEnv
from torchrl_demoaug.hardware.camera import CameraSource, Frame
from torchrl_demoaug.hardware.goals import FixedGoals, GoalTag
from torchrl_demoaug.hardware.interrupt import OperatorInterrupt
from torchrl_demoaug.hardware.operator import Operator
from torchrl_demoaug.hardware.recording import EpisodeRecorder, EpisodeSummary, StepTelemetry
from torchrl_demoaug.hardware.robot_driver import RobotDriver, RobotError, RobotState
from torchrl_demoaug.hardware.safety import SafetyLimits
from torchrl_demoaug.perception.block_measurement import BlockMeasurement, measure_blocks, measure_tag
from torchrl_demoaug.perception.block_tracker import BlockTracker
from torchrl_demoaug.perception.calibration import CameraCalibration
from torchrl_demoaug.perception.cube_tags import TagLayout
from torchrl_demoaug.perception.detection import TagDetection, TagDetector
from torchrl_demoaug.perception.transforms import make_transform, translation_only
from torchrl_demoaug.perception.visibility import box_fully_visible
from torchrl_demoaug.robot import GRIPPER_STEP, MAX_GRIPPER_WIDTH, action_targets
from torchrl_demoaug.tasks import Task, make_task

TIME_LIMIT = "time limit"
GRIPPER_OPEN_TOLERANCE = 0.005  # metres short of the open width that still counts as open
SAME_WAYPOINT = 0.002  # metres: reset way-points closer than this are merged
NEAR_HAND = 0.1  # metres: a block this close to the end effector may be moved by it
CAPPED_STEPS = ("shortened", "stretched")


def sim_start_ee_position(task: Task) -> np.ndarray:
    """Where the sim's episodes start the end effector (world frame): the hardware env's default start."""
    sim = TaskSimulation(task, num_worlds=1, seed=0)
    try:
        return sim.worlds.site_pos[0].copy()
    finally:
        sim.close()


@dataclass(frozen=True)
class HardwareEnvConfig:
    control_period: float = CONTROL_PERIOD  # seconds (25 Hz, as the sim)
    gripper_action_scale: float = 1.0  # as the policy was trained with (its env.gripper_action_scale)
    clock: bool = False  # the observation ends with the episode clock, as the policy was trained (its env.clock)
    max_episode_steps: int | None = None  # None: the task's
    base_in_world: tuple[float, float, float] = (-0.6, 0.0, 0.0)  # robot base origin in the sim world frame
    start_ee_position: tuple[float, float, float] | None = None  # world frame; None: the sim's start pose
    survey_lift: float | None = 0.2  # look at the table from this far above the start pose first; None: don't
    reset_frames: int = 3  # frames looked at from each reset pose
    reset_attempts: int = 3  # operator rearrangements before the reset gives up
    move_timeout: float = 20.0  # seconds (robot time) for one reset motion
    max_episodes: int | None = None  # park after this many episodes
    pose_smoothing: float = 1.0  # block tracker (perception.block_tracker)
    velocity_smoothing: float = 0.5
    hidden_block_follow_radius: float = 0.05  # a hidden block the hand touches this close to its centre moves with it (0: stays put)
    safety: SafetyLimits = field(default_factory=SafetyLimits)
    # A step whose target the speed cap would hold back: "stretched" takes as many periods as the cap
    # needs to get there, so the arm moves per action as in training, slower (of the five policies
    # scored on the twin both ways none did worse so, docs/RESULTS.md "On the twin at the robot's speed cap");
    # "shortened" moves as far as one control period at the cap allows.
    capped_steps: str = "stretched"

    def __post_init__(self):
        if self.capped_steps not in CAPPED_STEPS:
            raise ValueError(f"capped_steps={self.capped_steps!r}: one of {', '.join(CAPPED_STEPS)}")


class FrankaHardwareEnv(EnvBase):
    def __init__(
        self,
        task: str | Task,
        robot: RobotDriver,
        camera: CameraSource,
        calibration: CameraCalibration,
        goals: FixedGoals | GoalTag,
        operator: Operator,
        layout: TagLayout | None = None,
        config: HardwareEnvConfig = HardwareEnvConfig(),
        recorder: EpisodeRecorder | None = None,
        interrupt: OperatorInterrupt | None = None,
        device: str | torch.device = "cpu",
        ground_truth: Callable[[], np.ndarray] | None = None,
    ):
        """``ground_truth``: a digital twin's true block positions ``[n_blocks, 3]`` (world frame), to
        score each episode by the physics as well as by what the camera saw."""
        task = make_task(task) if isinstance(task, str) else task
        reference = PandaEnv(task, num_worlds=1, device=device, clock=config.clock)
        try:
            specs = {
                "observation_spec": reference.observation_spec.clone(),
                "action_spec": reference.action_spec.clone(),
                "reward_spec": reference.reward_spec.clone(),
                "done_spec": reference.done_spec.clone(),
            }
            sim_start = reference.sim.worlds.site_pos[0].copy()
        finally:
            reference.close()
        super().__init__(batch_size=torch.Size([1]), device=device)
        for name, spec in specs.items():
            setattr(self, name, spec)
        self.task = task
        self.ground_truth = ground_truth
        self.robot = robot
        self.camera = camera
        self.calibration = calibration
        self.goal_source = goals
        self.operator = operator
        self.layout = layout or TagLayout.default(len(task.objects), goal_tag_id=goals.tag_id)
        if self.layout.n_blocks != len(task.objects):
            raise ValueError(
                f"the tag layout has {self.layout.n_blocks} blocks, task {task.name!r} has {len(task.objects)}"
            )
        self.config = config
        self.safety = config.safety
        self.recorder = recorder
        self.interrupt = interrupt or OperatorInterrupt()
        self.max_episode_steps = config.max_episode_steps or task.max_episode_steps
        self.stretches_steps = config.capped_steps == "stretched"
        self.base_in_world = np.asarray(config.base_in_world, dtype=np.float64)
        self.world_from_base = translation_only(self.base_in_world)
        start = sim_start if config.start_ee_position is None else np.asarray(config.start_ee_position, float)
        self.start_ee_position = start
        for name, position in self._reset_waypoints_fixed().items():
            if not self.safety.contains(position):
                raise ValueError(f"the {name} {np.round(position, 3).tolist()} is outside the workspace box")
        self.detector = TagDetector(calibration.intrinsics, self.layout.tag_size, self.layout.tag_sizes())
        self.tracker = BlockTracker(len(task.objects), config.pose_smoothing, config.velocity_smoothing,
                                    config.hidden_block_follow_radius, self.layout.half_size)
        self.episodes_done = 0
        self.parked = False
        self.park_reason = ""
        self.last_stop_reason: str | None = None
        self._in_episode = False
        self._needs_recovery: str | None = None
        self._state: RobotState | None = None
        self._goals = np.zeros((len(task.objects), 3))
        self._goal_tag_pose: np.ndarray | None = None
        self._steps = 0
        self._last_success = False
        self._episode_starts = np.zeros((len(task.objects), 3))

    # -- frames -----------------------------------------------------------------------
    def _ee_world(self, state: RobotState) -> np.ndarray:
        return state.ee_position + self.base_in_world

    def _to_base(self, world_position: np.ndarray) -> np.ndarray:
        return np.asarray(world_position, dtype=np.float64) - self.base_in_world

    def _reset_waypoints_fixed(self) -> dict[str, np.ndarray]:
        points = {"start pose": self.start_ee_position}
        if self.config.survey_lift is not None:
            points["survey pose"] = self.start_ee_position + np.array([0.0, 0.0, self.config.survey_lift])
        return points

    # -- perception -------------------------------------------------------------------
    def _look(self, state: RobotState) -> tuple[Frame, list[TagDetection], dict[int, BlockMeasurement]]:
        """Read a frame, detect tags, and update the tracked blocks (and the goal tag, when one is seen)."""
        frame = self.camera.read()
        world_from_camera = self.calibration.world_from_camera(self.world_from_base @ state.base_from_ee)
        detections = self.detector.detect(frame.rgb)
        measurements = measure_blocks(detections, world_from_camera, self.layout)
        self.tracker.update(measurements, frame.timestamp, self._expected_in_frame(state, world_from_camera),
                            hand=self._ee_world(state))
        if self.goal_source.tag_id is not None:
            goal_tag = measure_tag(detections, world_from_camera, self.goal_source.tag_id)
            if goal_tag is not None:
                self._goal_tag_pose = goal_tag
        return frame, detections, measurements

    def _expected_in_frame(self, state: RobotState, world_from_camera: np.ndarray) -> np.ndarray:
        """Blocks a frame should show: inside the image where last seen, or near the hand (which may move them).

        A block out of view and out of reach cannot have moved, so not seeing
        it is no reason to stop; one the hand may be pushing or carrying is.
        """
        ee = self._ee_world(state)
        expected = np.ones(self.tracker.n_blocks, dtype=bool)
        for k, block in enumerate(self.tracker.blocks):
            if block is None:
                continue
            pose = make_transform(block.rotation, block.position)
            in_view = box_fully_visible(pose, self.layout.half_size, world_from_camera, self.calibration.intrinsics)
            expected[k] = in_view or np.linalg.norm(block.position - ee) < NEAR_HAND
        return expected

    def _scene_problem(self) -> str | None:
        if not self.tracker.all_seen:
            missing = [k for k, block in enumerate(self.tracker.blocks) if block is None]
            tags = [self.layout.block_face_ids[k].get("+z") for k in missing]
            return f"block(s) {missing} (top tags {tags}) not visible from the start and survey poses"
        if self.goal_source.tag_id is not None and self._goal_tag_pose is None:
            return f"goal tag {self.goal_source.tag_id} not visible from the start and survey poses"
        return None

    # -- motion -----------------------------------------------------------------------
    def _move_to(self, world_position: np.ndarray) -> bool:
        """Move and wait until the arm is there; False if the operator interrupted (the arm then holds)."""
        self.robot.move_ee(self._to_base(self.safety.clip_to_workspace(world_position)))
        for _ in range(max(1, round(self.config.move_timeout / self.config.control_period))):
            if self.interrupt.requested:
                self.robot.hold()
                return False
            self.robot.advance(self.config.control_period)
            if not self.robot.is_moving():
                self._state = self.robot.read_state()
                return True
        self.robot.hold()
        raise RobotError(
            f"the arm did not reach {np.round(world_position, 3).tolist()} in {self.config.move_timeout} s"
        )

    def _open_gripper(self) -> bool:
        self.robot.move_gripper(MAX_GRIPPER_WIDTH)
        for _ in range(max(1, round(self.config.move_timeout / self.config.control_period))):
            if self.interrupt.requested:
                return False
            self.robot.advance(self.config.control_period)
            state = self.robot.read_state()
            if state.gripper_width >= MAX_GRIPPER_WIDTH - GRIPPER_OPEN_TOLERANCE and not self.robot.is_moving():
                self._state = state
                return True
        raise RobotError(f"the gripper did not open in {self.config.move_timeout} s")

    def _reset_path(self, ee: np.ndarray) -> list[tuple[np.ndarray, bool]]:
        """Way-points ``(world position, look there)``: up, over, survey, down. Nothing sweeps low over the table."""
        fixed = self._reset_waypoints_fixed()
        survey = fixed.get("survey pose")
        clearance = max(ee[2], (survey if survey is not None else self.start_ee_position)[2])
        candidates = [(np.array([ee[0], ee[1], clearance]), False)]
        candidates.append((np.array([*self.start_ee_position[:2], clearance]), False))
        if survey is not None:
            candidates.append((survey, True))
        candidates.append((self.start_ee_position, True))
        path = [candidates[0]]
        for position, look in candidates[1:]:
            if np.linalg.norm(position - path[-1][0]) < SAME_WAYPOINT:
                path[-1] = (path[-1][0], path[-1][1] or look)
            else:
                path.append((position, look))
        return path

    def _go_to_start_and_look(self) -> tuple[bool, np.ndarray | None]:
        """Run the reset path; returns (not interrupted, the first frame seen)."""
        self.tracker.reset()
        self._goal_tag_pose = None
        first_image = None
        state = self.robot.read_state()
        for k, (position, look) in enumerate(self._reset_path(self._ee_world(state))):
            if not self._move_to(position):
                return False, first_image
            if k == 0 and not self._open_gripper():
                return False, first_image
            if look:
                for _ in range(self.config.reset_frames):
                    frame, _, _ = self._look(self._state)
                    first_image = frame.rgb if first_image is None else first_image
        return True, first_image

    def _hold_quietly(self) -> None:
        """Hold the arm; an error here (the robot is already down) is reported, not raised."""
        try:
            self.robot.hold()
        except RobotError as error:
            self.operator.tell(f"could not hold the arm: {error}")

    # -- episodes ---------------------------------------------------------------------
    def _should_park(self) -> str | None:
        if self.parked:
            return self.park_reason
        if self.interrupt.requested:
            return f"operator stop ({self.interrupt.reason})"
        if self.config.max_episodes is not None and self.episodes_done >= self.config.max_episodes:
            return f"{self.episodes_done} episodes done"
        return None

    def _park(self, reason: str) -> TensorDictBase:
        self.parked, self.park_reason = True, reason
        self._in_episode = False
        self.operator.tell(f"parked: {reason}; the robot stays where it is")
        return self._reset_output()

    def _recover_if_needed(self) -> str | None:
        """Clear the error that ended the last episode, if the operator agrees; a reason to park otherwise."""
        if self._needs_recovery is None:
            return None
        if not self.operator.confirm_recovery(self._needs_recovery):
            return f"the operator did not clear the robot error ({self._needs_recovery})"
        try:
            self.robot.recover()
            self._state = self.robot.read_state()
        except RobotError as error:
            return f"the robot could not be recovered: {error}"
        self._needs_recovery = None
        return None

    def _start_plan(self) -> str:
        state = self.robot.read_state()
        ee = self._ee_world(state)
        steps = " -> ".join(str(np.round(p, 3).tolist()) for p, _ in self._reset_path(ee))
        return (
            f"The arm will go from {np.round(ee, 3).tolist()} through {steps} (world frame, m), "
            f"open the gripper, and then run a {self.task.name} episode of up to {self.max_episode_steps} steps."
        )

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        reason = self._should_park() or self._recover_if_needed()
        if reason is not None:
            return self._park(reason)
        try:
            first_image, reason = self._start_episode()
        except RobotError as error:
            self._hold_quietly()
            self._needs_recovery = str(error)
            reason = f"robot error during the reset: {error}"
        if reason is not None:
            return self._park(reason)
        self._goals = self.goal_source.goals(self._goal_tag_pose)
        self.tracker.restart_unseen_counts()
        self._in_episode, self._steps = True, 0
        self._episode_starts = self.tracker.positions()
        if self.recorder is not None:
            self.recorder.begin_episode(first_image)
        return self._reset_output()

    def _start_episode(self) -> tuple[np.ndarray | None, str | None]:
        """Confirm, go to the start and find the scene, as often as the operator needs; (first image, park reason)."""
        problem = None
        for _ in range(self.config.reset_attempts):
            if not self.operator.confirm_start(self._start_plan()):
                return None, "the operator did not confirm the start"
            completed, first_image = self._go_to_start_and_look()
            if not completed:
                return None, f"operator stop ({self.interrupt.reason}) during the reset"
            problem = self._scene_problem()
            if problem is None:
                return first_image, None
            self.operator.tell(f"{problem}: rearrange the table")
        return None, f"{problem}, {self.config.reset_attempts} times"

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        if not self._in_episode:  # parked, or stepped past the end without a reset: nothing moves
            return self._step_output(done=True)
        started = time.monotonic()
        action = tensordict.get("action").detach().cpu().numpy().reshape(-1).astype(np.float64)
        if not np.isfinite(action).all():
            self._hold_quietly()
            raise ValueError(f"non-finite action {action.tolist()}; the robot holds")
        action = np.clip(action, -1.0, 1.0)
        stop_reason = None
        ee, width = self._ee_world(self._state), self._state.gripper_width
        target, gripper_target, limited, periods = ee, width, False, 0
        detections, measurements, image = [], {}, None
        if self.interrupt.requested:
            stop_reason = f"operator stop ({self.interrupt.reason})"
        else:
            try:
                # The action is relative to where the arm is now, not where it was when the frame was taken.
                now = self.robot.read_state()
                ee, width = self._ee_world(now), now.gripper_width
                desired, gripper_target = action_targets(ee, width, action, GRIPPER_STEP * self.config.gripper_action_scale)
                gripper_target = float(gripper_target)
                period = self.config.control_period
                periods = self.safety.periods_to_reach(ee, desired, period) if self.stretches_steps else 1
                self.robot.move_gripper(gripper_target)
                here = ee
                for _ in range(periods):
                    target, limited = self.safety.step_target(here, desired, period)
                    self.robot.move_ee(self._to_base(target))
                    self.robot.advance(period)
                    self._state = self.robot.read_state()
                    here = self._ee_world(self._state)
                frame, detections, measurements = self._look(self._state)
                image = frame.rgb
            except RobotError as error:
                stop_reason = f"robot error: {error}"
                self._needs_recovery = str(error)
        if stop_reason is None:
            unseen = self.tracker.frames_unseen
            lost = np.flatnonzero(unseen > self.safety.max_frames_unseen)
            if lost.size:
                stop_reason = f"block {int(lost[0])} not seen for {int(unseen[lost[0]])} frames"
        self._steps += 1
        if stop_reason is None and self._steps >= self.max_episode_steps:
            stop_reason = TIME_LIMIT
        output = self._step_output(done=stop_reason is not None)
        if self.recorder is not None:
            telemetry = StepTelemetry(
                ee_at_command=ee,
                ee_target=target,
                gripper_target=gripper_target,
                target_limited=limited,
                control_periods=periods,
                detections=detections,
                measurements=measurements,
                frames_unseen=self.tracker.frames_unseen,
                duration=time.monotonic() - started,
                image=image,
            )
            self.recorder.record_step(tensordict, output, telemetry)
        if stop_reason is not None:
            self.end_episode(stop_reason)
        return output

    def end_episode(self, reason: str) -> None:
        """End the running episode now (the arm holds; the recorder closes the episode). Idle: nothing happens."""
        if not self._in_episode:
            return
        self._in_episode = False
        self._hold_quietly()
        self.episodes_done += 1
        self.last_stop_reason = reason
        if self.recorder is not None:
            summary = EpisodeSummary(
                index=self.episodes_done - 1,
                steps=self._steps,
                success=self._last_success,
                stop_reason=reason,
                object_starts=self._episode_starts.tolist(),
                goals=self._goals.tolist(),
                true_success=None if self.ground_truth is None else bool(
                    self.task.is_success(self.ground_truth().reshape(-1), self._goals.reshape(-1))
                ),
            )
            self.recorder.end_episode(summary)
        if reason != TIME_LIMIT:
            self.operator.tell(f"episode {self.episodes_done - 1} stopped: {reason}")

    # -- tensordicts ------------------------------------------------------------------
    def _observation_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        state = self._state if self._state is not None else self.robot.read_state()
        self._state = state
        rows = np.zeros((len(self.task.objects), OBJECT_OBS_DIM))
        for k, block in enumerate(self.tracker.blocks):
            if block is not None:
                rows[k] = self.tracker.observation_row(k)
        observation = pack_observation(self._ee_world(state), state.ee_velocity, state.gripper_width, rows)
        if self.config.clock:  # the share of the training episode's length, as the sim counts it
            observation = with_clock(observation, self._steps, self.task.max_episode_steps)
        achieved = rows[:, BLOCK_POSITION].reshape(-1).astype(np.float32)
        desired = self._goals.reshape(-1).astype(np.float32)
        return observation, achieved, desired

    def _flag(self, value: bool) -> torch.Tensor:
        return torch.tensor([[value]], dtype=torch.bool, device=self.device)

    def _observation_td(self) -> TensorDict:
        observation, achieved, desired = self._observation_arrays()
        self._last_success = bool(self.task.is_success(achieved, desired))
        return TensorDict(
            {
                "observation": torch.as_tensor(observation, device=self.device)[None],
                "achieved_goal": torch.as_tensor(achieved, device=self.device)[None],
                "desired_goal": torch.as_tensor(desired, device=self.device)[None],
                "is_success": self._flag(self._last_success),
                "unstable": self._flag(False),
            },
            batch_size=self.batch_size,
            device=self.device,
        )

    def _reset_output(self) -> TensorDict:
        td = self._observation_td()
        for key in ("done", "terminated", "truncated"):
            td.set(key, self._flag(False))
        return td

    def _step_output(self, done: bool) -> TensorDict:
        td = self._observation_td()
        reward = self.task.compute_reward(td["achieved_goal"], td["desired_goal"])
        td.set("reward", reward.reshape(1, 1).to(torch.float32))
        td.set("done", self._flag(done))
        td.set("truncated", self._flag(done))
        td.set("terminated", self._flag(False))
        return td

    def _set_seed(self, seed: int | None) -> int | None:
        return seed  # nothing random happens on a robot

    def close(self, *, raise_if_closed: bool = True) -> None:
        """Leave the arm holding; the robot and camera belong to whoever made them, who closes them."""
        self._hold_quietly()
        super().close(raise_if_closed=raise_if_closed)
