"""Reservation records: what an action claims, pending assignments, resource usage.

As in the Java engine, a pending MOVE or PRODUCE reserves its target cell and a PRODUCE
reserves its cost from issue time until it completes, is cancelled, or its unit dies.
:func:`action_claim` is the one place that computes those claims: the engine reserves
with it when issuing, and the bots and the env's action decoding check their proposals
with :func:`action_usage`, built from it.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

from .actions import TYPE_MOVE, TYPE_PRODUCE, UnitAction
from .units import Unit

if TYPE_CHECKING:
    from .state import GameState

__all__ = ["Assignment", "ResourceUsage", "action_claim", "action_usage"]


def action_claim(unit: Unit, action: UnitAction, width: int) -> tuple[int, int]:
    """The cell and cost ``action`` by ``unit`` claims (Java ``UnitAction.resourceUsage``).

    MOVE claims its target cell, PRODUCE its target cell and the produced type's cost;
    other actions claim nothing. The cell is computed as Java does (``x + y * width``
    plus the direction's offset, so a direction outside 0..3 claims the unit's own cell).

    Returns:
        ``(cell index, cost)``; ``(-1, 0)`` when nothing is claimed.
    """
    t = action.type
    if t != TYPE_MOVE and t != TYPE_PRODUCE:
        return -1, 0
    d = action.parameter
    pos = unit.x + unit.y * width
    if d == 0:  # up
        pos -= width
    elif d == 1:  # right
        pos += 1
    elif d == 2:  # down
        pos += width
    elif d == 3:  # left
        pos -= 1
    cost = action.unit_type.cost if t == TYPE_PRODUCE else 0  # type: ignore[union-attr]
    return pos, cost


class Assignment:
    """A unit's pending action (Java ``UnitActionAssignment``).

    Attributes:
        unit: The acting unit.
        action: The action (possibly replaced by NONE through a conflict).
        time: Cycle at which it was issued.
        end: Cycle at which it completes (``time + duration``).
        pos: Reserved cell index (``x + y * width``) of a MOVE/PRODUCE, else -1.
        cost: Reserved resources of a PRODUCE, else 0.
    """

    __slots__ = ("unit", "action", "time", "end", "pos", "cost")

    def __init__(
        self, unit: Unit, action: UnitAction, time: int, pos: int, cost: int
    ) -> None:
        self.unit = unit
        self.action = action
        self.time = time
        self.end = time + action.eta(unit)
        self.pos = pos
        self.cost = cost

    def __repr__(self) -> str:
        return f"{self.unit!r} assigned action {self.action!r} at time {self.time}"


class ResourceUsage:
    """Cells and per-player resources claimed by actions (Java ``ResourceUsage``).

    Bots accumulate one of these over the orders they plan in a cycle so that they never
    plan two orders into one cell or beyond the bank.

    Attributes:
        positions: Reserved cell indices (``x + y * width``).
        resources: Reserved resources per player.
    """

    __slots__ = ("positions", "resources")

    def __init__(
        self, positions: Iterable[int] = (), resources: Sequence[int] = (0, 0)
    ) -> None:
        self.positions: set[int] = set(positions)
        self.resources: list[int] = [int(resources[0]), int(resources[1])]

    def merge(self, other: ResourceUsage) -> None:
        """Add ``other``'s claims to this one (in place)."""
        self.positions |= other.positions
        self.resources[0] += other.resources[0]
        self.resources[1] += other.resources[1]

    def consistent_with(self, other: ResourceUsage, state: GameState) -> bool:
        """Whether ``other`` can be added without double-booking a cell or the bank."""
        if not self.positions.isdisjoint(other.positions):
            return False
        banks = state.banks
        for i in (0, 1):
            extra = other.resources[i]
            if extra == 0:
                continue
            total = self.resources[i] + extra
            if total > 0 and total > banks[i]:
                return False
        return True

    def copy(self) -> ResourceUsage:
        """An independent copy."""
        return ResourceUsage(self.positions, self.resources)

    def __repr__(self) -> str:
        r0, r1 = self.resources
        return f"ResourceUsage({r0},{r1} positions: {sorted(self.positions)})"


def action_usage(state: GameState, unit: Unit, action: UnitAction) -> ResourceUsage:
    """:func:`action_claim` as a :class:`ResourceUsage` (the cost on the unit's player).

    Bots and the gridnet decoding add these up over a cycle's proposals and keep a
    proposal only when it is consistent with what is already claimed.
    """
    pos, cost = action_claim(unit, action, state.width)
    if pos == -1:
        return ResourceUsage()
    if not cost:
        return ResourceUsage((pos,))
    res = [0, 0]
    res[unit.player] = cost
    return ResourceUsage((pos,), res)
