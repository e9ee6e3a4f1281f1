"""``astar_goal``: the cell where the engine's A* search ends (the DSL's move goal)."""

from __future__ import annotations

from innatecoder.envs.microrts.engine import GameState, Unit, make_unit_type_table
from innatecoder.envs.microrts.engine.pathfinding import astar_distance, astar_goal


def _state() -> tuple[GameState, Unit, Unit]:
    utt = make_unit_type_table(2)
    gs = GameState(utt, 6, 6, [0] * 36, (5, 5))
    mine = Unit(utt["Worker"], 0, 0, 0, 0)
    theirs = Unit(utt["Worker"], 1, 1, 5, 5)
    gs.add_unit(mine)
    gs.add_unit(theirs)
    return gs, mine, theirs


def test_goal_is_the_first_in_range_cell_popped():
    """Range 3 of (5, 5) ends at (2, 5), 7 steps away, as the distance query says."""
    gs, mine, _ = _state()
    assert astar_goal(gs, mine, 5 + 5 * 6, 3) == 2 + 5 * 6
    assert astar_distance(gs, mine, 5 + 5 * 6, 3) == 7


def test_goal_is_own_cell_when_in_range_and_none_when_walled_off():
    """In range already: the unit's own cell; every route blocked: ``None``."""
    gs, mine, _ = _state()
    assert astar_goal(gs, mine, 1, 1) == 0
    assert astar_goal(gs, mine, 5 + 5 * 6, 1, blocked=[1, 6]) is None
