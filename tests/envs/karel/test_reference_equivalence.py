"""Pin the Karel envs to data measured from the reference (prog_policies).

``reference_data/`` was produced by running ``lelis-research/prog_policies`` (see
``reference_data/README.md``): initial layouts for task seeds 0..15, and fixed
action traces with the reference's per-action reward, termination and crash flag.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
import pytest

import innatecoder.envs  # noqa: F401  (registers the Karel ids)
from innatecoder.envs.karel import TASK_NAMES

DATA = Path(__file__).parent / "reference_data"
LAYOUTS: dict[str, Any] = json.loads((DATA / "layouts.json").read_text())["tasks"]
TRACES: list[dict[str, Any]] = json.loads((DATA / "traces.json").read_text())["traces"]
MARKER_CHARS = "0123456789A"
DIRS = "NESW"


def _make(task: str, config: str = "crashable") -> gymnasium.Env:
    """Build the registered env for a task under a reference config name."""
    if config == "crashable":
        return gymnasium.make(f"Karel-{task}-v0")
    assert config == "leaps"
    return gymnasium.make(f"Karel-{task}-v0", crashable=False)


def _agent(obs: np.ndarray) -> list[int]:
    """Return [row, col, dir] from the one-hot agent channels."""
    d, r, c = np.nonzero(obs[:4])
    assert len(d) == 1, f"expected exactly one agent cell, got {len(d)}"
    return [int(r[0]), int(c[0]), int(d[0])]


def _walls(obs: np.ndarray) -> list[str]:
    """Render the wall channel as row strings of '#'/'.'."""
    return ["".join("#" if v else "." for v in row) for row in obs[4]]


def _markers(obs: np.ndarray) -> list[str]:
    """Render the marker channels (ch 5+n = n markers) as row strings of counts."""
    counts = np.argmax(obs[5:16], axis=0)
    return ["".join(MARKER_CHARS[int(v)] for v in row) for row in counts]


def _grid_diff(got: list[str], want: list[str]) -> str:
    """Describe the first differing cells of two grids."""
    cells = [
        f"({r},{c}): got {g!r} want {w!r}"
        for r, (grow, wrow) in enumerate(zip(got, want, strict=True))
        for c, (g, w) in enumerate(zip(grow, wrow, strict=True))
        if g != w
    ]
    return "; ".join(cells[:8])


LAYOUT_CASES = [
    (task, int(seed)) for task, entry in LAYOUTS.items() for seed in entry["seeds"]
]


@pytest.mark.parametrize(
    ("task", "seed"), LAYOUT_CASES, ids=[f"{t}-s{s}" for t, s in LAYOUT_CASES]
)
def test_layout_matches_reference(task: str, seed: int) -> None:
    """reset(seed=s) gives the reference agent, walls and markers of task seed s."""
    entry = LAYOUTS[task]
    want = entry["seeds"][str(seed)]
    env = _make(task)
    obs, _ = env.reset(seed=seed)
    env.close()
    assert obs.dtype == np.uint8
    assert obs.shape == (16, entry["height"], entry["width"])
    assert _agent(obs) == want["agent"], f"{task} seed {seed}: agent"
    assert _walls(obs) == want["walls"], (
        f"{task} seed {seed} walls: {_grid_diff(_walls(obs), want['walls'])}"
    )
    assert _markers(obs) == want["markers"], (
        f"{task} seed {seed} markers: {_grid_diff(_markers(obs), want['markers'])}"
    )


def _trace_id(t: dict[str, Any]) -> str:
    """Readable pytest id of a trace."""
    return f"{t['task']}-s{t['seed']}-{t['config']}-{t['kind']}"


@pytest.mark.parametrize("trace", TRACES, ids=[_trace_id(t) for t in TRACES])
def test_trace_matches_reference(trace: dict[str, Any]) -> None:
    """Recorded actions give the reference rewards, flags and positions per step."""
    task, seed = trace["task"], trace["seed"]
    env = _make(task, trace["config"])
    obs, _ = env.reset(seed=seed)
    agents = trace["agent"].split(" ") if trace["actions"] else []
    for i, ch in enumerate(trace["actions"]):
        where = f"{_trace_id(trace)} step {i} (action {ch})"
        obs, reward, terminated, truncated, info = env.step(int(ch))
        ref_term = trace["terminated"][i] == "1"
        ref_crash = trace["crashed"][i] == "1"
        assert reward == pytest.approx(trace["rewards"][i], abs=1e-9), (
            f"{where}: reward"
        )
        assert bool(info["crashed"]) == ref_crash, f"{where}: crashed"
        assert bool(terminated) == (ref_term or ref_crash), f"{where}: terminated"
        assert not truncated, f"{where}: truncated"
        assert _agent(obs) == [int(v) for v in agents[i].split(",")], (
            f"{where}: agent [r, c, d]"
        )
    if "final_walls" in trace:
        tid, walls, markers = _trace_id(trace), _walls(obs), _markers(obs)
        assert walls == trace["final_walls"], (
            f"{tid} final walls: {_grid_diff(walls, trace['final_walls'])}"
        )
        assert markers == trace["final_markers"], (
            f"{tid} final markers: {_grid_diff(markers, trace['final_markers'])}"
        )
    env.close()


def test_data_covers_every_task_and_outcome() -> None:
    """The golden data spans every registered task, crashes, task -1s and solutions."""
    tasks = set(LAYOUTS)
    assert tasks == set(TASK_NAMES)
    assert all(len(e["seeds"]) == 16 for e in LAYOUTS.values())
    assert {t["task"] for t in TRACES} == tasks
    assert any(t["crashed"].endswith("1") for t in TRACES)
    assert any(-1 in t["rewards"] for t in TRACES)
    solved = {
        t["task"]
        for t in TRACES
        if t["kind"] == "solve" and t["return"] >= 35 / 36 - 1e-9
    }
    assert solved == tasks - {"Snake"}
