"""Where the user watches the sim: the MuJoCo viewer when a display exists, else the web page (webxr.py)."""

from __future__ import annotations

import os

from torchrl_demoaug.envs.core import TaskSimulation


def has_display() -> bool:
    """An X11 or Wayland display to open a window on."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class MujocoViewer:
    """MuJoCo's passive viewer on the recorder's world, refreshed every tick."""

    def __init__(self, sim: TaskSimulation):
        import mujoco.viewer  # imported here: it needs a display, and the recorder must run without one

        self.viewer = mujoco.viewer.launch_passive(sim.model, sim.worlds.datas[0])

    def publish(self, scene: dict) -> None:
        if self.viewer.is_running():
            self.viewer.sync()

    @property
    def closed(self) -> bool:
        return not self.viewer.is_running()

    def close(self) -> None:
        self.viewer.close()
