"""The abstract-action interface (Java ``ai.abstraction.AbstractAction``)."""

from __future__ import annotations

from ...engine import (
    DIRECTION_DOWN,
    DIRECTION_LEFT,
    DIRECTION_RIGHT,
    DIRECTION_UP,
    GameState,
    ResourceUsage,
    Unit,
    UnitAction,
)

__all__ = ["AbstractAction", "adjacent_direction"]


class AbstractAction:
    """A persistent, multi-cycle intention of one unit.

    Attributes:
        unit: The unit carrying it out.
    """

    __slots__ = ("unit",)

    def __init__(self, unit: Unit) -> None:
        self.unit = unit

    def completed(self, state: GameState) -> bool:
        """Whether the intention is fulfilled (then the layer drops it)."""
        raise NotImplementedError

    def execute(self, state: GameState, ru: ResourceUsage | None) -> UnitAction | None:
        """The low-level action to take now (the unit is idle), or ``None``."""
        raise NotImplementedError

    def key(self) -> tuple:
        """What the intention is, with units named by id (for repeat detection)."""
        raise NotImplementedError


def adjacent_direction(ux: int, uy: int, x: int, y: int) -> int:
    """Direction from ``(ux, uy)`` to the orthogonal neighbour ``(x, y)``, else -1."""
    if x == ux and y == uy - 1:
        return DIRECTION_UP
    if x == ux + 1 and y == uy:
        return DIRECTION_RIGHT
    if x == ux and y == uy + 1:
        return DIRECTION_DOWN
    if x == ux - 1 and y == uy:
        return DIRECTION_LEFT
    return -1
