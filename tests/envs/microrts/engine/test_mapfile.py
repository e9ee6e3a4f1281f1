"""Map XML: the shipped maps' layouts, XML → state → XML round trips, malformed files."""

from __future__ import annotations

import os

import pytest

from innatecoder.envs.microrts.engine import (
    GameState,
    MapFormatError,
    make_unit_type_table,
    map_to_xml,
    parse_map_xml,
    read_map_file,
)
from innatecoder.envs.microrts.engine.mapfile import (
    compress_terrain,
    terrain_from_string,
)
from innatecoder.envs.microrts.maps import MAP_NAMES, load_map

# (name, width, height, walls, units, starting workers, banks) from the reference's §4.2.
LAYOUTS = [
    ("NoWhereToRun9x8", 9, 8, 0, 10, 0, (5, 5)),
    ("basesWorkers8x8", 8, 8, 0, 6, 2, (5, 5)),
    ("basesWorkers16x16A", 16, 16, 0, 8, 2, (5, 5)),
    ("basesWorkers24x24", 24, 24, 0, 8, 2, (5, 5)),
    ("DoubleGame24x24", 24, 24, 44, 44, 8, (5, 5)),
    ("BWDistantResources32x32", 32, 32, 40, 16, 2, (20, 20)),
    ("basesWorkers32x32A", 32, 32, 0, 8, 2, (5, 5)),
    ("LetMeOut16x8", 16, 8, 14, 12, 2, (5, 5)),
    ("BloodBath64x64", 64, 64, 1016, 6, 0, (5, 5)),
]


def test_every_shipped_map_is_listed():
    """MAP_NAMES and the layout table agree."""
    assert sorted(MAP_NAMES) == sorted(x[0] for x in LAYOUTS)


@pytest.mark.parametrize(
    ("name", "w", "h", "walls", "units", "workers", "banks"), LAYOUTS
)
def test_shipped_map_layout(name, w, h, walls, units, workers, banks):
    """Size, wall count, unit count, starting workers and banks match the published layout."""
    m = load_map(name)
    assert (m.width, m.height, sum(m.terrain), len(m.units), m.banks) == (
        w,
        h,
        walls,
        units,
        banks,
    )
    assert sum(u.type_name == "Worker" for u in m.units) == workers
    assert m.name == name


def test_small_map_pictures():
    """NoWhereToRun's resource column and LetMeOut's plugged corners are where published."""
    assert load_map("NoWhereToRun9x8").ascii().splitlines()[1] == ".B..R...."
    assert load_map("NoWhereToRun9x8").ascii().splitlines()[6] == "....R..b."
    assert load_map("LetMeOut16x8").ascii().splitlines() == [
        "RWB.#...........",
        "R...R...........",
        "....#...........",
        "....#......###R#",
        "#R###......#....",
        "...........#....",
        "...........R...R",
        "...........#.bwR",
    ]


def _reachable(m, start: tuple[int, int]) -> set[tuple[int, int]]:
    """Free cells reachable from ``start`` by orthogonal steps (units ignored)."""
    seen, todo = {start}, [start]
    while todo:
        x, y = todo.pop()
        for nx, ny in ((x, y - 1), (x + 1, y), (x, y + 1), (x - 1, y)):
            if (
                0 <= nx < m.width
                and 0 <= ny < m.height
                and not m.terrain[nx + ny * m.width]
                and (nx, ny) not in seen
            ):
                seen.add((nx, ny))
                todo.append((nx, ny))
    return seen


def test_bloodbath_variant_b_layout():
    """BloodBath B: the published bases and 40-resource fields, all on one open area."""
    m = load_map("BloodBath64x64")
    units = [(u.type_name, u.player, u.x, u.y, u.resources) for u in m.units]
    assert units == [
        ("Resource", -1, 12, 61, 40),
        ("Resource", -1, 2, 13, 40),
        ("Resource", -1, 61, 53, 40),
        ("Resource", -1, 61, 11, 40),
        ("Base", 0, 53, 55, 0),
        ("Base", 1, 2, 6, 0),
    ]
    rows = m.ascii().splitlines()
    assert rows[-1] == "#" * 64  # the bottom row is wall
    assert rows[0] == "." * 16 + "#" * 12 + "." * 36
    open_area = _reachable(m, (53, 55))
    assert all((u.x, u.y) in open_area for u in m.units)


