"""examples/microrts_custom_bot.py: a user bot on the abstraction layer plays as the built-ins."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

from innatecoder.envs.microrts import GameState, load_map, make_bot, play_game

SCRIPT = Path(__file__).resolve().parents[3] / "examples" / "microrts_custom_bot.py"


def _example():
    spec = importlib.util.spec_from_file_location("microrts_custom_bot", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_user_bot_wins_against_passive_and_skipping_changes_nothing():
    """The example bot beats PassiveAI, and its skipped game equals the full one."""
    bot_class = _example().TwoWorkerRanged
    results = []
    for skip in (True, False):
        state = GameState.from_map(load_map("basesWorkers8x8"))
        results.append(play_game(state, bot_class(), make_bot("PassiveAI"), skip=skip))
    fast, full = results
    assert fast.winner == full.winner == 0
    assert fast.cycles == full.cycles
    assert fast.state.repeat_key() == full.state.repeat_key()
    assert fast.decisions < full.decisions


def test_example_script_prints_a_row_per_opponent():
    """The script plays both sides against the five deterministic bots."""
    out = subprocess.run(
        [sys.executable, str(SCRIPT), "--map", "basesWorkers8x8"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.splitlines()
    assert out[0] == "TwoWorkerRanged on basesWorkers8x8"
    rows = out[2:]
    assert [r.split()[0] for r in rows] == [
        "PassiveAI",
        "WorkerRush",
        "LightRush",
        "HeavyRush",
        "RangedRush",
    ]
    assert rows[0].split()[1] == "win"
