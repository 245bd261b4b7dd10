"""Push one cube to a goal on the table (panda-gym PandaPush, fingers free as in the paper)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from torchrl_demoaug.sim.mjcf import ObjectSpec
from torchrl_demoaug.tasks.base import CUBE_HALF_SIZE, Task, xy_uniform


@dataclass(frozen=True)
class Push(Task):
    name: str = "push"
    objects: tuple[ObjectSpec, ...] = (ObjectSpec("object0", mass=1.0, rgba=(0.1, 0.55, 0.9, 1.0)),)
    max_episode_steps: int = 50
    distance_threshold: float = 0.05

    def sample(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        start = np.array([[*xy_uniform(rng), CUBE_HALF_SIZE]])
        goal = np.array([[*xy_uniform(rng), CUBE_HALF_SIZE]])
        return start, goal