@pytest.mark.parametrize("name", MAP_NAMES)
def test_round_trip_xml_state_xml(name, tmp_path):
    """XML → GameState → XML reproduces the file, and re-reading gives the same map."""
    m = load_map(name)
    gs = GameState.from_map(m, make_unit_type_table(2))
    text = map_to_xml(gs.to_map(name))
    assert text == map_to_xml(m)
    path = tmp_path / f"{name}.xml"
    path.write_text(text)
    assert read_map_file(path) == m
    assert load_map(str(path)) == m


@pytest.mark.parametrize("name", ["DoubleGame24x24", "BWDistantResources32x32"])
def test_compressed_terrain_round_trip(name):
    """Java's run-length terrain form reads back to the same cells."""
    m = load_map(name)
    packed = compress_terrain(m.terrain)
    assert set(packed) <= set("AB0123456789")
    assert terrain_from_string(packed, len(m.terrain)) == m.terrain
    assert parse_map_xml(m.to_xml(compress_terrain=True)) == parse_map_xml(m.to_xml())


def test_state_after_play_round_trips():
    """A mid-game state (produced units, moved units, spent bank) survives XML."""
    gs = GameState.from_map(load_map("basesWorkers8x8"))
    from innatecoder.envs.microrts.engine import UnitAction

    base = next(u for u in gs.units if u.type.name == "Base" and u.player == 0)
    gs.issue([(base, UnitAction.produce(0, gs.utt["Worker"]))], 0)
    for _ in range(50):
        gs.cycle()
    snap = gs.to_map("mid")
    again = GameState.from_map(parse_map_xml(map_to_xml(snap)))
    assert again.to_map("mid") == snap and again.banks == [4, 5]


def test_aliases_and_unknown_names():
    """Official spellings load; unknown names raise ValueError naming the map."""
    assert load_map("basesWorkers8x8A") == load_map("basesWorkers8x8")
    assert load_map("letMeOut").name == "LetMeOut16x8"
    assert load_map("BloodBath.scmB").name == "BloodBath64x64"
    with pytest.raises(ValueError, match="noSuchMap"):
        load_map("noSuchMap")
    with pytest.raises(FileNotFoundError):
        read_map_file("/nonexistent/map.xml")


GOOD = load_map("basesWorkers8x8").to_xml()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('<!DOCTYPE x [<!ENTITY a "b">]>' + GOOD, "DOCTYPE"),
        ('<?xml version="1.0"?><!ENTITY a "b">' + GOOD, "well-formed"),
        ("<rts.PhysicalGameState width='8'", "well-formed"),
        (GOOD.replace("rts.PhysicalGameState", "rts.Other"), "root element"),
        (GOOD.replace('width="8"', 'width="x"'), "not an integer"),
        (GOOD.replace(' height="8"', ""), "height"),
        (
            GOOD.replace("0000000000000000</terrain>", "000000000000000</terrain>"),
            "63 cells",
        ),
        (
            GOOD.replace("0000000000000000</terrain>", "000000000000002</terrain>"),
            "only hold 0 and 1",
        ),
        (
            GOOD.replace("<players>", "<playerz>").replace("</players>", "</playerz>"),
            "missing <players>",
        ),
        (GOOD.replace('ID="5"', 'ID="4"'), "repeated unit ID 4"),
        (GOOD.replace('x="7" y="7"', 'x="0" y="0"'), "two units in position"),
        (GOOD.replace('x="7" y="7"', 'x="8" y="7"'), "outside"),
        (GOOD.replace('ID="1" resources="5"', 'ID="2" resources="5"'), "IDs 0, 1"),
        (GOOD.replace('player="1" x="6"', 'player="3" x="6"'), "owner 3"),
        (GOOD.replace(' hitpoints="10"', "", 1), "hitpoints"),
        (GOOD.replace('type="Worker" ', "", 1), "'type'"),
    ],
)
def test_malformed_maps_raise_clear_errors(text, message):
    """Each kind of malformed map gives a MapFormatError (a ValueError) saying what is wrong."""
    with pytest.raises(MapFormatError, match=message):
        parse_map_xml(text)
    assert issubclass(MapFormatError, ValueError)


