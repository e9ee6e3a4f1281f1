"""``innatecoder karel demo`` rolls out programs, prints returns and writes GIFs."""

from innatecoder.agents.cli import main
from innatecoder.agents.cli.karel import DEMO_PROGRAMS
from innatecoder.dsl.karel import parse
from innatecoder.envs.karel import TASK_NAMES
from innatecoder.envs.registration import KAREL_ENVS


def test_demo_prints_returns_and_saves_gifs(tmp_path, capsys):
    """Two tasks: one table row each, one GIF each."""
    status = main(
        ["karel", "demo", "--tasks", "Harvester,FourCorners", "--out", str(tmp_path)]
    )
    out = capsys.readouterr().out
    assert status == 0
    rows = [
        line.split()
        for line in out.splitlines()
        if line.startswith(("Harvester", "Four"))
    ]
    assert [r[0] for r in rows] == ["Harvester", "FourCorners"]
    assert float(rows[1][1]) == 1.0  # the corner program solves FourCorners
    assert "total steps" in out and "-1 rule" in out  # the columns are explained
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "FourCorners.gif",
        "Harvester.gif",
    ]


def test_demo_has_a_valid_program_for_every_task():
    """Every task of the registration table has a demo program, and each parses."""
    assert tuple(DEMO_PROGRAMS) == TASK_NAMES == tuple(s.task for s in KAREL_ENVS)
    for text in DEMO_PROGRAMS.values():
        parse(text)


def test_demo_rejects_unknown_task(tmp_path, capsys):
    """An unknown task name is an error naming it, exit status 2."""
    assert main(["karel", "demo", "--tasks", "Nope", "--out", str(tmp_path)]) == 2
    assert "Nope" in capsys.readouterr().err
