"""Which tag is on which face of which block, and where the block is given one of its tags.

Every face of a block carries its own tag, so any visible face gives the
block's full pose (a tipped-over block included). The face convention, which
is also how printed tags must be stuck on real blocks (docs/HARDWARE.md):

- the tag's z axis points into the block (tag frame of detection.py), so the
  block's centre is the tag's centre pushed in by half a block along tag z;
- on a side face the tag is upright when the block stands on its -z face
  (tag y = block -z, i.e. the tag's top edge is up);
- on the top face (+z) tag x = block +x and tag y = block -y (the tag's top
  edge towards block +y); on the bottom face tag x = block +x, tag y = block +y.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from torchrl_demoaug.perception.transforms import make_transform

FACE_NAMES = ("+z", "-z", "+x", "-x", "+y", "-y")
_AXES = {"+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0), "+z": (0, 0, 1), "-z": (0, 0, -1)}
# (tag x, tag y) on each face, in block coordinates; tag z = tag x cross tag y = -(outward normal).
_FACE_TAG_AXES = {
    "+z": ("+x", "-y"),
    "-z": ("+x", "+y"),
    "+x": ("+y", "-z"),
    "-x": ("-y", "-z"),
    "+y": ("-x", "-z"),
    "-y": ("+x", "-z"),
}


def face_normal(face: str) -> np.ndarray:
    """Outward normal of ``face`` in block coordinates."""
    return np.array(_AXES[face], dtype=np.float64)


def block_from_tag_rotation(face: str) -> np.ndarray:
    """Rotation whose columns are the tag's x, y, z axes in block coordinates."""
    x_name, y_name = _FACE_TAG_AXES[face]
    x, y = np.array(_AXES[x_name], float), np.array(_AXES[y_name], float)
    return np.stack([x, y, np.cross(x, y)], axis=1)


def block_from_tag(face: str, half_size: float) -> np.ndarray:
    """Pose of the tag on ``face`` in the block frame: on the face's centre, half a block out."""
    return make_transform(block_from_tag_rotation(face), face_normal(face) * half_size)


@dataclass(frozen=True)
class TagLayout:
    """The tags of a task's blocks and of the goal marker.

    ``block_face_ids[k][face]`` is the tag id on ``face`` of block ``k``
    (block order = the task's object order). ``tag_size`` is the black
    square's edge (3.2 cm for a tag covering a 4 cm face).
    """

    block_face_ids: tuple[dict[str, int], ...]
    half_size: float = 0.02
    tag_size: float = 0.032
    goal_tag_id: int | None = None
    goal_tag_size: float = 0.032
    _by_id: dict[int, tuple[int, str]] = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        by_id: dict[int, tuple[int, str]] = {}
        for block, faces in enumerate(self.block_face_ids):
            unknown = set(faces) - set(FACE_NAMES)
            if unknown:
                raise ValueError(f"block {block}: unknown face name(s) {sorted(unknown)}; faces are {FACE_NAMES}")
            for face, tag_id in faces.items():
                if tag_id in by_id or tag_id == self.goal_tag_id:
                    raise ValueError(f"tag id {tag_id} is used twice in the layout")
                by_id[int(tag_id)] = (block, face)
        object.__setattr__(self, "_by_id", by_id)

    @classmethod
    def default(cls, n_blocks: int, goal_tag_id: int | None = None, **kwargs) -> TagLayout:
        """Block ``k`` carries ids ``6k .. 6k + 5`` on faces +z, -z, +x, -x, +y, -y (its top face is ``6k``)."""
        faces = tuple({face: 6 * k + i for i, face in enumerate(FACE_NAMES)} for k in range(n_blocks))
        return cls(block_face_ids=faces, goal_tag_id=goal_tag_id, **kwargs)

    @property
    def n_blocks(self) -> int:
        return len(self.block_face_ids)

    def locate(self, tag_id: int) -> tuple[int, str] | None:
        """``(block index, face)`` that carries ``tag_id``, or None for a tag that is not on a block."""
        return self._by_id.get(int(tag_id))

    def tag_sizes(self) -> dict[int, float]:
        """Sizes of the tags that differ from ``tag_size`` (for the detector)."""
        return {} if self.goal_tag_id is None else {self.goal_tag_id: self.goal_tag_size}

    def world_from_block(self, world_from_tag: np.ndarray, face: str) -> np.ndarray:
        """The block's pose given the pose of the tag on its ``face``."""
        tag_from_block = np.linalg.inv(block_from_tag(face, self.half_size))
        return world_from_tag @ tag_from_block
