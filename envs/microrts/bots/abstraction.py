"""The abstraction layer under every scripted rush bot (Java ``ai.abstraction``).

A bot built on :class:`AbstractionLayerAI` does not order low-level actions. It keeps one
persistent *abstract action* per unit (move to a cell, harvest a resource for a base,
attack a unit, build a structure at a cell, train a unit type, stay idle) and, once per
cycle, :meth:`AbstractionLayerAI.translate_actions` turns the abstract actions of the idle
units into at most one :class:`~innatecoder.envs.microrts.engine.actions.UnitAction` each:

1. Entries whose unit died or whose abstract action is complete are dropped.
2. For every other entry whose unit is idle, the abstract action proposes an action; the
   cells it claims are added to a running :class:`ResourceUsage` that later path searches
   of the same cycle treat as blocked.
3. The proposals are kept only if they are consistent (cells and bank) with all pending
   reservations plus the proposals kept before them.
4. Every idle unit of the player without an order gets NONE(10): the "parking" that sets
   the decision rhythm of all scripted bots.

Everything follows the Java code of Farama-Foundation/MicroRTS (``AbstractionLayerAI``,
``Move``, ``Attack``, ``Harvest``, ``Train``, ``Build``, ``Idle``, ``AStarPathFinding``),
including its tie rules, so that games between these bots end exactly as in Java: the
A* open list pops the lowest f = g + h and, among equal f, the node inserted last;
neighbours are expanded up, right, down, left; the goal test (squared Euclidean distance
to the target at most range²) runs on the popped node; a start that already satisfies it
needs no move. Train picks, among the free neighbour cells scanned up, right, down,
left, the one closest (Manhattan) to a resource for harvesters or to an enemy otherwise,
replacing the best only on a strictly better score. Build sites come from a ring search
around the worker (top row, right column, bottom row, left column of rings 1, 2, ...).
"""

from __future__ import annotations

from collections.abc import Sequence

from ..engine import (
    DIRECTION_DOWN,
    DIRECTION_LEFT,
    DIRECTION_RIGHT,
    DIRECTION_UP,
    TYPE_ATTACK_LOCATION,
    TYPE_HARVEST,
    TYPE_MOVE,
    TYPE_NONE,
    TYPE_PRODUCE,
    TYPE_RETURN,
    GameState,
    ResourceUsage,
    Unit,
    UnitAction,
    UnitType,
)
from ..engine.pathfinding import java_divmod
from . import astar_kernel
from .base import Bot, PlayerAction, anyone_idle

__all__ = [
    "AbstractionLayerAI",
    "AbstractAction",
    "Move",
    "Attack",
    "Harvest",
    "Train",
    "Build",
    "Idle",
    "find_path_in_range",
    "CycleClaims",
    "action_usage",
    "is_unit_action_allowed",
    "fill_with_nones",
    "PARKING_DURATION",
    "closest_enemy",
    "Census",
]

#: NONE duration given to idle units that received no order (Java ``fillWithNones(.., 10)``).
PARKING_DURATION = 10

_MOVES = tuple(UnitAction(TYPE_MOVE, d) for d in range(4))


