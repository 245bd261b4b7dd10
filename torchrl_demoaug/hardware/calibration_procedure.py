"""The calibration step: intrinsics from the camera, the hand-eye transform from a tag at a known pose.

Lay a tag flat at a measured place on the table (its pose in the sim world
frame: ``world_from_tag``), then the robot visits a few poses above it with
the locked orientation; the views where the tag is detected give
the camera's pose in the end-effector frame
(perception.calibration.hand_eye_from_known_tag). The result and its residual
are written to a calibration file that the hardware env loads.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from torchrl_demoaug.hardware.camera import CameraSource
from torchrl_demoaug.hardware.interrupt import OperatorInterrupt
from torchrl_demoaug.hardware.operator import Operator
from torchrl_demoaug.hardware.robot_driver import RobotDriver
from torchrl_demoaug.hardware.safety import SafetyLimits
from torchrl_demoaug.perception.calibration import CameraCalibration, HandEyeResult, hand_eye_from_known_tag
from torchrl_demoaug.perception.detection import TagDetector
from torchrl_demoaug.perception.transforms import invert_transform, translation_only

MIN_VIEWS = 3
SETTLE_PERIODS = 5  # control periods to wait after a motion before the frame is used


def viewpoints_above(world_from_tag: np.ndarray, heights=(0.2, 0.26), spread: float = 0.06) -> list[np.ndarray]:
    """End-effector positions (world frame) around and above the tag, from where the wrist camera sees it.

    The wrist camera sits ahead of the hand (along +x) and looks slightly
    forward, so the hand stays a little behind the tag. Views from different
    sides and heights make the fit well conditioned (from one spot, a tag's
    tilt is poorly known).
    """
    x, y, z = world_from_tag[:3, 3]
    offsets = [(0.0, 0.0), (spread, 0.0), (-spread, 0.0), (0.0, spread), (0.0, -spread)]
    return [np.array([x - 0.04 + dx, y + dy, z + h]) for h in heights for dx, dy in offsets]


def calibrate_hand_eye(
    robot: RobotDriver,
    camera: CameraSource,
    operator: Operator,
    world_from_tag: np.ndarray,
    tag_id: int,
    tag_size: float,
    viewpoints: Sequence[np.ndarray],
    base_in_world=(-0.6, 0.0, 0.0),
    safety: SafetyLimits | None = None,
    interrupt: OperatorInterrupt | None = None,
    control_period: float = 0.04,
    move_timeout: float = 20.0,
) -> tuple[CameraCalibration, HandEyeResult]:
    """Visit ``viewpoints`` (world frame), detect tag ``tag_id`` from each, and solve the hand-eye transform."""
    interrupt = interrupt or OperatorInterrupt()
    safety = safety or SafetyLimits()
    world_from_base = translation_only(base_in_world)
    base_from_tag = invert_transform(world_from_base) @ world_from_tag
    outside = [np.round(p, 3).tolist() for p in viewpoints if not safety.contains(p)]
    if outside:
        raise ValueError(f"viewpoints outside the workspace box: {outside}")
    plan = " -> ".join(str(np.round(p, 3).tolist()) for p in viewpoints)
    if not operator.confirm_start(f"Calibration: the arm will visit {plan} (world frame, m) above tag {tag_id}."):
        raise RuntimeError("the operator did not confirm the calibration; nothing moved")
    detector = TagDetector(camera.intrinsics, tag_size)
    ee_poses, views = [], []
    for position in viewpoints:
        robot.move_ee(np.asarray(position, dtype=np.float64) - np.asarray(base_in_world))
        for _ in range(max(1, round(move_timeout / control_period))):
            if interrupt.requested:
                robot.hold()
                raise RuntimeError(f"calibration interrupted ({interrupt.reason}); the arm holds")
            robot.advance(control_period)
            if not robot.is_moving():
                break
        for _ in range(SETTLE_PERIODS):
            robot.advance(control_period)
        state = robot.read_state()
        detections = [d for d in detector.detect(camera.read().rgb) if d.tag_id == tag_id]
        if detections:
            ee_poses.append(state.base_from_ee)
            views.append(detections[0])
        else:
            operator.tell(f"tag {tag_id} not seen from {np.round(position, 3).tolist()}")
    if len(ee_poses) < MIN_VIEWS:
        raise RuntimeError(f"tag {tag_id} was seen from {len(ee_poses)} poses; the calibration needs {MIN_VIEWS}")
    result = hand_eye_from_known_tag(ee_poses, views, base_from_tag, tag_size, camera.intrinsics)
    calibration = CameraCalibration(
        intrinsics=camera.intrinsics,
        ee_from_camera=result.ee_from_camera,
        source={
            "method": "hand-eye from a tag at a known pose",
            "tag_id": tag_id,
            "tag_size": tag_size,
            "world_from_tag": np.asarray(world_from_tag).tolist(),
            "views": len(ee_poses),
            "reprojection_rms_px": result.reprojection_rms_px,
            "single_view_position_spread_mm": result.position_spread_mm,
            "single_view_rotation_spread_deg": result.rotation_spread_deg,
        },
    )
    return calibration, result