def test_entity_expansion_never_happens():
    """A billion-laughs style document is refused before parsing."""
    bomb = (
        '<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
        '<!ENTITY lol2 "&lol;&lol;">]><rts.PhysicalGameState>&lol2;</rts.PhysicalGameState>'
    )
    with pytest.raises(MapFormatError, match="DOCTYPE"):
        parse_map_xml(bomb)


def test_unknown_unit_type_in_map():
    """A map naming a type the table lacks fails when the state is built."""
    bad = parse_map_xml(GOOD.replace('type="Worker"', 'type="Dragon"', 1))
    with pytest.raises(ValueError, match="Dragon"):
        GameState.from_map(bad)


def test_units_keep_file_order():
    """Engine unit order is file order (bots break ties by it)."""
    m = load_map("NoWhereToRun9x8")
    gs = GameState.from_map(m)
    assert [(u.x, u.y) for u in gs.units] == [(s.x, s.y) for s in m.units]
    assert [u.type.name for u in gs.units][:3] == ["Base", "Base", "Resource"]


OFFICIAL = {
    "NoWhereToRun9x8": "NoWhereToRun9x8.xml",
    "basesWorkers8x8": "8x8/basesWorkers8x8A.xml",
    "basesWorkers16x16A": "16x16/basesWorkers16x16A.xml",
    "basesWorkers24x24": "24x24/basesWorkers24x24.xml",
    "DoubleGame24x24": "DoubleGame24x24.xml",
    "BWDistantResources32x32": "BWDistantResources32x32.xml",
    "basesWorkers32x32A": "basesWorkers32x32A.xml",
    "LetMeOut16x8": "letMeOut.xml",
    "BloodBath64x64": "BroodWar/(4)BloodBath.scmB.xml",
}


@pytest.mark.skipif(
    not os.environ.get("MICRORTS_DIR"), reason="set MICRORTS_DIR to a MicroRTS checkout"
)
@pytest.mark.parametrize("name", MAP_NAMES)
def test_shipped_maps_equal_official_files(name):
    """With a MicroRTS checkout at hand, each shipped map equals the official file."""
    official = read_map_file(
        os.path.join(os.environ["MICRORTS_DIR"], "maps", OFFICIAL[name])
    )
    mine = load_map(name)
    assert (mine.width, mine.height, mine.terrain, mine.banks, mine.units) == (
        official.width,
        official.height,
        official.terrain,
        official.banks,
        official.units,
    )


ONE_CELL = (
    '<rts.PhysicalGameState width="1" height="1"><terrain>{terrain}</terrain>'
    '<players><rts.Player ID="0" resources="0"></rts.Player>'
    '<rts.Player ID="1" resources="0"></rts.Player></players><units></units>'
    "</rts.PhysicalGameState>"
)


@pytest.mark.parametrize(
    ("terrain", "message"),
    [
        ("A99999999999999", "more than width\\*height = 1"),
        ("A" + "9" * 5000, "more than width\\*height = 1"),
        ("AA", "more than width\\*height = 1"),
        ("A0001", None),
    ],
)
def test_compressed_terrain_is_sized_before_expanding(terrain, message):
    """A huge run count is refused before any cell is built (no MemoryError)."""
    text = ONE_CELL.format(terrain=terrain)
    assert len(text) < 6000
    if message is None:
        assert parse_map_xml(text).terrain == (0,)
    else:
        with pytest.raises(MapFormatError, match=message):
            parse_map_xml(text)


def test_map_size_is_capped_before_expanding():
    """A map whose width*height is beyond MAX_MAP_CELLS is refused from its attributes."""
    text = ONE_CELL.format(terrain="A").replace(
        'width="1" height="1"', 'width="46340" height="46340"'
    )
    with pytest.raises(MapFormatError, match="46340x46340.*at most"):
        parse_map_xml(text)


