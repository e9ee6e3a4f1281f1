"""Reading and writing the official MicroRTS XML map format (``rts.PhysicalGameState``).

A map file looks like::

    <rts.PhysicalGameState width="8" height="8">
      <terrain>0000...</terrain>
      <players>
        <rts.Player ID="0" resources="5"></rts.Player>
        <rts.Player ID="1" resources="5"></rts.Player>
      </players>
      <units>
        <rts.units.Unit type="Worker" ID="8" player="0" x="1" y="1" resources="0"
                        hitpoints="1"></rts.units.Unit>
      </units>
    </rts.PhysicalGameState>

The terrain is ``width * height`` characters ``0``/``1`` in row-major order, or the
run-length form of the Java engine (``A``/``B`` for free/wall, each followed by an
optional repeat count). Parsing is safe: the XML parser itself refuses a DOCTYPE (the
only place an entity can be declared) as soon as it meets one, whatever the document's
encoding, so no entity is ever expanded. Sizes are checked before anything is built:
a map has at most :data:`MAX_MAP_CELLS` cells and a run-length terrain is refused as soon
as its counts pass ``width * height``. Numbers must fit the Java engine's fields (``int``,
``long`` for unit IDs), so a map Java cannot load is refused here too.
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from .errors import MapFormatError, MicroRTSError

__all__ = [
    "MAX_MAP_CELLS",
    "MAX_MAP_BYTES",
    "JAVA_INT_MAX",
    "JAVA_LONG_MAX",
    "java_int",
    "GameMap",
    "UnitSpec",
    "parse_map_xml",
    "read_map_file",
    "map_to_xml",
    "safe_fromstring",
    "terrain_from_string",
    "compress_terrain",
]

ROOT_TAG = "rts.PhysicalGameState"
PLAYER_TAG = "rts.Player"
UNIT_TAG = "rts.units.Unit"
#: Largest ``width * height`` accepted (1024x1024; MicroRTS maps go up to 64x64). The Java
#: engine has no bound short of its int arrays; this one keeps a tiny file from asking
#: for gigabytes.
MAX_MAP_CELLS = 1 << 20
#: Largest map file read: room for a MAX_MAP_CELLS map with a unit in every cell (about
#: 130 bytes each); official map files are a few KB.
MAX_MAP_BYTES = 256 * 1024 * 1024
JAVA_INT_MAX = 2**31 - 1
JAVA_LONG_MAX = 2**63 - 1
_JAVA_INTEGER = re.compile(r"[+-]?[0-9]+")
_COUNT = re.compile(r"([AB])([0-9]*)|(.)")


@dataclass(frozen=True)
class UnitSpec:
    """One unit of a map: type name (resolved against a unit-type table later) and fields."""

    type_name: str
    unit_id: int
    player: int
    x: int
    y: int
    resources: int
    hp: int


@dataclass(frozen=True)
class GameMap:
    """A parsed map: size, terrain (0/1 per cell ``x + y * width``), banks and units.

    Units keep file order, which becomes the engine's unit order.
    """

    name: str
    width: int
    height: int
    terrain: tuple[int, ...]
    banks: tuple[int, int]
    units: tuple[UnitSpec, ...]

    def to_xml(self, compress_terrain: bool = False) -> str:
        """Serialise in the Java engine's layout (see :func:`map_to_xml`)."""
        return map_to_xml(self, compress_terrain=compress_terrain)

    def ascii(self) -> str:
        """A text picture: ``#`` wall, ``R`` resource, upper case P0, lower case P1."""
        rows = [
            [
                "#" if self.terrain[x + y * self.width] else "."
                for x in range(self.width)
            ]
            for y in range(self.height)
        ]
        letters = {
            "Resource": "R",
            "Base": "B",
            "Barracks": "K",
            "Worker": "W",
            "Light": "L",
            "Heavy": "H",
            "Ranged": "A",
        }
        for u in self.units:
            ch = letters.get(u.type_name, "?")
            rows[u.y][u.x] = ch.lower() if u.player == 1 else ch
        return "\n".join("".join(r) for r in rows)


class _DeclarationRefused(Exception):
    """Raised from inside the parser when it meets a DOCTYPE."""


class _NoDoctypeBuilder(ET.TreeBuilder):
    """A tree builder that stops the parse at the start of any DOCTYPE.

    Expat reports the DOCTYPE (through ``doctype``) before it reads the internal subset,
    so no entity declaration is ever processed, in any encoding expat decodes.
    """

    def doctype(self, name: str, pubid: str | None, system: str | None) -> None:
        raise _DeclarationRefused(name)


def safe_fromstring(data: bytes | str, what: str = "document") -> ET.Element:
    """Parse XML, refusing any DOCTYPE (and so any entity declaration).

    Raises:
        MapFormatError: The text declares a DOCTYPE/entity or is not well-formed XML.
    """
    raw = data.encode("utf-8") if isinstance(data, str) else data
    parser = ET.XMLParser(target=_NoDoctypeBuilder())
    try:
        parser.feed(raw)
        return parser.close()
    except _DeclarationRefused:
        raise MapFormatError(
            f"{what}: DOCTYPE and entity declarations are not allowed"
        ) from None
    except ET.ParseError as exc:
        raise MapFormatError(f"{what}: not well-formed XML ({exc})") from None
    except (ValueError, LookupError) as exc:  # e.g. an encoding expat cannot decode
        raise MapFormatError(f"{what}: cannot be parsed as XML ({exc})") from None


