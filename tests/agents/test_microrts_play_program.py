"""``microrts play --p0 program:FILE``: saved strategies against bots or strategies."""

from __future__ import annotations

import json

import pytest

from innatecoder.agents.cli import main
from innatecoder.agents.harness.microrts_games import (
    make_player,
    play_match,
    read_strategy_file,
    strategy_bot,
)

RUSH = "for(Unit u){ u.harvest(1) u.train(Worker,EnemyDir,4) u.attack(Closest) }"
RUSH_STORED = (
    "S;For_S;S;S_S;S;C;Harvest;1;S;S_S;S;C;Train;Worker;EnemyDir;4;S;C;Attack;Closest"
)


def _play(capsys, *args):
    rc = main(["microrts", "play", "--map", "NoWhereToRun9x8", *args])
    captured = capsys.readouterr()
    return rc, captured.out, captured.err


def test_saved_strategy_beats_passive_bot(tmp_path, capsys):
    """A worker-rush strategy file as player 0 beats PassiveAI and is named in the output."""
    f = tmp_path / "rush.txt"
    f.write_text(f"<strategy>\n{RUSH}\n</strategy>\n")
    rc, out, _ = _play(capsys, "--p0", f"program:{f}", "--p1", "PassiveAI", "--json")
    result = json.loads(out)
    assert rc == 0
    assert result["winner"] == 0 and result["p0"] == "program:rush.txt"
    assert result["end"] == "elimination"


def test_stored_and_printed_forms_play_the_same_game(tmp_path, capsys):
    """The stored ; form of a strategy plays exactly the game its printed form plays."""
    printed, stored = tmp_path / "a.txt", tmp_path / "b.txt"
    printed.write_text(RUSH)
    stored.write_text(RUSH_STORED + "\n")
    games = []
    for f in (printed, stored):
        rc, out, _ = _play(
            capsys, "--p0", "LightRush", "--p1", f"program:{f}", "--json"
        )
        assert rc == 0
        games.append({k: v for k, v in json.loads(out).items() if k != "p1"})
    assert games[0] == games[1]


def test_strategy_against_strategy_with_gif(tmp_path, capsys):
    """Two strategy files play each other and the GIF option still writes frames."""
    f = tmp_path / "s.txt"
    f.write_text(RUSH)
    gif = tmp_path / "game.gif"
    rc, out, _ = _play(
        capsys,
        "--p0",
        f"program:{f}",
        "--p1",
        f"program:{f}",
        "--gif",
        str(gif),
        "--gif-every",
        "50",
    )
    assert rc == 0 and gif.is_file()
    assert "program:s.txt vs program:s.txt" in out and "GIF:" in out


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (None, "does not exist"),
        ("", "is empty"),
        ("for(Unit u){ u.harvest(30) }", "printed form): line 1, column 24"),
        ("S;For_S;S;C;Harvest", "stored (;) form)"),
        (b"\xff\xfe for", "is not UTF-8 text"),
        ("folder", "is a folder"),
    ],
)
def test_bad_program_file_is_a_one_line_error(tmp_path, capsys, content, message):
    """Missing, empty, malformed, binary or folder program files exit 2 naming the file."""
    f = tmp_path / "p.txt"
    if content == "folder":
        f.mkdir()
    elif isinstance(content, bytes):
        f.write_bytes(content)
    elif content is not None:
        f.write_text(content)
    rc, out, err = _play(capsys, "--p0", f"program:{f}")
    assert rc == 2 and out == ""
    assert f"program file {str(f)!r}" in err and message in err
    assert "Traceback" not in err


def test_unknown_player_lists_bots_and_program_form():
    """An unknown player name says which bots exist and how to name a file."""
    with pytest.raises(ValueError, match="WorkerRush.*program:FILE"):
        make_player("Zerg")
    with pytest.raises(ValueError, match="needs a file"):
        make_player("program:")


def test_program_that_raises_loses_the_game():
    """A strategy that raises mid-game loses it; the error is reported, not raised."""
    bot = strategy_bot(RUSH)

    def broken(pass_, unit):
        raise RuntimeError("boom")

    bot._code = broken
    result = play_match("NoWhereToRun9x8", "PassiveAI", bot)
    assert result.winner == 0
    assert (
        result.error is not None and result.error[0] == 1 and "boom" in result.error[1]
    )


def test_read_strategy_file_reads_tags_and_fences(tmp_path):
    """A file may hold model output: a fenced strategy reads as the bare program."""
    f = tmp_path / "fenced.txt"
    f.write_text(f"```\n{RUSH}\n```\n")
    assert read_strategy_file(f).to_text() == strategy_bot(RUSH).program.to_text()
