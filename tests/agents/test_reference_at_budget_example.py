"""examples/reference_at_budget.py reads the reference's run files as the README uses them."""

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "examples" / "reference_at_budget.py"


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(SCRIPT), *args],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip


def write_run(folder: Path, seed: int, rows: list[tuple[int, float]]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    lines = ["num_evaluations,best_reward,best_program"]
    lines += [f"{n},{r},DEF run m( move m)" for n, r in rows]
    (folder / f"seed_{seed}.csv").write_text("\n".join(lines) + "\n")


def test_mean_of_the_best_within_each_budget(tmp_path):
    """A run counts the best row at or below the budget, 0 before its first row."""
    shc = tmp_path / "StochasticHillClimbing2" / "Harvester_8x8_Crashable"
    write_run(shc, 0, [(10, 0.2), (500, 0.6), (5000, 1.0)])
    write_run(shc, 1, [(700, 0.4)])
    out = run(
        "--runs", str(tmp_path), "--evaluations", "100,600,5000", "--methods", "shc"
    )
    assert out.returncode == 0, out.stderr
    row = next(line for line in out.stdout.splitlines() if "Harvester" in line)
    assert row == "| Harvester | 0.100 (n=2) | 0.300 (n=2) | 0.700 (n=2) |"
    assert "| Snake | — | — | — |" in out.stdout


def test_bad_input_gets_a_clear_error(tmp_path):
    """A missing folder, an unknown method and a foreign CSV are named, no traceback."""
    assert "is not a folder" in run("--runs", str(tmp_path / "nope")).stderr
    assert (
        "unknown --methods ['foo']"
        in run("--runs", str(tmp_path), "--methods", "foo").stderr
    )
    folder = tmp_path / "StochasticHillClimbing2" / "Seeder_8x8_Crashable"
    folder.mkdir(parents=True)
    (folder / "seed_0.csv").write_text("a,b\n1,2\n")
    out = run("--runs", str(tmp_path), "--methods", "shc")
    assert out.returncode == 1 and "not a reference run file" in out.stderr
    assert "Traceback" not in out.stderr
