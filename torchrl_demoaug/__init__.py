"""torchrl-demoaug: learn manipulation from a single augmented demonstration."""

import os

# Headless machines render offscreen through EGL unless told otherwise; this
# must be decided before mujoco is first imported.
if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

from torchrl_demoaug.envs.gym_env import register_gym_envs

register_gym_envs()

__version__ = "0.1.0"
