"""``innatecoder microrts compare``: runs, the efficiency experiment, the tournament."""

from __future__ import annotations

import json

import pytest

from innatecoder.agents.cli import main
from innatecoder.agents.harness.cli import agent_specs
from innatecoder.agents.harness.microrts_report import (
    EMPTY_PROGRAM,
    MicroRTSRun,
    default_checkpoints,
    program_at,
)
from innatecoder.agents.harness.registry import MICRORTS_AGENTS

from .toy_rts_agents import HARVEST, RUSH

TOY = "tests.agents.toy_rts_agents:ScheduledRTS"


def _compare(tmp_path, *extra, capsys=None):
    args = [
        "microrts",
        "compare",
        "--map",
        "NoWhereToRun9x8",
        "--agents",
        f"{TOY}",
        "--seeds",
        "1",
        "--games",
        "8",
        "--checkpoints",
        "2,8",
        "--out",
        str(tmp_path),
        "--no-progress",
        *extra,
    ]
    return main(args)


def test_program_at_takes_the_last_output_within_g_games():
    """The policy after g games is the last row with at most g games; empty before."""
    run = MicroRTSRun("m", "a", 0, (2, 6, 9), ("p1", "p2", "p3"))
    assert program_at(run, 1) == EMPTY_PROGRAM
    assert [program_at(run, g) for g in (2, 5, 6, 100)] == ["p1", "p1", "p2", "p3"]
    assert run.final_program == "p3"
    assert default_checkpoints(100, 4) == [25, 50, 75, 100]


def test_compare_writes_curves_efficiency_and_tournament(tmp_path, capsys):
    """Two toy systems: curves keep program changes; tables, plot and games written."""
    toy_file = tmp_path / "toy2.py"
    toy_file.write_text(
        "from tests.agents.toy_rts_agents import ScheduledRTS, HARVEST\n"
        "class Harvester(ScheduledRTS):\n"
        "    def __init__(self):\n"
        "        super().__init__(((1, HARVEST),))\n"
    )
    out = tmp_path / "out"
    agents = ["--agents", f"{TOY},{toy_file}:Harvester"]
    assert _compare(out, *agents) == 0
    text = capsys.readouterr().out
    rows = (out / "runs/NoWhereToRun9x8/ScheduledRTS/seed_0.csv").read_text()
    assert rows.count("\n") == 3  # header, "e" at 2 games, RUSH at 6 (no improvement)
    assert (
        RUSH in rows
        and HARVEST in (out / "runs/NoWhereToRun9x8/Harvester/seed_0.csv").read_text()
    )
    eff = (out / "efficiency.csv").read_text().splitlines()
    assert eff[0] == "map,agent,games,winning_rate,seeds"
    assert len(eff) == 1 + 2 * 2
    tour = (out / "tournament.md").read_text()
    for bot in ("WorkerRush", "LightRush", "HeavyRush", "RangedRush"):
        assert bot in tour
    assert (out / "efficiency_NoWhereToRun9x8.png").stat().st_size > 1000
    games_file = out / "games/NoWhereToRun9x8.jsonl"
    before = games_file.read_text()
    assert all("score" in json.loads(g) for g in before.splitlines())
    # a rerun plays no run and no game again, and prints the same tables
    assert _compare(out, *agents) == 0
    again = capsys.readouterr().out
    assert "0 runs done, 2 already finished" in again
    assert games_file.read_text() == before
    assert again.split("\n", 1)[1] == text.split("\n", 1)[1]


def test_efficiency_scores_follow_the_games(tmp_path, capsys):
    """A worker rush after 6 games beats the empty program it was at 2 games."""
    out = tmp_path / "o"
    assert _compare(out) == 0
    capsys.readouterr()
    rates = {
        int(line.split(",")[2]): float(line.split(",")[3])
        for line in (out / "efficiency.csv").read_text().splitlines()[1:]
    }
    # at 2 games: the empty program vs the final rush (both sides): two losses
    assert rates[2] == 0.0
    # at 8 games: the final rush against itself: one win each side or draws, mean 0.5
    assert rates[8] == 0.5


def test_final_policies_play_each_other_even_off_the_checkpoints(tmp_path, capsys):
    """With no checkpoint at the final games, the final-vs-final table is still played."""
    out = tmp_path / "o"
    assert _compare(out, "--checkpoints", "2,5") == 0
    text = capsys.readouterr().out
    assert "| system | 2 games | 5 games |" in text


