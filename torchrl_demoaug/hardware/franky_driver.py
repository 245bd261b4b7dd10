"""A Franka (Panda or FR3) through ``franky-control``, or franky-sim, which speaks the same protocol.

Every end-effector target is an absolute Cartesian pose in the base frame with
the locked orientation: franky's relative motions are in the end-effector
frame (a +y displacement moves along base -y with the hand pointing down), and
an absolute target keeps the orientation from drifting. Each new target
replaces the running motion, which franky blends smoothly; a target the
running motion already heads for is not sent again (replanning to the same
pose from mid-motion, as when the workspace box holds targets on its wall,
now and then fails in franky's planner: "error code -111"). Speed is capped by
franky's relative dynamics factor (velocity, acceleration and jerk limits
scaled down), on top of the env's per-step displacement cap.

The gripper is slow (0.4 to 1.1 s a command) and takes one command at a time:
a closing command grasps with force (a plain move would stop on the block and
let go), an opening one moves; a new command is sent only when the target
changes by more than ``gripper_tolerance`` and the previous one is finished.
"""

from __future__ import annotations

import time
from contextlib import contextmanager

import numpy as np

from torchrl_demoaug.hardware.robot_driver import LOCKED_EE_ROTATION, RobotError, RobotState
from torchrl_demoaug.perception.transforms import quat_from_rotation


def _import_franky():
    try:
        import franky
    except ImportError as error:
        raise ImportError(f"the Franka driver needs franky-control (pip install 'torchrl-demoaug[hardware]'): {error}")
    return franky


def _xyzw(rotation: np.ndarray) -> np.ndarray:
    w, x, y, z = quat_from_rotation(rotation)
    return np.array([x, y, z, w])


class FrankyDriver:
    def __init__(
        self,
        hostname: str,
        relative_dynamics_factor: float = 0.1,
        realtime: bool = False,
        gripper_speed: float = 0.05,
        grasp_force: float = 20.0,
        gripper_tolerance: float = 0.005,
        target_tolerance: float = 1e-4,
    ):
        if not 0.0 < relative_dynamics_factor <= 1.0:
            raise ValueError(f"relative_dynamics_factor must be in (0, 1], got {relative_dynamics_factor}")
        self._franky = franky = _import_franky()
        # Realtime "Ignore" for kernels without PREEMPT_RT (franky-sim, most workstations).
        realtime_config = franky.RealtimeConfig.Enforce if realtime else franky.RealtimeConfig.Ignore
        self.gripper_speed = gripper_speed
        self.grasp_force = grasp_force
        self.gripper_tolerance = gripper_tolerance
        self.target_tolerance = target_tolerance
        self._locked_quaternion = _xyzw(LOCKED_EE_ROTATION)
        self._errors = (franky.Exception, franky.GripperException, RuntimeError)
        with self._robot_call("connect"):
            self.robot = franky.Robot(hostname, realtime_config=realtime_config)
            self.robot.relative_dynamics_factor = relative_dynamics_factor
            self.robot.recover_from_errors()
            self.gripper = franky.Gripper(hostname)
            self.max_gripper_width = float(self.gripper.max_width)
            self._gripper_target = float(self.gripper.width)
        self._gripper_command = None
        self._ee_target: np.ndarray | None = None  # what the running motion heads for
        self._last_tick: float | None = None

    @contextmanager
    def _robot_call(self, what: str):
        try:
            yield
        except self._errors as error:
            raise RobotError(f"{what}: {type(error).__name__}: {error}") from error

    def read_state(self) -> RobotState:
        with self._robot_call("read state"):
            self.robot.poll_motion()  # raises what a running motion failed with
            if self.robot.has_errors:
                state = self.robot.state
                raise RobotError(f"the robot reports {state.current_errors} (mode {state.robot_mode})")
            pose = self.robot.current_cartesian_state.pose.end_effector_pose
            velocity = self.robot.current_cartesian_velocity.end_effector_twist.linear
            width = float(self.gripper.width)
        return RobotState(
            base_from_ee=np.asarray(pose.matrix, dtype=np.float64),
            ee_velocity=np.asarray(velocity, dtype=np.float64),
            gripper_width=width,
            time=time.monotonic(),
        )

    def move_ee(self, position: np.ndarray) -> None:
        franky = self._franky
        position = np.asarray(position, dtype=np.float64)
        with self._robot_call("move"):
            heading_there = self._ee_target is not None and self.robot.is_in_control
            if heading_there and np.linalg.norm(position - self._ee_target) <= self.target_tolerance:
                return
            target = franky.Affine(position, self._locked_quaternion)
            self.robot.move(franky.CartesianMotion(target, franky.ReferenceType.Absolute), asynchronous=True)
        self._ee_target = position

    def move_gripper(self, width: float) -> None:
        width = float(np.clip(width, 0.0, self.max_gripper_width))
        if abs(width - self._gripper_target) <= self.gripper_tolerance:
            return
        with self._robot_call("gripper"):
            if self._gripper_command is not None and not self._gripper_command.wait(0.0):
                return  # busy: the next step will ask again
            if width < self._gripper_target:
                # Whatever the fingers close on, between fully closed and the start width, counts as grasped.
                self._gripper_command = self.gripper.grasp_async(
                    width,
                    self.gripper_speed,
                    self.grasp_force,
                    epsilon_inner=width,
                    epsilon_outer=self.max_gripper_width,
                )
            else:
                self._gripper_command = self.gripper.move_async(width, self.gripper_speed)
        self._gripper_target = width

    def is_moving(self) -> bool:
        with self._robot_call("poll motion"):
            self.robot.poll_motion()  # for the errors it raises; its return value is not "moving" (franky 2.0)
            arm = self.robot.is_in_control  # a motion's control loop is running
            gripper = self._gripper_command is not None and not self._gripper_command.wait(0.0)
        return bool(arm or gripper)

    def advance(self, period: float) -> float:
        now = time.monotonic()
        deadline = now + period if self._last_tick is None else self._last_tick + period
        if deadline > now:
            time.sleep(deadline - now)
        # Late steps do not bank time: the next period starts from now.
        previous, self._last_tick = self._last_tick, max(deadline, time.monotonic())
        return period if previous is None else self._last_tick - previous

    def hold(self) -> None:
        # A motion to where the arm is now brakes it smoothly and settles there. (franky's
        # CartesianStopMotion fails to plan from standstill, and now and then from low speed.)
        with self._robot_call("hold"):
            if self.robot.is_in_control:
                here = self.robot.current_cartesian_state.pose.end_effector_pose.translation
                target = self._franky.Affine(np.asarray(here, dtype=np.float64), self._locked_quaternion)
                self.robot.move(self._franky.CartesianMotion(target, self._franky.ReferenceType.Absolute))
            self._ee_target = None

    def recover(self) -> None:
        with self._robot_call("recover"):
            self._ee_target = None
            if not self.robot.recover_from_errors():
                raise RobotError("the robot's automatic error recovery failed")

    def close(self) -> None:
        # libfranka disconnects when its objects go; nothing is commanded here.
        self._gripper_command = None
        del self.robot, self.gripper