def java_int(
    text: str,
    name: str,
    what: str,
    *,
    long: bool = False,
    error: type[MicroRTSError] = MapFormatError,
) -> int:
    """Read ``text`` as Java's ``Integer.parseInt`` (``Long.parseLong``) would.

    Surrounding spaces are allowed; Python-only forms (``1_000``, non-ASCII digits) are
    not, and the digits are range-checked before any conversion.

    Raises:
        MapFormatError: (or ``error``) Not an integer, or outside the Java field's range;
            the message names ``name``.
    """
    value = text.strip()
    if not _JAVA_INTEGER.fullmatch(value):
        raise error(f"{what}: attribute {name}={text!r} is not an integer")
    top = JAVA_LONG_MAX if long else JAVA_INT_MAX
    kind = "long" if long else "int"
    # 20 digits pass any long: longer strings are out of range without converting
    n = int(value) if len(value.lstrip("+-").lstrip("0")) <= 20 else top * 4
    if not -top - 1 <= n <= top:
        shown = value if len(value) <= 24 else value[:20] + f"... ({len(value)} chars)"
        raise error(
            f"{what}: attribute {name}={shown} is outside the Java {kind} range "
            f"[{-top - 1}, {top}]"
        )
    return n


def terrain_from_string(text: str, size: int, what: str = "map") -> tuple[int, ...]:
    """Decode a terrain string (plain ``0``/``1`` or Java's run-length ``A``/``B`` form).

    Run lengths are added up before any cell is made, so a count past ``size`` is
    refused without building it.
    """
    text = "".join(text.split())
    if "A" in text or "B" in text:
        runs: list[tuple[int, int]] = []
        total = 0
        width = len(str(size))
        for m in _COUNT.finditer(text):
            if m.group(3) is not None:
                raise MapFormatError(
                    f"{what}: bad character {m.group(3)!r} in compressed terrain"
                )
            digits = m.group(2).lstrip("0") if m.group(2) else "1"
            if not digits:
                raise MapFormatError(
                    f"{what}: bad repeat count {m.group(2)!r} in compressed terrain"
                )
            n = int(digits) if len(digits) <= width else size + 1
            total += n
            if total > size:
                raise MapFormatError(
                    f"{what}: compressed terrain expands to more than "
                    f"width*height = {size} cells"
                )
            runs.append((0 if m.group(1) == "A" else 1, n))
        cells: list[int] = []
        for value, n in runs:
            cells.extend([value] * n)
    else:
        bad = set(text) - {"0", "1"}
        if bad:
            raise MapFormatError(
                f"{what}: terrain may only hold 0 and 1, found {sorted(bad)!r}"
            )
        if len(text) != size:
            raise MapFormatError(
                f"{what}: terrain has {len(text)} cells, expected width*height = {size}"
            )
        cells = [int(c) for c in text]
    if len(cells) != size:
        raise MapFormatError(
            f"{what}: terrain has {len(cells)} cells, expected width*height = {size}"
        )
    return tuple(cells)


def compress_terrain(terrain: tuple[int, ...] | list[int]) -> str:
    """Java's run-length form: ``A``/``B`` then the run length when it is above 1."""
    out: list[str] = []
    i = 0
    n = len(terrain)
    while i < n:
        j = i
        while j < n and terrain[j] == terrain[i]:
            j += 1
        out.append("B" if terrain[i] else "A")
        if j - i > 1:
            out.append(str(j - i))
        i = j
    return "".join(out)


def _int_attr(elem: ET.Element, name: str, what: str, long: bool = False) -> int:
    value = elem.get(name)
    if value is None:
        raise MapFormatError(f"{what}: <{elem.tag}> lacks the {name!r} attribute")
    return java_int(value, name, f"{what}: <{elem.tag}>", long=long)