class CycleClaims(ResourceUsage):
    """The cells and bank claimed by one cycle's proposals, plus a map for A*.

    ``blocked`` (built on first use) marks every cell a path may not enter: walls, units,
    cells targeted by pending moves/produces, and the cells claimed so far this cycle;
    :meth:`merge` keeps it up to date. The state must not change while it is in use.
    """

    __slots__ = ("_state", "_blocked", "_padded", "failed", "_labels", "memo")

    def __init__(
        self, state: GameState, memo: dict[tuple, UnitAction | None] | None = None
    ) -> None:
        super().__init__()
        self._state = state
        self._blocked: bytearray | None = None
        self._padded: bytearray | None = None
        #: Path results by (width, blocked map, start, target, range), shared across
        #: cycles by the bot that owns it (``None``: no memo).
        self.memo = memo
        #: (target x, target y, range) -> cells seen by searches that found no path.
        self.failed: dict[tuple[int, int, int], list[bytearray]] = {}
        self._labels: list[int] | None = None

    def labels(self) -> list[int]:
        """Connected-component label per cell of the blocked map (0 = blocked).

        Computed once, on first use; cells blocked later keep their old label. Blocking
        only splits components, so "different components" stays a proof of "no path".
        """
        lab = self._labels
        if lab is None:
            b = self.blocked()
            w = self._state.width
            n = len(b)
            lab = [0] * n
            nxt = 0
            last_col = w - 1
            for s0 in range(n):
                if b[s0] or lab[s0]:
                    continue
                nxt += 1
                lab[s0] = nxt
                stack = [s0]
                pop = stack.pop
                push = stack.append
                while stack:
                    p = pop()
                    x = p % w
                    q = p - w
                    if q >= 0 and not b[q] and not lab[q]:
                        lab[q] = nxt
                        push(q)
                    q = p + w
                    if q < n and not b[q] and not lab[q]:
                        lab[q] = nxt
                        push(q)
                    if x < last_col:
                        q = p + 1
                        if not b[q] and not lab[q]:
                            lab[q] = nxt
                            push(q)
                    if x > 0:
                        q = p - 1
                        if not b[q] and not lab[q]:
                            lab[q] = nxt
                            push(q)
            self._labels = lab
        return lab

    def blocked(self) -> bytearray:
        """One byte per cell, nonzero where a path may not go."""
        b = self._blocked
        if b is None:
            s = self._state
            w = s.width
            b = bytearray(s.terrain)
            n = len(b)
            for u in s.units:
                b[u.x + u.y * w] = 1
            for p in s.reserved_cells():
                if 0 <= p < n:
                    b[p] = 1
            for p in self.positions:
                if 0 <= p < n:
                    b[p] = 1
            self._blocked = b
        return b

    def padded(self) -> bytearray:
        """The blocked map with a blocked border ring, ``(width + 2) * (height + 2)``."""
        pb = self._padded
        if pb is None:
            s = self._state
            w = s.width
            ww = w + 2
            pb = bytearray(_padded_terrain(w, s.height, s.terrain))
            for u in s.units:
                pb[u.x + 1 + (u.y + 1) * ww] = 1
            n = w * s.height
            for group in (s._reserved, self.positions):
                for p in group:
                    if 0 <= p < n:
                        y, x = divmod(p, w)
                        pb[x + 1 + (y + 1) * ww] = 1
            self._padded = pb
        return pb

    def merge(self, other: ResourceUsage) -> None:  # noqa: D102
        super().merge(other)
        b = self._blocked
        pb = self._padded
        if b is not None or pb is not None:
            w = self._state.width
            n = w * self._state.height
            for p in other.positions:
                if 0 <= p < n:
                    if b is not None:
                        b[p] = 1
                    if pb is not None:
                        y, x = divmod(p, w)
                        pb[(y + 1) * (w + 2) + x + 1] = 1


#: (width, height, terrain) -> the terrain with a wall ring around it.
_PADDED_TERRAIN: dict[tuple[int, int, bytes], bytes] = {}


def _padded_terrain(w: int, h: int, terrain: bytes) -> bytes:
    """The terrain with a wall ring around it, built once per map."""
    key = (w, h, terrain)
    pt = _PADDED_TERRAIN.get(key)
    if pt is None:
        ww = w + 2
        buf = bytearray(b"\x01") * (ww * (h + 2))
        for y in range(h):
            o = (y + 1) * ww + 1
            buf[o : o + w] = terrain[y * w : y * w + w]
        if len(_PADDED_TERRAIN) >= 64:
            _PADDED_TERRAIN.clear()
        pt = _PADDED_TERRAIN[key] = bytes(buf)
    return pt


def _separated(
    claims: CycleClaims, w: int, h: int, sx: int, sy: int, tx: int, ty: int, rng: int
) -> bool:
    """Whether no neighbour of the start shares a component with a free goal cell."""
    lab = claims.labels()
    start = sx + sy * w
    mine = set()
    if sy > 0:
        mine.add(lab[start - w])
    if sx < w - 1:
        mine.add(lab[start + 1])
    if sy < h - 1:
        mine.add(lab[start + w])
    if sx > 0:
        mine.add(lab[start - 1])
    mine.discard(0)
    if not mine:
        return True
    r2 = rng * rng
    for y in range(max(0, ty - rng), min(h, ty + rng + 1)):
        dy2 = (y - ty) * (y - ty)
        for x in range(max(0, tx - rng), min(w, tx + rng + 1)):
            if (x - tx) * (x - tx) + dy2 <= r2 and lab[x + y * w] in mine:
                return False
    return True


