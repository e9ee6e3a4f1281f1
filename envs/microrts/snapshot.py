"""The game state as the env publishes it: the input contract of programmatic policies.

``infos[agent]["state"]`` is a :class:`GameSnapshot`: named tuples, so it is read only,
hashable, cheap to compare and safe to keep after the game has moved on. Units appear in
engine order (the order the scripted bots and the MicroLanguage break ties with), each
with its pending action. :func:`snapshot` freezes a live
:class:`~innatecoder.envs.microrts.engine.GameState`; it needs no numpy, gymnasium or
pettingzoo.
"""

from __future__ import annotations

from typing import NamedTuple

from .engine import ACTION_NAMES, GameState

__all__ = ["ActionInfo", "UnitInfo", "GameSnapshot", "snapshot"]


class ActionInfo(NamedTuple):
    """A unit's pending action.

    Attributes:
        type: Action code (0 NONE ... 5 ATTACK_LOCATION).
        name: ``"wait"``, ``"move"``, ``"harvest"``, ``"return"``, ``"produce"`` or
            ``"attack_location"``.
        parameter: Direction (0 up .. 3 right/down/left), or the wait duration for NONE.
        x: Attack target column (attacks only, else 0).
        y: Attack target row (attacks only, else 0).
        unit_type: Name of the type being produced, else ``None``.
        issued: Cycle the action was issued.
        end: Cycle at which it completes.
    """

    type: int
    name: str
    parameter: int
    x: int
    y: int
    unit_type: str | None
    issued: int
    end: int


class UnitInfo(NamedTuple):
    """One unit as the env publishes it.

    Attributes:
        id: Unit id.
        type: Type name (``"Worker"`` ...).
        type_id: Type id (0 Resource .. 6 Ranged).
        owner: 0 or 1, -1 for resources.
        x: Column.
        y: Row (0 at the top).
        hp: Hit points.
        resources: Carried (workers) or left (resource units).
        action: The pending action, or ``None`` when the unit is idle.
    """

    id: int
    type: str
    type_id: int
    owner: int
    x: int
    y: int
    hp: int
    resources: int
    action: ActionInfo | None


class GameSnapshot(NamedTuple):
    """A read-only picture of the whole game at one cycle.

    Attributes:
        time: The cycle.
        max_cycles: The draw limit.
        width: Map width.
        height: Map height.
        terrain: 0/1 per cell ``x + y * width``.
        banks: Player 0's and player 1's banked resources.
        units: All units in engine order (the order bots break ties with).
        utt_version: The unit-type table version.
    """

    time: int
    max_cycles: int
    width: int
    height: int
    terrain: tuple[int, ...]
    banks: tuple[int, int]
    units: tuple[UnitInfo, ...]
    utt_version: int

    def units_of(self, player: int) -> tuple[UnitInfo, ...]:
        """The units owned by ``player`` (-1: resources), in engine order."""
        return tuple(u for u in self.units if u.owner == player)

    def unit_at(self, x: int, y: int) -> UnitInfo | None:
        """The unit in cell ``(x, y)``, or ``None``."""
        for u in self.units:
            if u.x == x and u.y == y:
                return u
        return None

    def idle_units(self, player: int) -> tuple[UnitInfo, ...]:
        """The units of ``player`` that can take an order now."""
        return tuple(u for u in self.units if u.owner == player and u.action is None)


def snapshot(state: GameState) -> GameSnapshot:
    """Freeze ``state`` into a :class:`GameSnapshot`."""
    assignments = state.assignments
    units = []
    for u in state.units:
        a = assignments.get(u)
        info = None
        if a is not None:
            act = a.action
            info = ActionInfo(
                act.type,
                ACTION_NAMES[act.type],
                act.parameter,
                act.x,
                act.y,
                None if act.unit_type is None else act.unit_type.name,
                a.time,
                a.end,
            )
        units.append(
            UnitInfo(
                u.id,
                u.type.name,
                u.type.id,
                u.player,
                u.x,
                u.y,
                u.hp,
                u.resources,
                info,
            )
        )
    return GameSnapshot(
        state.time,
        state.max_cycles,
        state.width,
        state.height,
        tuple(state.terrain),
        (state.banks[0], state.banks[1]),
        tuple(units),
        state.utt.version,
    )
