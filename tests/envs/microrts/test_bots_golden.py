"""Bot-vs-bot games against numbers measured with the Java engine (data/bots_java_golden.json)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from innatecoder.envs.microrts.bots import make_bot, play_game
from innatecoder.envs.microrts.engine import GameState, make_unit_type_table
from innatecoder.envs.microrts.maps import load_map

GOLDEN = json.loads(
    (Path(__file__).parent / "data" / "bots_java_golden.json").read_text()
)
GAMES = GOLDEN["games"]


def state_digest(state: GameState) -> str:
    """The golden file's digest of a final state (units sorted by id, banks, time)."""
    units = sorted(state.units, key=lambda u: u.id)
    text = "".join(
        f"{u.id},{u.type.name},{u.player},{u.x},{u.y},{u.hp},{u.resources};"
        for u in units
    )
    text += f"banks:{state.banks[0]},{state.banks[1]};time:{state.time}"
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _play(game: dict, skip: bool):
    state = GameState.from_map(
        load_map(game["map"]),
        make_unit_type_table(game["utt_version"]),
        max_cycles=game["max_cycles"],
    )
    return play_game(state, make_bot(game["p0"]), make_bot(game["p1"]), skip=skip)


def _gid(game: dict) -> str:
    return f"{game['map']}-v{game['utt_version']}-{game['p0']}-{game['p1']}"


def _check(game: dict, result) -> None:
    state = result.state
    assert (result.winner, result.cycles) == (game["winner"], game["cycles"])
    assert list(state.banks) == game["banks"]
    assert len(state.units) == game["units"]
    assert state_digest(state) == game["digest"]


@pytest.mark.parametrize("game", GAMES, ids=_gid)
def test_skipping_game_matches_java(game):
    """With decision-point skipping, every golden game ends as in Java (winner, length, state)."""
    _check(game, _play(game, skip=True))


@pytest.mark.parametrize("game", GAMES, ids=_gid)
def test_cycle_by_cycle_game_matches_java(game):
    """Without skipping (bots asked every cycle, as in Java) every golden game matches too."""
    _check(game, _play(game, skip=False))


def test_skipping_asks_the_bots_less_often():
    """Skipping reaches the same end with far fewer bot calls."""
    game = next(
        g for g in GAMES if g["map"] == "basesWorkers16x16A" and g["p0"] == "LightRush"
    )
    full, fast = _play(game, skip=False), _play(game, skip=True)
    assert full.decisions == full.cycles
    assert fast.decisions < full.decisions * 3 // 4
    assert state_digest(fast.state) == state_digest(full.state)


def test_golden_file_covers_the_matchups():
    """The golden set holds all 25 ordered pairs of the five deterministic bots per map/table."""
    keys = {(g["map"], g["utt_version"]) for g in GAMES}
    assert len(keys) == 10
    for key in keys:
        pairs = {
            (g["p0"], g["p1"]) for g in GAMES if (g["map"], g["utt_version"]) == key
        }
        assert len(pairs) == 25
