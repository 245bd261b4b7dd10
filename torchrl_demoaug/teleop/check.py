"""The quick check after a recording: what share of episodes generated from the new demo succeed."""

from __future__ import annotations

from torchrl_demoaug.demos.augment import DemoAugmenter, augmenter_for
from torchrl_demoaug.demos.format import Demonstration


def augmentation_success(
    demo: Demonstration, episodes: int = 64, num_worlds: int = 32, seed: int = 0
) -> DemoAugmenter:
    """The augmenter after at least ``episodes`` generated episodes (whole batches of ``num_worlds``),
    its simulation closed: read ``successes``, ``attempts`` and ``success_share`` from it."""
    if episodes < 1:
        raise ValueError(f"the check needs at least one episode, got {episodes}")
    with augmenter_for(demo, num_worlds=min(num_worlds, episodes), seed=seed) as augmenter:
        augmenter.attempt(episodes)
    return augmenter
