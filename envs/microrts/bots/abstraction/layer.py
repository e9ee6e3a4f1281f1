"""The abstraction-layer AI (Java ``ai.abstraction.AbstractionLayerAI``).

A bot built on :class:`AbstractionLayerAI` does not order low-level actions. It keeps one
persistent *abstract action* per unit (move to a cell, harvest a resource for a base,
attack a unit, build a structure at a cell, train a unit type, stay idle) and, once per
cycle, :meth:`AbstractionLayerAI.translate_actions` turns the abstract actions of the idle
units into at most one :class:`~innatecoder.envs.microrts.engine.actions.UnitAction` each:

1. Entries whose unit died or whose abstract action is complete are dropped.
2. For every other entry whose unit is idle, the abstract action proposes an action; the
   cells it claims are added to a running :class:`CycleClaims` that later path searches
   of the same cycle treat as blocked.
3. The proposals are kept only if they are consistent (cells and bank) with all pending
   reservations plus the proposals kept before them.
4. Every idle unit of the player without an order gets NONE(10): the "parking" that sets
   the decision rhythm of all scripted bots.

Build sites come from Java's ring search around the worker (top row, right column,
bottom row, left column of rings 1, 2, ...).
"""

from __future__ import annotations

from collections.abc import Sequence

from ...engine import GameState, ResourceUsage, Unit, UnitAction, UnitType, action_usage
from ...engine.pathfinding import java_divmod
from ...engine.usage import action_claim
from ..base import PARKING_DURATION, Bot, PlayerAction, fill_with_nones
from .abstract_action import AbstractAction
from .attack import Attack, Idle
from .build import Build
from .census import Census, nearest
from .harvest import Harvest
from .move import Move
from .pathfinding import CycleClaims
from .train import Train

__all__ = ["AbstractionLayerAI"]


class AbstractionLayerAI(Bot):
    """Base class of the rush bots: abstract actions per unit, translated every cycle.

    Subclasses implement :meth:`plan`, which sets abstract actions with :meth:`move`,
    :meth:`train`, :meth:`build`, :meth:`harvest`, :meth:`attack` and :meth:`idle`;
    :meth:`get_action` then calls :meth:`translate_actions`.
    """

    def __init__(self, seed: int | None = None) -> None:
        super().__init__(seed)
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
            and not state.has_idle_unit()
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
        # a proposal that claims no cell and no cost carries None: always consistent
        desires: list[tuple[Unit, UnitAction, ResourceUsage | None]] = []
        ru: CycleClaims | None = None
        tried_train = False
        to_delete = []
        assignments = state.assignments
        contains = state.contains
        width = state.width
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
                    if action_claim(u, ua, width) == (-1, 0):
                        desires.append((u, ua, None))
                    else:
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
                if usage is None:
                    pa.append((u, ua))
                elif r.consistent_with(usage, state):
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
        resource = nearest(census.resources, worker.x, worker.y)
        base = nearest(census.stockpiles, worker.x, worker.y)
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
