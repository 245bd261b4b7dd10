"""Offscreen frames of one world, for either physics backend: one MuJoCo renderer per frame size."""

from __future__ import annotations

import mujoco
import numpy as np


class FrameRenderers:
    """MuJoCo renderers of ``model``, made on first use for each frame size and kept (an OpenGL
    context is slow to make)."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self._by_size: dict[tuple[int, int], mujoco.Renderer] = {}

    def frame(self, data: mujoco.MjData, camera: str, width: int, height: int) -> np.ndarray:
        """RGB frame ``[height, width, 3]`` (uint8) of ``data`` from ``camera``."""
        renderer = self._by_size.get((width, height))
        if renderer is None:
            renderer = mujoco.Renderer(self.model, height=height, width=width)
            self._by_size[(width, height)] = renderer
        renderer.update_scene(data, camera=camera)
        return renderer.render()

    def close(self) -> None:
        for renderer in self._by_size.values():
            renderer.close()
        self._by_size.clear()
