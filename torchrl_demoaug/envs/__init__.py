"""Front ends over the batched task simulation: TorchRL and Gymnasium."""

from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.envs.torchrl_env import PandaEnv


def make_env(task: str, num_worlds: int = 1, seed: int | None = None, **kwargs) -> PandaEnv:
    """A batched TorchRL env of ``task`` ("push", "pick_and_place" or "stack")."""
    return PandaEnv(task, num_worlds=num_worlds, seed=seed, **kwargs)


__all__ = ["PandaEnv", "TaskSimulation", "make_env"]