def test_bad_map_agent_games_and_checkpoints_are_clear_errors(tmp_path, capsys):
    """Unknown map or agent, fractional games, bad checkpoints: exit 2 with the reason."""
    cases = [
        (["--map", "Atlantis"], "unknown MicroRTS map 'Atlantis'; shipped maps:"),
        (["--agents", "cem"], "unknown MicroRTS agent(s) 'cem'; use ic, shc"),
        (["--games", "2.5"], "--games must be a positive whole number"),
        (["--checkpoints", "x"], "--checkpoints must be"),
    ]
    for extra, message in cases:
        rc = _compare(tmp_path / "bad", *extra)
        err = capsys.readouterr().err
        assert rc == 2 and message in err, err


def test_a_map_the_corpus_does_not_cover_fails_before_any_run(tmp_path, capsys):
    """IC/FM on a map without corpus answers: exit 2 naming agent and map, nothing run."""
    out = tmp_path / "nocorpus"
    rc = _compare(out, "--map", "basesWorkers8x8", "--agents", "shc,fm")
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "fm: MicroRTS corpus 'hand' has no answers for map 'basesWorkers8x8'" in err
    assert not list(out.rglob("*.csv"))


def test_silent_agent_fails_its_run(tmp_path, capsys):
    """A MicroRTS agent that reports no curve point fails its run with the reason."""
    rc = main(
        [
            "microrts",
            "compare",
            "--map",
            "NoWhereToRun9x8",
            "--agents",
            "tests.agents.toy_rts_agents:SilentRTS",
            "--seeds",
            "1",
            "--games",
            "4",
            "--out",
            str(tmp_path),
            "--no-progress",
        ]
    )
    assert rc == 1
    assert "reported no learning-curve point" in capsys.readouterr().err


def test_corpus_flag_sets_the_corpus_of_ic_liss_r_and_fm_only():
    """--corpus NAME is --param A.corpus=NAME on ic, liss-r and fm; --param wins."""
    specs = agent_specs(
        ["ic", "shc", "liss-o", "liss-r", "fm"],
        ["fm.corpus=other"],
        registry=MICRORTS_AGENTS,
        corpus="hand",
    )
    kwargs = {s.label: dict(s.kwargs) for s in specs}
    assert kwargs == {
        "ic": {"corpus": "hand"},
        "shc": {},
        "liss-o": {},
        "liss-r": {"corpus": "hand"},
        "fm": {"corpus": "other"},
    }
    assert specs[0].target == MICRORTS_AGENTS["ic"]
    karel = agent_specs(["ic", "shc"], corpus="hand")
    assert [(s.target, dict(s.kwargs)) for s in karel] == [
        ("ic", {"corpus": "hand"}),
        ("shc", {}),
    ]


@pytest.mark.parametrize("name", sorted(MICRORTS_AGENTS))
def test_registry_names_resolve_to_microrts_agents(name):
    """Every MicroRTS short name imports to a class with learn()."""
    from innatecoder.agents.harness.registry import resolve_factory

    assert callable(resolve_factory(MICRORTS_AGENTS[name]).learn)


def test_karel_compare_and_run_take_corpus(capsys):
    """karel compare and karel run list --corpus in their help."""
    for command in ("compare", "run"):
        with pytest.raises(SystemExit):
            main(["karel", command, "--help"])
        assert "--corpus NAME" in capsys.readouterr().out


def test_game_table_skips_a_cut_line_and_plays_the_pair_again(tmp_path):
    """A games file cut mid-line keeps its sound records; the cut pair counts as missing."""
    from innatecoder.agents.harness.microrts_report import GameTable

    a, b, c = ("program", RUSH), ("program", HARVEST), ("bot", "WorkerRush")
    path = tmp_path / "games.jsonl"
    table = GameTable(path, "NoWhereToRun9x8")
    table.add(a, b, 1.0)
    with path.open("a") as f:
        f.write('{"key": "[[\\"program\\"')  # an interrupted write
    again = GameTable(path, "NoWhereToRun9x8")
    assert again.get(a, b) == 1.0 and again.get(b, a) == 0.0
    assert again.missing([(a, b), (b, a), (a, c)]) == [(a, c)]
    again.add(a, c, 0.5)  # appended after the cut piece was dropped
    assert GameTable(path, "NoWhereToRun9x8").get(a, c) == 0.5
