"""From tag detections in one image to block and goal-tag poses in the world frame.

When a block shows several faces, the one seen most squarely wins: a tag's
pose is most accurate face-on, and averaging in an oblique view would only
add its error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from torchrl_demoaug.perception.cube_tags import TagLayout
from torchrl_demoaug.perception.detection import TagDetection


@dataclass(frozen=True)
class BlockMeasurement:
    block: int
    world_from_block: np.ndarray  # [4, 4]
    tag_id: int
    face: str
    facing: float  # cosine between the tag's normal and the line of sight: 1 is face-on

    @property
    def position(self) -> np.ndarray:
        return self.world_from_block[:3, 3]

    @property
    def rotation(self) -> np.ndarray:
        return self.world_from_block[:3, :3]


def facing(detection: TagDetection) -> float:
    """How squarely the camera sees the tag (1 face-on, 0 edge-on)."""
    camera_from_tag = detection.camera_from_tag
    line_of_sight = camera_from_tag[:3, 3] / np.linalg.norm(camera_from_tag[:3, 3])
    return float(np.dot(camera_from_tag[:3, 2], line_of_sight))  # tag z points away from a camera that sees it


def measure_blocks(
    detections: list[TagDetection], world_from_camera: np.ndarray, layout: TagLayout
) -> dict[int, BlockMeasurement]:
    """One measurement per block that has at least one detected tag."""
    best: dict[int, BlockMeasurement] = {}
    for detection in detections:
        located = layout.locate(detection.tag_id)
        if located is None:
            continue
        block, face = located
        world_from_tag = world_from_camera @ detection.camera_from_tag
        candidate = BlockMeasurement(
            block=block,
            world_from_block=layout.world_from_block(world_from_tag, face),
            tag_id=detection.tag_id,
            face=face,
            facing=facing(detection),
        )
        if block not in best or candidate.facing > best[block].facing:
            best[block] = candidate
    return best


def measure_tag(detections: list[TagDetection], world_from_camera: np.ndarray, tag_id: int) -> np.ndarray | None:
    """World pose ``world_from_tag`` of tag ``tag_id`` (a goal or calibration tag), or None if not detected."""
    for detection in detections:
        if detection.tag_id == tag_id:
            return world_from_camera @ detection.camera_from_tag
    return None