@pytest.mark.parametrize(
    ("encoding", "declared", "message"),
    [
        ("utf-16", "UTF-16", "DOCTYPE"),
        ("utf-16-be", "UTF-16", "DOCTYPE"),
        ("utf-16-le", "UTF-16", "DOCTYPE"),
        ("utf-8-sig", "UTF-8", "DOCTYPE"),
        ("latin-1", "ISO-8859-1", "DOCTYPE"),
        ("utf-32", "UTF-32", "well-formed"),
    ],
)
def test_declarations_are_refused_in_any_encoding(encoding, declared, message):
    """An internal entity in a UTF-16 (or other) map is refused, never expanded."""
    text = GOOD.replace(
        "<rts.PhysicalGameState",
        '<!DOCTYPE m [<!ENTITY big "8">]><rts.PhysicalGameState',
        1,
    ).replace('width="8"', 'width="&big;"')
    data = (f'<?xml version="1.0" encoding="{declared}"?>' + text).encode(encoding)
    with pytest.raises(MapFormatError, match=message):
        parse_map_xml(data)


def test_utf16_map_without_declarations_loads():
    """A plain map saved as UTF-16 (with its BOM) reads like the UTF-8 file."""
    data = ('<?xml version="1.0" encoding="UTF-16"?>\n' + GOOD).encode("utf-16")
    assert parse_map_xml(data) == parse_map_xml(GOOD)


@pytest.mark.parametrize(
    ("old", "new", "name"),
    [
        (' hitpoints="10"', f' hitpoints="{10**30}"', "hitpoints"),
        (' hitpoints="10"', f' hitpoints="{2**31}"', "hitpoints"),
        (
            'resources="0" hitpoints',
            f'resources="{-(2**31) - 1}" hitpoints',
            "resources",
        ),
        ('x="7" y="7"', 'x="7" y="99999999999"', "y"),
        ('ID="5"', f'ID="{2**63}"', "ID"),
        ('ID="1" resources="5"', f'ID="1" resources="{2**40}"', "resources"),
        ('width="8"', f'width="{2**32}"', "width"),
        (' hitpoints="10"', f' hitpoints="{"9" * 5000}"', "hitpoints"),
    ],
)
def test_numbers_beyond_java_fields_are_refused(old, new, name):
    """Values outside the Java int (long for IDs) fields raise MapFormatError naming them."""
    assert old in GOOD
    with pytest.raises(MapFormatError, match=f"{name}=.*outside"):
        parse_map_xml(GOOD.replace(old, new, 1))


def test_numbers_at_java_limits_are_accepted():
    """The largest Java int hit points and long ID still load and reset."""
    text = GOOD.replace(' hitpoints="10"', f' hitpoints="{2**31 - 1}"', 1).replace(
        'ID="5"', f'ID="{2**63 - 1}"', 1
    )
    gs = GameState.from_map(parse_map_xml(text))
    assert max(u.hp for u in gs.units) == 2**31 - 1


@pytest.mark.parametrize("value", ["1_0", "+-1", "0x10", "１"])
def test_integers_are_java_integers(value):
    """Python-only integer spellings (underscores, other digits) are refused."""
    with pytest.raises(MapFormatError, match="not an integer"):
        parse_map_xml(GOOD.replace(' hitpoints="10"', f' hitpoints="{value}"', 1))


def test_oversized_map_file_is_refused_unread(tmp_path, monkeypatch):
    """A file over MAX_MAP_BYTES is refused from its size, before it is read."""
    from innatecoder.envs.microrts.engine import mapfile

    path = tmp_path / "big.xml"
    path.write_text(GOOD)
    monkeypatch.setattr(mapfile, "MAX_MAP_BYTES", 100)
    with pytest.raises(MapFormatError, match="at most 100 are read"):
        read_map_file(path)
    monkeypatch.setattr(mapfile, "MAX_MAP_BYTES", len(GOOD))
    assert read_map_file(path).width == 8
