"""The quick check after a recording: what share of episodes generated from the new demo succeed."""

from __future__ import annotations

from torchrl_demoaug.demos.augment import DemoAugmenter
from torchrl_demoaug.demos.format import Demonstration
from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.tasks import make_task


def augmentation_success(
    demo: Demonstration, episodes: int = 64, num_worlds: int = 32, seed: int = 0
) -> tuple[int, int]:
    """``(successes, attempts)`` over at least ``episodes`` generated episodes (whole batches of ``num_worlds``)."""
    if episodes < 1:
        raise ValueError(f"the check needs at least one episode, got {episodes}")
    sim = TaskSimulation(make_task(demo.task), num_worlds=min(num_worlds, episodes), seed=seed)
    try:
        augmenter = DemoAugmenter(sim, demo, seed=seed)
        while augmenter.attempts < episodes:
            augmenter.run_batch()
    finally:
        sim.close()
    return augmenter.successes, augmenter.attempts
