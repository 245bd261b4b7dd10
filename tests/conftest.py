import os

# Offscreen rendering without a display; wandb never reaches the network in tests.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("WANDB_MODE", "offline")
