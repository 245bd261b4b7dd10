"""tag36h11 images in the official AprilTag layout, generated with OpenCV's aruco module.

OpenCV draws the 8 x 8-cell marker (data bits plus the black border); the
standard tag adds one white cell all round, 10 x 10 cells in all. OpenCV 5.1
draws the marker rotated 180 degrees against the official AprilRobotics
layout (it still decodes, but a cube's yaw would come out 180 degrees off
against printed tags). Rather than trusting any one OpenCV version, the
marker is turned until the AprilTag library itself (pupil-apriltags) reads it
upright: its first corner at the bottom-left, its x axis to the right.
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np

from torchrl_demoaug.perception.apriltag_library import SafeDetector

FAMILY = "tag36h11"
MARKER_CELLS = 8  # data bits and black border
TAG_CELLS = MARKER_CELLS + 2  # with the white border
# Edge of the black square over the edge of the whole tag (white border included):
# a tag printed over a 4 cm face has a 3.2 cm black square, the detector's tag_size.
BLACK_SQUARE_FRACTION = MARKER_CELLS / TAG_CELLS

_PADDING_CELLS = 2  # white margin around the tag while checking its orientation


@lru_cache(maxsize=1)
def _checker() -> SafeDetector:
    return SafeDetector(families=FAMILY, nthreads=1, quad_decimate=1.0)


def _reads_upright(tag_cells: np.ndarray, tag_id: int) -> bool:
    """Whether the AprilTag library decodes ``tag_cells`` as ``tag_id`` with the official orientation."""
    cell = 12
    image = np.kron(np.pad(tag_cells, _PADDING_CELLS, constant_values=255), np.ones((cell, cell), np.uint8))
    detections = [d for d in _checker().detect(image) if d.tag_id == tag_id]
    if len(detections) != 1:
        return False
    first_corner, centre = detections[0].corners[0], detections[0].center
    return bool(first_corner[0] < centre[0] and first_corner[1] > centre[1])  # bottom-left in the image


@lru_cache(maxsize=256)
def tag_cells(tag_id: int) -> np.ndarray:
    """The 10 x 10 cells of tag ``tag_id`` (uint8, 0 black, 255 white), as printed by the AprilTag project."""
    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    marker = cv2.aruco.generateImageMarker(dictionary, tag_id, MARKER_CELLS)
    for quarter_turns in (2, 0, 1, 3):  # OpenCV 5.1 needs the half turn; try it first
        cells = np.pad(np.rot90(marker, quarter_turns), 1, constant_values=255)
        if _reads_upright(cells, tag_id):
            cells.setflags(write=False)
            return cells
    raise RuntimeError(f"the AprilTag library does not read OpenCV's {FAMILY} marker {tag_id} in any orientation")


def tag_image(tag_id: int, pixels_per_cell: int = 16) -> np.ndarray:
    """Tag ``tag_id`` as a square grayscale image of ``10 * pixels_per_cell`` pixels (for printing or textures)."""
    return np.kron(tag_cells(tag_id), np.ones((pixels_per_cell, pixels_per_cell), np.uint8))
