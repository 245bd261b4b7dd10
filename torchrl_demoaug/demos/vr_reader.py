"""Read a Quest recording's frames and map them from the VR scene into the sim world.

A recording is one line per VR frame, ``<frame>\\t(<x>, <y>, <z>)\\t<finger>``,
in the VR scene's frame (Unity, y up), where ``finger`` is half the gripper
opening. See docs/DEMOS.md.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np

from torchrl_demoaug.demos.format import DemoFormatError, read_lines
from torchrl_demoaug.robot import MAX_GRIPPER_WIDTH

_LINE = re.compile(r"^(\d+)\t\(([^,()]+),([^,()]+),([^,()]+)\)\t(\S+)$")
MAX_FINGER = MAX_GRIPPER_WIDTH / 2


def read_vr_frames(path: str | os.PathLike) -> np.ndarray:
    """The raw rows ``[n_frames, 4]`` of a recording: VR x, y, z and finger, frame numbers checked."""
    path = Path(path)
    lines = read_lines(path)
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise DemoFormatError(path, "the recording is empty", 1)
    rows = []
    for line_no, line in enumerate(lines, start=1):
        match = _LINE.match(line.strip())
        if match is None:
            raise DemoFormatError(path, f"expected '<frame>\\t(<x>, <y>, <z>)\\t<finger>', got {line[:80]!r}", line_no)
        frame, *numbers = match.groups()
        if int(frame) != line_no - 1:
            raise DemoFormatError(
                path, f"frame number {frame}, expected {line_no - 1} (frames must be consecutive)", line_no
            )
        try:
            values = [float(v) for v in numbers]
        except ValueError:
            raise DemoFormatError(path, f"not a number in {line.strip()[:80]!r}", line_no) from None
        if not all(math.isfinite(v) for v in values):
            raise DemoFormatError(path, "non-finite value", line_no)
        if not -1e-6 <= values[3] <= MAX_FINGER + 1e-6:
            raise DemoFormatError(path, f"finger {values[3]} outside [0, {MAX_FINGER}]", line_no)
        rows.append(values)
    return np.array(rows)


def vr_to_sim(vr_xyz: np.ndarray) -> np.ndarray:
    """VR scene (Unity, y up) to sim world (z up): ``sim = [z, -x, y]``."""
    x, y, z = np.moveaxis(np.asarray(vr_xyz, dtype=np.float64), -1, 0)
    return np.stack([z, -x, y], axis=-1)
