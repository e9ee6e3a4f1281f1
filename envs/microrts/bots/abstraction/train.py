"""Train (Java ``ai.abstraction.Train``): produce one unit next to the producer.

The producer picks, among its free neighbour cells scanned up, right, down, left, the one
closest (Manhattan) to a resource when training a harvester, else to an enemy, replacing
the best only on a strictly better score. The MicroLanguage's ``train`` (the Lelis-group
engine's Train) adds a preferred direction that wins whenever its cell is free.
"""

from __future__ import annotations

from ...engine import (
    DIRECTION_DOWN,
    DIRECTION_LEFT,
    DIRECTION_RIGHT,
    DIRECTION_UP,
    TYPE_PRODUCE,
    GameState,
    ResourceUsage,
    Unit,
    UnitAction,
    UnitType,
)
from .abstract_action import AbstractAction

__all__ = ["Train"]


class Train(AbstractAction):
    """Produce one unit of ``utype`` next to the producer; one-shot (complete once tried)."""

    __slots__ = ("utype", "preference", "done")

    def __init__(self, unit: Unit, utype: UnitType, preference: int = -1) -> None:
        super().__init__(unit)
        self.utype = utype
        self.preference = preference  # a direction that always wins when free; -1: none
        self.done = False

    def completed(self, state: GameState) -> bool:  # noqa: D102
        return self.done

    def key(self) -> tuple:  # noqa: D102
        return ("Train", self.utype.id, self.preference, self.done)

    def _score(self, state: GameState, x: int, y: int) -> int:
        distance = 0
        first = True
        if self.utype.can_harvest:
            for o in state.units:
                if o.type.is_resource:
                    d = abs(o.x - x) + abs(o.y - y)
                    if first or d < distance:
                        distance = d
                        first = False
        else:
            me = self.unit.player
            for o in state.units:
                if o.player >= 0 and o.player != me:
                    d = abs(o.x - x) + abs(o.y - y)
                    if first or d < distance:
                        distance = d
                        first = False
        return -distance

    def execute(self, state: GameState, ru: ResourceUsage | None) -> UnitAction | None:  # noqa: D102
        u = self.unit
        x, y = u.x, u.y
        best_dir = -1
        best = -1
        for d, nx, ny, ok in (
            (DIRECTION_UP, x, y - 1, y > 0),
            (DIRECTION_RIGHT, x + 1, y, x < state.width - 1),
            (DIRECTION_DOWN, x, y + 1, y < state.height - 1),
            (DIRECTION_LEFT, x - 1, y, x > 0),
        ):
            if ok and state.free(nx, ny):
                if d == self.preference:
                    score = 1 << 30
                else:
                    score = self._score(state, nx, ny)
                if score > best or best_dir == -1:
                    best = score
                    best_dir = d
        self.done = True
        if best_dir != -1:
            ua = UnitAction(TYPE_PRODUCE, best_dir, unit_type=self.utype)
            if state.is_action_allowed(u, ua):
                return ua
        return None
