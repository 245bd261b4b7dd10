"""AprilTag perception of the tasks' blocks: tag images, detection and pose, block poses, tracking, calibration.

Nothing here knows about a robot or a camera device: it maps images (and the
camera's pose) to block poses and velocities in the sim's world frame.
"""

from torchrl_demoaug.perception.block_measurement import BlockMeasurement, measure_blocks, measure_tag
from torchrl_demoaug.perception.block_tracker import BlockTracker
from torchrl_demoaug.perception.calibration import CameraCalibration, HandEyeResult, hand_eye_from_known_tag
from torchrl_demoaug.perception.cube_tags import FACE_NAMES, TagLayout
from torchrl_demoaug.perception.detection import TagDetection, TagDetector
from torchrl_demoaug.perception.intrinsics import CameraIntrinsics
from torchrl_demoaug.perception.tag_images import tag_cells, tag_image

__all__ = [
    "FACE_NAMES",
    "BlockMeasurement",
    "BlockTracker",
    "CameraCalibration",
    "CameraIntrinsics",
    "HandEyeResult",
    "TagDetection",
    "TagDetector",
    "TagLayout",
    "hand_eye_from_known_tag",
    "measure_blocks",
    "measure_tag",
    "tag_cells",
    "tag_image",
]
