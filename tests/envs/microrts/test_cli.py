"""The ``innatecoder microrts`` commands: play (text, JSON, GIF, maps by path) and replay-trace."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

from PIL import Image

from innatecoder.agents.cli import main
from innatecoder.envs.microrts.maps import load_map

GOLDEN = {
    "winner": 0,
    "cycles": 195,
}  # WorkerRush vs LightRush, basesWorkers8x8, v2 (Java)


def test_play_json_matches_java(capsys):
    """--json prints one object whose winner and length are the Java engine's."""
    rc = main(
        [
            "microrts",
            "play",
            "--map",
            "basesWorkers8x8",
            "--p0",
            "WorkerRush",
            "--p1",
            "LightRush",
            "--json",
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert rc == 0
    assert {k: out[k] for k in GOLDEN} == GOLDEN
    assert out["units"][0] == {
        "id": 4,
        "type": "Resource",
        "owner": -1,
        "x": 0,
        "y": 0,
        "hp": 1,
        "resources": 16,
    }
    assert out["banks"] == [5, 1]
    assert out["end"] == "elimination"


def test_play_text_says_who_wins(capsys):
    """The text result says 'wins' after the winner, not just a name."""
    assert main(["microrts", "play", "--p0", "WorkerRush", "--p1", "LightRush"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first == (
        "WorkerRush vs LightRush on basesWorkers8x8: player 0 (WorkerRush) wins "
        "after 195 cycles"
    )


def test_play_mutual_elimination_is_a_draw_said_so(tmp_path, capsys):
    """A map on which neither side owns units ends at once as a draw, saying why."""
    m = load_map("basesWorkers8x8")
    path = tmp_path / "empty.xml"
    path.write_text(
        m.to_xml().split("<units>")[0]
        + "<units>\n  </units>\n</rts.PhysicalGameState>\n"
    )
    assert main(["microrts", "play", "--map", str(path)]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.endswith("draw after 0 cycles (neither player has units left)")
    assert main(["microrts", "play", "--map", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["winner"], out["end"]) == (-1, "mutual elimination")


def test_gif_frame_count_matches_the_file(tmp_path, capsys):
    """The printed and JSON frame counts are the file's own, on a game with idle stretches."""
    gif = tmp_path / "g.gif"
    argv = ["microrts", "play", "--map", "NoWhereToRun9x8", "--max-cycles", "120"]
    assert main([*argv, "--gif", str(gif), "--gif-every", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    with Image.open(gif) as im:
        assert out["gif_frames"] == im.n_frames == 41
        im.seek(0)
        assert im.size == (9 * 16, 8 * 16 + 48)


def test_gif_to_a_directory_or_missing_folder_is_refused(tmp_path, capsys):
    """--gif DIR or a path in a missing folder is a clear error before the game runs."""
    assert main(["microrts", "play", "--gif", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "is a directory" in err and "game.gif" in err and "Traceback" not in err
    assert main(["microrts", "play", "--gif", str(tmp_path / "no" / "g.gif")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_play_bad_map_files_exit_2(tmp_path, capsys):
    """A map with a huge run-length count or out-of-range numbers is a MapFormatError."""
    bomb = tmp_path / "bomb.xml"
    bomb.write_text(
        '<rts.PhysicalGameState width="1" height="1"><terrain>A99999999999999'
        '</terrain><players><rts.Player ID="0" resources="0"></rts.Player>'
        '<rts.Player ID="1" resources="0"></rts.Player></players><units></units>'
        "</rts.PhysicalGameState>"
    )
    assert main(["microrts", "play", "--map", str(bomb)]) == 2
    assert "more than width*height = 1 cells" in capsys.readouterr().err
    big = tmp_path / "hp.xml"
    big.write_text(
        load_map("basesWorkers8x8")
        .to_xml()
        .replace('hitpoints="1"', 'hitpoints="1' + "0" * 30 + '"', 1)
    )
    assert main(["microrts", "play", "--map", str(big)]) == 2
    assert "hitpoints=" in capsys.readouterr().err


def test_play_text_map_by_path_and_gif(tmp_path, capsys):
    """A map given by XML path plays; --gif writes an animation; text output names the winner."""
    path = tmp_path / "m.xml"
    path.write_text(load_map("NoWhereToRun9x8").to_xml())
    gif = tmp_path / "g.gif"
    rc = main(
        [
            "microrts",
            "play",
            "--map",
            str(path),
            "--p0",
            "WorkerRush",
            "--p1",
            "LightRush",
            "--max-cycles",
            "40",
            "--gif",
            str(gif),
            "--gif-every",
            "10",
        ]
    )
    text = capsys.readouterr().out
    assert rc == 0
    assert (
        "draw after 40 cycles (cycle limit reached; both players still have units)"
        in (text)
    )
    with Image.open(gif) as im:
        assert im.n_frames == 5  # cycles 0, 10, 20, 30, 40: each frame has its counter
    assert f"GIF: {gif} (5 frames, one per 10 cycles)" in text


def test_play_bad_arguments_exit_2(capsys):
    """Unknown maps and bots give exit status 2 and a message, not a traceback."""
    assert main(["microrts", "play", "--map", "noSuchMap"]) == 2
    assert "noSuchMap" in capsys.readouterr().err
    assert main(["microrts", "play", "--p0", "Nobody"]) == 2
    assert "Nobody" in capsys.readouterr().err


# A Java-recorded trace shipped with the engine tests (rts.Trace.toZip, table v2).
TRACE = Path(__file__).parent / "engine" / "data" / "trace_skirmish_v2.zip"


def test_replay_trace_ok_and_divergence(tmp_path, capsys):
    """replay-trace exits 0 when every recorded state is reproduced and 1 at a divergence."""
    assert main(["microrts", "replay-trace", str(TRACE), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["ok"] and out["first_divergence"] is None and out["cycles"] == 567
    with zipfile.ZipFile(TRACE) as z:
        name = z.namelist()[0]
        text = z.read(name).decode()
    key = '<rts.Player ID="1" resources="'
    i = text.index(key, text.index('<rts.TraceEntry time = "', len(text) // 2))
    j = i + len(key)
    k = text.index('"', j)
    altered = tmp_path / "altered.zip"
    with zipfile.ZipFile(altered, "w") as z:
        z.writestr(name, text[:j] + str(int(text[j:k]) + 3) + text[k:])
    assert main(["microrts", "replay-trace", str(altered)]) == 1
    assert "DIVERGED at cycle" in capsys.readouterr().out


def test_replay_trace_far_time_exit_2(tmp_path, capsys, monkeypatch):
    """An entry time past Java's int range is a clear error, not an endless replay."""
    from innatecoder.envs.microrts.engine import GameState

    real = GameState.cycle
    calls = [0]

    def bounded(self):
        calls[0] += 1
        assert calls[0] < 100_000, "replay-trace stepped towards cycle 10**12"
        return real(self)

    monkeypatch.setattr(GameState, "cycle", bounded)
    with zipfile.ZipFile(TRACE) as z:
        name = z.namelist()[0]
        text = z.read(name).decode()
    last = text.rindex('<rts.TraceEntry time = "')
    end = text.index('"', last + len('<rts.TraceEntry time = "'))
    bad = tmp_path / "far.zip"
    with zipfile.ZipFile(bad, "w") as z:
        z.writestr(
            name, text[:last] + '<rts.TraceEntry time = "1000000000000' + text[end:]
        )
    assert main(["microrts", "replay-trace", str(bad)]) == 2
    assert "time=1000000000000 is outside the Java int range" in capsys.readouterr().err


def test_replay_trace_bad_file_exit_2(tmp_path, capsys):
    """A file that is not a trace zip gives exit status 2 and a clear message."""
    bad = tmp_path / "bad.zip"
    bad.write_bytes(b"not a zip")
    assert main(["microrts", "replay-trace", str(bad)]) == 2
    assert "error" in capsys.readouterr().err
