"""Build (Java ``ai.abstraction.Build``): a worker walks to a site and builds there."""

from __future__ import annotations

from ...engine import TYPE_PRODUCE, GameState, ResourceUsage, Unit, UnitAction, UnitType
from .abstract_action import AbstractAction, adjacent_direction
from .pathfinding import find_path_in_range

__all__ = ["Build"]


class Build(AbstractAction):
    """Walk next to ``(x, y)`` and produce a ``utype`` there; complete when any unit is there."""

    __slots__ = ("utype", "x", "y")

    def __init__(self, unit: Unit, utype: UnitType, x: int, y: int) -> None:
        super().__init__(unit)
        self.utype = utype
        self.x = x
        self.y = y

    def completed(self, state: GameState) -> bool:  # noqa: D102
        return state.unit_at(self.x, self.y) is not None

    def key(self) -> tuple:  # noqa: D102
        return ("Build", self.utype.id, self.x, self.y)

    def execute(self, state: GameState, ru: ResourceUsage | None) -> UnitAction | None:  # noqa: D102
        u = self.unit
        move = find_path_in_range(state, u, self.x + self.y * state.width, 1, ru)
        if move is not None:
            return move if state.is_action_allowed(u, move) else None
        d = adjacent_direction(u.x, u.y, self.x, self.y)
        if d < 0:
            return None
        ua = UnitAction(TYPE_PRODUCE, d, unit_type=self.utype)
        return ua if state.is_action_allowed(u, ua) else None
