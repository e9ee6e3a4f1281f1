"""Move (Java ``ai.abstraction.Move``): walk to a cell by A*."""

from __future__ import annotations

from ...engine import GameState, ResourceUsage, Unit, UnitAction
from .abstract_action import AbstractAction
from .pathfinding import find_path_in_range

__all__ = ["Move"]


class Move(AbstractAction):
    """Walk to ``(x, y)`` by A*; complete when the unit stands there."""

    __slots__ = ("x", "y")

    def __init__(self, unit: Unit, x: int, y: int) -> None:
        super().__init__(unit)
        self.x = x
        self.y = y

    def completed(self, state: GameState) -> bool:  # noqa: D102
        return self.unit.x == self.x and self.unit.y == self.y

    def key(self) -> tuple:  # noqa: D102
        return ("Move", self.x, self.y)

    def execute(self, state: GameState, ru: ResourceUsage | None) -> UnitAction | None:  # noqa: D102
        move = find_path_in_range(
            state, self.unit, self.x + self.y * state.width, 0, ru
        )
        if move is not None and state.is_action_allowed(self.unit, move):
            return move
        return None
