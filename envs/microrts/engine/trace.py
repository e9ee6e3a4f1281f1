"""Reading and replaying official MicroRTS traces (``rts.Trace`` inside a zip file).

A trace zip holds one XML entry whose root ``rts.Trace`` carries the unit-type table it
was recorded with (``rts.units.UnitTypeTable``) and a list of ``rts.TraceEntry``
elements. Each entry has a cycle ``time``, the full physical state at that cycle (before
the orders were issued) and the orders both players gave then (``<action unitID=..>``
holding a ``<UnitAction>``). The Java recorders write an entry at time 0, one for every
cycle in which some order was given, and a last one with the final state.

:func:`replay_trace` starts from the first entry's state under the recorded table,
issues each entry's orders (P0's, then P1's, as the Java loop does), cycles up to the
next entry and compares the whole physical state; it reports the first cycle at which
this engine's state differs from the recorded one.

Entry times are Java ``int`` values (``TraceEntry`` reads them with ``Integer.parseInt``),
so a time past 2**31 - 1, like any other number a Java field cannot hold, is a
:class:`TraceFormatError`. Between two entries nobody gives an order, so the replay jumps
from one action completion to the next instead of stepping cycle by cycle, as Java's
``Trace.getGameStateAtCycle`` does: same states, and the cost no longer grows with the
gap (an entry at cycle 2**31 - 1 replays as fast as one at cycle 600).
"""

from __future__ import annotations

import os
import zipfile
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from xml.etree.ElementTree import Element

from .actions import UnitAction
from .errors import MapFormatError, TraceFormatError
from .mapfile import GameMap, java_int, map_from_element, map_lines, safe_fromstring
from .state import GameState
from .units import _BOOL_FIELDS, _INT_FIELDS, Unit, UnitType, UnitTypeTable

__all__ = [
    "TraceRecorder",
    "trace_to_xml",
    "write_trace",
    "Trace",
    "TraceEntry",
    "TraceOrder",
    "ReplayResult",
    "read_trace",
    "parse_trace_xml",
    "replay_trace",
    "utt_from_element",
]

_XML_NAMES = {
    "cost": "cost",
    "hp": "hp",
    "min_damage": "minDamage",
    "max_damage": "maxDamage",
    "attack_range": "attackRange",
    "produce_time": "produceTime",
    "move_time": "moveTime",
    "attack_time": "attackTime",
    "harvest_time": "harvestTime",
    "return_time": "returnTime",
    "harvest_amount": "harvestAmount",
    "sight_radius": "sightRadius",
    "is_resource": "isResource",
    "is_stockpile": "isStockpile",
    "can_harvest": "canHarvest",
    "can_move": "canMove",
    "can_attack": "canAttack",
}
_MAX_TRACE_BYTES = 512 * 1024 * 1024


@dataclass(frozen=True)
class TraceOrder:
    """One recorded order: the acting unit's id (in that entry's state) and the action."""

    unit_id: int
    action: UnitAction


@dataclass(frozen=True)
class TraceEntry:
    """One recorded cycle: its time, the physical state then, and the orders given."""

    time: int
    state: GameMap
    orders: tuple[TraceOrder, ...]


@dataclass(frozen=True)
class Trace:
    """A whole trace: the unit-type table it was recorded with and its entries."""

    utt: UnitTypeTable
    entries: tuple[TraceEntry, ...]


@dataclass
class ReplayResult:
    """Outcome of :func:`replay_trace`.

    Attributes:
        ok: Every recorded state was reproduced.
        first_divergence: The first cycle whose state differs, or ``None``.
        cycles: The last cycle reached by the replay.
        entries_checked: How many recorded states were compared (and matched).
        message: What differed (empty when ``ok``).
        winner: The replayed game's :meth:`GameState.winner` at the end.
    """

    ok: bool
    first_divergence: int | None
    cycles: int
    entries_checked: int
    message: str = ""
    winner: int = -1


def _bool(value: str | None) -> bool:
    return (value or "").strip().lower() == "true"


