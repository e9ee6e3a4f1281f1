"""The protocol exchange without sockets: commands, answers, and whole games."""

from __future__ import annotations

import gzip
import json
import logging
from pathlib import Path

import pytest

from innatecoder.dsl.microrts import parse
from innatecoder.dsl.microrts.interpreter import ProgramBot
from innatecoder.envs.microrts.bots import make_bot, play_game
from innatecoder.envs.microrts.bridge import (
    BridgeSession,
    Command,
    ProtocolError,
    actions_from_json,
    as_player,
    parse_command,
    play_through,
    state_from_json,
    state_to_json,
    utt_from_json,
    utt_to_json,
)
from innatecoder.envs.microrts.engine import GameState, UnitAction, make_unit_type_table
from innatecoder.envs.microrts.maps import load_map

UTT = make_unit_type_table(2)
DATA = Path(__file__).parent / "data"


@pytest.mark.parametrize(
    ("line", "command"),
    [
        ("budget 100 0", Command("budget", (100, 0))),
        ("budget 100 -1\n", Command("budget", (100, -1))),
        ("utt", Command("utt", ())),
        ("getAction 1", Command("getAction", (1,))),
        ("preGameAnalysis 0", Command("preGameAnalysis", (0,))),
        (
            'preGameAnalysis 1000  "/tmp/a b"',
            Command("preGameAnalysis", (1000,), "/tmp/a b"),
        ),
        ("gameOver -1", Command("gameOver", (-1,))),
        ("end", Command("end", ())),
    ],
)
def test_commands_parse(line, command):
    """Every command SocketAI sends parses to its name and numbers."""
    assert parse_command(line) == command


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("hello", "unknown command 'hello'"),
        ("budget 100", "budget needs"),
        ("budget x 0", "must be an integer"),
        ("getAction 2", "0 or 1"),
        ("getAction", "needs one integer"),
        ("gameOver 99999999999", "integer"),
        ("utt extra", "takes no arguments"),
        ("preGameAnalysis", "needs <ms>"),
    ],
)
def test_bad_commands_are_named(line, message):
    """A line that is no SocketAI message raises ProtocolError saying why."""
    with pytest.raises(ProtocolError, match=message):
        parse_command(line)


def open_session(player: object) -> BridgeSession:
    """A session past the handshake, with table 2."""
    session = BridgeSession(player)
    assert session.receive("budget 100 0") == ["ack"]
    assert session.receive("utt") == []
    assert session.receive(utt_to_json(UTT)) == ["ack"]
    return session


def ask_through(session: BridgeSession):
    """A play_through ``ask`` that goes through ``session`` as text."""

    def ask(player, state):
        assert session.receive(f"getAction {player}") == []
        [answer] = session.receive(state_to_json(state))
        return actions_from_json(answer, state)

    return ask


GAMES = [
    ("basesWorkers8x8", "WorkerRush", "LightRush", 0),
    ("basesWorkers8x8", "HeavyRush", "WorkerRush", 1),
    ("basesWorkers16x16A", "RangedRush", "LightRush", 1),
]


@pytest.mark.parametrize(("name", "served", "opponent", "seat"), GAMES)
def test_a_bot_through_the_bridge_plays_the_same_game(name, served, opponent, seat):
    """Serving a stateful bot over the protocol gives the very game it plays directly."""
    bots = [make_bot(served), make_bot(opponent)]
    if seat == 1:
        bots.reverse()
    direct = GameState.from_map(load_map(name), UTT)
    result = play_game(direct, *bots)
    session = open_session(make_bot(served))
    bridged = GameState.from_map(load_map(name), UTT)
    play_through(ask_through(session), bridged, make_bot(opponent), player=seat)
    assert (bridged.winner(), bridged.time) == (result.winner, result.cycles)
    assert bridged.to_map() == direct.to_map()
    assert session.errors == 0


def test_a_program_through_the_bridge_plays_the_same_game():
    """A MicroLanguage ProgramBot served over the protocol plays as in the engine loop."""
    program = parse(
        "for(Unit u){ u.train(Worker,EnemyDir,6) u.harvest(2) u.attack(Closest) }"
    )
    direct = GameState.from_map(load_map("basesWorkers8x8"), UTT)
    result = play_game(direct, ProgramBot(program), make_bot("LightRush"))
    bridged = GameState.from_map(load_map("basesWorkers8x8"), UTT)
    session = open_session(ProgramBot(program))
    play_through(ask_through(session), bridged, make_bot("LightRush"))
    assert (bridged.winner(), bridged.time) == (result.winner, result.cycles)
    assert bridged.to_map() == direct.to_map()


def test_replays_a_recorded_java_socketai_exchange():
    """The lines a real Java SocketAI sent get, line for line, the answers recorded then.

    The transcript is a basesWorkers8x8 game of the Java engine (SocketAI, JSON, table
    2) against Java's LightRush, with this bridge serving WorkerRush; that game matched
    Java's own WorkerRush vs LightRush (winner 0 at cycle 195).
    """
    with gzip.open(DATA / "java_socketai_8x8.txt.gz", "rt", encoding="utf-8") as f:
        lines = f.read().splitlines()
    assert lines[0].startswith("< ")  # the welcome
    session = BridgeSession(make_bot("WorkerRush"))
    expected: list[str] = []
    got: list[str] = []
    states = 0
    for line in lines[1:]:
        tag, text = line[:2], line[2:]
        if tag == "> ":
            if text.startswith("{") and '"pgs"' in text:
                states += 1
            got.extend(session.receive(text))
        else:
            expected.append(text)
    assert [json.loads(g) if g != "ack" else g for g in got] == [
        json.loads(e) if e != "ack" else e for e in expected
    ]
    assert states > 150 and session.errors == 0 and session.game_over


