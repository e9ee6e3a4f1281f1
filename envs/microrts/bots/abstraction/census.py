"""Unit queries the rush bots share: nearest units and a one-pass census."""

from __future__ import annotations

from ...engine import GameState, Unit

__all__ = ["Census", "closest_enemy", "nearest"]


def nearest(units: list[Unit], x: int, y: int) -> Unit | None:
    """The first unit of ``units`` with the smallest Manhattan distance to ``(x, y)``."""
    best = None
    best_d = 0
    for o in units:
        dx = o.x - x
        dy = o.y - y
        d = (dx if dx >= 0 else -dx) + (dy if dy >= 0 else -dy)
        if best is None or d < best_d:
            best = o
            best_d = d
    return best


def closest_enemy(state: GameState, unit: Unit, player: int) -> Unit | None:
    """The nearest (Manhattan) unit of the other player; the first in unit order wins ties."""
    return nearest(
        [o for o in state.units if o.player >= 0 and o.player != player], unit.x, unit.y
    )


class Census:
    """One pass over the unit list, split the way the rush bots look at it.

    Every list keeps engine order, so "first found wins" ties come out as in Java.

    Attributes:
        idle_bases: Own idle units of type Base.
        idle_barracks: Own idle units of type Barracks.
        idle_fighters: Own idle units that can attack but not harvest.
        workers: Own units that can harvest (busy or not).
        n_workers: Own units of type Worker.
        n_bases: Own units of type Base.
        n_barracks: Own units of type Barracks.
        resources: Resource units.
        stockpiles: Own stockpiles.
        enemies: Units of the other player.
    """

    __slots__ = (
        "idle_bases",
        "idle_barracks",
        "idle_fighters",
        "workers",
        "n_workers",
        "n_bases",
        "n_barracks",
        "resources",
        "stockpiles",
        "enemies",
    )

    def __init__(self, state: GameState, player: int) -> None:
        assignments = state.assignments
        self.idle_bases: list[Unit] = []
        self.idle_barracks: list[Unit] = []
        self.idle_fighters: list[Unit] = []
        self.workers: list[Unit] = []
        self.resources: list[Unit] = []
        self.stockpiles: list[Unit] = []
        self.enemies: list[Unit] = []
        n_workers = n_bases = n_barracks = 0
        for u in state.units:
            t = u.type
            owner = u.player
            if owner == player:
                if t.is_stockpile:
                    self.stockpiles.append(u)
                name = t.name
                if name == "Base":
                    n_bases += 1
                    if u not in assignments:
                        self.idle_bases.append(u)
                elif name == "Barracks":
                    n_barracks += 1
                    if u not in assignments:
                        self.idle_barracks.append(u)
                elif name == "Worker":
                    n_workers += 1
                if t.can_harvest:
                    self.workers.append(u)
                elif t.can_attack and u not in assignments:
                    self.idle_fighters.append(u)
            elif owner >= 0:
                self.enemies.append(u)
            elif t.is_resource:
                self.resources.append(u)
        self.n_workers = n_workers
        self.n_bases = n_bases
        self.n_barracks = n_barracks

    def closest_enemy(self, unit: Unit) -> Unit | None:
        """The nearest enemy of ``unit`` (first in unit order on ties)."""
        return nearest(self.enemies, unit.x, unit.y)