def utt_from_element(elem: Element, what: str = "trace") -> UnitTypeTable:
    """Build a :class:`UnitTypeTable` from an ``rts.units.UnitTypeTable`` element."""
    try:
        policy = java_int(
            elem.get("moveConflictResolutionStrategy", "1"),
            "moveConflictResolutionStrategy",
            what,
            error=TraceFormatError,
        )
        type_elems = [e for e in elem if e.tag == "rts.units.UnitType"]
        types: list[UnitType] = []
        for i, te in enumerate(type_elems):
            name = te.get("name")
            if not name:
                raise TraceFormatError(f"{what}: a unit type lacks its name")
            tid = java_int(
                te.get("ID", str(i)),
                "ID",
                f"{what}: unit type {name!r}",
                error=TraceFormatError,
            )
            if tid != i:
                raise TraceFormatError(
                    f"{what}: unit type {name!r} has ID {tid}, expected {i}"
                )
            fields: dict[str, int | bool] = {}
            for key in _INT_FIELDS:
                raw = te.get(_XML_NAMES[key])
                if raw is None:
                    raise TraceFormatError(
                        f"{what}: unit type {name!r} lacks {_XML_NAMES[key]!r}"
                    )
                fields[key] = java_int(
                    raw,
                    _XML_NAMES[key],
                    f"{what}: unit type {name!r}",
                    error=TraceFormatError,
                )
            for key in _BOOL_FIELDS:
                fields[key] = _bool(te.get(_XML_NAMES[key]))
            types.append(UnitType(tid, name, **fields))
        by_name = {t.name: t for t in types}
        for t, te in zip(types, type_elems, strict=True):
            for tag, target in (
                ("produces", t.produces),
                ("producedBy", t.produced_by),
            ):
                for pe in te.findall(tag):
                    other = by_name.get(pe.get("type", ""))
                    if other is None:
                        raise TraceFormatError(
                            f"{what}: unit type {t.name!r} {tag} unknown type {pe.get('type')!r}"
                        )
                    target.append(other)
        return UnitTypeTable(types, version=0, conflict_policy=policy)
    except ValueError as exc:
        if isinstance(exc, TraceFormatError):
            raise
        raise TraceFormatError(f"{what}: bad unit type table ({exc})") from None


def _action_from_element(e: Element, utt: UnitTypeTable, what: str) -> UnitAction:
    where = f"{what}: <UnitAction>"
    kind, param, x, y = (
        java_int(e.get(k, default), k, where, error=TraceFormatError)
        for k, default in (("type", "0"), ("parameter", "-1"), ("x", "0"), ("y", "0"))
    )
    tname = e.get("unitType")
    utype = None
    if tname is not None:
        utype = utt.get(tname)
        if utype is None:
            raise TraceFormatError(
                f"{what}: UnitAction names unknown unit type {tname!r}"
            )
    if not 0 <= kind <= 5:
        raise TraceFormatError(f"{what}: UnitAction type {kind} is not 0..5")
    if kind == 4 and utype is None:
        raise TraceFormatError(f"{what}: a PRODUCE UnitAction lacks its unitType")
    return UnitAction(kind, param, x, y, utype)


def parse_trace_xml(data: bytes | str, what: str = "trace") -> Trace:
    """Parse the XML text of an ``rts.Trace`` document.

    Raises:
        TraceFormatError: Not a well-formed trace (the message says what is wrong).
    """
    try:
        root = safe_fromstring(data, what)
    except MapFormatError as exc:
        raise TraceFormatError(str(exc)) from None
    if root.tag != "rts.Trace":
        raise TraceFormatError(
            f"{what}: root element is <{root.tag}>, expected <rts.Trace>"
        )
    utt_e = root.find("rts.units.UnitTypeTable")
    entries_e = root.find("entries")
    if utt_e is None or entries_e is None:
        raise TraceFormatError(f"{what}: needs <rts.units.UnitTypeTable> and <entries>")
    utt = utt_from_element(utt_e, what)
    entries: list[TraceEntry] = []
    for k, ee in enumerate(entries_e):
        where = f"{what}, entry {k}"
        raw_time = ee.get("time")
        if raw_time is None:
            raise TraceFormatError(f"{where}: missing time attribute")
        time = java_int(raw_time, "time", where, error=TraceFormatError)
        if time < 0:
            raise TraceFormatError(f"{where}: time {time} is negative")
        pgs_e = ee.find("rts.PhysicalGameState")
        if pgs_e is None:
            raise TraceFormatError(f"{where}: missing <rts.PhysicalGameState>")
        try:
            gm = map_from_element(pgs_e, f"t{time}", where)
        except MapFormatError as exc:
            raise TraceFormatError(str(exc)) from None
        orders: list[TraceOrder] = []
        actions_e = ee.find("actions")
        for ae in [] if actions_e is None else list(actions_e):
            ua_e = ae.find("UnitAction")
            if ua_e is None:
                raise TraceFormatError(f"{where}: an <action> lacks its <UnitAction>")
            uid = java_int(
                ae.get("unitID", ""),
                "unitID",
                f"{where}: <action>",
                long=True,
                error=TraceFormatError,
            )
            orders.append(TraceOrder(uid, _action_from_element(ua_e, utt, where)))
        entries.append(TraceEntry(time, gm, tuple(orders)))
    if not entries:
        raise TraceFormatError(f"{what}: the trace has no entries")
    return Trace(utt, tuple(entries))


