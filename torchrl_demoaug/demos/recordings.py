"""The paper's shipped Quest recordings and the scenes they were recorded in.

``SHIPPED_DEMOS`` names the four recordings in demos/oculus/ with the
authors' cut of each (trim start, z offset, segment frames);
``RECORDING_SCENES`` holds where the blocks and goals were while recording,
for the shipped files and for any new recording of the same task.
See docs/DEMOS.md.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

SHIPPED_DIR = Path(__file__).resolve().parents[2] / "demos" / "oculus"

# Where the blocks and goals were while recording (sim frame, metres; from
# the recordings' README). Stack's top block lay on the table, hence z 0.02.
RECORDING_SCENES: dict[str, tuple[list[list[float]], list[list[float]]]] = {
    "push": ([[0.1, 0.1, 0.02]], [[-0.1, -0.1, 0.02]]),
    "pick_and_place": ([[0.1, 0.1, 0.02]], [[-0.1, -0.1, 0.12]]),
    "stack": ([[0.1, -0.1, 0.02], [0.1, 0.1, 0.02]], [[-0.1, 0.0, 0.02], [-0.1, 0.0, 0.06]]),
}


@dataclass(frozen=True)
class Recording:
    """One recording style: its file and how it is cut.

    ``trim_start``: the first frame used (the authors'). ``z_offset``: metres
    added to every z in this project; ``authors_z_offset``: the authors'
    value, kept for the record (docs/DEMOS.md says where and why they
    differ). ``segment_frames``: segment markers as frame numbers of the file.
    """

    task: str
    style: str | None
    file: str
    trim_start: int
    z_offset: float = 0.0
    authors_z_offset: float = 0.0
    segment_frames: dict[str, int] = field(default_factory=dict)
    description: str = ""

    @property
    def path(self) -> Path:
        return SHIPPED_DIR / self.file


SHIPPED_DEMOS: dict[str, Recording] = {
    "push_pickup": Recording("push", "pickup", "test57.txt", 160, description="grasp, lift, set down at the goal"),
    "push_drag": Recording(
        "push",
        "drag",
        "test56.txt",
        110,
        z_offset=-0.02,
        authors_z_offset=-0.02,
        description="closed gripper drags the block",
    ),
    "pick_and_place": Recording(
        "pick_and_place", None, "test59.txt", 205, segment_frames={"z_start": 260}, description="grasp, lift, carry"
    ),
    # Stack: -0.01 rather than the authors' -0.02, which puts our fingertips on
    # the table while the 2 kg bottom block is carried low (docs/DEMOS.md).
    "stack": Recording(
        "stack",
        None,
        "test69.txt",
        0,
        z_offset=-0.01,
        authors_z_offset=-0.02,
        segment_frames={"switch": 340},
        description="block 1 to the goal, then block 2 on top",
    ),
}
DEFAULT_DEMO_FOR_TASK = {"push": "push_pickup", "pick_and_place": "pick_and_place", "stack": "stack"}


def find_recording(task: str, style: str | None) -> Recording:
    """The one shipped recording of ``task`` and ``style`` (None: any style); ValueError naming the known ones."""
    matches = [r for r in SHIPPED_DEMOS.values() if r.task == task and (style is None or r.style == style)]
    if len(matches) != 1:
        known = ", ".join(f"{r.task}/{r.style}" for r in SHIPPED_DEMOS.values())
        problem = "no" if not matches else "more than one"
        raise ValueError(f"{problem} recording style for task {task!r}, style {style!r}; known: {known}")
    return matches[0]


def shipped_for(path: Path, task: str, style: str | None) -> Recording | None:
    """The shipped recording ``path`` is (same bytes) if it is one of ``task`` (and ``style``), else None."""
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    for recording in SHIPPED_DEMOS.values():
        if (recording.task == task and style in (None, recording.style) and recording.path.exists()
                and hashlib.sha256(recording.path.read_bytes()).hexdigest() == digest):
            return recording
    return None
