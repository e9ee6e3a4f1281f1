import subprocess
import sys
from pathlib import Path

import pytest

from innatecoder.agents.cli import main

ENV = "Karel-Harvester-v0"
GOOD = "DEF run m( WHILE c( frontIsClear c) w( pickMarker move w) m)"
ROOT = Path(__file__).resolve().parents[2]


def test_karel_compare_writes_table_plot_and_resumes(tmp_path, capsys):
    """`karel compare` runs the grid, prints the table; a rerun skips everything."""
    argv = [
        "karel", "compare", "--tasks", "Harvester", "--agents", "shc,fm",
        "--seeds", "2", "--budget", "15", "--out", str(tmp_path), "--no-progress",
        "--x-axis", "evaluations,episodes", "--param", "shc.k=10",
    ]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "4 runs done" in out and "| Harvester |" in out
    assert (tmp_path / "table.md").is_file() and (tmp_path / "table.csv").is_file()
    assert (tmp_path / "curves_evaluations.png").is_file()
    assert (tmp_path / "curves_episodes.png").is_file()
    assert len(list((tmp_path / "runs" / "Harvester" / "shc").glob("seed_*.csv"))) == 2
    assert main(argv) == 0
    assert "0 runs done, 4 already finished" in capsys.readouterr().out


def test_karel_compare_takes_an_options_file(tmp_path, capsys):
    """--options-file programs feed IC and FM (id,"program" lines accepted)."""
    f = tmp_path / "opts.txt"
    f.write_text(f'0,"{GOOD}"\nnot a program\n')
    argv = [
        "karel", "compare", "--tasks", "Harvester", "--agents", "fm", "--seeds", "1",
        "--budget", "5", "--out", str(tmp_path / "out"), "--no-progress",
        "--options-file", str(f),
    ]  # fmt: skip
    from innatecoder.dsl.karel import evaluate

    best = evaluate(GOOD, ENV)
    assert main(argv) == 0
    assert f"| Harvester | {best.mean_return:.3f} ± 0.000 |" in capsys.readouterr().out


def test_karel_compare_bad_arguments_exit_2(tmp_path, capsys):
    """Unknown agents or bad seeds give exit status 2 and a one-line error."""
    base = [
        "karel",
        "compare",
        "--tasks",
        "Harvester",
        "--out",
        str(tmp_path),
        "--no-progress",
    ]
    assert main([*base, "--agents", "nope"]) == 2
    assert "unknown agent" in capsys.readouterr().err
    assert main([*base, "--agents", "shc", "--seeds", "x"]) == 2
    assert "--seeds" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["run", "compare"])
def test_karel_budget_units_leave_out_microrts_games(command, capsys):
    """--budget-unit offers the Karel units; MicroRTS's 'games' is a usage error."""
    from innatecoder.agents.harness.cli import KAREL_BUDGET_UNITS
    from innatecoder.agents.types import BUDGET_UNITS

    assert "games" in BUDGET_UNITS and "games" not in KAREL_BUDGET_UNITS
    assert set(KAREL_BUDGET_UNITS) == set(BUDGET_UNITS) - {"games"}
    with pytest.raises(SystemExit) as done:
        main(["karel", command, "--budget-unit", "games"])
    assert done.value.code == 2
    assert "invalid choice: 'games'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["karel", command, "--help"])
    usage = capsys.readouterr().out
    assert "{evaluations,episodes,steps,seconds}" in usage and "games" not in usage


def test_karel_run_prints_the_best_program(tmp_path, capsys):
    """`karel run` learns with one agent and prints its best return and program."""
    argv = ["karel", "run", "--task", "Harvester", "--agent", "shc", "--budget", "10",
            "--no-progress", "--param", "shc.k=5"]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert out.startswith("best return ") and "DEF run m(" in out
    assert main([*argv, "--out", str(tmp_path)]) == 0
    assert (tmp_path / "runs" / "Harvester" / "shc" / "seed_0.csv").is_file()