def read_trace(path: str | os.PathLike[str]) -> Trace:
    """Read a trace file: a zip with a single ``rts.Trace`` entry, or the bare XML.

    Raises:
        FileNotFoundError: No such file.
        TraceFormatError: Not a valid trace.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"no trace file at {str(p)!r}")
    what = f"trace {p.name!r}"
    if zipfile.is_zipfile(p):
        with zipfile.ZipFile(p) as z:
            infos = [i for i in z.infolist() if not i.is_dir()]
            if len(infos) != 1:
                raise TraceFormatError(
                    f"{what}: the zip must hold exactly one entry, found {len(infos)}"
                )
            if infos[0].file_size > _MAX_TRACE_BYTES:
                raise TraceFormatError(
                    f"{what}: the trace entry is larger than {_MAX_TRACE_BYTES} bytes"
                )
            data = z.read(infos[0])
    else:
        data = p.read_bytes()
    return parse_trace_xml(data, what)


def _physical_diff(gs: GameState, recorded: GameMap) -> str:
    """Empty when the physical states agree, else a description of the first difference."""
    if list(recorded.banks) != gs.banks:
        return f"banks {gs.banks} != recorded {list(recorded.banks)}"
    if len(recorded.units) != len(gs.units):
        return f"{len(gs.units)} units != recorded {len(recorded.units)}"
    for i, (u, r) in enumerate(zip(gs.units, recorded.units, strict=True)):
        mine = (u.type.name, u.player, u.x, u.y, u.resources, u.hp)
        theirs = (r.type_name, r.player, r.x, r.y, r.resources, r.hp)
        if mine != theirs:
            return f"unit #{i}: {mine} != recorded {theirs} (type, owner, x, y, resources, hp)"
    return ""


def _run_until(gs: GameState, time: int) -> None:
    """Run the cycles up to ``time`` with no new orders, jumping over idle stretches.

    A cycle in which no pending action ends only moves the clock, so the clock is set
    to the cycle before the next completion and that one cycle is run: the states are
    those of cycling one at a time, at a cost per completion rather than per cycle.
    """
    while gs.time < time:
        pending = gs.assignments
        nxt = min((a.end for a in pending.values()), default=time)
        nxt = min(nxt, time)
        if nxt - 1 > gs.time:
            gs.time = nxt - 1
        gs.cycle()


def replay_trace(trace: Trace | str | os.PathLike[str]) -> ReplayResult:
    """Replay a trace under its recorded unit table and compare every recorded state.

    Unit ids of produced units differ between engines (Java draws them from a
    JVM-wide counter), so orders are matched to units by position and type in the
    recorded state, as the Java ``Trace.getGameStateAtCycle`` does.
    """
    if not isinstance(trace, Trace):
        trace = read_trace(trace)
    first = trace.entries[0]
    gs = GameState.from_map(first.state, trace.utt, max_cycles=2**62)
    gs.time = first.time
    checked = 0
    for entry in trace.entries:
        if entry.time < gs.time:
            return ReplayResult(
                False,
                entry.time,
                gs.time,
                checked,
                f"entry times go backwards at {entry.time}",
                gs.winner(),
            )
        _run_until(gs, entry.time)
        diff = _physical_diff(gs, entry.state)
        if diff:
            return ReplayResult(
                False,
                entry.time,
                gs.time,
                checked,
                f"cycle {entry.time}: {diff}",
                gs.winner(),
            )
        checked += 1
        if not entry.orders:
            continue
        by_id = {r.unit_id: r for r in entry.state.units}
        lists: list[list[tuple]] = [[], []]
        for order in entry.orders:
            spec = by_id.get(order.unit_id)
            if spec is None or spec.player not in (0, 1):
                continue
            unit = gs.unit_at(spec.x, spec.y)
            if unit is None or unit.type.name != spec.type_name:
                continue
            lists[spec.player].append((unit, order.action))
        gs.issue(lists[0])
        gs.issue(lists[1])
    return ReplayResult(True, None, gs.time, checked, "", gs.winner())


# ---------------------------------------------------------------------- writing
def _utt_lines(utt: UnitTypeTable, indent: str) -> list[str]:
    lines = [
        f'{indent}<rts.units.UnitTypeTable moveConflictResolutionStrategy="{utt.conflict_policy}">'
    ]
    for t in utt:
        attrs = [f'ID="{t.id}"', f'name="{t.name}"']
        attrs += [f'{_XML_NAMES[k]}="{getattr(t, k)}"' for k in _INT_FIELDS]
        attrs += [
            f'{_XML_NAMES[k]}="{str(getattr(t, k)).lower()}"' for k in _BOOL_FIELDS
        ]
        lines.append(f"{indent}  <rts.units.UnitType {' '.join(attrs)}>")
        for tag, others in (("produces", t.produces), ("producedBy", t.produced_by)):
            for o in others:
                lines.append(f'{indent}    <{tag} type="{o.name}">')
                lines.append(f"{indent}    </{tag}>")
        lines.append(f"{indent}  </rts.units.UnitType>")
    lines.append(f"{indent}</rts.units.UnitTypeTable>")
    return lines


def _action_attrs(a: UnitAction) -> str:
    """Java ``UnitAction.toxml``'s attribute string."""
    if a.type == 5:
        return f'type="{a.type}" x="{a.x}" y="{a.y}"'
    out = f'type="{a.type}" '
    if a.parameter != -1:
        out += f'parameter="{a.parameter}"'
        if a.unit_type is not None:
            out += " "
    if a.unit_type is not None:
        out += f'unitType="{a.unit_type.name}"'
    return out


