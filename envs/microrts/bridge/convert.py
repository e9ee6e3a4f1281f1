"""The Java engine's JSON forms of unit tables, game states and actions, both ways.

The Java ``SocketAI`` (JSON language) sends ``UnitTypeTable.toJSON`` and
``GameState.toJSON`` and reads back ``PlayerAction.fromJSON``. The readers here turn
those into this engine's :class:`~innatecoder.envs.microrts.engine.UnitTypeTable` and
:class:`~innatecoder.envs.microrts.engine.GameState` (unit types by name, units in the
Java list order, pending actions with their cell and cost reservations); the writers
produce the same text the Java engine writes, which the tests and the benchmark use to
play the Java side.

Every reader raises :class:`BridgeFormatError` naming the field that was wrong, never a
``KeyError`` from deep inside.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, MutableMapping
from typing import Any

from ..engine import (
    TYPE_ATTACK_LOCATION,
    TYPE_NONE,
    TYPE_PRODUCE,
    GameState,
    MicroRTSError,
    Unit,
    UnitAction,
    UnitType,
    UnitTypeTable,
    default_max_cycles,
    make_unit_type_table,
)
from ..engine.mapfile import MAX_MAP_CELLS, compress_terrain, terrain_from_string
from .errors import BridgeFormatError

__all__ = [
    "BridgeFormatError",
    "Constants",
    "utt_from_json",
    "utt_to_json",
    "state_from_json",
    "state_to_json",
    "actions_to_json",
    "actions_from_json",
]

#: Java field name -> this engine's UnitType attribute (``UnitType.toJSON`` order).
_UTT_INTS = (
    ("cost", "cost"),
    ("hp", "hp"),
    ("minDamage", "min_damage"),
    ("maxDamage", "max_damage"),
    ("attackRange", "attack_range"),
    ("produceTime", "produce_time"),
    ("moveTime", "move_time"),
    ("attackTime", "attack_time"),
    ("harvestTime", "harvest_time"),
    ("returnTime", "return_time"),
    ("harvestAmount", "harvest_amount"),
    ("sightRadius", "sight_radius"),
)
_UTT_BOOLS = (
    ("isResource", "is_resource"),
    ("isStockpile", "is_stockpile"),
    ("canHarvest", "can_harvest"),
    ("canMove", "can_move"),
    ("canAttack", "can_attack"),
)
_JAVA_INT = 2**31 - 1
#: Most units a state may hold (real games have a few hundred; the engine's repeated-id
#: check is linear per unit, so this also bounds the work one message can cause).
MAX_UNITS = 10_000
#: A pending action further from now than this is refused (Java ints; games end far sooner).
_MAX_DURATION = 10**6


class Constants:
    """The map size and terrain, kept when a state omits them (``constants_in_state=false``).

    Attributes:
        width: Map width.
        height: Map height.
        terrain: 0/1 per cell ``x + y * width``.
        text: The terrain as the state wrote it (a repeat is not decoded again).
    """

    __slots__ = ("width", "height", "terrain", "text")

    def __init__(
        self, width: int, height: int, terrain: tuple[int, ...], text: str = ""
    ) -> None:
        self.width = width
        self.height = height
        self.terrain = terrain
        self.text = text

    def __repr__(self) -> str:
        return f"Constants({self.width}x{self.height})"


# ---------------------------------------------------------------------- field access
def _load(text: str | bytes | Any, what: str) -> Any:
    if not isinstance(text, (str, bytes, bytearray)):
        return text
    try:
        return json.loads(text)
    except (ValueError, RecursionError) as exc:
        raise BridgeFormatError(f"{what}: not valid JSON ({exc})") from None


def _obj(value: Any, what: str) -> Mapping[str, Any]:
    if not isinstance(value, dict):
        raise BridgeFormatError(
            f"{what}: expected a JSON object, got {type(value).__name__}"
        )
    return value


def _int(
    o: Mapping[str, Any],
    key: str,
    what: str,
    default: int | None = None,
    low: int = -_JAVA_INT - 1,
    high: int = _JAVA_INT,
) -> int:
    value = o.get(key, default)
    if value is None:
        raise BridgeFormatError(f"{what}: missing field {key!r}")
    if type(value) is not int:
        raise BridgeFormatError(
            f"{what}: field {key!r} must be an integer, got {value!r}"
        )
    if not low <= value <= high:
        raise BridgeFormatError(
            f"{what}: field {key!r} = {value} is outside [{low}, {high}]"
        )
    return value


def _unit_ref(
    o: Mapping[str, Any], key: str, by_id: Mapping[int, Unit], what: str
) -> Unit:
    """The unit whose (Java ``long``) ID is ``o[key]``; a message may name only known units."""
    uid = _int(o, key, what, None, -(2**63), 2**63 - 1)
    unit = by_id.get(uid)
    if unit is None:
        raise BridgeFormatError(f"{what}: no unit with ID {uid}")
    return unit


def _bool(o: Mapping[str, Any], key: str, what: str, default: bool) -> bool:
    value = o.get(key, default)
    if type(value) is not bool:
        raise BridgeFormatError(
            f"{what}: field {key!r} must be true or false, got {value!r}"
        )
    return value


def _str(o: Mapping[str, Any], key: str, what: str) -> str:
    value = o.get(key)
    if not isinstance(value, str):
        raise BridgeFormatError(
            f"{what}: field {key!r} must be a string, got {value!r}"
        )
    return value


def _list(o: Mapping[str, Any], key: str, what: str) -> list[Any]:
    value = o.get(key, [])
    if not isinstance(value, list):
        raise BridgeFormatError(f"{what}: field {key!r} must be a list, got {value!r}")
    return value


# ---------------------------------------------------------------------- unit tables
def utt_from_json(text: str | bytes | Mapping[str, Any]) -> UnitTypeTable:
    """Read ``UnitTypeTable.toJSON``; a stock table (1, 2 or 3) keeps its version number.

    Raises:
        BridgeFormatError: Not JSON, a missing or mistyped field, type ids out of order,
            or a ``produces`` name that no type has.
    """
    root = _obj(_load(text, "unit type table"), "unit type table")
    policy = _int(root, "moveConflictResolutionStrategy", "unit type table", 1, 1, 3)
    raw_types = _list(root, "unitTypes", "unit type table")
    if not raw_types:
        raise BridgeFormatError("unit type table: no unitTypes")
    types: list[UnitType] = []
    names: dict[str, UnitType] = {}
    for i, raw in enumerate(raw_types):
        what = f"unit type table: unitTypes[{i}]"
        o = _obj(raw, what)
        type_id = _int(o, "ID", what, i)
        if type_id != i:
            raise BridgeFormatError(
                f"{what}: ID {type_id}, expected {i} (the list order)"
            )
        name = _str(o, "name", what)
        if name in names:
            raise BridgeFormatError(f"{what}: repeated type name {name!r}")
        fields: dict[str, int | bool] = {}
        for key, attr in _UTT_INTS:
            if key in o:
                fields[attr] = _int(o, key, what)
        for key, attr in _UTT_BOOLS:
            if key in o:
                fields[attr] = _bool(o, key, what, False)
        ut = UnitType(i, name, **fields)
        types.append(ut)
        names[name] = ut
    for raw, ut in zip(raw_types, types, strict=True):
        for key, target in (("produces", ut.produces), ("producedBy", ut.produced_by)):
            for other in _list(raw, key, f"unit type {ut.name!r}"):
                if not isinstance(other, str) or other not in names:
                    raise BridgeFormatError(
                        f"unit type {ut.name!r}: {key} names an unknown type {other!r}"
                    )
                target.append(names[other])
    table = UnitTypeTable(types, conflict_policy=policy)
    wanted = [t.as_dict() for t in table]
    for version in (2, 1, 3):
        stock = make_unit_type_table(version, policy)
        if [t.as_dict() for t in stock] == wanted:
            return stock
    return table


def utt_to_json(utt: UnitTypeTable) -> str:
    """The table in ``UnitTypeTable.toJSON``'s form (what ``SocketAI`` sends after ``utt``)."""
    out = []
    for ut in utt:
        o: dict[str, Any] = {"ID": ut.id, "name": ut.name}
        for key, attr in _UTT_INTS + _UTT_BOOLS:
            o[key] = getattr(ut, attr)
        o["produces"] = [t.name for t in ut.produces]
        o["producedBy"] = [t.name for t in ut.produced_by]
        out.append(o)
    return json.dumps(
        {"moveConflictResolutionStrategy": utt.conflict_policy, "unitTypes": out}
    )


