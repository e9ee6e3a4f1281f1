"""Action legality (Java ``Unit.getUnitActions`` / ``canExecuteAction``) as a mixin.

:class:`~innatecoder.envs.microrts.engine.state.GameState` inherits these methods; they
read the board but never change it.
"""

from __future__ import annotations

from collections.abc import Callable

from .actions import (
    DIRECTION_OFFSET_X,
    DIRECTION_OFFSET_Y,
    HARVESTS,
    MOVES,
    RETURNS,
    TYPE_ATTACK_LOCATION,
    TYPE_HARVEST,
    TYPE_MOVE,
    TYPE_NONE,
    TYPE_PRODUCE,
    TYPE_RETURN,
    UnitAction,
)
from .units import Unit
from .usage import action_claim

__all__ = ["ActionRules"]


class ActionRules:
    """Legality queries over a game state (mixed into ``GameState``)."""

    __slots__ = ()

    width: int
    height: int
    terrain: bytes
    banks: list[int]
    units: list[Unit]
    _grid: list[Unit | None]
    _reserved: dict[int, int]
    _reserved_cost: list[int]

    physically_free: Callable[[int, int], bool]

    def can_execute(self, unit: Unit, action: UnitAction) -> bool:
        """Java ``Unit.canExecuteAction``: is ``action`` legal for ``unit`` right now.

        Legality looks at terrain, units and the *current* bank; pending reservations
        are not considered here (they are handled as conflicts when issuing).
        """
        t = action.type
        if t == TYPE_NONE:
            return True
        ut = unit.type
        w = self.width
        if t == TYPE_ATTACK_LOCATION:
            if not ut.can_attack:
                return False
            tx, ty = action.x, action.y
            if not (0 <= tx < w and 0 <= ty < self.height):
                return False
            other = self._grid[tx + ty * w]
            if other is None or other.player < 0 or other.player == unit.player:
                return False
            dx, dy = tx - unit.x, ty - unit.y
            if ut.attack_range == 1:
                return dx * dx + dy * dy == 1
            return dx * dx + dy * dy <= ut.attack_range * ut.attack_range
        d = action.parameter
        if not 0 <= d <= 3:
            return False
        tx = unit.x + DIRECTION_OFFSET_X[d]
        ty = unit.y + DIRECTION_OFFSET_Y[d]
        if not (0 <= tx < w and 0 <= ty < self.height):
            return False
        pos = tx + ty * w
        other = self._grid[pos]
        if t == TYPE_MOVE:
            return ut.can_move and other is None and not self.terrain[pos]
        if t == TYPE_HARVEST:
            return (
                ut.can_harvest
                and unit.resources == 0
                and other is not None
                and other.type.is_resource
            )
        if t == TYPE_RETURN:
            return (
                ut.can_harvest
                and unit.resources > 0
                and other is not None
                and other.type.is_stockpile
                and other.player == unit.player
            )
        # PRODUCE
        pt = action.unit_type
        if pt is None or not any(p is pt for p in ut.produces) or unit.player < 0:
            return False
        return (
            self.banks[unit.player] >= pt.cost
            and other is None
            and not self.terrain[pos]
        )

    def legal_actions(self, unit: Unit, none_duration: int = 10) -> list[UnitAction]:
        """Java ``Unit.getUnitActions``: every legal action, in the Java order.

        The order is attacks (up/right/down/left, or unit-list order for ranged units),
        harvests, returns, produces (type by type, then direction), moves, and last
        NONE(``none_duration``). Random bots index into this list, so the order matters.
        """
        out: list[UnitAction] = []
        ut = unit.type
        x, y, w, h = unit.x, unit.y, self.width, self.height
        grid = self._grid
        terrain = self.terrain
        neigh: list[Unit | None] = []
        inb: list[bool] = []
        for d in range(4):
            nx, ny = x + DIRECTION_OFFSET_X[d], y + DIRECTION_OFFSET_Y[d]
            ok = 0 <= nx < w and 0 <= ny < h
            inb.append(ok)
            neigh.append(grid[nx + ny * w] if ok else None)
        me = unit.player
        if ut.can_attack:
            if ut.attack_range == 1:
                for d in range(4):
                    o = neigh[d]
                    if o is not None and o.player != me and o.player >= 0:
                        out.append(UnitAction(TYPE_ATTACK_LOCATION, -1, o.x, o.y))
            else:
                sq = ut.attack_range * ut.attack_range
                for o in self.units:
                    if o.player < 0 or o.player == me:
                        continue
                    dx, dy = o.x - x, o.y - y
                    if dx * dx + dy * dy <= sq:
                        out.append(UnitAction(TYPE_ATTACK_LOCATION, -1, o.x, o.y))
        if ut.can_harvest:
            if unit.resources == 0:
                for d in range(4):
                    o = neigh[d]
                    if o is not None and o.type.is_resource:
                        out.append(HARVESTS[d])
            if unit.resources > 0:
                for d in range(4):
                    o = neigh[d]
                    if o is not None and o.type.is_stockpile and o.player == me:
                        out.append(RETURNS[d])
        if ut.produces and me >= 0:
            bank = self.banks[me]
            for pt in ut.produces:
                if bank >= pt.cost:
                    for d in range(4):
                        if inb[d] and neigh[d] is None:
                            nx, ny = (
                                x + DIRECTION_OFFSET_X[d],
                                y + DIRECTION_OFFSET_Y[d],
                            )
                            if not terrain[nx + ny * w]:
                                out.append(UnitAction(TYPE_PRODUCE, d, unit_type=pt))
        if ut.can_move:
            for d in range(4):
                if inb[d] and neigh[d] is None:
                    nx, ny = x + DIRECTION_OFFSET_X[d], y + DIRECTION_OFFSET_Y[d]
                    if not terrain[nx + ny * w]:
                        out.append(MOVES[d])
        out.append(UnitAction(TYPE_NONE, none_duration))
        return out

    def is_action_allowed(self, unit: Unit, action: UnitAction) -> bool:
        """Java ``isUnitActionAllowed``: the order fits every pending reservation.

        A MOVE must also be physically possible (target in the map, no wall, no unit).
        """
        if action.type == TYPE_MOVE:
            d = action.parameter
            if not 0 <= d <= 3:
                return False
            tx, ty = unit.x + DIRECTION_OFFSET_X[d], unit.y + DIRECTION_OFFSET_Y[d]
            if not self.physically_free(tx, ty):
                return False
        pos, cost = action_claim(unit, action, self.width)
        if pos != -1 and pos in self._reserved:
            return False
        # Java checks, for every player with pending costs, pending + new <= bank.
        for i in (0, 1):
            pending = self._reserved_cost[i]
            if pending == 0:
                continue
            total = pending + (cost if unit.player == i else 0)
            if total > 0 and total > self.banks[i]:
                return False
        return True
