"""Pick one cube up and place it at a goal that is in the air in 70% of episodes
(panda-gym PandaPickAndPlace)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from torchrl_demoaug.sim.mjcf import ObjectSpec
from torchrl_demoaug.tasks.base import CUBE_HALF_SIZE, Task, xy_uniform


@dataclass(frozen=True)
class PickAndPlace(Task):
    name: str = "pick_and_place"
    objects: tuple[ObjectSpec, ...] = (ObjectSpec("object0", mass=1.0, rgba=(0.1, 0.55, 0.9, 1.0)),)
    max_episode_steps: int = 50
    distance_threshold: float = 0.05
    max_goal_height: float = 0.2
    goal_on_table_share: float = 0.3

    def sample(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        start = np.array([[*xy_uniform(rng), CUBE_HALF_SIZE]])
        goal_xy = xy_uniform(rng)
        height = rng.uniform(0.0, self.max_goal_height)
        if rng.random() < self.goal_on_table_share:
            height = 0.0
        goal = np.array([[*goal_xy, CUBE_HALF_SIZE + height]])
        return start, goal
