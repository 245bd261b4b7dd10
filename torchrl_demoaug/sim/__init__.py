"""Physics layer: MJCF composition and N MuJoCo worlds stepped together (C MuJoCo or MuJoCo Warp)."""

import importlib.util

from torchrl_demoaug.sim.mjcf import MJCF_DIR, ObjectSpec, build_model
from torchrl_demoaug.sim.worlds import BatchedWorlds

PHYSICS_BACKENDS = ("mujoco", "warp")


def check_backend(backend: str) -> None:
    """Raise, naming the fix, unless ``backend`` is a physics backend that can run here."""
    if backend not in PHYSICS_BACKENDS:
        raise ValueError(f"backend={backend!r} is not a physics backend; use one of {', '.join(PHYSICS_BACKENDS)}")
    if backend == "warp" and importlib.util.find_spec("mujoco_warp") is None:
        raise RuntimeError("backend=warp needs mujoco-warp, which is not installed: pip install -e '.[warp]'")


def make_worlds(backend: str, model, num_worlds: int, tracked_site: str, n_substeps: int, num_threads=None,
                tracked_bodies=(), device: str = "cpu"):
    """``num_worlds`` worlds of ``model`` stepped by ``backend``: ``BatchedWorlds`` (C MuJoCo, on the CPU
    whatever ``device`` says) or ``WarpWorlds`` (MuJoCo Warp on the Warp ``device``); one face."""
    check_backend(backend)
    if backend == "mujoco":
        return BatchedWorlds(model, num_worlds, tracked_site, n_substeps, num_threads, tracked_bodies=tracked_bodies)
    from torchrl_demoaug.sim.warp_worlds import WarpWorlds

    return WarpWorlds(model, num_worlds, tracked_site, n_substeps, num_threads, tracked_bodies=tracked_bodies,
                      device=device)


__all__ = ["MJCF_DIR", "PHYSICS_BACKENDS", "BatchedWorlds", "ObjectSpec", "build_model", "check_backend", "make_worlds"]
