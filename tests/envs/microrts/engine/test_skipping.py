"""Decision-point stepping (engine.run_skipping): when scripted players are asked."""

from __future__ import annotations

from innatecoder.envs.microrts.engine import (
    GameState,
    Unit,
    UnitAction,
    make_unit_type_table,
    run_skipping,
)

UTT = make_unit_type_table(2)


def two_workers(max_cycles: int) -> GameState:
    """A 4x1 map with one worker per player, nothing else."""
    gs = GameState(UTT, 4, 1, [0] * 4, (0, 0), max_cycles=max_cycles)
    gs.add_unit(Unit(UTT["Worker"], 0, 0, 0, 0))
    gs.add_unit(Unit(UTT["Worker"], 1, 1, 3, 0))
    return gs


def park_all(gs: GameState, cycles: int) -> None:
    """Give every idle unit NONE(cycles)."""
    for p in (0, 1):
        gs.issue([(u, UnitAction.none(cycles)) for u in gs.player_units(p)], p)


def test_follow_up_is_asked_once_then_busy_cycles_are_jumped():
    """Asked at idle cycles and at the follow-up after them; waits in between are jumped."""
    gs = two_workers(max_cycles=12)
    asked = []

    def ask(state: GameState, died: bool, follow_up: bool) -> bool:
        asked.append((state.time, follow_up))
        park_all(state, 5)
        return True  # always wants the next cycle too

    over = run_skipping(gs, ask)
    assert not over and gs.time == 12
    # the follow-up call (not made for an idle unit) asks for no further one
    assert asked == [
        (0, False),
        (1, True),
        (5, False),
        (6, True),
        (10, False),
        (11, True),
    ]


def test_stop_when_idle_lands_where_cycling_one_by_one_first_finds_an_idle_unit():
    """With no one to ask, stop_when_idle jumps to the first cycle with an idle unit."""
    jumped, stepped = two_workers(100), two_workers(100)
    for gs in (jumped, stepped):
        park_all(gs, 7)
        gs.cycle()
    seen = []
    run_skipping(
        jumped, None, stop_when_idle=True, on_cycle=lambda s: seen.append(s.time)
    )
    while not stepped.has_idle_unit():
        stepped.cycle()
    assert jumped.time == stepped.time == 7 and seen == [7]
    assert jumped.repeat_key() == stepped.repeat_key()