def find_path_in_range(
    state: GameState, unit: Unit, target_pos: int, rng: int, ru: ResourceUsage | None
) -> UnitAction | None:
    """First step of Java ``AStarPathFinding.findPathToPositionInRange``.

    Args:
        state: The game.
        unit: The unit to move (its own cell is never tested for being free).
        target_pos: Target cell index ``x + y * width`` (Java arithmetic for odd values).
        rng: Goal radius: any cell with squared Euclidean distance to the target at most
            ``rng ** 2`` is a goal (0 = the target itself, 1 = orthogonally adjacent).
        ru: Cells already claimed this cycle, treated as blocked (may be ``None``).

    Returns:
        A MOVE toward the goal, or ``None`` when no path exists or the unit already
        satisfies the goal.
    """
    w = state.width
    tx, ty = java_divmod(target_pos, w)
    sx, sy = unit.x, unit.y
    if (sx - tx) * (sx - tx) + (sy - ty) * (sy - ty) <= rng * rng:
        return None
    claims = ru if isinstance(ru, CycleClaims) and ru._state is state else None
    memo = claims.memo if claims is not None else None
    if memo is None:
        return _search_path(state, sx, sy, tx, ty, rng, ru, claims)
    # The search reads nothing but the blocked map, the map size, the start, the
    # target and the range, so an equal key gives the same answer.
    key = (w, bytes(claims.padded()), sx + sy * w, target_pos, rng)  # type: ignore[union-attr]
    try:
        return memo[key]
    except KeyError:
        pass
    if len(memo) >= _MEMO_LIMIT:
        memo.clear()
    found = memo[key] = _search_path(state, sx, sy, tx, ty, rng, ru, claims)
    return found


#: Entries a bot's path memo may hold before it is emptied.
_MEMO_LIMIT = 1 << 14


def _search_path(
    state: GameState,
    sx: int,
    sy: int,
    tx: int,
    ty: int,
    rng: int,
    ru: ResourceUsage | None,
    claims: CycleClaims | None,
) -> UnitAction | None:
    """The A* of :func:`find_path_in_range` for a start not yet in range."""
    w = state.width
    h = state.height
    if claims is None:
        claims = CycleClaims(state)
        if ru is not None:
            claims.positions |= ru.positions
        failed = None
    else:
        failed = claims.failed
    # Padded coordinates: a blocked border ring, so no neighbour needs a bounds test.
    ww = w + 2
    start = sx + 1 + (sy + 1) * ww
    key = (tx, ty, rng)
    if failed and _separated(claims, w, h, sx, sy, tx, ty, rng):
        return None
    if failed is not None and key in failed:
        # Cells seen by a failed search to the same goal (earlier this cycle) are either
        # blocked or lead nowhere; blocked cells only grow. A start whose every neighbour
        # is such a cell has no path either.
        up, right, down, left = start - ww, start + 1, start + ww, start - 1
        for prev in failed[key]:
            if prev[up] and prev[right] and prev[down] and prev[left]:
                return None
    d, seen = astar_kernel.bucket_astar(
        claims.padded(), ww, start, tx + 1, ty + 1, rng * rng
    )
    if d >= 0:
        return _MOVES[d]
    if failed is not None:
        failed.setdefault(key, []).append(seen)
    return None


