"""``karel compare`` and ``microrts compare`` end a failed sweep the same way."""

from __future__ import annotations

import pytest

from innatecoder.agents.cli import main
from innatecoder.agents.harness import sweep
from innatecoder.agents.harness.cli import sweep_failure
from innatecoder.agents.harness.sweep import SweepError, SweepInterrupted, SweepResult

_EMPTY = SweepResult([], [], [])

KAREL = ["karel", "compare", "--tasks", "Harvester", "--agents", "shc",
         "--seeds", "1", "--budget", "5", "--no-progress"]  # fmt: skip
MICRORTS = ["microrts", "compare", "--map", "NoWhereToRun9x8", "--agents", "shc",
            "--seeds", "1", "--games", "4", "--checkpoints", "2,4",
            "--no-progress"]  # fmt: skip


@pytest.mark.parametrize(
    ("exc", "code", "start"),
    [
        (SweepInterrupted(_EMPTY, 3), 130, "interrupted: 0 runs finished"),
        (SweepError([], _EMPTY), 1, "error: 0 of 0 runs failed"),
        (ValueError("--games must be positive"), 2, "error: --games must"),
        (TypeError("bad type"), 2, "error: bad type"),
    ],
)
def test_sweep_failure_prints_one_line_and_returns_its_status(capsys, exc, code, start):
    """Each failure kind has its exit status and a stderr line, nothing on stdout."""
    assert sweep_failure(exc) == code
    out, err = capsys.readouterr()
    assert out == "" and err.startswith(start)


@pytest.mark.parametrize("argv", [KAREL, MICRORTS], ids=["karel", "microrts"])
@pytest.mark.parametrize(
    ("exc", "code"),
    [(SweepInterrupted(_EMPTY, 1), 130), (SweepError([], _EMPTY), 1)],
)
def test_both_compare_commands_map_sweep_failures_alike(
    tmp_path, monkeypatch, capsys, argv, exc, code
):
    """A sweep that is interrupted or has failed runs exits 130 or 1 in both commands."""
    seen = {}

    def fake_run_sweep(runs, **kwargs):
        seen.update(kwargs)
        raise exc

    monkeypatch.setattr(sweep, "run_sweep", fake_run_sweep)
    assert main([*argv, "--out", str(tmp_path), "--workers", "2"]) == code
    assert seen == {
        "workers": 2,
        "executor": "process",
        "address": None,
        "progress": False,
    }
    assert "Traceback" not in capsys.readouterr().err


def test_microrts_compare_keeps_its_own_ctrl_c_message(tmp_path, monkeypatch, capsys):
    """A bare Ctrl-C outside the sweep still exits 130 with the games-kept hint."""

    def fake_run_sweep(runs, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep, "run_sweep", fake_run_sweep)
    assert main([*MICRORTS, "--out", str(tmp_path)]) == 130
    assert "the games played so far are kept" in capsys.readouterr().err
