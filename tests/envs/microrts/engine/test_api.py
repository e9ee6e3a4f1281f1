"""Engine API details: constructors' errors, policies, pickling, the path-finding wrapper."""

from __future__ import annotations

import pickle

import pytest

from innatecoder.envs.microrts.bots.abstraction import find_path_in_range
from innatecoder.envs.microrts.engine import (
    CANCEL_ALTERNATING,
    AStarPathFinding,
    GameState,
    ResourceUsage,
    Unit,
    UnitAction,
    make_unit_type_table,
)
from innatecoder.envs.microrts.engine.pathfinding import java_divmod
from innatecoder.envs.microrts.maps import load_map


def _state(units, policy=1, size=(6, 6), banks=(5, 5)):
    utt = make_unit_type_table(2, conflict_policy=policy)
    gs = GameState(utt, size[0], size[1], [0] * (size[0] * size[1]), banks)
    out = []
    for i, (name, owner, x, y) in enumerate(units):
        u = Unit(utt[name], i, owner, x, y)
        gs.add_unit(u)
        out.append(u)
    return gs, out


@pytest.mark.parametrize(
    ("factory", "error"),
    [
        (lambda: UnitAction.move(4), ValueError),
        (lambda: UnitAction.harvest(-1), ValueError),
        (lambda: UnitAction.move("up"), TypeError),
        (lambda: UnitAction(4, 0), ValueError),
        (lambda: UnitAction(9), ValueError),
        (lambda: UnitAction.produce(0, "Worker"), TypeError),
        (lambda: UnitAction.attack(1.5, 2), TypeError),
        (lambda: UnitAction.none("x"), TypeError),
    ],
)
def test_unit_action_factories_reject_bad_arguments(factory, error):
    """Bad directions, types and coordinates are refused when the action is built."""
    with pytest.raises(error):
        factory()


def test_unit_action_equality_and_immutability():
    """Equality follows Java's equals (attack by cell, produce by dir and type); immutable."""
    utt = make_unit_type_table()
    assert UnitAction.attack(1, 2) == UnitAction(5, 3, 1, 2)
    assert UnitAction.produce(0, utt["Worker"]) != UnitAction.produce(0, utt["Base"])
    assert UnitAction.none(10) == UnitAction.none(10) and UnitAction.none(
        10
    ) != UnitAction.none(5)
    assert len({UnitAction.move(1), UnitAction.move(1)}) == 1
    assert repr(UnitAction.produce(1, utt["Barracks"])) == "produce(right,Barracks)"
    with pytest.raises(AttributeError):
        UnitAction.move(1).type = 2


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"width": 0}, "positive"),
        ({"terrain": [0] * 5}, "terrain"),
        ({"banks": [5]}, "two players"),
        ({"max_cycles": -1}, "max_cycles"),
        ({"utt": "v2"}, "UnitTypeTable"),
    ],
)
def test_game_state_constructor_errors(kwargs, match):
    """Bad sizes, terrain, banks, limits and tables name the bad value."""
    args = {
        "utt": make_unit_type_table(),
        "width": 4,
        "height": 4,
        "terrain": [0] * 16,
        "banks": [5, 5],
    }
    args.update(kwargs)
    with pytest.raises((ValueError, TypeError), match=match):
        GameState(**args)


def test_conflict_policy_alternating():
    """CANCEL_ALTERNATING cancels the new order first, the old one next time."""
    gs, (a, b, c, d) = _state(
        [
            ("Worker", 0, 1, 1),
            ("Worker", 1, 3, 1),
            ("Worker", 0, 1, 4),
            ("Worker", 1, 3, 4),
        ],
        policy=CANCEL_ALTERNATING,
    )
    gs.issue([(a, UnitAction.move(1)), (c, UnitAction.move(1))], 0)
    gs.issue([(b, UnitAction.move(3)), (d, UnitAction.move(3))], 1)
    assert gs.action_of(a) == UnitAction.move(1) and gs.action_of(b) == UnitAction.none(
        10
    )
    assert gs.action_of(c) == UnitAction.none(10) and gs.action_of(
        d
    ) == UnitAction.move(3)