def test_the_java_unit_table_text_is_read():
    """The unit table exactly as Java's toJSON wrote it is the stock table 2."""
    with gzip.open(DATA / "java_socketai_8x8.txt.gz", "rt", encoding="utf-8") as f:
        text = next(ln[2:] for ln in f if ln.startswith('> {"moveConflict'))
    assert utt_from_json(text).version == 2


def test_hand_written_exchange():
    """An exchange written from SocketAI.java: handshake, preGame, getAction, gameOver."""
    session = BridgeSession(make_bot("WorkerRush"))
    terrain = "0" * 64
    units = (
        '{"type":"Resource", "ID":0, "player":-1, "x":0, "y":0, "resources":20, '
        '"hitpoints":1}, {"type":"Base", "ID":1, "player":0, "x":2, "y":1, '
        '"resources":0, "hitpoints":10}, {"type":"Worker", "ID":2, "player":0, '
        '"x":1, "y":1, "resources":0, "hitpoints":1}, {"type":"Worker", "ID":3, '
        '"player":0, "x":3, "y":3, "resources":0, "hitpoints":1}, {"type":"Base", '
        '"ID":4, "player":1, "x":5, "y":6, "resources":0, "hitpoints":10}'
    )
    state = (
        '{"time":7,"pgs":{"width":8,"height":8,"terrain":"' + terrain + '",'
        '"players":[{"ID":0, "resources":5},{"ID":1, "resources":0}],'
        '"units":[' + units + ']},"actions":[{"ID":3, "time":5, "action":'
        '{"type":1, "parameter":1}}]}'
    )
    assert session.receive("budget 100 0") == ["ack"]
    assert session.receive("utt") == []
    assert session.receive(utt_to_json(UTT)) == ["ack"]
    assert session.receive("preGameAnalysis 0") == []
    assert session.receive(state) == ["ack"]
    assert session.receive("getAction 0") == []
    [answer] = session.receive(state)
    orders = json.loads(answer)
    ordered = {o["unitID"] for o in orders}
    assert ordered <= {1, 2}  # its own idle units: worker 3 is busy moving
    game, _ = state_from_json(state, UTT)
    assert actions_from_json(answer, game)  # every order names a live unit
    assert game.action_of(game.unit_by_id(3)) == UnitAction.move(1)
    assert session.receive("gameOver 0") == ["ack"]
    assert session.errors == 0


def test_bad_payloads_get_safe_answers_and_the_session_goes_on(caplog):
    """Malformed JSON gets [] or ack with a log line; the next valid message works."""
    session = open_session(make_bot("WorkerRush"))
    good = state_to_json(GameState.from_map(load_map("basesWorkers8x8"), UTT))
    with caplog.at_level(logging.WARNING, logger="innatecoder.bridge"):
        assert session.receive("getAction 0") == []
        assert session.receive('{"time": 0, "pgs": ') == ["[]"]
        assert session.receive("utt") == []
        assert session.receive("{broken") == ["ack"]
        assert session.receive("teleport 3") == []
        assert session.receive('{"stray": "json"}') == []
        session.receive("getAction 0")
        [answer] = session.receive(good)
    assert json.loads(answer)
    text = caplog.text
    assert "not valid JSON" in text and "answered []" in text
    assert "keeping unit type table 2" in text
    assert "unknown command 'teleport 3'" in text
    assert "a JSON line where a command was expected" in text
    assert session.errors == 4


def test_a_failing_policy_costs_only_its_answer(caplog):
    """A policy that raises gets [] answered and a log line naming the error."""

    def broken(player, state):
        raise RuntimeError("boom")

    session = open_session(broken)
    session.receive("getAction 0")
    with caplog.at_level(logging.WARNING, logger="innatecoder.bridge"):
        answer = session.receive(
            state_to_json(GameState.from_map(load_map("basesWorkers8x8"), UTT))
        )
    assert answer == ["[]"]
    assert "RuntimeError: boom" in caplog.text


def test_orders_for_busy_or_foreign_units_are_dropped():
    """Only the asked player's idle live units get orders (Java would overwrite busy)."""
    state = GameState.from_map(load_map("basesWorkers8x8"), UTT)
    mine = [u for u in state.units if u.player == 0 and u.type.name == "Worker"]
    theirs = [u for u in state.units if u.player == 1 and u.type.name == "Worker"]
    state.issue([(mine[0], UnitAction.move(2))], 0)

    def greedy(player, s):
        return [(u, UnitAction.none(3)) for u in s.units if u.player >= 0] * 2

    session = open_session(greedy)
    session.receive("getAction 0")
    [answer] = session.receive(state_to_json(state))
    ids = [o["unitID"] for o in json.loads(answer)]
    assert mine[0].id not in ids and theirs[0].id not in ids
    assert len(ids) == len(set(ids)) == 1  # the base, once


def test_as_player_refuses_what_cannot_act():
    """Something that is neither a bot nor a callable is a TypeError naming its type."""
    with pytest.raises(TypeError, match="got int"):
        as_player(3)


def test_end_closes_the_session():
    """``end`` (Java's wrapper stops on it) closes this connection only."""
    session = open_session(make_bot("PassiveAI"))
    assert session.receive("end") == []
    assert session.closed and session.receive("budget 1 0") == []
