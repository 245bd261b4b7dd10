"""Per-block state over time: smoothed pose, finite-difference velocities, and how long since each was seen.

Each block's pose is smoothed with a first-order filter (``pose_smoothing``
is the weight of a new measurement: 1 keeps the raw measurement), and its
linear and angular velocities are finite differences of the smoothed pose
over the frames' own timestamps, smoothed the same way. A block that is not
seen keeps its last pose with zero velocity (a block nobody touches stays
put) and, if it should have been seen, its unseen-frame count grows; the
hardware env ends the episode when that count passes its limit.

Given the hand's position each frame, a hidden block the hand can be moving
moves with it instead: a wrist camera cannot see a block under closed fingers or
between them, which is where a push drags it and a grasp carries it, so
holding its last pose would show the policy a block left behind. The hand moves
a block only where it touches it: within ``follow_radius`` of its centre along
the table and no higher than its top (``ON_TOP_MARGIN`` over it). From its top
the hand drags the block along the table; between the fingers
(``BETWEEN_FINGERS`` of its centre's height) it carries it up and down too,
never below the lowest height the block was seen at, the table. A hand that
lifts off a block's top leaves it where it was: following it up and across, as
a radius around the hand alone did, moved the estimate of a block a drag had
let go of centimetres from where it lay.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from torchrl_demoaug.envs.layout import pack_block
from torchrl_demoaug.perception.block_measurement import BlockMeasurement
from torchrl_demoaug.perception.cube_tags import TagLayout
from torchrl_demoaug.perception.transforms import (
    euler_from_rotation,
    nearest_rotation,
    rotation_from_vector,
    rotation_vector,
)

# The grasp point reads 7 mm over a top its fingertips rest on (docs/DEMOS.md, the steered drag);
# the rest allows for a tilted block and the measured hand's error (m).
ON_TOP_MARGIN = 0.015
# A block whose centre is within this of the grasp point's height is between the fingers (m):
# the pads are 5 cm tall, a grasp holds the block by its middle.
BETWEEN_FINGERS = 0.01


@dataclass
class TrackedBlock:
    position: np.ndarray
    rotation: np.ndarray
    linear_velocity: np.ndarray
    angular_velocity: np.ndarray  # world frame, rad/s
    timestamp: float  # of the last measurement
    floor: float  # the lowest height it was seen at: a block the hand moves stays above it
    frames_unseen: int = 0


class BlockTracker:
    def __init__(self, n_blocks: int, pose_smoothing: float = 1.0, velocity_smoothing: float = 0.5,
                 follow_radius: float = 0.0, block_half_size: float = TagLayout.half_size):
        for name, value in (("pose_smoothing", pose_smoothing), ("velocity_smoothing", velocity_smoothing)):
            if not 0.0 < value <= 1.0:
                raise ValueError(f"{name} must be in (0, 1], got {value}")
        if follow_radius < 0:
            raise ValueError(f"follow_radius must be >= 0 (0: hidden blocks stay put), got {follow_radius}")
        if block_half_size <= 0:
            raise ValueError(f"block_half_size must be > 0 (half a block's edge, m), got {block_half_size}")
        self.n_blocks = n_blocks
        self.pose_smoothing = pose_smoothing
        self.velocity_smoothing = velocity_smoothing
        self.follow_radius = follow_radius
        self.block_half_size = block_half_size
        self.blocks: list[TrackedBlock | None] = [None] * n_blocks
        self._hand: tuple[np.ndarray, float] | None = None  # the last frame's hand position and time

    def reset(self) -> None:
        self.blocks = [None] * self.n_blocks
        self._hand = None

    @property
    def all_seen(self) -> bool:
        """Whether every block has been measured at least once since the last reset."""
        return all(block is not None for block in self.blocks)

    @property
    def frames_unseen(self) -> np.ndarray:
        """Consecutive frames without a measurement, per block (a block never seen counts as unseen forever)."""
        return np.array([np.iinfo(np.int32).max if b is None else b.frames_unseen for b in self.blocks])

    def restart_unseen_counts(self) -> None:
        """Count unseen frames from now on (at an episode's start, after the reset's survey)."""
        for block in self.blocks:
            if block is not None:
                block.frames_unseen = 0

    def update(
        self, measurements: dict[int, BlockMeasurement], timestamp: float, expected: np.ndarray | None = None,
        hand: np.ndarray | None = None,
    ) -> None:
        """Take one frame's measurements. ``expected[k]`` False: block k could not have been seen in this
        frame (out of the image, say), so missing it does not count as unseen; None: every block counts.
        ``hand``: the end effector's position at this frame (world frame), which hidden blocks near it follow."""
        last_hand, hand_motion = None, None
        if hand is not None:
            hand = np.asarray(hand, dtype=np.float64)
            if self._hand is not None and timestamp > self._hand[1]:
                last_hand = self._hand[0]
                hand_motion = (hand - last_hand, timestamp - self._hand[1])
            self._hand = (hand.copy(), timestamp)
        for k in range(self.n_blocks):
            measurement = measurements.get(k)
            block = self.blocks[k]
            if measurement is None:
                if block is not None and (expected is None or expected[k]):
                    block.frames_unseen += 1
                    block.linear_velocity = np.zeros(3)
                    block.angular_velocity = np.zeros(3)
                    if hand_motion is not None:
                        self._follow(block, last_hand, *hand_motion)
                continue
            if block is None or block.frames_unseen > 0 or timestamp <= block.timestamp:
                # First sight, or seen again after a gap: no trustworthy difference to take.
                floor = measurement.position[2] if block is None else min(block.floor, measurement.position[2])
                self.blocks[k] = TrackedBlock(
                    position=measurement.position.copy(),
                    rotation=measurement.rotation.copy(),
                    linear_velocity=np.zeros(3),
                    angular_velocity=np.zeros(3),
                    timestamp=timestamp,
                    floor=floor,
                )
                continue
            self._filter(block, measurement, timestamp)
            block.floor = min(block.floor, block.position[2])

    def _follow(self, block: TrackedBlock, hand: np.ndarray, motion: np.ndarray, dt: float) -> None:
        """A hidden block the hand at ``hand`` touches moves as the hand did since then: along the table
        from its top, in 3D between the fingers (not into the table)."""
        offset = hand - block.position
        if np.linalg.norm(offset[:2]) >= self.follow_radius or offset[2] > self.block_half_size + ON_TOP_MARGIN:
            return
        position = block.position.copy()
        position[:2] += motion[:2]
        if abs(offset[2]) <= BETWEEN_FINGERS:
            position[2] = max(position[2] + motion[2], block.floor)
        block.linear_velocity = (position - block.position) / dt
        block.position = position

    def _filter(self, block: TrackedBlock, measurement: BlockMeasurement, timestamp: float) -> None:
        dt = timestamp - block.timestamp
        a, b = self.pose_smoothing, self.velocity_smoothing
        position = block.position + a * (measurement.position - block.position)
        correction = rotation_vector(block.rotation.T @ measurement.rotation)
        rotation = nearest_rotation(block.rotation @ rotation_from_vector(a * correction))
        linear = (position - block.position) / dt
        angular = rotation_vector(rotation @ block.rotation.T) / dt  # world-frame angular velocity
        block.linear_velocity = block.linear_velocity + b * (linear - block.linear_velocity)
        block.angular_velocity = block.angular_velocity + b * (angular - block.angular_velocity)
        block.position, block.rotation, block.timestamp = position, rotation, timestamp

    def positions(self) -> np.ndarray:
        """``[n_blocks, 3]``; raises if a block has never been seen."""
        return np.stack([self._seen(k).position for k in range(self.n_blocks)])

    def observation_row(self, k: int) -> np.ndarray:
        """Block ``k``'s ``OBJECT_OBS_DIM`` observation entries in the sim's layout (envs/layout.py):
        position, Euler xyz, linear and angular velocity."""
        block = self._seen(k)
        euler = euler_from_rotation(block.rotation)
        return pack_block(block.position, euler, block.linear_velocity, block.angular_velocity)

    def _seen(self, k: int) -> TrackedBlock:
        block = self.blocks[k]
        if block is None:
            raise RuntimeError(f"block {k} has not been seen yet")
        return block
