"""``bucket_astar_goal``: the bucket kernel ends where the engine's ``astar_goal`` ends."""

from __future__ import annotations

import random

import pytest

from innatecoder.envs.microrts.bots import astar_kernel
from innatecoder.envs.microrts.bots.abstraction import CycleClaims
from innatecoder.envs.microrts.engine import (
    GameState,
    Unit,
    UnitAction,
    make_unit_type_table,
)
from innatecoder.envs.microrts.engine.pathfinding import astar_goal


def _random_state(rng: random.Random) -> GameState:
    """Walls, workers of both players and a few pending moves on a random board."""
    utt = make_unit_type_table(2)
    w, h = rng.randrange(2, 20), rng.randrange(2, 20)
    density = rng.choice((0.0, 0.1, 0.25, 0.4))
    terrain = [1 if rng.random() < density else 0 for _ in range(w * h)]
    state = GameState(utt, w, h, terrain, (5, 5))
    free = [p for p in range(w * h) if not terrain[p]]
    rng.shuffle(free)
    for i, p in enumerate(free[: rng.randrange(2, max(3, len(free) // 3))]):
        state.add_unit(Unit(utt["Worker"], i, i % 2, p % w, p // w))
    for u in list(state.units)[:3]:  # pending moves reserve their target cells
        state.issue([(u, UnitAction.move(rng.randrange(4)))], u.player)
    return state


@pytest.mark.parametrize("impl", ["python", "compiled"])
def test_goal_equals_the_engine_search(impl, monkeypatch):
    """Same goal cell (or none) as ``astar_goal`` for range 1 on random boards."""
    if impl == "compiled" and astar_kernel.compiled_kernel() is None:
        pytest.skip("numba not installed")
    chosen = (
        astar_kernel._goal_python if impl == "python" else astar_kernel._goal_compiled
    )
    monkeypatch.setattr(astar_kernel, "_goal_kernel", chosen)
    rng = random.Random(11)
    found = failed = 0
    for _ in range(600):
        state = _random_state(rng)
        w = state.width
        pb = CycleClaims(state).padded()
        ww = w + 2
        for u in state.units[:4]:
            t = rng.choice(state.units)
            if abs(u.x - t.x) + abs(u.y - t.y) <= 1:
                continue
            want = astar_goal(state, u, t.x + t.y * w, 1)
            got = astar_kernel.bucket_astar_goal(
                pb, ww, u.x + 1 + (u.y + 1) * ww, t.x + 1, t.y + 1, 1
            )
            if want is None:
                assert got == -1
                failed += 1
            else:
                y, x = divmod(got, ww)
                assert (x - 1) + (y - 1) * w == want
                found += 1
    assert found > 200 and failed > 100