# ---------------------------------------------------------------------- actions
def _action_to_obj(action: UnitAction) -> dict[str, Any]:
    o: dict[str, Any] = {"type": action.type}
    if action.type == TYPE_ATTACK_LOCATION:
        o["x"] = action.x
        o["y"] = action.y
    else:
        if action.parameter != -1:
            o["parameter"] = action.parameter
        if action.unit_type is not None:
            o["unitType"] = action.unit_type.name
    return o


def _action_from_obj(raw: Any, utt: UnitTypeTable, what: str) -> UnitAction:
    o = _obj(raw, what)
    t = _int(o, "type", what, TYPE_NONE, 0, 5)
    if t == TYPE_ATTACK_LOCATION:
        return UnitAction(t, -1, _int(o, "x", what), _int(o, "y", what))
    parameter = _int(o, "parameter", what, -1)
    if t == TYPE_NONE:
        if not -1 <= parameter <= _MAX_DURATION:
            raise BridgeFormatError(
                f"{what}: wait duration {parameter} is outside [-1, {_MAX_DURATION}]"
            )
        return UnitAction(t, parameter)
    if not 0 <= parameter <= 3:
        raise BridgeFormatError(
            f"{what}: direction {parameter} is not 0 (up), 1 (right), 2 (down) or 3 (left)"
        )
    unit_type = None
    if t == TYPE_PRODUCE:
        name = _str(o, "unitType", what)
        unit_type = utt.get(name)
        if unit_type is None:
            raise BridgeFormatError(f"{what}: unknown unitType {name!r}")
    return UnitAction(t, parameter, unit_type=unit_type)


