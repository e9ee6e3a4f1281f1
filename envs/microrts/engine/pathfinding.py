"""A* path finding with the Java ``AStarPathFinding`` tie rules.

What the scripted bots rely on, as in the Java class:

* 4-connected grid, step cost 1, heuristic = Manhattan distance to the target cell.
* A cell is passable when :meth:`GameState.free` holds (no wall, no unit, no pending
  move/produce into it) and it is not among the caller's extra ``blocked`` cells (the
  cells of this cycle's earlier orders). The start cell is never tested.
* Among open nodes of equal f = g + h the most recently inserted is expanded first
  (LIFO ties); neighbours are generated up, right, down, left; a node is inserted only
  the first time it is seen (no re-opening).
* The goal test is on the popped node: squared Euclidean distance to the target at most
  ``range**2`` (0 = reach the cell, 1 = orthogonally adjacent, r = within attack range).
* Only the first step is returned, as a MOVE; ``None`` when there is no path *or* when the
  start already satisfies the goal.
"""

from __future__ import annotations

from collections.abc import Collection
from heapq import heappop, heappush

from .actions import (
    DIRECTION_DOWN,
    DIRECTION_LEFT,
    DIRECTION_RIGHT,
    DIRECTION_UP,
    MOVES,
    UnitAction,
)
from .state import GameState, ResourceUsage
from .units import Unit

__all__ = [
    "AStarPathFinding",
    "astar_first_step",
    "astar_distance",
    "astar_goal",
    "java_divmod",
]

_MOVES = MOVES

Blocked = ResourceUsage | Collection[int] | None


def java_divmod(pos: int, width: int) -> tuple[int, int]:
    """Java's ``pos % width`` and ``pos / width`` (truncating toward zero) as ``(x, y)``."""
    y = int(pos / width)
    return pos - y * width, y


def _blocked_set(blocked: Blocked) -> Collection[int]:
    if blocked is None:
        return ()
    if isinstance(blocked, ResourceUsage):
        return blocked.positions
    return blocked


def _search(
    state: GameState, start: Unit, target_pos: int, range_: int, blocked: Blocked
) -> tuple[int, dict[int, int]] | None:
    """Run A*; return (goal cell, parent map) or ``None`` when no path exists."""
    w = state.width
    h = state.height
    # Java decodes the index with truncating division, so an index outside the map is
    # an off-map target whose in-range cells may still be on the map (Build gives -1).
    tx, ty = java_divmod(target_pos, w)
    sq_range = range_ * range_
    extra = _blocked_set(blocked)
    terrain = state.terrain
    grid = state._grid
    reserved = state._reserved
    sx, sy = start.x, start.y
    start_pos = sx + sy * w
    parents: dict[int, int] = {start_pos: start_pos}
    cost: dict[int, int] = {start_pos: 0}
    # Heap key (f, -insertion_counter): pops the smallest f, the newest among ties.
    counter = 0
    heap = [(abs(sx - tx) + abs(sy - ty), 0, start_pos)]
    last_row = h - 1
    last_col = w - 1
    push = heappush
    pop = heappop
    while heap:
        pos = pop(heap)[2]
        y, x = divmod(pos, w)
        if (x - tx) * (x - tx) + (y - ty) * (y - ty) <= sq_range:
            return pos, parents
        g = cost[pos] + 1
        # Neighbours up, right, down, left (Java order); each node enters once.
        if y > 0:
            n = pos - w
            if (
                n not in parents
                and not terrain[n]
                and grid[n] is None
                and n not in reserved
                and n not in extra
            ):
                parents[n] = pos
                cost[n] = g
                counter -= 1
                push(heap, (g + abs(x - tx) + abs(y - 1 - ty), counter, n))
        if x < last_col:
            n = pos + 1
            if (
                n not in parents
                and not terrain[n]
                and grid[n] is None
                and n not in reserved
                and n not in extra
            ):
                parents[n] = pos
                cost[n] = g
                counter -= 1
                push(heap, (g + abs(x + 1 - tx) + abs(y - ty), counter, n))
        if y < last_row:
            n = pos + w
            if (
                n not in parents
                and not terrain[n]
                and grid[n] is None
                and n not in reserved
                and n not in extra
            ):
                parents[n] = pos
                cost[n] = g
                counter -= 1
                push(heap, (g + abs(x - tx) + abs(y + 1 - ty), counter, n))
        if x > 0:
            n = pos - 1
            if (
                n not in parents
                and not terrain[n]
                and grid[n] is None
                and n not in reserved
                and n not in extra
            ):
                parents[n] = pos
                cost[n] = g
                counter -= 1
                push(heap, (g + abs(x - 1 - tx) + abs(y - ty), counter, n))
    return None


