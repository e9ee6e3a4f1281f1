"""Harvest (Java ``ai.abstraction.Harvest``): gather from a resource for a base."""

from __future__ import annotations

from ...engine import (
    TYPE_HARVEST,
    TYPE_RETURN,
    GameState,
    ResourceUsage,
    Unit,
    UnitAction,
)
from .abstract_action import AbstractAction, adjacent_direction
from .pathfinding import find_path_in_range

__all__ = ["Harvest"]


class Harvest(AbstractAction):
    """Gather from ``target`` and deliver to ``base``, one trip at a time.

    Empty-handed, the unit walks next to the resource and harvests; carrying, it walks
    next to the base and returns. Complete when the resource (empty-handed) or the base
    (carrying) is gone.
    """

    __slots__ = ("target", "base")

    def __init__(self, unit: Unit, target: Unit | None, base: Unit | None) -> None:
        super().__init__(unit)
        self.target = target
        self.base = base

    def completed(self, state: GameState) -> bool:  # noqa: D102
        ref = self.base if self.unit.resources > 0 else self.target
        return ref is None or not state.contains(ref)

    def key(self) -> tuple:  # noqa: D102
        t, b = self.target, self.base
        return ("Harvest", -1 if t is None else t.id, -1 if b is None else b.id)

    def execute(self, state: GameState, ru: ResourceUsage | None) -> UnitAction | None:  # noqa: D102
        u = self.unit
        if u.resources == 0:
            ref, kind = self.target, TYPE_HARVEST
        else:
            ref, kind = self.base, TYPE_RETURN
        if ref is None:
            return None
        move = find_path_in_range(state, u, ref.x + ref.y * state.width, 1, ru)
        if move is not None:
            return move if state.is_action_allowed(u, move) else None
        d = adjacent_direction(u.x, u.y, ref.x, ref.y)
        if d < 0:
            return None
        return UnitAction(kind, d)
