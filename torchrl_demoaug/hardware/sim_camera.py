"""A camera source that renders the digital twin (tag_scene.TagScene) wherever the twin says things are."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from torchrl_demoaug.hardware.camera import Frame
from torchrl_demoaug.hardware.tag_scene import TagScene
from torchrl_demoaug.perception.intrinsics import CameraIntrinsics


@dataclass(frozen=True)
class TwinView:
    """Where the camera, the blocks and the flat tags are at the moment of a frame."""

    world_from_camera: np.ndarray
    world_from_blocks: list[np.ndarray]
    world_from_flat_tags: dict[int, np.ndarray] = field(default_factory=dict)
    time: float = 0.0


class SimulatedCamera:
    """Renders ``scene`` as seen at ``view()``: the twin (twins.py) supplies the poses, the scene the pixels."""

    def __init__(self, scene: TagScene, view: Callable[[], TwinView]):
        self.scene = scene
        self.view = view

    @property
    def intrinsics(self) -> CameraIntrinsics:
        return self.scene.intrinsics

    def read(self) -> Frame:
        view = self.view()
        rgb = self.scene.render(view.world_from_camera, view.world_from_blocks, view.world_from_flat_tags)
        return Frame(rgb=rgb, timestamp=view.time)

    def close(self) -> None:
        self.scene.close()