def action_usage(state: GameState, unit: Unit, action: UnitAction) -> ResourceUsage:
    """Cells and bank an action claims (Java ``UnitAction.resourceUsage``).

    MOVE claims its target cell, PRODUCE its target cell plus the produced type's cost;
    the cell is computed as Java does (``x + y * width`` plus the direction offset).
    """
    t = action.type
    if t != TYPE_MOVE and t != TYPE_PRODUCE:
        return ResourceUsage()
    w = state.width
    pos = unit.x + unit.y * w
    d = action.parameter
    if d == DIRECTION_UP:
        pos -= w
    elif d == DIRECTION_RIGHT:
        pos += 1
    elif d == DIRECTION_DOWN:
        pos += w
    elif d == DIRECTION_LEFT:
        pos -= 1
    if t == TYPE_MOVE:
        return ResourceUsage((pos,))
    res = [0, 0]
    res[unit.player] = action.unit_type.cost  # type: ignore[union-attr]
    return ResourceUsage((pos,), res)


def is_unit_action_allowed(state: GameState, unit: Unit, action: UnitAction) -> bool:
    """Java ``GameState.isUnitActionAllowed`` (the engine's :meth:`is_action_allowed`).

    A MOVE must lead into a free in-map cell with no unit; then the action's claims must
    be consistent with every pending reservation. As in Java, a player's cost is only
    compared with the bank when that player already has reserved resources.
    """
    return state.is_action_allowed(unit, action)


def fill_with_nones(
    actions: PlayerAction,
    state: GameState,
    player: int,
    duration: int = PARKING_DURATION,
) -> PlayerAction:
    """Give NONE(``duration``) to every idle unit of ``player`` not yet in ``actions``."""
    ordered = {u for u, _ in actions} if actions else ()
    assignments = state.assignments
    none = None
    for u in state.units:
        if u.player == player and u not in assignments and u not in ordered:
            if none is None:
                none = UnitAction(TYPE_NONE, duration)
            actions.append((u, none))
    return actions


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
        if move is not None and is_unit_action_allowed(state, self.unit, move):
            return move
        return None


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
        if move is not None and is_unit_action_allowed(state, u, move):
            return move
        return None


def _adjacent_direction(ux: int, uy: int, x: int, y: int) -> int:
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
            return move if is_unit_action_allowed(state, u, move) else None
        d = _adjacent_direction(u.x, u.y, ref.x, ref.y)
        if d < 0:
            return None
        return UnitAction(kind, d)


class Train(AbstractAction):
    """Produce one unit of ``utype`` next to the producer; one-shot (complete once tried)."""

    __slots__ = ("utype", "done")

    def __init__(self, unit: Unit, utype: UnitType) -> None:
        super().__init__(unit)
        self.utype = utype
        self.done = False

    def completed(self, state: GameState) -> bool:  # noqa: D102
        return self.done

    def key(self) -> tuple:  # noqa: D102
        return ("Train", self.utype.id, self.done)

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
                score = self._score(state, nx, ny)
                if score > best or best_dir == -1:
                    best = score
                    best_dir = d
        self.done = True
        if best_dir != -1:
            ua = UnitAction(TYPE_PRODUCE, best_dir, unit_type=self.utype)
            if is_unit_action_allowed(state, u, ua):
                return ua
        return None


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
            return move if is_unit_action_allowed(state, u, move) else None
        d = _adjacent_direction(u.x, u.y, self.x, self.y)
        if d < 0:
            return None
        ua = UnitAction(TYPE_PRODUCE, d, unit_type=self.utype)
        return ua if is_unit_action_allowed(state, u, ua) else None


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


