"""The flat observation vector's layout, defined once for everyone who builds or reads it.

``observation [..., ROBOT_OBS_DIM + OBJECT_OBS_DIM * n_obj]`` (float32) is

- the robot part: end-effector position (3), end-effector velocity (3),
  gripper width (1);
- then, per block k, ``OBJECT_OBS_DIM`` entries: position (3), Euler angles
  xyz (3), linear velocity (3), angular velocity (3, world frame);
- with the episode clock (``env.clock``), last: the share of the episode elapsed, ``t / T``
  (``with_clock``), which a policy needs to follow a time-indexed path such as an augmented
  demonstration's.

The sim (``TaskSimulation.observe``) and the hardware env assemble it with
``pack_observation`` / ``pack_block``; readers take fields with the slices
and accessors below, never with hand-written indices. The slices and the
one-field readers index the last axis, so they work on numpy arrays and
torch tensors with any leading batch dimensions; ``ee_position_and_width``
is numpy only.
"""

from __future__ import annotations

import numpy as np

# -- the robot part ---------------------------------------------------------------
EE_POSITION = slice(0, 3)
EE_VELOCITY = slice(3, 6)
GRIPPER_WIDTH = slice(6, 7)  # one entry; ``gripper_width`` reads it without the trailing axis
ROBOT_OBS_DIM = 7

# -- one block's entries, relative to the start of its block (see ``block_entries``) --
BLOCK_POSITION = slice(0, 3)
BLOCK_EULER = slice(3, 6)
BLOCK_LINEAR_VELOCITY = slice(6, 9)
BLOCK_ANGULAR_VELOCITY = slice(9, 12)
OBJECT_OBS_DIM = 12


CLOCK_DIM = 1


def obs_dim(n_objects: int, clock: bool = False) -> int:
    """Length of the observation of a task with ``n_objects`` blocks (and the episode clock)."""
    return ROBOT_OBS_DIM + OBJECT_OBS_DIM * n_objects + (CLOCK_DIM if clock else 0)


def block_entries(k: int) -> slice:
    """Where block ``k``'s ``OBJECT_OBS_DIM`` entries lie in the observation."""
    start = ROBOT_OBS_DIM + OBJECT_OBS_DIM * k
    return slice(start, start + OBJECT_OBS_DIM)


def block_position(k: int) -> slice:
    """Where block ``k``'s position (3) lies in the observation."""
    start = block_entries(k).start + BLOCK_POSITION.start
    return slice(start, start + (BLOCK_POSITION.stop - BLOCK_POSITION.start))


# -- readers ------------------------------------------------------------------------
def ee_position(observation):
    """``[..., 3]``."""
    return observation[..., EE_POSITION]


def ee_velocity(observation):
    """``[..., 3]``."""
    return observation[..., EE_VELOCITY]


def gripper_width(observation):
    """``[...]``: one width per observation."""
    return observation[..., GRIPPER_WIDTH.start]


def block_tilt(observation, k: int):
    """``[...]``: how far block ``k``'s up axis leans from the world's z, in radians (0: resting on
    a face as it started; pi / 2: tipped onto a side; numpy only). From the Euler angles xyz:
    the rotation's zz entry is cos(roll) * cos(pitch)."""
    euler = observation[..., block_entries(k)][..., BLOCK_EULER]
    return np.arccos(np.clip(np.cos(euler[..., 0]) * np.cos(euler[..., 1]), -1.0, 1.0))


def ee_position_and_width(observation):
    """``[..., 4]``: end-effector x, y, z and gripper width, what demonstrations record and tracking follows."""
    return np.concatenate([observation[..., EE_POSITION], observation[..., GRIPPER_WIDTH]], axis=-1)


# -- writers ------------------------------------------------------------------------
def pack_block(position, euler, linear_velocity, angular_velocity) -> np.ndarray:
    """One block's entries ``[..., OBJECT_OBS_DIM]`` (float64) from its four ``[..., 3]`` parts."""
    position = np.asarray(position)
    row = np.empty((*position.shape[:-1], OBJECT_OBS_DIM))
    row[..., BLOCK_POSITION] = position
    row[..., BLOCK_EULER] = euler
    row[..., BLOCK_LINEAR_VELOCITY] = linear_velocity
    row[..., BLOCK_ANGULAR_VELOCITY] = angular_velocity
    return row


def pack_observation(ee_position, ee_velocity, gripper_width, blocks) -> np.ndarray:
    """The observation ``[..., obs_dim(n_obj)]`` (float32).

    ``ee_position``, ``ee_velocity``: ``[..., 3]``; ``gripper_width``: ``[...]``;
    ``blocks``: ``[..., n_obj, OBJECT_OBS_DIM]`` (``pack_block``'s rows).
    """
    ee_position, blocks = np.asarray(ee_position), np.asarray(blocks)
    batch = ee_position.shape[:-1]
    n_objects = blocks.shape[-2]
    observation = np.empty((*batch, obs_dim(n_objects)))
    observation[..., EE_POSITION] = ee_position
    observation[..., EE_VELOCITY] = ee_velocity
    observation[..., GRIPPER_WIDTH.start] = gripper_width
    # The blocks' entries follow the robot part back to back (block_entries), so they go in as one.
    observation[..., ROBOT_OBS_DIM:] = blocks.reshape(*batch, n_objects * OBJECT_OBS_DIM)
    return observation.astype(np.float32)


def with_clock(observation, elapsed_steps, episode_steps: int) -> np.ndarray:
    """``observation [..., D]`` with the episode clock appended: ``[..., D + 1]`` (float32), the last
    entry ``elapsed_steps / episode_steps`` (``elapsed_steps [...]``: 0 at the reset, 1 after the last step)."""
    clock = (np.asarray(elapsed_steps, dtype=np.float64) / episode_steps)[..., None]
    return np.concatenate([np.asarray(observation), clock], axis=-1).astype(np.float32)
