"""The camera's digital twin: the project's table scene with tag-labelled blocks, rendered by MuJoCo.

A render-only model, composed at run time with ``MjSpec`` from mjcf/scene.xml
(table, lights), so the sim tasks' physics files stay untouched: each block is
a mocap box whose cube texture carries one tag per face, generated with
OpenCV (perception.tag_images) and handed to MuJoCo as pixel data; flat tags
(a goal or calibration marker) are thin boxes with a tag on top; the camera is
a mocap body too. The robot is not drawn: the twin shows what the perception
must find, not what could hide it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import mujoco
import numpy as np

from torchrl_demoaug.perception.cube_tags import TagLayout
from torchrl_demoaug.perception.intrinsics import CameraIntrinsics
from torchrl_demoaug.perception.tag_images import BLACK_SQUARE_FRACTION, tag_image
from torchrl_demoaug.perception.transforms import MUJOCO_FROM_OPENCV_CAMERA, invert_transform, quat_from_rotation
from torchrl_demoaug.sim.mjcf import MJCF_DIR

# MuJoCo's cube texture takes its six images in this order and puts them on
# these block faces (measured, MuJoCo 4.0.1) ...
_TEXTURE_FACE_ORDER = ("+x", "-x", "+y", "-y", "+z", "-z")
# ... each turned in its plane; these quarter turns (np.rot90) of the tag image
# give the tag the orientation of perception.cube_tags' face convention
# (checked by tests/test_perception.py, which reads every face back).
_QUARTER_TURNS = {"+x": 1, "-x": 3, "+y": 2, "-y": 0, "+z": 0, "-z": 2}
FLAT_TAG_THICKNESS = 0.001
_CAMERA = "twin_camera"


def _cube_texture(face_ids: Mapping[str, int], pixels_per_cell: int) -> np.ndarray:
    """Six stacked RGB face images [6 * side, side, 3]; faces without a tag are white."""
    side = 10 * pixels_per_cell
    faces = []
    for face in _TEXTURE_FACE_ORDER:
        if face in face_ids:
            image = np.rot90(tag_image(face_ids[face], pixels_per_cell), _QUARTER_TURNS[face])
        else:
            image = np.full((side, side), 255, np.uint8)
        faces.append(np.repeat(image[:, :, None], 3, axis=2))
    return np.ascontiguousarray(np.concatenate(faces, axis=0))


def flat_tag_frame(tag_size: float) -> np.ndarray:
    """``body_from_tag`` of a flat tag: the tag lies on the body's top face, facing +z."""
    transform = np.eye(4)
    transform[:3, :3] = np.diag([1.0, -1.0, -1.0])  # the +z face's tag axes (cube_tags convention)
    transform[2, 3] = FLAT_TAG_THICKNESS / 2
    return transform


def tag_lying_on_table(x: float, y: float, yaw: float = 0.0, table_z: float = 0.0) -> np.ndarray:
    """``world_from_tag`` of a tag lying face up on the table, its top edge towards world +y rotated by ``yaw``."""
    c, s = np.cos(yaw), np.sin(yaw)
    transform = np.eye(4)
    transform[:3, :3] = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ np.diag([1.0, -1.0, -1.0])
    transform[:3, 3] = (x, y, table_z + FLAT_TAG_THICKNESS)
    return transform


def _set_mocap(data: mujoco.MjData, mocap_id: int, world_from_body: np.ndarray) -> None:
    data.mocap_pos[mocap_id] = world_from_body[:3, 3]
    data.mocap_quat[mocap_id] = quat_from_rotation(world_from_body[:3, :3])


