"""The game state: map, units, banks, pending actions, and the cycle rules.

Rules follow the Java engine (``rts.GameState``, ``rts.UnitAction``, ``rts.units.Unit``):

* Orders are issued player by player (P0's list, then P1's). Each order is checked for
  legality against the state at issue time; an illegal order becomes NONE with the
  duration the illegal action would have had. Orders to busy units, dead units and
  neutral units are ignored (DESIGN.md; Java would overwrite a busy unit's action).
* Issuing reserves the target cell of MOVE and PRODUCE and the cost of PRODUCE. A new
  order that conflicts (same reserved cell, or two produces whose summed cost exceeds
  the bank) with an order issued in the same cycle cancels both (CANCEL_BOTH: both
  become NONE of the shorter duration); a conflict with an older order turns the new one
  into NONE(-1).
* :meth:`GameState.cycle` advances time by one and executes, in assignment order, every
  action whose issue time plus duration has been reached. All effects happen at
  completion (movement, damage, harvest, deposit, the new unit and its cost).
* The game is over when at most one player owns units; :meth:`GameState.winner` is that
  player, or -1. :attr:`GameState.max_cycles` is the draw limit.
"""

from __future__ import annotations

import random
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

from .actions import (
    DIRECTION_OFFSET_X,
    DIRECTION_OFFSET_Y,
    TYPE_ATTACK_LOCATION,
    TYPE_HARVEST,
    TYPE_MOVE,
    TYPE_NONE,
    TYPE_PRODUCE,
    TYPE_RETURN,
    UnitAction,
)
from .rules import ActionRules
from .units import CANCEL_ALTERNATING, CANCEL_RANDOM, Unit, UnitTypeTable
from .usage import Assignment, ResourceUsage, action_claim

if TYPE_CHECKING:
    from .mapfile import GameMap

__all__ = ["GameState", "Assignment", "ResourceUsage", "default_max_cycles"]

TERRAIN_NONE = 0
TERRAIN_WALL = 1

_CYCLES_BY_HEIGHT = {8: 3000, 16: 4000, 24: 5000, 32: 6000, 64: 8000}
_CYCLES_OTHER = 12000
_NEVER = 1 << 62


def default_max_cycles(height: int) -> int:
    """The per-map cycle limit, keyed on map height (8→3000 … 64→8000, else 12000)."""
    return _CYCLES_BY_HEIGHT.get(height, _CYCLES_OTHER)


