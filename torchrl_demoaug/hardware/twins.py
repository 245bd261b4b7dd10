"""Digital twins: a robot driver, a simulated camera, a calibration and an operator that fit together.

- ``FrankySimTwin``: the real franky client against franky-sim, whose world
  holds only the robot; the blocks stand where the twin placed them, and the
  simulated wrist camera follows the arm's measured pose.
- ``MujocoTwin``: the project's own sim is the robot (hardware.mujoco_driver),
  so blocks are really pushed and grasped; the camera renders them where the
  physics has them.

Both place blocks (and the goal tag) where the camera sees them from the
survey pose, as a person arranging the table would, and both give the
perception the wrist camera's exact calibration from the MJCF model (a twin's
ground truth; calibration_procedure.py recovers it from views of a tag).
"""

from __future__ import annotations

import numpy as np

from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.hardware.mujoco_driver import MujocoDriver
from torchrl_demoaug.hardware.operator import TwinOperator
from torchrl_demoaug.hardware.robot_driver import LOCKED_EE_ROTATION, RobotDriver
from torchrl_demoaug.hardware.sim_camera import SimulatedCamera, TwinView
from torchrl_demoaug.hardware.tag_scene import TagScene, tag_lying_on_table
from torchrl_demoaug.hardware.wrist_camera_model import (
    ee_from_wrist_camera,
    world_from_wrist_camera,
    wrist_camera_intrinsics,
)
from torchrl_demoaug.perception.calibration import CameraCalibration
from torchrl_demoaug.perception.cube_tags import TagLayout
from torchrl_demoaug.perception.tag_images import BLACK_SQUARE_FRACTION
from torchrl_demoaug.perception.transforms import make_transform, rotation_about_z, rotation_from_quat, translation_only
from torchrl_demoaug.perception.visibility import box_fully_visible
from torchrl_demoaug.tasks import Task, make_task

MIN_BLOCK_SPACING = 0.06  # metres between block centres when the twin places blocks on the table
MAX_PLACEMENT_TRIES = 10_000


def sim_calibration(task: Task) -> CameraCalibration:
    """The MJCF wrist camera's intrinsics and hand-eye transform."""
    sim = TaskSimulation(task, num_worlds=1, seed=0)
    try:
        model, data = sim.model, sim.worlds.datas[0]
        return CameraCalibration(
            intrinsics=wrist_camera_intrinsics(model),
            ee_from_camera=ee_from_wrist_camera(model, data),
            source={"method": "MJCF wrist camera (digital twin ground truth)"},
        )
    finally:
        sim.close()