def actions_to_json(actions: list[tuple[Unit, UnitAction]]) -> str:
    """One player's orders in ``PlayerAction.toJSON``'s form (the ``getAction`` answer)."""
    return json.dumps(
        [{"unitID": u.id, "unitAction": _action_to_obj(a)} for u, a in actions]
    )


def actions_from_json(
    text: str | bytes | list[Any], state: GameState
) -> list[tuple[Unit, UnitAction]]:
    """Read a ``getAction`` answer against ``state`` (what Java's ``fromJSON`` does).

    Raises:
        BridgeFormatError: Not a JSON list of ``{unitID, unitAction}``, or a unit id that
            is not in ``state``.
    """
    raw = _load(text, "action list")
    if not isinstance(raw, list):
        raise BridgeFormatError(
            f"action list: expected a JSON list, got {type(raw).__name__}"
        )
    by_id = {u.id: u for u in state.units}
    out = []
    for i, item in enumerate(raw):
        what = f"action list[{i}]"
        o = _obj(item, what)
        unit = _unit_ref(o, "unitID", by_id, what)
        out.append((unit, _action_from_obj(o.get("unitAction"), state.utt, what)))
    return out


# ---------------------------------------------------------------------- game states
def _terrain(text: str, width: int, height: int) -> tuple[int, ...]:
    size = width * height
    try:
        return terrain_from_string(text, size, "game state")
    except MicroRTSError as exc:
        # Java's compressTerrain drops a last run of length one; that cell differs
        # from the cell before it, so it can be put back.
        if "A" in text or "B" in text:
            try:
                cells = terrain_from_string(text, size - 1, "game state")
            except MicroRTSError:
                raise BridgeFormatError(str(exc)) from None
            return cells + (1 - cells[-1],)
        raise BridgeFormatError(str(exc)) from None


