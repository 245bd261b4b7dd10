"""Stack two cubes at a goal (panda-gym PandaStack, with the paper's success
rule: EACH cube within 4 cm of its own target)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from torchrl_demoaug.sim.mjcf import ObjectSpec
from torchrl_demoaug.tasks.base import CUBE_HALF_SIZE, Task, xy_uniform


@dataclass(frozen=True)
class Stack(Task):
    name: str = "stack"
    objects: tuple[ObjectSpec, ...] = (
        ObjectSpec("object0", mass=2.0, rgba=(0.1, 0.55, 0.9, 1.0)),  # bottom block
        ObjectSpec("object1", mass=1.0, rgba=(0.1, 0.8, 0.3, 1.0)),  # top block
    )
    max_episode_steps: int = 100
    distance_threshold: float = 0.04

    def sample(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        # As panda-gym: the top block starts 4 cm up and drops; no minimum
        # separation between the blocks is enforced.
        bottom = [*xy_uniform(rng), CUBE_HALF_SIZE]
        top = [*xy_uniform(rng), 3 * CUBE_HALF_SIZE]
        goal_xy = xy_uniform(rng)
        goals = [[*goal_xy, CUBE_HALF_SIZE], [*goal_xy, 3 * CUBE_HALF_SIZE]]
        return np.array([bottom, top]), np.array(goals)
