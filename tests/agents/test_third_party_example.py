"""examples/third_party_agent.py keeps its output out of the source tree by default."""

import os
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "examples" / "third_party_agent.py"


def test_default_output_goes_under_runs(tmp_path):
    """Without --out the script writes runs/third_party/ (git-ignored) and nothing else."""
    subprocess.run(
        [sys.executable, str(SCRIPT), "--budget", "3", "--seeds", "1"],
        cwd=tmp_path, capture_output=True, text=True, timeout=120, check=True,
    )  # fmt: skip
    assert [p.name for p in tmp_path.iterdir()] == ["runs"]
    assert (tmp_path / "runs" / "third_party" / "table.md").is_file()
    assert "runs/" in (SCRIPT.parents[1] / ".gitignore").read_text().split()


def test_help_shows_defaults():
    """--help lists every option's default."""
    env = {**os.environ, "COLUMNS": "200"}  # no line wrapping inside a default
    out = subprocess.run(
        [sys.executable, str(SCRIPT), "--help"],
        capture_output=True, text=True, timeout=60, check=True, env=env,
    ).stdout  # fmt: skip
    assert "(default: 200)" in out and "(default: runs/third_party)" in out