def state_from_json(
    text: str | bytes | Mapping[str, Any],
    utt: UnitTypeTable,
    *,
    constants: Constants | None = None,
    reuse: MutableMapping[int, Unit] | None = None,
) -> tuple[GameState, Constants]:
    """Read ``GameState.toJSON`` into an engine state.

    Units keep the Java list order; each pending action is re-issued at the cycle it
    was issued (banks raised meanwhile, so an order Java accepted is never cancelled
    here as over budget), so it ends when Java's does and holds the same cell and cost.
    An order that is no longer legal on this state (an attack whose target has walked
    off) stays pending as a wait of the same length.

    Args:
        text: The state JSON (text or already parsed).
        utt: The table the ``utt`` message gave.
        constants: Map size and terrain to use when the state leaves them out.
        reuse: Units of the previous state by id. A unit with the same id, owner and
            type is updated in place and kept, so a bot that remembers units between
            calls (the abstraction-layer bots) sees the same objects; the mapping is
            refilled with this state's units.

    Returns:
        The state and the constants it used (to pass to the next call).

    Raises:
        BridgeFormatError: Not JSON, a missing or mistyped field, an unknown unit type,
            two units in one cell, a unit outside the map, or a pending action for a
            unit that is not there.
    """
    root = _obj(_load(text, "game state"), "game state")
    time = _int(root, "time", "game state", None, 0)
    pgs = _obj(root.get("pgs"), "game state: pgs")
    if "width" in pgs or "height" in pgs or "terrain" in pgs:
        width = _int(pgs, "width", "game state: pgs", None, 1)
        height = _int(pgs, "height", "game state: pgs", None, 1)
        if width * height > MAX_MAP_CELLS:
            raise BridgeFormatError(
                f"game state: a {width}x{height} map is over {MAX_MAP_CELLS} cells"
            )
        raw_terrain = _str(pgs, "terrain", "game state: pgs")
        if constants is None or (constants.width, constants.height, constants.text) != (
            width,
            height,
            raw_terrain,
        ):
            terrain = _terrain(raw_terrain, width, height)
            constants = Constants(width, height, terrain, raw_terrain)
    elif constants is None:
        raise BridgeFormatError(
            "game state: no width/height/terrain, and no earlier state or "
            "preGameAnalysis gave them (constants_in_state=false needs preGameAnalysis)"
        )
    width, height = constants.width, constants.height
    banks = [0, 0]
    seen = set()
    for i, raw in enumerate(_list(pgs, "players", "game state: pgs")):
        what = f"game state: players[{i}]"
        o = _obj(raw, what)
        pid = _int(o, "ID", what, None, 0, 1)
        if pid in seen:
            raise BridgeFormatError(f"{what}: repeated player ID {pid}")
        seen.add(pid)
        banks[pid] = _int(o, "resources", what, 0)
    if seen != {0, 1}:
        raise BridgeFormatError(
            f"game state: players must be IDs 0 and 1, got {sorted(seen)}"
        )
    old = reuse if reuse is not None else {}
    units: list[Unit] = []
    by_id: dict[int, Unit] = {}
    raw_units = _list(pgs, "units", "game state: pgs")
    if len(raw_units) > MAX_UNITS:
        raise BridgeFormatError(
            f"game state: {len(raw_units)} units, more than the {MAX_UNITS} accepted"
        )
    for i, raw in enumerate(raw_units):
        what = f"game state: units[{i}]"
        o = _obj(raw, what)
        name = _str(o, "type", what)
        utype = utt.get(name)
        if utype is None:
            raise BridgeFormatError(f"{what}: unknown unit type {name!r}")
        uid = _int(o, "ID", what, None, 0, 2**63 - 1)
        if uid in by_id:
            raise BridgeFormatError(f"{what}: repeated unit ID {uid}")
        player = _int(o, "player", what, -1, -1, 1)
        x = _int(o, "x", what, None, 0, width - 1)
        y = _int(o, "y", what, None, 0, height - 1)
        resources = _int(o, "resources", what, 0)
        hp = _int(o, "hitpoints", what, utype.hp)
        unit = old.get(uid)
        if unit is not None and unit.type is utype and unit.player == player:
            unit.x, unit.y, unit.resources, unit.hp = x, y, resources, hp
        else:
            unit = Unit(utype, uid, player, x, y, resources, hp)
        units.append(unit)
        by_id[uid] = unit
    max_cycles = max(default_max_cycles(height), time + 1)
    try:
        state = GameState(
            utt,
            width,
            height,
            constants.terrain,
            banks,
            units,
            max_cycles=max_cycles,
        )
    except ValueError as exc:
        raise BridgeFormatError(f"game state: {exc}") from None
    pending = []
    for i, raw in enumerate(_list(root, "actions", "game state")):
        what = f"game state: actions[{i}]"
        o = _obj(raw, what)
        unit = _unit_ref(o, "ID", by_id, what)
        if unit.player < 0:
            raise BridgeFormatError(f"{what}: unit {unit.id} is a resource")
        issued = _int(o, "time", what, None, 0, time)
        action = _action_from_obj(o.get("action"), utt, f"{what}: action")
        pending.append((unit, action, issued))
    if pending:
        state.banks = [_JAVA_INT, _JAVA_INT]
        for unit, action, issued in pending:
            state.time = issued
            state.issue([(unit, action)], unit.player)
        state.banks = banks
    state.time = time
    if reuse is not None:
        reuse.clear()
        reuse.update(by_id)
    return state, constants


def state_to_json(
    state: GameState, *, include_constants: bool = True, compress: bool = False
) -> str:
    """The state in ``GameState.toJSON``'s form (pending actions in assignment order).

    Args:
        state: The state.
        include_constants: Write width, height and terrain (Java's ``constants_in_state``).
        compress: Write the terrain run-length coded (Java's ``compress_terrain``).
    """
    pgs: dict[str, Any] = {}
    if include_constants:
        pgs["width"] = state.width
        pgs["height"] = state.height
        pgs["terrain"] = (
            compress_terrain(tuple(state.terrain))
            if compress
            else "".join("1" if t else "0" for t in state.terrain)
        )
    pgs["players"] = [
        {"ID": 0, "resources": state.banks[0]},
        {"ID": 1, "resources": state.banks[1]},
    ]
    pgs["units"] = [
        {
            "type": u.type.name,
            "ID": u.id,
            "player": u.player,
            "x": u.x,
            "y": u.y,
            "resources": u.resources,
            "hitpoints": u.hp,
        }
        for u in state.units
    ]
    actions = [
        {"ID": a.unit.id, "time": a.time, "action": _action_to_obj(a.action)}
        for a in state.assignments.values()
    ]
    return json.dumps({"time": state.time, "pgs": pgs, "actions": actions})
