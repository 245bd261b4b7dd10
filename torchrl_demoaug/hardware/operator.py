"""The person at the robot: asked before anything moves, told what went wrong.

``ConsoleOperator`` asks on the terminal. ``TwinOperator`` stands in for the
person in a digital twin: it says yes, and between episodes rearranges the
twin's blocks as a person would.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol


class Operator(Protocol):
    def confirm_start(self, plan: str) -> bool:
        """The blocks are arranged and the robot may go to its start pose as ``plan`` says: True means go."""
        ...

    def confirm_recovery(self, error: str) -> bool:
        """The robot stopped on ``error``: True means clear it and carry on."""
        ...

    def tell(self, message: str) -> None: ...


class ConsoleOperator:
    def __init__(self, input_function: Callable[[str], str] = input, print_function: Callable[[str], None] = print):
        self._input = input_function
        self._print = print_function

    def _ask(self, question: str) -> bool:
        try:
            answer = self._input(f"{question}\nType 'yes' to go, anything else to stop: ")
        except EOFError:  # no terminal to answer from: never move
            return False
        return answer.strip().lower() == "yes"

    def confirm_start(self, plan: str) -> bool:
        return self._ask(f"Arrange the blocks (and the goal tag) on the table. Then:\n{plan}")

    def confirm_recovery(self, error: str) -> bool:
        return self._ask(f"The robot stopped: {error}\nCheck the cell; clear the error and continue?")

    def tell(self, message: str) -> None:
        self._print(message)


class TwinOperator:
    """Says yes to everything; before each start it calls ``rearrange`` to place the twin's blocks anew."""

    def __init__(self, rearrange: Callable[[], None] | None = None):
        self.rearrange = rearrange
        self.plans: list[str] = []
        self.errors: list[str] = []
        self.messages: list[str] = []

    def confirm_start(self, plan: str) -> bool:
        self.plans.append(plan)
        if self.rearrange is not None:
            self.rearrange()
        return True

    def confirm_recovery(self, error: str) -> bool:
        self.errors.append(error)
        return True

    def tell(self, message: str) -> None:
        self.messages.append(message)
