"""What a task is: its blocks, how starts and goals are drawn, and when it is solved.

A task knows nothing of the robot or of MuJoCo beyond the blocks it asks
for; reward and success are pure functions of achieved and desired goals so
that hindsight relabelling can call them on any batch (numpy or torch).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from torchrl_demoaug.sim.mjcf import ObjectSpec

CUBE_HALF_SIZE = 0.02
OBJECT_XY_RANGE = 0.15  # object starts and goals: U(-0.15, 0.15) on x and y (panda-gym)


def _norm_last(x):
    if isinstance(x, torch.Tensor):
        return torch.linalg.vector_norm(x, dim=-1)
    # What np.linalg.norm computes for real input, without its dispatch (every env step calls this).
    return np.sqrt(np.add.reduce(x * x, axis=-1))


@dataclass(frozen=True)
class Task:
    """Base class: subclasses set the fields and implement ``sample``."""

    name: str
    objects: tuple[ObjectSpec, ...]
    max_episode_steps: int
    distance_threshold: float
    # Draw again when the blocks already lie on their goals (the paper's code does,
    # so that no episode is a free success; panda-gym does not).
    redraw_solved_starts: bool = False

    # The achieved goal is where the blocks are; Reach overrides it to be the end effector.
    achieved_is_end_effector = False

    @property
    def targets(self) -> tuple[ObjectSpec, ...]:
        """One goal marker per goal: by default one per block."""
        return self.objects

    @property
    def goal_dim(self) -> int:
        return 3 * len(self.targets)

    def sample(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Draw ``(object_starts [n_obj, 3], goals [n_targets, 3])`` for one episode."""
        raise NotImplementedError

    def draw_episode(self, rng: np.random.Generator, max_draws: int = 1000) -> tuple[np.ndarray, np.ndarray]:
        """``sample``, drawn again while the episode would already be solved if ``redraw_solved_starts``."""
        for _ in range(max_draws):
            starts, goals = self.sample(rng)
            if not self.redraw_solved_starts or self.achieved_is_end_effector:
                return starts, goals
            if not self.is_success(starts.reshape(-1), goals.reshape(-1)):
                return starts, goals
        raise RuntimeError(f"{self.name}: {max_draws} draws in a row were already solved; is the goal range empty?")

    def object_distances(self, achieved_goal, desired_goal):
        """Distance of every block (or the end effector) to its own goal: ``[..., n_targets]``."""
        shape = (*achieved_goal.shape[:-1], len(self.targets), 3)
        return _norm_last(achieved_goal.reshape(shape) - desired_goal.reshape(shape))

    def is_success(self, achieved_goal, desired_goal):
        """True where EVERY block is within ``distance_threshold`` of its goal: ``[...]`` bool."""
        close = self.object_distances(achieved_goal, desired_goal) < self.distance_threshold
        return close.all(-1) if isinstance(close, torch.Tensor) else close.all(axis=-1)

    def compute_reward(self, achieved_goal, desired_goal):
        """Sparse reward: 0 on success, -1 otherwise (float32, shape ``[...]``)."""
        return self.reward_of(self.is_success(achieved_goal, desired_goal))

    @staticmethod
    def reward_of(success):
        """The sparse reward of success flags (for a caller that has them already)."""
        if isinstance(success, torch.Tensor):
            return success.to(torch.float32) - 1.0
        return success.astype(np.float32) - 1.0


def xy_uniform(rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(-OBJECT_XY_RANGE, OBJECT_XY_RANGE, size=2)