def test_bad_conflict_policy():
    """Only policies 1, 2 and 3 exist."""
    with pytest.raises(ValueError, match="conflict_policy"):
        make_unit_type_table(2, conflict_policy=5)


def test_resource_usage_consistency():
    """ResourceUsage merges and checks cells and bank as Java's consistentWith."""
    gs, _ = _state([("Worker", 0, 1, 1), ("Worker", 1, 4, 4)], banks=(3, 0))
    a = ResourceUsage({7}, (2, 0))
    assert not a.consistent_with(ResourceUsage({7}), gs)
    assert not a.consistent_with(ResourceUsage((), (2, 0)), gs)
    assert a.consistent_with(ResourceUsage({8}, (1, 0)), gs)
    a.merge(ResourceUsage({8}, (1, 0)))
    assert a.positions == {7, 8} and a.resources == [3, 0]
    assert a.copy().positions is not a.positions


def test_state_pickles():
    """A mid-game state survives pickling with its pending actions."""
    gs = GameState.from_map(load_map("basesWorkers8x8"))
    base = gs.units[2]
    gs.issue([(base, UnitAction.produce(0, gs.utt["Worker"]))], 0)
    twin = pickle.loads(pickle.dumps(gs))
    for g in (gs, twin):
        for _ in range(50):
            g.cycle()
    assert [repr(u) for u in twin.units] == [
        repr(u) for u in gs.units
    ] and twin.banks == gs.banks


def test_pathfinding_wrapper():
    """Java-named A* methods: None when already there, blocked cells respected."""
    gs, (w, e) = _state([("Worker", 0, 0, 0), ("Worker", 1, 5, 5)])
    pf = AStarPathFinding()
    assert pf.find_path(w, 0, gs) is None and pf.path_exists(w, 0, gs)
    assert pf.find_path(w, 2, gs) == UnitAction.move(1)
    assert pf.find_path(w, 2, gs, ru=[1]) == UnitAction.move(2)
    assert pf.find_path(w, 5 + 5 * 6, gs) is None  # occupied target cell
    assert pf.find_path_to_adjacent_position(w, 5 + 5 * 6, gs) is not None
    assert pf.find_dist_to_position_in_range(w, 5 + 5 * 6, 1, gs) == 9
    # The heuristic aims at the target cell, so the first in-range cell popped can be a
    # farther one (7 steps to (5, 2), not 6 to (3, 3)): Java behaves the same way.
    assert pf.find_dist_to_position_in_range(w, 5 + 5 * 6, 3, gs) == 7
    assert pf.path_to_position_in_range_exists(w, 2, 3, gs)
    assert pf.find_path(w, 2, gs, ru=ResourceUsage({1, 6})) is None


def test_pathfinding_decodes_off_map_targets_as_java():
    """An index off the map is decoded with Java's truncating division, as the bots do."""
    gs, (w, e) = _state([("Worker", 0, 0, 0), ("Worker", 1, 5, 5)])
    pf = AStarPathFinding()
    assert java_divmod(38, 6) == (2, 6) and java_divmod(-1, 6) == (-1, 0)
    # (2, 6) lies one row below the map; (2, 5) is within range 1 of it.
    assert pf.find_path_to_adjacent_position(e, 38, gs) == UnitAction.move(3)
    assert pf.find_dist_to_position_in_range(e, 38, 1, gs) == 3
    assert find_path_in_range(gs, e, 38, 1, None) == UnitAction.move(3)
    # (-1, 0) (a Build with no site) is in range 1 of (0, 0), where the other worker is.
    assert pf.path_to_position_in_range_exists(w, -1, 1, gs)
    assert pf.find_path_to_adjacent_position(e, -1, gs) is None
    assert find_path_in_range(gs, e, -1, 1, None) is None
    assert pf.find_path(w, 99, gs) is None  # (3, 16): no cell of the map is in range 0