class TagScene:
    """Renders the table, the tagged blocks of ``layout`` and the flat tags ``flat_tags`` (id -> size).

    ``render`` places everything for one frame: the camera by its OpenCV pose
    ``world_from_camera`` (z forward, y down), block ``k`` at
    ``world_from_blocks[k]``, a flat tag by the pose of the tag itself
    (``world_from_tag``, see ``tag_lying_on_table``); flat tags not given are
    kept out of sight.
    """

    def __init__(
        self,
        layout: TagLayout,
        intrinsics: CameraIntrinsics,
        flat_tags: Mapping[int, float] | None = None,
        pixels_per_cell: int = 16,
    ):
        if not intrinsics.is_centred_pinhole:
            raise ValueError(
                f"a MuJoCo camera has square pixels, a centred principal point and no distortion: {intrinsics}"
            )
        self.layout = layout
        self.intrinsics = intrinsics
        self.flat_tags = dict(flat_tags or {})
        spec = mujoco.MjSpec.from_file(str(MJCF_DIR / "scene.xml"))
        spec.visual.global_.offwidth = max(spec.visual.global_.offwidth, intrinsics.width)
        spec.visual.global_.offheight = max(spec.visual.global_.offheight, intrinsics.height)
        for k, face_ids in enumerate(layout.block_face_ids):
            size = [layout.half_size] * 3
            self._add_textured_box(spec, f"block{k}", face_ids, size, pixels_per_cell)
        for tag_id, tag_size in self.flat_tags.items():
            half_edge = tag_size / BLACK_SQUARE_FRACTION / 2
            size = [half_edge, half_edge, FLAT_TAG_THICKNESS / 2]
            self._add_textured_box(spec, f"tag{tag_id}", {"+z": tag_id}, size, pixels_per_cell)
        camera_body = spec.worldbody.add_body(name=_CAMERA, mocap=True)
        camera_body.add_camera(name=_CAMERA, fovy=intrinsics.vertical_fov_degrees)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self._block_mocap = [self.model.body(f"block{k}").mocapid[0] for k in range(layout.n_blocks)]
        self._tag_mocap = {tag_id: self.model.body(f"tag{tag_id}").mocapid[0] for tag_id in self.flat_tags}
        self._camera_mocap = self.model.body(_CAMERA).mocapid[0]
        self._renderer = mujoco.Renderer(self.model, height=intrinsics.height, width=intrinsics.width)

    @staticmethod
    def _add_textured_box(spec: mujoco.MjSpec, name: str, face_ids, size, pixels_per_cell: int) -> None:
        pixels = _cube_texture(face_ids, pixels_per_cell)
        side = pixels.shape[1]
        texture = spec.add_texture(name=name, type=mujoco.mjtTexture.mjTEXTURE_CUBE, width=side, height=6 * side)
        texture.nchannel = 3
        texture.data = pixels.tobytes()
        material = spec.add_material(name=name, specular=0.0, shininess=0.0, reflectance=0.0)
        material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = name
        body = spec.worldbody.add_body(name=name, mocap=True, pos=[0.0, 0.0, -10.0])
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=size, material=name, contype=0, conaffinity=0)

    def render(
        self,
        world_from_camera: np.ndarray,
        world_from_blocks: Sequence[np.ndarray],
        world_from_flat_tags: Mapping[int, np.ndarray] | None = None,
    ) -> np.ndarray:
        """One RGB frame ``[height, width, 3]`` (uint8)."""
        if len(world_from_blocks) != self.layout.n_blocks:
            raise ValueError(f"expected {self.layout.n_blocks} block poses, got {len(world_from_blocks)}")
        data = self.data
        camera_body = world_from_camera.copy()
        camera_body[:3, :3] = world_from_camera[:3, :3] @ MUJOCO_FROM_OPENCV_CAMERA
        _set_mocap(data, self._camera_mocap, camera_body)
        for mocap_id, pose in zip(self._block_mocap, world_from_blocks):
            _set_mocap(data, mocap_id, pose)
        placed = world_from_flat_tags or {}
        for tag_id, mocap_id in self._tag_mocap.items():
            if tag_id in placed:
                body_from_tag = flat_tag_frame(self.flat_tags[tag_id])
                _set_mocap(data, mocap_id, placed[tag_id] @ invert_transform(body_from_tag))
            else:
                data.mocap_pos[mocap_id] = (0.0, 0.0, -10.0)  # under the floor
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_camlight(self.model, data)  # camera poses are not part of mj_kinematics
        self._renderer.update_scene(data, camera=_CAMERA)
        return self._renderer.render()

    def close(self) -> None:
        self._renderer.close()
