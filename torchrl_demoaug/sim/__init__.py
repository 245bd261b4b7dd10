"""Physics layer: MJCF composition and N MuJoCo worlds stepped together."""

from torchrl_demoaug.sim.mjcf import MJCF_DIR, ObjectSpec, build_model
from torchrl_demoaug.sim.worlds import BatchedWorlds

__all__ = ["MJCF_DIR", "BatchedWorlds", "ObjectSpec", "build_model"]
