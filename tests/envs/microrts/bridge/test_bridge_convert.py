"""Java JSON <-> engine conversion: states, unit tables and action lists."""

from __future__ import annotations

import json

import pytest

from innatecoder.envs.microrts.bots import make_bot
from innatecoder.envs.microrts.bridge import (
    BridgeFormatError,
    actions_from_json,
    actions_to_json,
    state_from_json,
    state_to_json,
    utt_from_json,
    utt_to_json,
)
from innatecoder.envs.microrts.engine import (
    GameState,
    Unit,
    UnitAction,
    make_unit_type_table,
)
from innatecoder.envs.microrts.maps import load_map, map_names

UTT = make_unit_type_table(2)


def picture(state: GameState) -> tuple:
    """Everything a policy can see of a state, as plain values."""
    return (
        state.to_map(),
        state.time,
        tuple(state.banks),
        tuple((a.unit.id, a.action, a.time, a.end) for a in state.assignments.values()),
        state.reserved_cells(),
        tuple(state.resource_usage().resources),
    )


def mid_game(name: str, cycles: int) -> GameState:
    """A state ``cycles`` into WorkerRush vs LightRush on map ``name``."""
    state = GameState.from_map(load_map(name), UTT)
    b0, b1 = make_bot("WorkerRush"), make_bot("LightRush")
    for _ in range(cycles):
        if state.done:
            break
        state.step(b0.get_action(0, state), b1.get_action(1, state))
    return state


@pytest.mark.parametrize("name", map_names())
def test_round_trip_on_every_shipped_map(name):
    """Our state -> Java-style JSON -> our state is equal, at the start and mid-game."""
    for state in (GameState.from_map(load_map(name), UTT), mid_game(name, 60)):
        back, _ = state_from_json(state_to_json(state), UTT)
        assert picture(back) == picture(state)
        assert state.assignments or state.time == 0


def test_round_trip_keeps_playing_the_same_game():
    """A rebuilt mid-game state plays on exactly as the original (pending actions kept)."""
    state = mid_game("basesWorkers16x16A", 150)
    back, _ = state_from_json(state_to_json(state), UTT)
    bots = [make_bot("WorkerRush"), make_bot("LightRush")]
    twins = [make_bot("WorkerRush"), make_bot("LightRush")]
    for _ in range(5):
        state.cycle()
        back.cycle()
    assert picture(back) == picture(state)
    for _ in range(200):
        state.step(bots[0].get_action(0, state), bots[1].get_action(1, state))
        back.step(twins[0].get_action(0, back), twins[1].get_action(1, back))
    assert picture(back) == picture(state)


@pytest.mark.parametrize("compress", [False, True])
def test_constants_may_be_left_out(compress):
    """A state without width/height/terrain uses the constants of an earlier one."""
    state = mid_game("DoubleGame24x24", 30)
    _, constants = state_from_json(state_to_json(state, compress=compress), UTT)
    bare = state_to_json(state, include_constants=False)
    assert "terrain" not in json.loads(bare)["pgs"]
    back, _ = state_from_json(bare, UTT, constants=constants)
    assert picture(back) == picture(state)
    with pytest.raises(BridgeFormatError, match="preGameAnalysis"):
        state_from_json(bare, UTT)


def test_java_compressed_terrain_missing_its_last_cell():
    """Java's compressTerrain drops a last run of one cell; the reader puts it back."""
    terrain = [0] * 63 + [1]
    state = GameState(UTT, 8, 8, terrain, [5, 5])
    doc = json.loads(state_to_json(state, compress=True))
    assert doc["pgs"]["terrain"] == "A63B"
    doc["pgs"]["terrain"] = "A63"  # what Java writes for this terrain
    back, _ = state_from_json(json.dumps(doc), UTT)
    assert back.terrain == state.terrain


@pytest.mark.parametrize("version", [1, 2, 3])
def test_stock_unit_tables_round_trip_with_their_version(version):
    """A stock table read back is that stock table, version number included."""
    utt = make_unit_type_table(version)
    back = utt_from_json(utt_to_json(utt))
    assert back.version == version
    assert [t.as_dict() for t in back] == [t.as_dict() for t in utt]


def test_a_custom_unit_table_is_read_field_by_field():
    """A table that matches no stock one keeps its own numbers (version 0)."""
    doc = json.loads(utt_to_json(UTT))
    doc["unitTypes"][3]["hp"] = 3
    doc["moveConflictResolutionStrategy"] = 3
    back = utt_from_json(json.dumps(doc))
    assert back.version == 0 and back.conflict_policy == 3
    assert back["Worker"].hp == 3 and back["Worker"].produces == [
        back["Base"],
        back["Barracks"],
    ]