def test_third_party_example_runs_in_the_harness(tmp_path):
    """examples/third_party_agent.py runs head to head with SHC on a tiny budget."""
    script = ROOT / "examples" / "third_party_agent.py"
    out = subprocess.run(
        [sys.executable, str(script), "--budget", "10", "--seeds", "1", "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=120, check=True,
    ).stdout  # fmt: skip
    assert "| Harvester |" in out and "random" in out and "shc" in out
    assert (tmp_path / "curves_evaluations.png").is_file()


def test_karel_compare_rejects_bad_agent_settings_before_running(tmp_path, capsys):
    """A bad --param value is a one-line error (exit 2), found before any run starts."""
    argv = ["karel", "compare", "--tasks", "Harvester", "--agents", "ic", "--out",
            str(tmp_path), "--no-progress", "--param", "ic.epsilon=5"]  # fmt: skip
    assert main(argv) == 2
    assert "epsilon" in capsys.readouterr().err
    assert not (tmp_path / "runs").exists()


def _compare_argv(out, *extra):
    return ["karel", "compare", "--tasks", "Harvester", "--seeds", "1", "--budget", "5",
            "--out", str(out), "--no-progress", *extra]  # fmt: skip


def test_options_file_with_no_parsable_program_is_refused(tmp_path, capsys):
    """No program parses: exit 2 naming the file and the first bad lines; nothing runs."""
    f = tmp_path / "opts.txt"
    f.write_text("# answers\nnot a program\n\nrun { fly }\n")
    for agent in ("fm", "ic"):
        argv = _compare_argv(
            tmp_path / "out", "--agents", agent, "--options-file", str(f)
        )
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert str(f) in err and "none of its 2 programs parses" in err
        assert "line 2:" in err and "line 4:" in err
    assert not (tmp_path / "out" / "runs").exists()


def test_options_file_rejected_lines_are_reported(tmp_path, capsys):
    """Rejected lines are counted on stderr, the first few with line numbers."""
    f = tmp_path / "opts.txt"
    f.write_text("\n".join([GOOD, "bad 1", GOOD, "bad 2", "bad 3", "bad 4"]) + "\n")
    argv = _compare_argv(tmp_path / "out", "--agents", "fm", "--options-file", str(f))
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert f"options file {f}: 2 programs, 4 lines rejected" in err
    assert "line 2:" in err and "line 5:" in err and "and 1 more" in err
    assert "line 6:" not in err


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda p: p.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR"), "binary"),
        (lambda p: p.write_bytes("run { move }\n".encode("utf-16")), "UTF-16"),
        (lambda p: p.write_bytes(b"run { move } # caf\xe9\n"), "not UTF-8"),
        (lambda p: p.mkdir(), "is a folder"),
        (lambda p: None, "does not exist"),
    ],
    ids=["binary", "utf-16", "latin-1", "folder", "missing"],
)
def test_unreadable_options_file_is_a_clear_error(tmp_path, capsys, make, message):
    """Binary, non-UTF-8, folder and missing paths each get their own one-line error."""
    f = tmp_path / "opts"
    make(f)
    argv = _compare_argv(tmp_path / "out", "--agents", "fm", "--options-file", str(f))
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err and str(f) in err
    assert "Traceback" not in err


def test_karel_compare_checks_task_names_before_running(tmp_path, capsys):
    """Repeated and unknown tasks are exit 2 before any run; the error lists the tasks."""
    base = ["karel", "compare", "--agents", "shc", "--seeds", "1", "--budget", "5",
            "--out", str(tmp_path), "--no-progress"]  # fmt: skip
    assert main([*base, "--tasks", "Harvester,Harvester"]) == 2
    assert "'Harvester' is listed twice" in capsys.readouterr().err
    assert main([*base, "--tasks", "Harvester,Seedr"]) == 2
    err = capsys.readouterr().err
    assert "unknown task 'Seedr'" in err and "StairClimber" in err and "Seeder" in err
    assert not (tmp_path / "runs").exists()
    argv = ["karel", "run", "--task", "Seedr", "--agent", "shc", "--no-progress"]
    assert main(argv) == 2
    assert "unknown task 'Seedr'" in capsys.readouterr().err


def test_karel_compare_redoes_a_cut_csv(tmp_path, capsys):
    """A CSV cut mid-line: the rerun names it, redoes the run and prints the true table."""
    argv = [
        *_compare_argv(tmp_path, "--agents", "shc", "--param", "shc.k=3"),
        "--seeds",
        "2",
    ]
    assert main(argv) == 0
    table = capsys.readouterr().out.split("\n", 1)[1]
    path = tmp_path / "runs" / "Harvester" / "shc" / "seed_0.csv"
    path.write_bytes(path.read_bytes()[:-9])
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert f"warning: {path}" in captured.err
    assert "1 runs done (1 redone: damaged files), 1 already finished" in captured.out
    assert captured.out.split("\n", 1)[1] == table
