"""How well the perception recovers tagged blocks from the digital twin's wrist camera.

Blocks are placed at random (position within what the camera sees, any
yaw) on the table, the twin renders the wrist camera's view from the robot's
start pose, and the pipeline's block poses are compared with the truth.
Run: ``python -m torchrl_demoaug.hardware.perception_benchmark --placements 50 --seed 0``.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict, dataclass

import numpy as np

from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.hardware.tag_scene import TagScene
from torchrl_demoaug.hardware.wrist_camera_model import world_from_wrist_camera, wrist_camera_intrinsics
from torchrl_demoaug.perception.block_measurement import measure_blocks
from torchrl_demoaug.perception.cube_tags import TagLayout
from torchrl_demoaug.perception.detection import TagDetector
from torchrl_demoaug.perception.intrinsics import CameraIntrinsics
from torchrl_demoaug.perception.transforms import euler_from_rotation, make_transform, rotation_about_z
from torchrl_demoaug.perception.visibility import box_fully_visible
from torchrl_demoaug.tasks import make_task


@dataclass
class PerceptionErrors:
    placements: int
    top_faces_detected: int
    centre_error_mm_mean: float
    centre_error_mm_p95: float
    centre_error_mm_max: float
    yaw_error_deg_mean: float
    yaw_error_deg_max: float
    tilt_error_deg_mean: float
    render_ms_median: float
    detect_ms_median: float


def start_pose_camera(task_name: str = "push", lift: float = 0.0) -> tuple[np.ndarray, CameraIntrinsics]:
    """The wrist camera's world pose with the robot in the sim's start pose, raised by ``lift`` metres."""
    sim = TaskSimulation(make_task(task_name), num_worlds=1, seed=0)
    try:
        world_from_camera = world_from_wrist_camera(sim.model, sim.worlds.datas[0])
        intrinsics = wrist_camera_intrinsics(sim.model)
    finally:
        sim.close()
    world_from_camera[2, 3] += lift
    return world_from_camera, intrinsics


def random_visible_placement(
    rng: np.random.Generator, world_from_camera, intrinsics, half_size: float, xy_range: float = 0.15
) -> np.ndarray:
    """A block resting on the table at a uniformly random position and yaw that the camera sees whole."""
    for _ in range(10_000):
        x, y = rng.uniform(-xy_range, xy_range, size=2)
        pose = make_transform(rotation_about_z(rng.uniform(-np.pi, np.pi)), [x, y, half_size])
        if box_fully_visible(pose, half_size, world_from_camera, intrinsics):
            return pose
    raise RuntimeError("the camera sees no part of the table where a block fits")


def _wrap(angle: float) -> float:
    return float((angle + np.pi) % (2 * np.pi) - np.pi)


def measure_perception_errors(placements: int = 50, seed: int = 0, lift: float = 0.0) -> PerceptionErrors:
    world_from_camera, intrinsics = start_pose_camera(lift=lift)
    layout = TagLayout.default(1)
    scene = TagScene(layout, intrinsics)
    detector = TagDetector(intrinsics, layout.tag_size)
    rng = np.random.default_rng(seed)
    centre_errors, yaw_errors, tilt_errors, render_ms, detect_ms = [], [], [], [], []
    top_faces = 0
    try:
        for _ in range(placements):
            truth = random_visible_placement(rng, world_from_camera, intrinsics, layout.half_size)
            start = time.perf_counter()
            image = scene.render(world_from_camera, [truth])
            render_ms.append(1000 * (time.perf_counter() - start))
            start = time.perf_counter()
            detections = detector.detect(image)
            detect_ms.append(1000 * (time.perf_counter() - start))
            top_faces += any(d.tag_id == layout.block_face_ids[0]["+z"] for d in detections)
            measured = measure_blocks(detections, world_from_camera, layout).get(0)
            if measured is None:
                continue
            centre_errors.append(1000 * np.linalg.norm(measured.position - truth[:3, 3]))
            true_euler, measured_euler = euler_from_rotation(truth[:3, :3]), euler_from_rotation(measured.rotation)
            yaw_errors.append(abs(np.degrees(_wrap(measured_euler[2] - true_euler[2]))))
            up = measured.rotation[:, 2]
            tilt_errors.append(np.degrees(np.arccos(np.clip(up[2], -1.0, 1.0))))
    finally:
        scene.close()
    centre = np.array(centre_errors) if centre_errors else np.array([np.inf])
    return PerceptionErrors(
        placements=placements,
        top_faces_detected=int(top_faces),
        centre_error_mm_mean=float(centre.mean()),
        centre_error_mm_p95=float(np.percentile(centre, 95)),
        centre_error_mm_max=float(centre.max()),
        yaw_error_deg_mean=float(np.mean(yaw_errors)) if yaw_errors else float("inf"),
        yaw_error_deg_max=float(np.max(yaw_errors)) if yaw_errors else float("inf"),
        tilt_error_deg_mean=float(np.mean(tilt_errors)) if tilt_errors else float("inf"),
        render_ms_median=float(np.median(render_ms)),
        detect_ms_median=float(np.median(detect_ms)),
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--placements", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--lift", type=float, default=0.0, help="raise the camera this many metres above the start pose"
    )
    args = parser.parse_args()
    print(json.dumps(asdict(measure_perception_errors(args.placements, args.seed, args.lift)), indent=2))


if __name__ == "__main__":
    main()