def map_from_element(root: ET.Element, name: str = "", what: str = "map") -> GameMap:
    """Build a :class:`GameMap` from a parsed ``rts.PhysicalGameState`` element."""
    if root.tag != ROOT_TAG:
        raise MapFormatError(
            f"{what}: root element is <{root.tag}>, expected <{ROOT_TAG}>"
        )
    width = _int_attr(root, "width", what)
    height = _int_attr(root, "height", what)
    if width < 1 or height < 1:
        raise MapFormatError(f"{what}: map size must be positive, got {width}x{height}")
    if width * height > MAX_MAP_CELLS:
        raise MapFormatError(
            f"{what}: map size {width}x{height} has {width * height} cells; at most "
            f"{MAX_MAP_CELLS} are supported"
        )
    terrain_e = root.find("terrain")
    players_e = root.find("players")
    units_e = root.find("units")
    for tag, e in (("terrain", terrain_e), ("players", players_e), ("units", units_e)):
        if e is None:
            raise MapFormatError(f"{what}: missing <{tag}> element")
    terrain = terrain_from_string(terrain_e.text or "", width * height, what)  # type: ignore[union-attr]
    banks: list[int] = []
    for i, pe in enumerate(list(players_e)):  # type: ignore[arg-type]
        pid = _int_attr(pe, "ID", what)
        if pid != i:
            raise MapFormatError(
                f"{what}: players must be listed with IDs 0, 1; got ID {pid} at position {i}"
            )
        banks.append(_int_attr(pe, "resources", what))
    if len(banks) != 2:
        raise MapFormatError(
            f"{what}: exactly two players are supported, found {len(banks)}"
        )
    units: list[UnitSpec] = []
    seen_ids: set[int] = set()
    seen_cells: set[tuple[int, int]] = set()
    for ue in list(units_e):  # type: ignore[arg-type]
        type_name = ue.get("type")
        if not type_name:
            raise MapFormatError(f"{what}: a <{ue.tag}> lacks the 'type' attribute")
        spec = UnitSpec(
            type_name,
            _int_attr(ue, "ID", what, long=True),
            _int_attr(ue, "player", what),
            _int_attr(ue, "x", what),
            _int_attr(ue, "y", what),
            _int_attr(ue, "resources", what),
            _int_attr(ue, "hitpoints", what),
        )
        if spec.unit_id in seen_ids:
            raise MapFormatError(f"{what}: repeated unit ID {spec.unit_id}")
        if not (0 <= spec.x < width and 0 <= spec.y < height):
            raise MapFormatError(
                f"{what}: unit {spec.unit_id} at ({spec.x}, {spec.y}) is outside the "
                f"{width}x{height} map"
            )
        if (spec.x, spec.y) in seen_cells:
            raise MapFormatError(f"{what}: two units in position ({spec.x}, {spec.y})")
        if spec.player not in (-1, 0, 1):
            raise MapFormatError(
                f"{what}: unit {spec.unit_id} has owner {spec.player}; owners are -1, 0 or 1"
            )
        seen_ids.add(spec.unit_id)
        seen_cells.add((spec.x, spec.y))
        units.append(spec)
    return GameMap(name, width, height, terrain, (banks[0], banks[1]), tuple(units))


def parse_map_xml(data: bytes | str, name: str = "") -> GameMap:
    """Parse map XML text.

    Raises:
        MapFormatError: The text is not a valid MicroRTS map (the message says why).
    """
    what = f"map {name!r}" if name else "map"
    return map_from_element(safe_fromstring(data, what), name, what)


def read_map_file(path: str | os.PathLike[str]) -> GameMap:
    """Read a map file (any ``.xml`` map of a MicroRTS checkout).

    Raises:
        FileNotFoundError: No such file.
        MapFormatError: The file is not a valid MicroRTS map.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"no map file at {str(p)!r}")
    size = p.stat().st_size
    if size > MAX_MAP_BYTES:
        raise MapFormatError(
            f"map {p.stem!r}: the file has {size} bytes; at most {MAX_MAP_BYTES} are read"
        )
    return parse_map_xml(p.read_bytes(), name=p.stem)


def _unit_xml(u: UnitSpec, indent: str) -> list[str]:
    return [
        f'{indent}<{UNIT_TAG} type="{u.type_name}" ID="{u.unit_id}" player="{u.player}" x="{u.x}" '
        f'y="{u.y}" resources="{u.resources}" hitpoints="{u.hp}" >',
        f"{indent}</{UNIT_TAG}>",
    ]


def map_lines(
    game_map: GameMap, indent: str = "", compress_terrain_: bool = False
) -> list[str]:
    """The map's XML lines in the Java engine's layout (2-space indentation)."""
    terrain = (
        compress_terrain(game_map.terrain)
        if compress_terrain_
        else "".join(str(t) for t in game_map.terrain)
    )
    lines = [
        f'{indent}<{ROOT_TAG} width="{game_map.width}" height="{game_map.height}">',
        f"{indent}  <terrain>{terrain}</terrain>",
        f"{indent}  <players>",
    ]
    for i, bank in enumerate(game_map.banks):
        lines.append(f'{indent}    <{PLAYER_TAG} ID="{i}" resources="{bank}">')
        lines.append(f"{indent}    </{PLAYER_TAG}>")
    lines.append(f"{indent}  </players>")
    lines.append(f"{indent}  <units>")
    for u in game_map.units:
        lines.extend(_unit_xml(u, indent + "    "))
    lines.append(f"{indent}  </units>")
    lines.append(f"{indent}</{ROOT_TAG}>")
    return lines


def map_to_xml(game_map: GameMap, compress_terrain: bool = False) -> str:
    """Serialise a map as the Java engine writes it (type names must be XML-safe)."""
    for u in game_map.units:
        if not re.fullmatch(r"[A-Za-z0-9_]+", u.type_name):
            raise ValueError(
                f"unit type name {u.type_name!r} cannot be written to a map file"
            )
    return "\n".join(map_lines(game_map, compress_terrain_=compress_terrain)) + "\n"
