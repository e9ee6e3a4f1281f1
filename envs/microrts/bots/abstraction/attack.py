"""Attack and Idle (Java ``ai.abstraction.Attack``, ``Idle``): the fighting actions.

Attack pursues one target until it is gone; Idle holds position and hits whatever enemy
comes in range.
"""

from __future__ import annotations

from ...engine import TYPE_ATTACK_LOCATION, GameState, ResourceUsage, Unit, UnitAction
from .abstract_action import AbstractAction
from .pathfinding import find_path_in_range

__all__ = ["Attack", "Idle"]


class Attack(AbstractAction):
    """Attack ``target`` when in range, else approach it; complete when it is gone."""

    __slots__ = ("target",)

    def __init__(self, unit: Unit, target: Unit) -> None:
        super().__init__(unit)
        self.target = target

    def completed(self, state: GameState) -> bool:  # noqa: D102
        return not state.contains(self.target)

    def key(self) -> tuple:  # noqa: D102
        return ("Attack", self.target.id)

    def execute(self, state: GameState, ru: ResourceUsage | None) -> UnitAction | None:  # noqa: D102
        u, t = self.unit, self.target
        dx, dy = t.x - u.x, t.y - u.y
        r = u.type.attack_range
        if dx * dx + dy * dy <= r * r:
            return UnitAction(TYPE_ATTACK_LOCATION, -1, t.x, t.y)
        move = find_path_in_range(state, u, t.x + t.y * state.width, r, ru)
        if move is not None and state.is_action_allowed(u, move):
            return move
        return None


class Idle(AbstractAction):
    """Hold position, attacking the first enemy (unit-list order) within range; never completes."""

    __slots__ = ()

    def completed(self, state: GameState) -> bool:  # noqa: D102
        return False

    def key(self) -> tuple:  # noqa: D102
        return ("Idle",)

    def execute(self, state: GameState, ru: ResourceUsage | None) -> UnitAction | None:  # noqa: D102
        u = self.unit
        if not u.type.can_attack:
            return None
        r2 = u.type.attack_range * u.type.attack_range
        for t in state.units:
            if t.player != -1 and t.player != u.player:
                dx, dy = t.x - u.x, t.y - u.y
                if dx * dx + dy * dy <= r2:
                    return UnitAction(TYPE_ATTACK_LOCATION, -1, t.x, t.y)
        return None