class GameState(ActionRules):
    """A running game: map, units (in Java list order), banks, time and pending actions.

    Create one from a map (:func:`~innatecoder.envs.microrts.maps.load_map` gives a
    :class:`~innatecoder.envs.microrts.engine.GameMap`) with :meth:`from_map`.

    Attributes:
        utt: The unit-type table.
        width: Map width.
        height: Map height.
        terrain: Terrain per cell index ``x + y * width`` (0 free, 1 wall).
        units: Units in engine order (map order, then produced units appended). Read it,
            don't mutate it.
        banks: Each player's banked resources, ``[p0, p1]``.
        time: The current cycle (0 at the start).
        max_cycles: The draw limit: the game ends as a draw when ``time`` reaches it.
        assignments: Pending actions keyed by unit, in assignment order (read only).
        next_unit_id: The id the next produced unit gets (max map id + 1 at the start).
        rng: The engine's own RNG (table 3's random damage, CANCEL_RANDOM only).
    """

    __slots__ = (
        "utt",
        "width",
        "height",
        "terrain",
        "units",
        "banks",
        "time",
        "max_cycles",
        "assignments",
        "next_unit_id",
        "rng",
        "_grid",
        "_reserved",
        "_usage",
        "_reserved_cost",
        "_counts",
        "_cancel_counter",
        "_next_end",
    )

    def __init__(
        self,
        utt: UnitTypeTable,
        width: int,
        height: int,
        terrain: Sequence[int],
        banks: Sequence[int],
        units: Iterable[Unit] = (),
        *,
        max_cycles: int | None = None,
        seed: int | None = None,
    ) -> None:
        if not isinstance(utt, UnitTypeTable):
            raise TypeError(f"utt must be a UnitTypeTable, got {utt!r}")
        if width < 1 or height < 1:
            raise ValueError(f"map size must be positive, got {width}x{height}")
        if len(terrain) != width * height:
            raise ValueError(
                f"terrain has {len(terrain)} cells, expected {width * height}"
            )
        if len(banks) != 2:
            raise ValueError(
                f"exactly two players are supported, got banks {list(banks)!r}"
            )
        if max_cycles is None:
            max_cycles = default_max_cycles(height)
        if not isinstance(max_cycles, int) or max_cycles < 0:
            raise ValueError(
                f"max_cycles must be a non-negative int, got {max_cycles!r}"
            )
        self.utt = utt
        self.width = width
        self.height = height
        self.terrain = bytes(1 if t else 0 for t in terrain)
        self.banks = [int(banks[0]), int(banks[1])]
        self.time = 0
        self.max_cycles = max_cycles
        self.units: list[Unit] = []
        self.assignments: dict[Unit, Assignment] = {}
        self.next_unit_id = 0
        self.rng = random.Random(seed)
        self._grid: list[Unit | None] = [None] * (width * height)
        self._reserved: dict[int, int] = {}
        self._usage: dict[Unit, Assignment] = {}
        self._reserved_cost = [0, 0]
        self._counts = [0, 0]
        self._cancel_counter = 0
        self._next_end = _NEVER
        for u in units:
            self.add_unit(u)

    # ------------------------------------------------------------------ creation
    @classmethod
    def from_map(
        cls,
        game_map: GameMap,
        utt: UnitTypeTable | None = None,
        *,
        max_cycles: int | None = None,
        seed: int | None = None,
    ) -> GameState:
        """A fresh game at time 0 on ``game_map`` (types resolved by name in ``utt``).

        Args:
            game_map: The parsed map.
            utt: Unit-type table; version 2 when omitted.
            max_cycles: Draw limit; the per-height default when omitted.
            seed: Seeds the engine's own RNG (used only by table 3's random damage and the
                CANCEL_RANDOM policy; the stock game is deterministic without it).
        """
        from .units import make_unit_type_table

        if utt is None:
            utt = make_unit_type_table(2)
        state = cls(
            utt,
            game_map.width,
            game_map.height,
            game_map.terrain,
            game_map.banks,
            max_cycles=max_cycles,
            seed=seed,
        )
        for spec in game_map.units:
            utype = utt.get(spec.type_name)
            if utype is None:
                raise ValueError(
                    f"map unit {spec.unit_id} has type {spec.type_name!r}, which the unit "
                    f"type table does not define"
                )
            state.add_unit(
                Unit(
                    utype,
                    spec.unit_id,
                    spec.player,
                    spec.x,
                    spec.y,
                    spec.resources,
                    spec.hp,
                )
            )
        return state

    def to_map(self, name: str = "") -> GameMap:
        """Snapshot the physical state (terrain, banks, units in order) as a map."""
        from .mapfile import GameMap, UnitSpec

        return GameMap(
            name=name,
            width=self.width,
            height=self.height,
            terrain=tuple(self.terrain),
            banks=tuple(self.banks),
            units=tuple(
                UnitSpec(u.type.name, u.id, u.player, u.x, u.y, u.resources, u.hp)
                for u in self.units
            ),
        )

    def clone(self) -> GameState:
        """A deep copy (units are copied; pending actions are remapped to the copies)."""
        new = GameState.__new__(GameState)
        new.utt = self.utt
        new.width = self.width
        new.height = self.height
        new.terrain = self.terrain
        new.banks = list(self.banks)
        new.time = self.time
        new.max_cycles = self.max_cycles
        new.next_unit_id = self.next_unit_id
        new.rng = random.Random()
        new.rng.setstate(self.rng.getstate())
        new._cancel_counter = self._cancel_counter
        new._next_end = self._next_end
        mapping = {u: u.copy() for u in self.units}
        new.units = [mapping[u] for u in self.units]
        new._grid = [None if u is None else mapping[u] for u in self._grid]
        new.assignments = {}
        new._usage = {}
        for u, a in self.assignments.items():
            nu = mapping.get(u)
            if nu is None:
                continue
            na = Assignment.__new__(Assignment)
            na.unit, na.action, na.time, na.end, na.pos, na.cost = (
                nu,
                a.action,
                a.time,
                a.end,
                a.pos,
                a.cost,
            )
            new.assignments[nu] = na
            if u in self._usage:
                new._usage[nu] = na
        new._reserved = dict(self._reserved)
        new._reserved_cost = list(self._reserved_cost)
        new._counts = list(self._counts)
        return new

    # ------------------------------------------------------------------ units
    def add_unit(self, unit: Unit) -> None:
        """Place ``unit`` on the map, appended to the unit list.

        Raises:
            ValueError: The cell is outside the map or already holds a unit, the id is
                already used, or the owner is not -1, 0 or 1.
        """
        if not (0 <= unit.x < self.width and 0 <= unit.y < self.height):
            raise ValueError(
                f"unit {unit!r} is outside the {self.width}x{self.height} map"
            )
        pos = unit.x + unit.y * self.width
        if self._grid[pos] is not None:
            raise ValueError(
                f"two units in position ({unit.x}, {unit.y}): {self._grid[pos]!r} and {unit!r}"
            )
        if unit.player not in (-1, 0, 1):
            raise ValueError(f"unit owner must be -1, 0 or 1, got {unit.player!r}")
        if unit.id >= self.next_unit_id:
            self.next_unit_id = unit.id + 1
        elif any(u.id == unit.id for u in self.units):
            raise ValueError(f"repeated unit id {unit.id}")
        self._grid[pos] = unit
        self.units.append(unit)
        if unit.player >= 0:
            self._counts[unit.player] += 1

    def has_idle_unit(self) -> bool:
        """Whether some unit of either player has no pending action.

        Only live player units ever hold an assignment (one each), so this is a count
        comparison, not a scan of the unit list.
        """
        c = self._counts
        return len(self.assignments) < c[0] + c[1]

    def remove_unit(self, unit: Unit) -> None:
        """Remove ``unit`` and its pending action (freeing its reservation)."""
        pos = unit.x + unit.y * self.width
        if 0 <= unit.x < self.width and self._grid[pos] is unit:
            self._grid[pos] = None
        else:
            return
        self.units.remove(unit)
        if unit.player >= 0:
            self._counts[unit.player] -= 1
        a = self.assignments.pop(unit, None)
        if a is not None:
            self._release(a)

    def move_unit(self, unit: Unit, x: int, y: int) -> None:
        """Teleport a live ``unit`` to the empty cell ``(x, y)`` (for editors and tests).

        Raises:
            ValueError: The unit is not in this state, or the cell is outside the map,
                a wall, or occupied.
        """
        if not self.contains(unit):
            raise ValueError(f"unit {unit!r} is not in this game state")
        if unit in self.assignments:
            raise ValueError(
                f"unit {unit!r} has a pending action; only idle units can be placed"
            )
        if (x, y) == (unit.x, unit.y):
            return
        if not self.physically_free(x, y):
            raise ValueError(
                f"cannot place {unit!r} at ({x}, {y}): outside the map, wall or occupied"
            )
        self._grid[unit.x + unit.y * self.width] = None
        unit.x, unit.y = x, y
        self._grid[x + y * self.width] = unit

    def unit_at(self, x: int, y: int) -> Unit | None:
        """The unit in cell ``(x, y)``, or ``None`` (also ``None`` outside the map)."""
        if 0 <= x < self.width and 0 <= y < self.height:
            return self._grid[x + y * self.width]
        return None

    def unit_by_id(self, unit_id: int) -> Unit | None:
        """The live unit with this id, or ``None``."""
        for u in self.units:
            if u.id == unit_id:
                return u
        return None

    def contains(self, unit: Unit) -> bool:
        """Whether ``unit`` (this very object) is alive in this state."""
        x, y = unit.x, unit.y
        return (
            0 <= x < self.width
            and 0 <= y < self.height
            and self._grid[x + y * self.width] is unit
        )

    def player_units(self, player: int) -> list[Unit]:
        """The units owned by ``player``, in engine order."""
        return [u for u in self.units if u.player == player]

    # ------------------------------------------------------------------ cells
    def terrain_at(self, x: int, y: int) -> int:
        """Terrain of ``(x, y)``: 0 free, 1 wall (outside the map counts as wall)."""
        if 0 <= x < self.width and 0 <= y < self.height:
            return self.terrain[x + y * self.width]
        return TERRAIN_WALL

    def free(self, x: int, y: int) -> bool:
        """Java ``gs.free``: in the map, no wall, no unit, no pending move/produce into it."""
        if not (0 <= x < self.width and 0 <= y < self.height):
            return False
        pos = x + y * self.width
        return (
            not self.terrain[pos]
            and self._grid[pos] is None
            and pos not in self._reserved
        )

    def free_pos(self, pos: int) -> bool:
        """:meth:`free` for a cell index ``x + y * width`` inside the map."""
        return (
            not self.terrain[pos]
            and self._grid[pos] is None
            and pos not in self._reserved
        )

    def physically_free(self, x: int, y: int) -> bool:
        """Java ``pgs.getAllFree``: in the map, no wall, no unit (reservations ignored)."""
        if not (0 <= x < self.width and 0 <= y < self.height):
            return False
        pos = x + y * self.width
        return not self.terrain[pos] and self._grid[pos] is None

    def reserved_cells(self) -> frozenset[int]:
        """Cell indices targeted by pending MOVE/PRODUCE actions."""
        return frozenset(self._reserved)

    def resource_usage(self) -> ResourceUsage:
        """All pending reservations as a :class:`ResourceUsage` (Java ``getResourceUsage``)."""
        return ResourceUsage(self._reserved, self._reserved_cost)

    # ------------------------------------------------------------------ actions
    def assignment(self, unit: Unit) -> Assignment | None:
        """The unit's pending action record, or ``None`` when it is idle."""
        return self.assignments.get(unit)

    def action_of(self, unit: Unit) -> UnitAction | None:
        """The unit's current action, or ``None`` when it is idle."""
        a = self.assignments.get(unit)
        return None if a is None else a.action

    def is_idle(self, unit: Unit) -> bool:
        """Whether ``unit`` has no pending action (and can take an order)."""
        return unit not in self.assignments

    def _release(self, a: Assignment) -> None:
        """Drop ``a``'s reservation (when it completes, is cancelled or its unit dies)."""
        if a.pos != -1 or a.cost:
            if self._usage.pop(a.unit, None) is not None:
                if a.pos != -1:
                    n = self._reserved[a.pos] - 1
                    if n:
                        self._reserved[a.pos] = n
                    else:
                        del self._reserved[a.pos]
                if a.cost:
                    self._reserved_cost[a.unit.player] -= a.cost
            a.pos = -1
            a.cost = 0

    def _cancel_old(self, a: Assignment, duration: int) -> None:
        self._release(a)
        a.action = UnitAction(TYPE_NONE, duration)
        a.end = a.time + duration
        if a.end < self._next_end:
            self._next_end = a.end

    def issue(
        self, actions: Iterable[tuple[Unit, UnitAction]], player: int | None = None
    ) -> bool:
        """Issue one player's orders (Java ``issueSafe``), in list order.

        Orders to units that are busy, dead, neutral (or, when ``player`` is given,
        owned by someone else) are ignored, so a second order to the same unit in one
        list is ignored too. An illegal order becomes NONE of the same duration. A legal
        MOVE/PRODUCE then goes through the conflict check described in the module
        docstring.

        Args:
            actions: ``(unit, action)`` pairs.
            player: When given, every unit must belong to this player.

        Returns:
            Whether any non-NONE action was assigned.

        Raises:
            TypeError: A pair is not ``(Unit, UnitAction)``.
            ValueError: ``player`` is given and a unit belongs to the other player.
        """
        issued = False
        now = self.time
        assignments = self.assignments
        grid = self._grid
        w, h = self.width, self.height
        for pair in actions:
            try:
                unit, action = pair
            except (TypeError, ValueError):
                raise TypeError(
                    f"expected (Unit, UnitAction) pairs, got {pair!r}"
                ) from None
            if not isinstance(action, UnitAction) or not isinstance(unit, Unit):
                raise TypeError(f"expected (Unit, UnitAction) pairs, got {pair!r}")
            if player is not None and unit.player != player:
                raise ValueError(f"player {player} cannot order unit {unit!r}")
            x, y = unit.x, unit.y
            if not (0 <= x < w and 0 <= y < h and grid[x + y * w] is unit):
                # Not alive here (contains, inlined). Java substitutes the unit standing in
                # the same cell (orders planned on a clone); we require the same owner and
                # type, else the order is ignored.
                sub = self.unit_at(unit.x, unit.y)
                if (
                    sub is None
                    or sub.player != unit.player
                    or sub.type.id != unit.type.id
                ):
                    continue
                unit = sub
            if unit in assignments or unit.player < 0:
                continue
            if action.type == TYPE_NONE:  # always legal, claims nothing
                pos = -1
                cost = 0
            else:
                if not self.can_execute(unit, action):
                    action = UnitAction(TYPE_NONE, action.eta(unit))
                pos, cost = action_claim(unit, action, w)
                if pos != -1 or cost:
                    action = self._resolve_conflicts(unit, action, pos, cost)
                    if action.type == TYPE_NONE:
                        pos, cost = -1, 0
            a = Assignment(unit, action, now, pos, cost)
            assignments[unit] = a
            if a.end < self._next_end:
                self._next_end = a.end
            if pos != -1 or cost:
                self._usage[unit] = a
                if pos != -1:
                    self._reserved[pos] = self._reserved.get(pos, 0) + 1
                if cost:
                    self._reserved_cost[unit.player] += cost
            if action.type != TYPE_NONE:
                issued = True
        return issued

    def _resolve_conflicts(
        self, unit: Unit, action: UnitAction, pos: int, cost: int
    ) -> UnitAction:
        """Java ``issue``'s pairwise conflict loop against every pending claim.

        The new action's claims are computed once (as in Java), so after it has been
        cancelled it can still cancel later same-cycle claims it conflicted with.
        """
        if not cost and pos not in self._reserved:
            # a MOVE clashes only with a pending claim on its cell, and there is none
            return action
        player = unit.player
        bank = self.banks[player]
        now = self.time
        policy = self.utt.conflict_policy
        for old in list(self._usage.values()):
            if old.pos == -1 and not old.cost:
                continue
            clash = pos != -1 and old.pos == pos
            if not clash and cost and old.cost and old.unit.player == player:
                total = old.cost + cost
                clash = total > 0 and total > bank
            if not clash:
                continue
            if old.time == now:
                d_old = old.action.eta(old.unit)
                d_new = action.eta(unit)
                duration = min(d_old, d_new)
                cancel_old = cancel_new = False
                if policy == CANCEL_RANDOM:
                    if self.rng.randrange(2) == 0:
                        cancel_new = True
                    else:
                        cancel_old = True
                elif policy == CANCEL_ALTERNATING:
                    if self._cancel_counter % 2 == 0:
                        cancel_new = True
                    else:
                        cancel_old = True
                    self._cancel_counter += 1
                else:  # CANCEL_BOTH
                    cancel_old = cancel_new = True
                if cancel_old:
                    self._cancel_old(old, duration)
                if cancel_new:
                    action = UnitAction(TYPE_NONE, duration)
            else:
                action = UnitAction(TYPE_NONE, -1)
        return action

    def step(
        self,
        actions0: Iterable[tuple[Unit, UnitAction]] = (),
        actions1: Iterable[tuple[Unit, UnitAction]] = (),
    ) -> bool:
        """Issue P0's orders, then P1's, then run one :meth:`cycle`; returns :meth:`gameover`."""
        self.issue(actions0, 0)
        self.issue(actions1, 1)
        return self.cycle()

    # ------------------------------------------------------------------ time
    def cycle(self) -> bool:
        """Advance one cycle and execute every action due now, in assignment order.

        Returns:
            Whether the game is over (:meth:`gameover`; the cycle limit is separate, see
            :attr:`done`).
        """
        self.time = now = self.time + 1
        if now >= self._next_end:
            # _next_end is a lower bound of every pending end (it may be stale-low after
            # a removal, which only costs one extra scan).
            ready = []
            nxt = _NEVER
            for a in self.assignments.values():
                if a.end <= now:
                    ready.append(a)
                elif a.end < nxt:
                    nxt = a.end
            self._next_end = nxt
            assignments = self.assignments
            for a in ready:
                if assignments.get(a.unit) is a:
                    del assignments[a.unit]
                    self._release(a)
                self._execute(a)
        c = self._counts
        return c[0] == 0 or c[1] == 0

    def _execute(self, a: Assignment) -> None:
        """Apply a completed action's effect (Java ``UnitAction.execute``)."""
        action = a.action
        t = action.type
        if t == TYPE_NONE:
            return
        u = a.unit
        w = self.width
        grid = self._grid
        if t == TYPE_ATTACK_LOCATION:
            tx, ty = action.x, action.y
            if 0 <= tx < w and 0 <= ty < self.height:
                other = grid[tx + ty * w]
                if other is not None:
                    ut = u.type
                    if ut.min_damage == ut.max_damage:
                        damage = ut.min_damage
                    else:
                        damage = ut.min_damage + self.rng.randrange(
                            1 + ut.max_damage - ut.min_damage
                        )
                    other.hp -= damage
                    if other.hp <= 0:
                        self.remove_unit(other)
            return
        d = action.parameter
        if not 0 <= d <= 3:
            return
        tx = u.x + DIRECTION_OFFSET_X[d]
        ty = u.y + DIRECTION_OFFSET_Y[d]
        inside = 0 <= tx < w and 0 <= ty < self.height
        if t == TYPE_MOVE:
            old = u.x + u.y * w
            alive = grid[old] is u
            u.x, u.y = tx, ty
            if alive:
                grid[old] = None
                grid[tx + ty * w] = u
            return
        target = grid[tx + ty * w] if inside else None
        if t == TYPE_HARVEST:
            if (
                target is not None
                and target.type.is_resource
                and u.type.can_harvest
                and u.resources == 0
            ):
                target.resources -= u.type.harvest_amount
                if target.resources <= 0:
                    self.remove_unit(target)
                u.resources = u.type.harvest_amount
            return
        if t == TYPE_RETURN:
            if target is not None and target.type.is_stockpile and u.resources > 0:
                self.banks[u.player] += u.resources
                u.resources = 0
            return
        if t == TYPE_PRODUCE:
            pt = action.unit_type
            new_id = self.next_unit_id
            self.next_unit_id += 1
            if self.banks[u.player] - pt.cost >= 0 and inside and target is None:  # type: ignore[union-attr]
                self.add_unit(Unit(pt, new_id, u.player, tx, ty, 0))  # type: ignore[arg-type]
                self.banks[u.player] -= pt.cost  # type: ignore[union-attr]

    # ------------------------------------------------------------------ end
    def gameover(self) -> bool:
        """Java ``gameover``: at most one player still owns units (resources don't count)."""
        c = self._counts
        return c[0] == 0 or c[1] == 0

    def winner(self) -> int:
        """The only player that still owns units, or -1 (both or neither: a draw)."""
        c0, c1 = self._counts
        if c0 > 0 and c1 == 0:
            return 0
        if c1 > 0 and c0 == 0:
            return 1
        return -1

    @property
    def done(self) -> bool:
        """Whether the game has ended: :meth:`gameover` or ``time >= max_cycles``."""
        c = self._counts
        return c[0] == 0 or c[1] == 0 or self.time >= self.max_cycles

    def unit_count(self, player: int) -> int:
        """How many units ``player`` owns (O(1))."""
        return self._counts[player]

    def next_change_time(self) -> int:
        """Java ``getNextChangeTime``: the next cycle at which something can change.

        That is now if any player has an idle unit, else the earliest completion time of
        a pending action (now when there is none).
        """
        assignments = self.assignments
        for u in self.units:
            if u.player >= 0 and u not in assignments:
                return self.time
        if not assignments:
            return self.time
        return min(a.end for a in assignments.values())

    # ------------------------------------------------------------------ clock
    def cycle_to_next_completion(self) -> bool:
        """Run cycles up to and including the next one in which a pending action can end.

        Equal to calling :meth:`cycle` until then (the cycles in between execute
        nothing), at the cost of one. With nothing pending it runs one cycle; it never
        runs past ``max_cycles``.

        Returns:
            Whether the game is over (:meth:`gameover`).
        """
        if self.assignments:
            # a lower bound of every pending end (exact unless a unit died since)
            target = min(self._next_end, self.max_cycles)
            if target - 1 > self.time:
                self.time = target - 1
        return self.cycle()

    def repeat_key(self) -> tuple | None:
        """Everything the rest of the game depends on, with times relative to now.

        Two states with equal keys, at different times, play on identically under the
        same orders (the engine never reads the absolute time, only ``max_cycles``
        does). Game loops use it to spot a game that has settled into a cycle.

        Returns:
            A hashable key, or ``None`` when the engine's own RNG is in play (random
            damage or ``CANCEL_RANDOM``), which the key does not cover.
        """
        utt = self.utt
        if utt.conflict_policy == CANCEL_RANDOM or any(
            t.min_damage != t.max_damage for t in utt.types
        ):
            return None
        now = self.time
        usage = self._usage
        pending = []
        for u, a in self.assignments.items():
            act = a.action
            pt = act.unit_type
            pending.append(
                (
                    u.id,
                    act.type,
                    act.parameter,
                    act.x,
                    act.y,
                    -1 if pt is None else pt.id,
                    a.time - now,
                    a.end - now,
                    a.pos,
                    a.cost,
                )
            )
        return (
            tuple(
                (u.id, u.type.id, u.player, u.x, u.y, u.hp, u.resources)
                for u in self.units
            ),
            tuple(pending),
            tuple(u.id for u in usage),
            self.banks[0],
            self.banks[1],
            self.next_unit_id,
            self._cancel_counter,
        )

    def shift_time(self, cycles: int) -> None:
        """Move the clock ``cycles`` ahead, with every pending action moved alike.

        When :meth:`repeat_key` (and the players' own state) repeats with period ``p``,
        shifting by a multiple of ``p`` lands exactly where playing on would have.

        Raises:
            ValueError: ``cycles`` is negative or would pass ``max_cycles``.
        """
        if cycles < 0 or self.time + cycles > self.max_cycles:
            raise ValueError(
                f"cannot shift the clock by {cycles} cycles from {self.time} "
                f"(the game ends at {self.max_cycles})"
            )
        self.time += cycles
        for a in self.assignments.values():
            a.time += cycles
            a.end += cycles
        if self._next_end != _NEVER:
            self._next_end += cycles

    def __repr__(self) -> str:
        return (
            f"GameState({self.width}x{self.height}, time={self.time}, banks={self.banks}, "
            f"units={len(self.units)})"
        )