BAD_UTTS = [
    ("{", "not valid JSON"),
    ("[]", "expected a JSON object"),
    ('{"unitTypes": []}', "no unitTypes"),
    ('{"unitTypes": [{"ID": 1, "name": "A"}]}', "expected 0"),
    ('{"unitTypes": [{"ID": 0, "name": "A", "hp": "x"}]}', "'hp' must be an integer"),
    ('{"unitTypes": [{"ID": 0, "name": "A", "produces": ["B"]}]}', "unknown type 'B'"),
    ('{"moveConflictResolutionStrategy": 7, "unitTypes": []}', "outside"),
]


@pytest.mark.parametrize(("text", "message"), BAD_UTTS)
def test_bad_unit_tables_are_named_errors(text, message):
    """A broken unit table raises BridgeFormatError saying what is wrong."""
    with pytest.raises(BridgeFormatError, match=message):
        utt_from_json(text)


def _state_doc() -> dict:
    return json.loads(state_to_json(mid_game("basesWorkers8x8", 40)))


def _edit(path: list, value: object) -> str:
    doc = _state_doc()
    node = doc
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return json.dumps(doc)


BAD_STATES = [
    ("not json", "not valid JSON"),
    ("[1, 2]", "expected a JSON object"),
    (_edit(["time"], KeyError), "missing field 'time'"),
    (_edit(["time"], -3), "outside"),
    (_edit(["pgs", "units", 0, "type"], "Dragon"), "unknown unit type 'Dragon'"),
    (_edit(["pgs", "units", 1, "x"], 99), "'x' = 99 is outside"),
    (_edit(["pgs", "units", 1, "hitpoints"], True), "must be an integer"),
    (_edit(["pgs", "players"], [{"ID": 0, "resources": 1}]), "IDs 0 and 1"),
    (_edit(["pgs", "terrain"], "01"), "terrain"),
    (_edit(["pgs", "width"], 10**6), "over"),
    (_edit(["actions", 0, "ID"], 9999), "no unit with ID 9999"),
    (_edit(["pgs", "units"], [{}] * 10_001), "10001 units, more than the 10000"),
    (_edit(["actions", 0, "action", "type"], 9), "'type' = 9 is outside"),
]


@pytest.mark.parametrize(("text", "message"), BAD_STATES)
def test_bad_states_are_named_errors(text, message):
    """A broken game state raises BridgeFormatError naming the field."""
    with pytest.raises(BridgeFormatError, match=message):
        state_from_json(text, UTT)


def test_two_units_in_one_cell_is_an_error():
    """Overlapping units are refused with the engine's reason."""
    doc = _state_doc()
    units = doc["pgs"]["units"]
    units[1]["x"], units[1]["y"] = units[0]["x"], units[0]["y"]
    with pytest.raises(BridgeFormatError, match="two units in position"):
        state_from_json(json.dumps(doc), UTT)


def test_units_are_reused_by_id_between_states():
    """With ``reuse``, a unit that survives keeps its object; a new id gets a new one."""
    state = mid_game("basesWorkers8x8", 10)
    cache: dict[int, Unit] = {}
    first, _ = state_from_json(state_to_json(state), UTT, reuse=cache)
    kept = {u.id: u for u in first.units}
    for _ in range(60):
        state.cycle()
    second, _ = state_from_json(state_to_json(state), UTT, reuse=cache)
    for u in second.units:
        if u.id in kept:
            assert u is kept[u.id]
    assert set(cache) == {u.id for u in second.units}


def test_action_lists_round_trip():
    """Orders of every kind survive actions_to_json -> actions_from_json."""
    state = mid_game("basesWorkers8x8", 0)
    base = next(u for u in state.units if u.type.name == "Base" and u.player == 0)
    worker = next(u for u in state.units if u.type.name == "Worker" and u.player == 0)
    orders = [
        (base, UnitAction.produce(2, UTT["Worker"])),
        (worker, UnitAction.attack(3, 4)),
        (worker, UnitAction.none(7)),
        (worker, UnitAction.move(1)),
    ]
    text = actions_to_json(orders)
    assert json.loads(text)[0] == {
        "unitID": base.id,
        "unitAction": {"type": 4, "parameter": 2, "unitType": "Worker"},
    }
    assert actions_from_json(text, state) == orders


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("{}", "expected a JSON list"),
        ('[{"unitID": 12345, "unitAction": {"type": 0}}]', "no unit with ID 12345"),
        ('[{"unitID": WID, "unitAction": {"type": 1, "parameter": 7}}]', "direction 7"),
        ('[{"unitID": WID, "unitAction": {"type": 4, "parameter": 1}}]', "unitType"),
        ('[{"unitID": WID}]', "expected a JSON object"),
    ],
)
def test_bad_action_lists_are_named_errors(text, message):
    """A broken answer raises BridgeFormatError naming the problem."""
    state = mid_game("basesWorkers8x8", 0)
    worker = next(u for u in state.units if u.type.name == "Worker")
    with pytest.raises(BridgeFormatError, match=message):
        actions_from_json(text.replace("WID", str(worker.id)), state)