def _nearest(units: list[Unit], x: int, y: int) -> Unit | None:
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
    return _nearest(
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
        return _nearest(self.enemies, unit.x, unit.y)


class AbstractionLayerAI(Bot):
    """Base class of the rush bots: abstract actions per unit, translated every cycle.

    Subclasses implement :meth:`plan`, which sets abstract actions with :meth:`move`,
    :meth:`train`, :meth:`build`, :meth:`harvest`, :meth:`attack` and :meth:`idle`;
    :meth:`get_action` then calls :meth:`translate_actions`.
    """

    def __init__(self) -> None:
        super().__init__()
        #: unit -> abstract action, in first-assignment order (a Java LinkedHashMap).
        self.actions: dict[Unit, AbstractAction] = {}
        # (state, time, unit count, follow-up needed) after the last full call
        self._last: tuple[GameState, int, int, bool] | None = None
        self._tried_train = False
        #: path results by blocked map, start, target and range (see find_path_in_range)
        self._path_memo: dict[tuple, UnitAction | None] = {}

    def reset(self) -> None:
        """Forget every abstract action (start of a game)."""
        self.actions.clear()
        self._path_memo.clear()
        self._last = None
        self._tried_train = False

    def plan(self, player: int, state: GameState) -> None:
        """Set this cycle's abstract actions (the bot's strategy)."""
        raise NotImplementedError

    def repeat_key(self, state: GameState) -> tuple:
        """The abstract actions in order, the pending Train flag and the last call.

        Subclasses that keep more state must add it. The path memo is left out: it
        only caches answers.
        """
        last = self._last
        return (
            tuple((u.id, aa.key()) for u, aa in self.actions.items()),
            self._tried_train,
            None
            if last is None
            else (last[0] is state, state.time - last[1], last[2], last[3]),
        )

    def shift_time(self, cycles: int) -> None:  # noqa: D102
        last = self._last
        if last is not None:
            self._last = (last[0], last[1] + cycles, last[2], last[3])

    def needs_next_cycle(self) -> bool:
        """True when a one-shot Train was tried in the last call.

        The next call drops it, which moves the producer to the end of the bookkeeping
        order; nothing else changes in a call on an unchanged state.
        """
        return self._tried_train

    def get_action(self, player: int, state: GameState) -> PlayerAction:
        """Plan, then translate the abstract actions into this cycle's orders.

        A call one cycle after the previous one, with no unit of either player idle, no
        unit lost and no follow-up pending, finds the state as the previous call left it
        (nothing completed in between) and would change nothing: it returns no orders
        without replanning. The result is the same as Java's, only cheaper.
        """
        last = self._last
        n = len(state.units)
        if (
            last is not None
            and last[0] is state
            and last[1] == state.time - 1
            and not last[3]
            and n >= last[2]
            and not anyone_idle(state)
        ):
            self._last = (state, state.time, n, False)
            self._tried_train = False
            return []
        self.plan(player, state)
        orders = self.translate_actions(player, state)
        self._last = (state, state.time, n, self.needs_next_cycle())
        return orders

    # -- setting abstract actions (a re-set keeps the unit's place in the order) --
    def move(self, unit: Unit, x: int, y: int) -> None:
        """Walk ``unit`` to ``(x, y)``."""
        self.actions[unit] = Move(unit, x, y)

    def train(self, unit: Unit, utype: UnitType) -> None:
        """Have ``unit`` produce one ``utype`` next to itself."""
        self.actions[unit] = Train(unit, utype)

    def build(self, unit: Unit, utype: UnitType, x: int, y: int) -> None:
        """Have worker ``unit`` build a ``utype`` at ``(x, y)``."""
        self.actions[unit] = Build(unit, utype, x, y)

    def harvest(self, unit: Unit, target: Unit | None, base: Unit | None) -> None:
        """Have worker ``unit`` gather from ``target`` for ``base``."""
        self.actions[unit] = Harvest(unit, target, base)

    def attack(self, unit: Unit, target: Unit) -> None:
        """Have ``unit`` attack ``target``."""
        self.actions[unit] = Attack(unit, target)

    def idle(self, unit: Unit) -> None:
        """Have ``unit`` hold position (attacking what comes in range)."""
        self.actions[unit] = Idle(unit)

    def translate_actions(self, player: int, state: GameState) -> PlayerAction:
        """Java ``AbstractionLayerAI.translateActions`` (see the module docstring)."""
        desires: list[tuple[Unit, UnitAction, ResourceUsage]] = []
        ru: CycleClaims | None = None
        tried_train = False
        to_delete = []
        assignments = state.assignments
        contains = state.contains
        for aa in self.actions.values():
            u = aa.unit
            if not contains(u) or aa.completed(state):
                to_delete.append(u)
            elif u not in assignments:
                if ru is None:
                    ru = CycleClaims(state, self._path_memo)
                if type(aa) is Train:
                    tried_train = True
                ua = aa.execute(state, ru)
                if ua is not None:
                    usage = action_usage(state, u, ua)
                    desires.append((u, ua, usage))
                    ru.merge(usage)
        # Trains tried now are dropped by the next call (older ones were dropped above).
        self._tried_train = tried_train
        actions = self.actions
        for u in to_delete:
            del actions[u]
        pa: PlayerAction = []
        if desires:
            r = state.resource_usage()
            for u, ua, usage in desires:
                if r.consistent_with(usage, state):
                    pa.append((u, ua))
                    r.merge(usage)
        return fill_with_nones(pa, state, player, PARKING_DURATION)

    def find_building_position(
        self, reserved: Sequence[int], desired_x: int, desired_y: int, state: GameState
    ) -> int:
        """Java ``findBuildingPosition``: a build site near ``(desired_x, desired_y)``.

        Returns:
            The first physically free, unreserved cell index on square rings of growing
            radius around the desired cell, or -1 when there is none.
        """
        w, h = state.width, state.height
        free = state.physically_free
        for r in range(1, max(w, h)):
            # top row
            y = desired_y - r
            if y >= 0:
                for dx in range(-r, r + 1):
                    x = desired_x + dx
                    if 0 <= x < w and (x + y * w) not in reserved and free(x, y):
                        return x + y * w
            # right column
            x = desired_x + r
            if x < w:
                for dy in range(-r, r + 1):
                    y = desired_y + dy
                    if 0 <= y < h and (x + y * w) not in reserved and free(x, y):
                        return x + y * w
            # bottom row
            y = desired_y + r
            if y < h:
                for dx in range(-r, r + 1):
                    x = desired_x + dx
                    if 0 <= x < w and (x + y * w) not in reserved and free(x, y):
                        return x + y * w
            # left column
            x = desired_x - r
            if x >= 0:
                for dy in range(-r, r + 1):
                    y = desired_y + dy
                    if 0 <= y < h and (x + y * w) not in reserved and free(x, y):
                        return x + y * w
        return -1

    def build_if_not_already_building(
        self,
        unit: Unit,
        utype: UnitType,
        desired_x: int,
        desired_y: int,
        reserved: list[int],
        state: GameState,
    ) -> bool:
        """Start a Build of ``utype`` unless ``unit`` already has one (Java semantics).

        Returns:
            Whether a new Build was set.
        """
        current = self.actions.get(unit)
        if isinstance(current, Build) and current.utype is utype:
            return False
        pos = self.find_building_position(reserved, desired_x, desired_y, state)
        x, y = java_divmod(pos, state.width)
        self.build(unit, utype, x, y)
        reserved.append(pos)
        return True

    def build_if_missing(
        self,
        have: int,
        type_name: str,
        free_workers: list[Unit],
        reserved: list[int],
        bank: int,
        committed: int,
        state: GameState,
    ) -> int:
        """The rush bots' rule for a missing building (Java ``workersBehavior``).

        When the player has no ``type_name`` (``have == 0``), a worker is free and the
        bank covers its cost on top of what is already ``committed``, the first free
        worker builds one next to itself. Returns the new committed amount.
        """
        if have == 0 and free_workers:
            utype = state.utt[type_name]
            if bank >= utype.cost + committed:
                u = free_workers.pop(0)
                self.build_if_not_already_building(u, utype, u.x, u.y, reserved, state)
                committed += utype.cost
        return committed

    def attack_nearest(self, unit: Unit, census: Census) -> None:
        """Attack the nearest enemy, if any (Java ``meleeUnitBehavior``)."""
        target = census.closest_enemy(unit)
        if target is not None:
            self.attack(unit, target)

    def harvest_nearest(self, worker: Unit, census: Census) -> bool:
        """Keep ``worker`` harvesting the nearest resource for the nearest own base.

        Returns:
            False when the worker has nothing to do (no base, or no resource while empty).
        """
        resource = _nearest(census.resources, worker.x, worker.y)
        base = _nearest(census.stockpiles, worker.x, worker.y)
        current = self.actions.get(worker)
        if worker.resources > 0:
            if base is None:
                return False
            if not isinstance(current, Harvest) or current.base is not base:
                self.harvest(worker, None, base)
            return True
        if resource is None or base is None:
            return False
        if (
            not isinstance(current, Harvest)
            or current.target is not resource
            or current.base is not base
        ):
            self.harvest(worker, resource, base)
        return True