class _TwinPlacer:
    """Draws block starts and goals from the task, kept where the survey camera sees them whole."""

    def __init__(self, task: Task, layout: TagLayout, calibration: CameraCalibration, survey_ee: np.ndarray, seed):
        self.task, self.layout, self.calibration = task, layout, calibration
        self.world_from_survey_camera = calibration.world_from_camera(make_transform(LOCKED_EE_ROTATION, survey_ee))
        self.rng = np.random.default_rng(seed)

    def _visible(self, pose: np.ndarray, half_size: float) -> bool:
        return box_fully_visible(pose, half_size, self.world_from_survey_camera, self.calibration.intrinsics)

    def goal_tag_pose(self, goals: np.ndarray) -> np.ndarray:
        return tag_lying_on_table(goals[0, 0], goals[0, 1])

    def draw(self, blocks_on_table: bool, yaw_range: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(block starts [n, 3], yaws [n], goals [n, 3])``."""
        goal_half = self.layout.goal_tag_size / BLACK_SQUARE_FRACTION / 2
        for _ in range(MAX_PLACEMENT_TRIES):
            starts, goals = self.task.draw_episode(self.rng)
            if blocks_on_table:
                starts[:, 2] = self.layout.half_size
            yaws = self.rng.uniform(-yaw_range, yaw_range, size=len(starts))
            xy = np.vstack([starts[:, :2], goals[:1, :2]])
            spacing = np.linalg.norm(xy[:, None] - xy[None], axis=-1)[np.triu_indices(len(xy), 1)]
            if spacing.size and spacing.min() < MIN_BLOCK_SPACING:
                continue  # blocks apart, and none on the goal tag
            poses = [make_transform(rotation_about_z(yaw), p) for p, yaw in zip(starts, yaws)]
            if self.layout.goal_tag_id is not None:
                poses.append(self.goal_tag_pose(goals))
            halves = [self.layout.half_size] * len(starts) + [goal_half] * (self.layout.goal_tag_id is not None)
            if all(self._visible(pose, half) for pose, half in zip(poses, halves)):
                return starts, yaws, goals
        raise RuntimeError("could not place the blocks where the survey camera sees them")


class FrankySimTwin:
    """Blocks standing still on the table, seen by a camera that rides on a franky-driven arm."""

    def __init__(
        self,
        task: str | Task,
        driver: RobotDriver,
        survey_ee: np.ndarray,
        base_in_world=(-0.6, 0.0, 0.0),
        goal_tag_id: int | None = None,
        seed: int | None = None,
        yaw_range: float = np.pi,
        calibration_tag: tuple[int, float, np.ndarray] | None = None,
    ):
        """``calibration_tag``: ``(id, size, world_from_tag)`` of a tag that lies on the table as well."""
        self.task = make_task(task) if isinstance(task, str) else task
        self.driver = driver
        self.layout = TagLayout.default(len(self.task.objects), goal_tag_id=goal_tag_id)
        self.calibration = sim_calibration(self.task)
        self.world_from_base = translation_only(base_in_world)
        self.yaw_range = yaw_range
        self._placer = _TwinPlacer(self.task, self.layout, self.calibration, np.asarray(survey_ee, float), seed)
        flat_tags = {goal_tag_id: self.layout.goal_tag_size} if goal_tag_id is not None else {}
        self._calibration_tag = {}
        if calibration_tag is not None:
            tag_id, size, world_from_tag = calibration_tag
            flat_tags[tag_id] = size
            self._calibration_tag = {tag_id: np.asarray(world_from_tag, dtype=np.float64)}
        self.scene = TagScene(self.layout, self.calibration.intrinsics, flat_tags)
        self.camera = SimulatedCamera(self.scene, self.view)
        self.operator = TwinOperator(rearrange=self.rearrange)
        self.world_from_blocks: list[np.ndarray] = []
        self.goals = np.zeros((len(self.task.objects), 3))
        self.world_from_flat_tags: dict[int, np.ndarray] = {}
        self.rearrange()

    def rearrange(self) -> None:
        starts, yaws, goals = self._placer.draw(blocks_on_table=True, yaw_range=self.yaw_range)
        self.world_from_blocks = [make_transform(rotation_about_z(yaw), p) for p, yaw in zip(starts, yaws)]
        self.goals = goals
        self.world_from_flat_tags = dict(self._calibration_tag)
        if self.layout.goal_tag_id is not None:
            self.world_from_flat_tags[self.layout.goal_tag_id] = self._placer.goal_tag_pose(goals)

    def view(self) -> TwinView:
        state = self.driver.read_state()
        world_from_camera = self.world_from_base @ state.base_from_ee @ self.calibration.ee_from_camera
        return TwinView(world_from_camera, list(self.world_from_blocks), dict(self.world_from_flat_tags), state.time)

    def close(self) -> None:
        self.camera.close()


class MujocoTwin:
    """The sim is the robot and the world; the camera renders the tagged blocks where the physics has them."""

    def __init__(
        self, task: str | Task, survey_ee: np.ndarray, goal_tag_id: int | None = None, seed: int | None = None
    ):
        self.task = make_task(task) if isinstance(task, str) else task
        self.sim = TaskSimulation(self.task, num_worlds=1, seed=seed)
        self.driver = MujocoDriver(self.sim)
        self.layout = TagLayout.default(len(self.task.objects), goal_tag_id=goal_tag_id)
        self.calibration = sim_calibration(self.task)
        self._placer = _TwinPlacer(self.task, self.layout, self.calibration, np.asarray(survey_ee, float), seed)
        self._block_bodies = [self.sim.model.body(f"{o.name}/cube").id for o in self.task.objects]
        flat_tags = {goal_tag_id: self.layout.goal_tag_size} if goal_tag_id is not None else {}
        self.scene = TagScene(self.layout, self.calibration.intrinsics, flat_tags)
        self.camera = SimulatedCamera(self.scene, self.view)
        self.operator = TwinOperator(rearrange=self.rearrange)
        self.rearrange()

    @property
    def base_in_world(self) -> np.ndarray:
        return self.driver.base_in_world

    def rearrange(self) -> None:
        """A new episode's blocks and goals (the sim also puts the arm back in its start pose)."""
        starts, _, goals = self._placer.draw(blocks_on_table=False, yaw_range=0.0)
        self.sim.reset_world(0, starts, goals)

    def block_poses(self) -> list[np.ndarray]:
        data = self.sim.worlds.datas[0]
        return [make_transform(rotation_from_quat(data.xquat[b]), data.xpos[b]) for b in self._block_bodies]

    def block_positions(self) -> np.ndarray:
        """Where the physics has the blocks, ``[n_blocks, 3]`` (world frame): the truth perception estimates."""
        return np.stack([pose[:3, 3] for pose in self.block_poses()])

    def view(self) -> TwinView:
        data = self.sim.worlds.datas[0]
        flat_tags = {}
        if self.layout.goal_tag_id is not None:
            flat_tags[self.layout.goal_tag_id] = self._placer.goal_tag_pose(self.sim.goals[0])
        return TwinView(world_from_wrist_camera(self.sim.model, data), self.block_poses(), flat_tags, float(data.time))

    def close(self) -> None:
        self.camera.close()
        self.sim.close()
