"""Move the end effector to a point in the air (panda-gym PandaReach, fingers free).

Not one of the paper's tasks: the quickest sparse-reward goal task, used to
check that the learner learns (tests, CI) in minutes on a laptop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from torchrl_demoaug.sim.mjcf import ObjectSpec
from torchrl_demoaug.tasks.base import Task, xy_uniform

GOAL_HEIGHT_RANGE = 0.3  # panda-gym: goal z ~ U(0, 0.3)


@dataclass(frozen=True)
class Reach(Task):
    name: str = "reach"
    objects: tuple[ObjectSpec, ...] = ()
    max_episode_steps: int = 50
    distance_threshold: float = 0.05
    achieved_is_end_effector = True

    @property
    def targets(self) -> tuple[ObjectSpec, ...]:
        return (ObjectSpec("ee", mass=0.0, rgba=(0.9, 0.2, 0.2, 1.0)),)

    def sample(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        goal = np.array([[*xy_uniform(rng), rng.uniform(0.0, GOAL_HEIGHT_RANGE)]])
        return np.zeros((0, 3)), goal
