"""Front ends over the batched task simulation: TorchRL and Gymnasium."""

from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.envs.torchrl_env import PandaEnv


def make_env(task: str, num_worlds: int = 1, seed: int | None = None, backend: str = "mujoco", **kwargs) -> PandaEnv:
    """A batched TorchRL env of ``task`` ("push", "pick_and_place" or "stack"), its worlds stepped by
    ``backend``: "mujoco" (C MuJoCo) or "warp" (MuJoCo Warp, ``pip install -e '.[warp]'``)."""
    return PandaEnv(task, num_worlds=num_worlds, seed=seed, backend=backend, **kwargs)


__all__ = ["PandaEnv", "TaskSimulation", "make_env"]