def test_orders_planned_on_a_clone_reach_the_real_units():
    """As Java's issueSafe, an order for a clone's unit goes to the unit in that cell."""
    gs = GameState.from_map(load_map("basesWorkers8x8"))
    twin = gs.clone()
    worker = next(u for u in twin.units if u.type.name == "Worker" and u.player == 0)
    real = gs.unit_at(worker.x, worker.y)
    gs.issue([(worker, UnitAction.move(2))], 0)
    assert gs.action_of(real) == UnitAction.move(2) and twin.is_idle(worker)
    enemy_clone = next(
        u for u in twin.units if u.player == 1 and u.type.name == "Worker"
    )
    gs.remove_unit(gs.unit_at(enemy_clone.x, enemy_clone.y))
    gs.issue([(enemy_clone, UnitAction.move(0))], 1)  # nobody there any more: ignored
    assert all(a.unit.player == 0 for a in gs.assignments.values())


def test_cycle_to_next_completion_equals_single_cycles():
    """The jump lands where cycling one at a time first completes an action."""
    gs, (w, e) = _state([("Worker", 0, 1, 1), ("Worker", 1, 4, 4)])
    gs.issue([(w, UnitAction.move(1))], 0)  # a worker move lasts 10 cycles
    gs.issue([(e, UnitAction(0, 4))], 1)
    slow = gs.clone()
    assert not gs.cycle_to_next_completion()
    assert gs.time == 4 and gs.action_of(e) is None and (w.x, w.y) == (1, 1)
    for _ in range(4):
        slow.cycle()
    assert slow.repeat_key() == gs.repeat_key() and slow.time == gs.time
    gs.cycle_to_next_completion()
    assert gs.time == 10 and (w.x, w.y) == (2, 1)
    gs.cycle_to_next_completion()
    assert gs.time == 11  # nothing pending: one cycle
    gs.issue([(e, UnitAction(0, 500))], 1)
    gs.max_cycles = 60
    gs.cycle_to_next_completion()
    assert gs.time == 60  # never past the cycle limit


def test_repeat_key_is_relative_to_the_clock_and_shift_time_keeps_it():
    """A state and its clone shifted by k cycles have equal keys and play on alike."""
    gs, (w, e) = _state([("Worker", 0, 1, 1), ("Worker", 1, 4, 4)])
    gs.issue([(w, UnitAction.move(1))], 0)
    gs.issue([(e, UnitAction(0, 7))], 1)
    later = gs.clone()
    later.shift_time(40)
    assert later.time == gs.time + 40
    assert later.repeat_key() == gs.repeat_key()
    for _ in range(12):
        gs.cycle()
        later.cycle()
        assert later.repeat_key() == gs.repeat_key()
    assert (w.x, w.y) == (2, 1)
    with pytest.raises(ValueError, match="shift the clock by -1"):
        gs.shift_time(-1)
    with pytest.raises(ValueError, match="ends at"):
        gs.shift_time(gs.max_cycles)


def test_repeat_key_sees_every_difference_and_refuses_engine_randomness():
    """Moving a unit, a bank or a pending action changes the key; RNG rules give None."""
    gs, (w, _) = _state([("Worker", 0, 1, 1), ("Worker", 1, 4, 4)])
    key = gs.repeat_key()
    other = gs.clone()
    other.banks[1] += 1
    assert other.repeat_key() != key
    other = gs.clone()
    other.move_unit(other.units[0], 2, 2)
    assert other.repeat_key() != key
    gs.issue([(w, UnitAction(0, 10))], 0)
    assert gs.repeat_key() != key
    assert _state([("Worker", 0, 1, 1)], policy=2)[0].repeat_key() is None
    v3 = GameState.from_map(load_map("basesWorkers8x8"), make_unit_type_table(3))
    assert v3.repeat_key() is None
