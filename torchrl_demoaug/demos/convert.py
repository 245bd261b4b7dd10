"""Any episode (a scripted oracle's, a trained agent's, a teleop session's) as a Demonstration.

The waypoints are the episode's end-effector path, one per observation (T
steps give T + 1 waypoints), and the gripper width the episode COMMANDED
(width + action[3] * the sim's gripper step, as the controller computes its target): a hand
closed on a block measures the block's 4 cm, but a demonstration must say
"closed", or tracking it would never squeeze. The scene is the blocks'
positions at the first observation and their goals. Segment markers are
inferred from the blocks' motion (docs/DEMOS.md, "Converted episodes").
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from tensordict import TensorDictBase

from torchrl_demoaug.demos.format import Demonstration
from torchrl_demoaug.envs.layout import ee_position, gripper_width
from torchrl_demoaug.robot import GRIPPER_STEP, MAX_GRIPPER_WIDTH
from torchrl_demoaug.tasks import make_task

LIFT_THRESHOLD = 0.005  # metres a block must rise above its start to count as lifted
OPENING_THRESHOLD = 1e-3  # metres of width gained in one step that count as the gripper opening


def _episode_arrays(episode) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """``(observation [L, obs_dim], achieved_goal [L, goal_dim], desired_goal [goal_dim], action [L-1, 4] or None)``."""
    if isinstance(episode, TensorDictBase):
        if episode.batch_dims != 1:
            raise ValueError(f"expected one episode (batch [T]), got batch size {list(episode.batch_size)}")

        def frames(key: str) -> np.ndarray:
            return np.concatenate([episode[key].numpy(), episode["next", key][-1:].numpy()])

        action = episode["action"].numpy() if "action" in episode else None
        return frames("observation"), frames("achieved_goal"), episode["desired_goal"][0].numpy(), action
    if isinstance(episode, Mapping):
        observation = np.asarray(episode["observation"])
        achieved = np.asarray(episode["achieved_goal"])
        desired = np.asarray(episode["desired_goal"])
        action = np.asarray(episode["action"]) if "action" in episode else None
        if observation.ndim != 2 or achieved.shape[0] != observation.shape[0]:
            raise ValueError(
                f"observation [L, obs_dim] and achieved_goal [L, goal_dim] must cover the same frames, "
                f"got {observation.shape} and {achieved.shape}"
            )
        if action is not None and action.shape != (len(observation) - 1, 4):
            raise ValueError(f"action must be [L - 1, 4] = [{len(observation) - 1}, 4], got {action.shape}")
        return observation, achieved, desired[0] if desired.ndim == 2 else desired, action
    raise TypeError(f"expected a TensorDict episode or a mapping of arrays, got {type(episode).__name__}")


def _commanded_width(measured: np.ndarray, action: np.ndarray | None, gripper_step: float) -> np.ndarray:
    """The width target of each frame (the last frame keeps the last command); the measured width without actions."""
    if action is None:
        return measured
    command = np.clip(action[:, 3].astype(np.float64), -1.0, 1.0)
    target = np.clip(measured[:-1] + command * gripper_step, 0.0, MAX_GRIPPER_WIDTH)
    return np.append(target, target[-1])


def _lift_start(block_z: np.ndarray, ee_z: np.ndarray) -> int:
    """pick-and-place's "z_start": the last frame before the block rises (the grasp); the lowest hand if it never does."""
    rising = np.flatnonzero(block_z > block_z[0] + LIFT_THRESHOLD)
    return max(int(rising[0]) - 1, 0) if len(rising) else int(np.argmin(ee_z))


def _release_frame(bottom_distance: np.ndarray, width: np.ndarray, threshold: float) -> int:
    """stack's "switch": where the gripper starts to open once the bottom block has settled at its goal.

    Around that frame the hand is over the goal, where the two blocks' maps
    agree, so the path stays continuous across the switch.
    """
    outside = np.flatnonzero(bottom_distance >= threshold)
    settled = int(outside[-1]) + 1 if len(outside) else 0
    if settled >= len(bottom_distance):  # never settled: take its closest approach
        return int(np.argmin(bottom_distance))
    opening = np.flatnonzero(np.diff(width[settled:]) > OPENING_THRESHOLD)
    return settled + int(opening[0]) if len(opening) else settled


def episode_to_demonstration(
    episode, task: str, source: dict | None = None, gripper_step: float = GRIPPER_STEP
) -> Demonstration:
    """Convert one episode into a Demonstration of ``task``.

    ``episode``: a TensorDict ``[T]`` in the collector layout ("observation",
    "achieved_goal", "desired_goal" and their ("next", ...) counterparts), or
    a mapping with numpy arrays "observation" ``[L, obs_dim]``,
    "achieved_goal" ``[L, goal_dim]`` (every frame, the final one included),
    "desired_goal" ``[goal_dim]`` (or one row per frame) and, optionally,
    "action" ``[L - 1, 4]``. Without actions (a teleop log of poses only) the
    measured width is used. ``gripper_step``: metres of width target per unit
    gripper action in the sim that ran the episode (``sim.robot.gripper_step``).
    """
    spec = make_task(task)
    observation, achieved, desired, action = _episode_arrays(episode)
    n_obj = len(spec.objects)
    if achieved.shape[1] != 3 * n_obj or desired.shape != (3 * n_obj,):
        raise ValueError(f"goals of a {task!r} episode must have {3 * n_obj} values, got {achieved.shape[1]}")
    blocks = achieved.reshape(len(achieved), n_obj, 3)
    goals = desired.reshape(n_obj, 3)
    ee = ee_position(observation)
    width = _commanded_width(gripper_width(observation).astype(np.float64), action, gripper_step)
    segments = {}
    if task == "pick_and_place":
        segments["z_start"] = _lift_start(blocks[:, 0, 2], ee[:, 2])
    elif task == "stack":
        bottom_distance = np.linalg.norm(blocks[:, 0] - goals[0], axis=1)
        segments["switch"] = _release_frame(bottom_distance, width, spec.distance_threshold)
    return Demonstration(
        task=task,
        waypoints=np.column_stack([ee, width]),
        object_starts=blocks[0],
        goals=goals,
        segments=segments,
        source={"kind": "episode", "n_steps": len(observation) - 1, **(source or {})},
    )