def astar_first_step(
    state: GameState,
    unit: Unit,
    target_pos: int,
    range_: int = 0,
    blocked: Blocked = None,
) -> UnitAction | None:
    """First MOVE of a shortest path from ``unit`` to within ``range_`` of ``target_pos``.

    Args:
        state: The game.
        unit: The unit that would move (its own cell is never tested).
        target_pos: Target cell index ``x + y * width``, decoded as Java does (an index
            off the map is an off-map target; cells within range of it still count).
        range_: Goal radius (squared Euclidean distance at most ``range_**2``).
        blocked: Extra impassable cells (a :class:`ResourceUsage` or cell indices).

    Returns:
        The MOVE action, or ``None`` if there is no path or the unit is already in range.
    """
    found = _search(state, unit, target_pos, range_, blocked)
    if found is None:
        return None
    pos, parents = found
    start = unit.x + unit.y * state.width
    if pos == start:
        return None
    last = pos
    while parents[pos] != pos:
        last = pos
        pos = parents[pos]
    w = state.width
    # Java checks down, left, up, right in that order.
    if last == pos + w:
        return _MOVES[DIRECTION_DOWN]
    if last == pos - 1:
        return _MOVES[DIRECTION_LEFT]
    if last == pos - w:
        return _MOVES[DIRECTION_UP]
    if last == pos + 1:
        return _MOVES[DIRECTION_RIGHT]
    return None


def astar_goal(
    state: GameState,
    unit: Unit,
    target_pos: int,
    range_: int = 0,
    blocked: Blocked = None,
) -> int | None:
    """Cell index where the A* search toward ``target_pos`` ends; ``None`` when none.

    The end of the path (Java's ``findPathToPositionInRange2``), which the DSL's
    ``moveToUnit``/``moveAway`` need; it is the unit's own cell when it is already in range.
    """
    found = _search(state, unit, target_pos, range_, blocked)
    return None if found is None else found[0]


def astar_distance(
    state: GameState,
    unit: Unit,
    target_pos: int,
    range_: int = 0,
    blocked: Blocked = None,
) -> int:
    """Length of the A* path to within ``range_`` of ``target_pos``; -1 when there is none."""
    found = _search(state, unit, target_pos, range_, blocked)
    if found is None:
        return -1
    pos, parents = found
    dist = 0
    while parents[pos] != pos:
        pos = parents[pos]
        dist += 1
    return dist


class AStarPathFinding:
    """Java-named wrapper (``ai.abstraction.pathfinding.AStarPathFinding``) for the bots.

    Every method takes the target as a cell index ``x + y * width`` and an optional
    ``ru`` (a :class:`ResourceUsage` or cell indices) of extra blocked cells.
    """

    def find_path(
        self, unit: Unit, target_pos: int, state: GameState, ru: Blocked = None
    ) -> UnitAction | None:
        """First step towards the exact cell (range 0; the cell itself must be free)."""
        return astar_first_step(state, unit, target_pos, 0, ru)

    def find_path_to_adjacent_position(
        self, unit: Unit, target_pos: int, state: GameState, ru: Blocked = None
    ) -> UnitAction | None:
        """First step towards a cell orthogonally adjacent to the target (range 1)."""
        return astar_first_step(state, unit, target_pos, 1, ru)

    def find_path_to_position_in_range(
        self,
        unit: Unit,
        target_pos: int,
        range_: int,
        state: GameState,
        ru: Blocked = None,
    ) -> UnitAction | None:
        """First step towards any cell within Euclidean ``range_`` of the target."""
        return astar_first_step(state, unit, target_pos, range_, ru)

    def find_dist_to_position_in_range(
        self,
        unit: Unit,
        target_pos: int,
        range_: int,
        state: GameState,
        ru: Blocked = None,
    ) -> int:
        """Path length to within ``range_`` of the target, or -1."""
        return astar_distance(state, unit, target_pos, range_, ru)

    def path_exists(
        self, unit: Unit, target_pos: int, state: GameState, ru: Blocked = None
    ) -> bool:
        """Whether the unit stands on the target or can reach it."""
        return (
            unit.x + unit.y * state.width == target_pos
            or self.find_path(unit, target_pos, state, ru) is not None
        )

    def path_to_position_in_range_exists(
        self,
        unit: Unit,
        target_pos: int,
        range_: int,
        state: GameState,
        ru: Blocked = None,
    ) -> bool:
        """Whether the unit is within ``range_`` of the target or can get there."""
        x, y = java_divmod(target_pos, state.width)
        d = (x - unit.x) ** 2 + (y - unit.y) ** 2
        return (
            d <= range_ * range_
            or self.find_path_to_position_in_range(unit, target_pos, range_, state, ru)
            is not None
        )
