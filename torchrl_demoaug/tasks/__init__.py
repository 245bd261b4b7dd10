"""The tasks by name: the paper's three, and Reach for quick learning checks."""

from torchrl_demoaug.tasks.base import Task
from torchrl_demoaug.tasks.pick_and_place import PickAndPlace
from torchrl_demoaug.tasks.push import Push
from torchrl_demoaug.tasks.reach import Reach
from torchrl_demoaug.tasks.stack import Stack

TASKS: dict[str, type[Task]] = {"reach": Reach, "push": Push, "pick_and_place": PickAndPlace, "stack": Stack}


def make_task(name: str, redraw_solved_starts: bool = False) -> Task:
    try:
        return TASKS[name](redraw_solved_starts=redraw_solved_starts)
    except KeyError:
        raise ValueError(f"unknown task {name!r}; known tasks: {', '.join(sorted(TASKS))}") from None


__all__ = ["TASKS", "PickAndPlace", "Push", "Reach", "Stack", "Task", "make_task"]