def trace_to_xml(trace: Trace) -> str:
    """Serialise a trace in the Java engine's ``rts.Trace`` layout."""
    for t in trace.utt:
        if not t.name.isidentifier():
            raise ValueError(f"unit type name {t.name!r} cannot be written to a trace")
    lines = ["<rts.Trace>", *_utt_lines(trace.utt, "  "), "  <entries>"]
    for e in trace.entries:
        lines.append(f'    <rts.TraceEntry time = "{e.time}">')
        lines.extend(map_lines(e.state, indent="      "))
        lines.append("      <actions>")
        for o in e.orders:
            lines.append(f'        <action unitID="{o.unit_id}">')
            lines.append(f"          <UnitAction {_action_attrs(o.action)}>")
            lines.append("          </UnitAction>")
            lines.append("        </action>")
        lines.append("      </actions>")
        lines.append("    </rts.TraceEntry>")
    lines += ["  </entries>", "</rts.Trace>"]
    return "\n".join(lines) + "\n"


def write_trace(trace: Trace, path: str | os.PathLike[str]) -> Path:
    """Write ``trace`` as a zip holding one ``rts.Trace`` entry (what Java's ``toZip`` makes).

    The Java engine reads it back with ``Trace.fromZip``.
    """
    p = Path(path)
    with zipfile.ZipFile(p, "w", compression=zipfile.ZIP_DEFLATED) as z:
        z.writestr(p.with_suffix(".xml").name, trace_to_xml(trace))
    return p


class TraceRecorder:
    """Record a game as an official trace, as Java's ``GenerateTestTraces`` does.

    Call :meth:`record` every cycle with both players' orders *before* issuing them, and
    :meth:`finish` at the end. Entries are written at time 0, at every cycle in which an
    order was given, and at the end. Only the orders the engine will consider are kept
    (the first one per idle unit of its owner), so Java replays the trace the same way.
    """

    def __init__(self, state: GameState) -> None:
        self.utt = state.utt
        self.entries: list[TraceEntry] = [TraceEntry(state.time, state.to_map(), ())]

    def record(
        self, state: GameState, *player_actions: Iterable[tuple[Unit, UnitAction]]
    ) -> None:
        """Note the orders of this cycle (P0's list first, then P1's)."""
        orders: list[TraceOrder] = []
        seen: set[int] = set()
        for player, actions in enumerate(player_actions):
            for unit, action in actions:
                if (
                    unit.player != player
                    or not state.contains(unit)
                    or not state.is_idle(unit)
                ):
                    continue
                if id(unit) in seen:
                    continue
                seen.add(id(unit))
                orders.append(TraceOrder(unit.id, action))
        if orders:
            self.entries.append(TraceEntry(state.time, state.to_map(), tuple(orders)))

    def finish(self, state: GameState) -> Trace:
        """Add the final state and return the whole :class:`Trace`."""
        return Trace(
            self.utt, (*self.entries, TraceEntry(state.time, state.to_map(), ()))
        )
