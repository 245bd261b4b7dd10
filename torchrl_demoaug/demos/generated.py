"""The "generated successes" demonstration source of the paper's ablation.

Instead of a human demonstration, the agent's own successful episodes seen
so far during training are converted into demonstrations and augmented
exactly like the human one. The learner offers it every batch of finished
episodes and asks it for augmented episodes when it refreshes its demo
buffer.
"""

from __future__ import annotations

from collections import deque

import numpy as np
from tensordict import TensorDict

from torchrl_demoaug.demos.augment import DemoAugmenter
from torchrl_demoaug.demos.convert import episode_to_demonstration
from torchrl_demoaug.demos.format import Demonstration
from torchrl_demoaug.demos.noise import AUTHORS_NOISE, NoiseRanges
from torchrl_demoaug.demos.tracking import PAPER_TRACKING, Tracking
from torchrl_demoaug.envs.core import TaskSimulation


class GeneratedSuccesses:
    """Keeps the ``max_sources`` most recent successful agent episodes and augments them on request.

    ``sim`` is a TaskSimulation of the training task reserved for generation
    (it is reset freely).
    """

    def __init__(
        self,
        sim: TaskSimulation,
        noise: NoiseRanges = AUTHORS_NOISE,
        seed: int | None = None,
        max_sources: int = 16,
        tracking: Tracking = PAPER_TRACKING,
    ):
        self.sim = sim
        self.noise = noise
        self.tracking = tracking
        self.rng = np.random.default_rng(seed)
        self.sources: deque[Demonstration] = deque(maxlen=max_sources)
        self.attempts = 0
        self.successes = 0

    def add_episodes(self, episodes: TensorDict) -> int:
        """Convert the episodes of ``episodes [B, T]`` that end in success into sources; returns how many."""
        final_success = episodes["next", "is_success"][:, -1].reshape(-1).numpy()
        for i in np.flatnonzero(final_success):
            self.sources.append(
                episode_to_demonstration(
                    episodes[int(i)], self.sim.task.name, {"kind": "agent_success"}, self.sim.robot.gripper_step
                )
            )
        return int(final_success.sum())

    def state_dict(self) -> dict:
        """The stored successes and every random stream, so that a resumed run augments as an uninterrupted one."""
        return {
            "sources": list(self.sources),
            "rng": self.rng.bit_generator.state,
            "sim_streams": self.sim.random_state(),
            "attempts": self.attempts,
            "successes": self.successes,
        }

    def load_state_dict(self, state: dict) -> None:
        self.sources = deque(state["sources"], maxlen=self.sources.maxlen)
        self.rng.bit_generator.state = state["rng"]
        if "sim_streams" in state:
            self.sim.load_random_state(state["sim_streams"])
        else:  # a checkpoint from before the sim saved all its streams holds only the world streams
            for rng, saved in zip(self.sim.rngs, state["sim_rngs"], strict=True):
                rng.bit_generator.state = saved
        self.attempts, self.successes = state["attempts"], state["successes"]

    def generate(self, n_success: int, max_attempts: int | None = None) -> TensorDict | None:
        """Up to ``n_success`` successful episodes ``[E, T]`` augmented from one stored success drawn at random.

        None while no successful episode has been offered. Fewer than
        ``n_success`` when ``max_attempts`` runs out (an agent's lucky success
        may augment badly).
        """
        if not self.sources:
            return None
        demo = self.sources[int(self.rng.integers(len(self.sources)))]
        augmenter = DemoAugmenter(self.sim, demo, self.noise, seed=int(self.rng.integers(2**63)), tracking=self.tracking)
        episodes = augmenter.collect(n_success, max_attempts)
        self.attempts += augmenter.attempts
        self.successes += augmenter.successes
        return episodes
