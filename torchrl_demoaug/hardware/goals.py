"""Where the blocks must go: fixed in the config, or read from a goal tag lying on the table.

A goal tag marks the goal's x, y; the heights are the task's: a block's
half size above the table (push, and pick-and-place with ``lift`` = 0), the
second block of a stack one block higher, plus ``lift`` for a goal in the air.
The tag's measured height is not used: it lies on the table, and the table is
z = 0.
"""

from __future__ import annotations

import numpy as np

from torchrl_demoaug.tasks import Task


class FixedGoals:
    def __init__(self, task: Task, goals):
        goals = np.asarray(goals, dtype=np.float64)
        if goals.shape != (len(task.objects), 3):
            raise ValueError(
                f"task {task.name!r} needs goals of shape [{len(task.objects)}, 3], got {list(goals.shape)}"
            )
        self._goals = goals
        self.tag_id = None

    def goals(self, world_from_goal_tag: np.ndarray | None) -> np.ndarray:
        return self._goals.copy()


class GoalTag:
    def __init__(self, task: Task, tag_id: int, half_size: float, lift: float = 0.0):
        self.tag_id = int(tag_id)
        n = len(task.objects)
        self._heights = half_size * (2 * np.arange(n) + 1) + lift  # blocks stacked bottom to top

    def goals(self, world_from_goal_tag: np.ndarray | None) -> np.ndarray:
        if world_from_goal_tag is None:
            raise ValueError(f"the goal tag {self.tag_id} was not seen")
        x, y = world_from_goal_tag[:2, 3]
        return np.stack([[x, y, z] for z in self._heights])
