"""Hand-built rule tests: durations, effects at completion, legality, conflicts, game end.

Expected values are the Java engine's behaviour (reference §2–3; the "verified" cases there
and the golden scenarios in test_golden_java.py were measured with the Java engine).
"""

from __future__ import annotations

import pytest

from innatecoder.envs.microrts.engine import (
    DIRECTION_DOWN,
    DIRECTION_LEFT,
    DIRECTION_RIGHT,
    DIRECTION_UP,
    GameState,
    Unit,
    UnitAction,
    default_max_cycles,
    make_unit_type_table,
)
from innatecoder.envs.microrts.maps import MAP_NAMES, load_map

UP, RIGHT, DOWN, LEFT = DIRECTION_UP, DIRECTION_RIGHT, DIRECTION_DOWN, DIRECTION_LEFT


def build(units, *, size=(6, 6), banks=(5, 5), walls=(), version=2, max_cycles=None):
    """A GameState of ``size`` with ``units`` = [(type name, owner, x, y[, resources])]."""
    w, h = size
    utt = make_unit_type_table(version)
    terrain = [0] * (w * h)
    for x, y in walls:
        terrain[x + y * w] = 1
    gs = GameState(utt, w, h, terrain, banks, max_cycles=max_cycles)
    made = []
    for i, (name, owner, x, y, *rest) in enumerate(units):
        u = Unit(utt[name], i, owner, x, y, rest[0] if rest else 0)
        gs.add_unit(u)
        made.append(u)
    return gs, made


def run(gs, n):
    """Advance ``n`` cycles."""
    for _ in range(n):
        gs.cycle()


# ---------------------------------------------------------------- unit tables
@pytest.mark.parametrize(
    ("version", "name", "field", "value"),
    [
        (1, "Base", "produce_time", 250),
        (2, "Base", "produce_time", 200),
        (3, "Base", "produce_time", 10),
        (1, "Barracks", "produce_time", 200),
        (2, "Barracks", "produce_time", 100),
        (1, "Heavy", "cost", 2),
        (2, "Heavy", "cost", 3),
        (1, "Heavy", "hp", 4),
        (2, "Heavy", "hp", 8),
        (1, "Heavy", "move_time", 12),
        (2, "Heavy", "move_time", 10),
        (2, "Light", "move_time", 8),
        (2, "Light", "min_damage", 2),
        (3, "Light", "max_damage", 3),
        (2, "Ranged", "attack_range", 3),
        (2, "Worker", "harvest_time", 20),
        (2, "Worker", "attack_time", 5),
        (2, "Base", "cost", 10),
        (2, "Barracks", "cost", 5),
        (2, "Resource", "sight_radius", 0),
        (2, "Base", "is_stockpile", True),
        (2, "Worker", "can_harvest", True),
        (2, "Base", "can_move", False),
    ],
)
def test_unit_table_values(version, name, field, value):
    """Stock tables carry the Java numbers, quirks included (v3 Base builds in 10)."""
    assert getattr(make_unit_type_table(version)[name], field) == value


def test_unit_table_ids_and_production():
    """Type ids follow insertion order and production lists match Java."""
    utt = make_unit_type_table()
    assert [t.name for t in utt] == [
        "Resource",
        "Base",
        "Barracks",
        "Worker",
        "Light",
        "Heavy",
        "Ranged",
    ]
    assert [t.name for t in utt["Barracks"].produces] == ["Light", "Heavy", "Ranged"]
    assert [t.name for t in utt["Worker"].produces] == ["Base", "Barracks"]
    assert [t.name for t in utt["Worker"].produced_by] == ["Base"]
    assert utt.version == 2 and utt.conflict_policy == 1


def test_unit_table_bad_version():
    """Unknown table versions are refused with the value in the message."""
    with pytest.raises(ValueError, match="7"):
        make_unit_type_table(7)


# ---------------------------------------------------------------- durations
@pytest.mark.parametrize(
    ("unit", "action", "eta"),
    [
        ("Worker", UnitAction.move(RIGHT), 10),
        ("Light", UnitAction.move(RIGHT), 8),
        ("Worker", UnitAction.harvest(LEFT), 20),
        ("Worker", UnitAction.return_(LEFT), 10),
        ("Light", UnitAction.attack(0, 0), 5),
        ("Worker", UnitAction.none(7), 7),
        ("Worker", UnitAction.none(-1), -1),
    ],
)
def test_action_durations(unit, action, eta):
    """ETA is moveTime for MOVE and RETURN, harvestTime, attackTime, or the NONE parameter."""
    utt = make_unit_type_table(2)
    assert action.eta(Unit(utt[unit], 0, 0, 1, 1)) == eta


@pytest.mark.parametrize(
    ("version", "product", "eta"),
    [(1, "Barracks", 200), (2, "Barracks", 100), (2, "Base", 200), (1, "Base", 250)],
)
def test_produce_duration_is_the_products(version, product, eta):
    """PRODUCE lasts the produce time of the produced type."""
    utt = make_unit_type_table(version)
    assert (
        UnitAction.produce(UP, utt[product]).eta(Unit(utt["Worker"], 0, 0, 1, 1)) == eta
    )


# ---------------------------------------------------------------- effects at completion
def test_move_happens_at_completion():
    """A worker ordered at t=0 is still in its old cell at t=9 and in the new one at t=10."""
    gs, (w, _) = build([("Worker", 0, 1, 1), ("Worker", 1, 4, 4)])
    gs.issue([(w, UnitAction.move(RIGHT))], 0)
    assert not gs.free(2, 1) and gs.physically_free(2, 1)
    run(gs, 9)
    assert (w.x, w.y) == (1, 1) and not gs.is_idle(w)
    gs.cycle()
    assert (w.x, w.y) == (2, 1) and gs.is_idle(w)
    assert gs.unit_at(2, 1) is w and gs.unit_at(1, 1) is None


def test_harvest_then_return():
    """Harvest lands at t=20 (carry 1, resource -1); RETURN adds to the bank at completion."""
    gs, (w, r, b, _) = build(
        [
            ("Worker", 0, 1, 1),
            ("Resource", -1, 0, 1, 5),
            ("Base", 0, 2, 1),
            ("Worker", 1, 5, 5),
        ]
    )
    gs.issue([(w, UnitAction.harvest(LEFT))], 0)
    run(gs, 19)
    assert (w.resources, r.resources) == (0, 5)
    gs.cycle()
    assert (w.resources, r.resources, gs.time) == (1, 4, 20)
    gs.issue([(w, UnitAction.return_(RIGHT))], 0)
    run(gs, 9)
    assert gs.banks[0] == 5
    gs.cycle()
    assert gs.banks[0] == 6 and w.resources == 0


def test_resource_removed_when_exhausted():
    """A resource with 1 left disappears when harvested."""
    gs, (w, r, _) = build(
        [("Worker", 0, 1, 1), ("Resource", -1, 1, 0, 1), ("Worker", 1, 5, 5)]
    )
    gs.issue([(w, UnitAction.harvest(UP))], 0)
    run(gs, 20)
    assert r not in gs.units and gs.unit_at(1, 0) is None and w.resources == 1


def test_produce_appears_at_completion_and_costs_then():
    """A base's worker appears at t=50, appended last, when the cost is deducted."""
    gs, (b, _) = build([("Base", 0, 2, 2), ("Worker", 1, 5, 5)])
    gs.issue([(b, UnitAction.produce(DOWN, gs.utt["Worker"]))], 0)
    assert gs.resource_usage().resources == [1, 0]
    run(gs, 49)
    assert gs.unit_at(2, 3) is None and gs.banks[0] == 5
    gs.cycle()
    new = gs.units[-1]
    assert (new.type.name, new.player, new.x, new.y, new.hp, new.resources) == (
        "Worker",
        0,
        2,
        3,
        1,
        0,
    )
    assert new.id == 2 and gs.banks[0] == 4 and gs.is_idle(new)


def test_barracks_build_time_v2():
    """A worker's barracks (v2) appears at t=100 and costs 5 then."""
    gs, (w, _) = build([("Worker", 0, 1, 1), ("Worker", 1, 5, 5)])
    gs.issue([(w, UnitAction.produce(RIGHT, gs.utt["Barracks"]))], 0)
    run(gs, 99)
    assert gs.banks[0] == 5 and gs.unit_at(2, 1) is None
    gs.cycle()
    assert gs.unit_at(2, 1).type.name == "Barracks" and gs.banks[0] == 0


def test_attack_damages_and_kills():
    """Damage lands at t=5; a unit at hp <= 0 is removed with its pending action."""
    gs, (light, heavy, worker) = build(
        [("Light", 0, 2, 2), ("Heavy", 1, 3, 2), ("Worker", 1, 2, 3)]
    )
    gs.issue([(light, UnitAction.attack(3, 2))], 0)
    run(gs, 4)
    gs.issue([(worker, UnitAction.move(DOWN))], 1)  # done t=14
    gs.cycle()
    assert heavy.hp == 6 and gs.time == 5
    gs.issue([(light, UnitAction.attack(2, 3))], 0)  # done t=10
    assert not gs.free(2, 4)
    run(gs, 5)
    assert worker not in gs.units and gs.assignment(worker) is None
    assert gs.free(2, 4) and gs.unit_at(2, 3) is None


def test_attack_target_escapes_on_same_tick():
    """A target whose move completes on the attack's tick dodges it (move issued first)."""
    gs, (light, ranged) = build([("Light", 1, 2, 2), ("Ranged", 0, 2, 5)], size=(8, 8))
    gs.issue([(light, UnitAction.move(RIGHT))], 1)
    run(gs, 3)
    gs.issue([(ranged, UnitAction.attack(2, 2))], 0)
    assert gs.action_of(ranged) == UnitAction.attack(2, 2)
    run(gs, 5)
    assert gs.time == 8 and (light.x, light.y) == (3, 2) and light.hp == 4


def test_mutual_kill_is_a_draw():
    """Two workers attacking each other both die at t=5; the game is over, winner -1."""
    gs, (a, b) = build([("Worker", 0, 2, 2), ("Worker", 1, 3, 2)])
    gs.issue([(a, UnitAction.attack(3, 2))], 0)
    gs.issue([(b, UnitAction.attack(2, 2))], 1)
    run(gs, 4)
    assert not gs.gameover()
    assert gs.cycle() is True
    assert gs.units == [] and gs.winner() == -1 and gs.done


def test_melee_target_moving_away_on_the_same_tick_escapes():
    """A move issued earlier and completing on the attack's tick runs first: a miss."""
    gs, (w, light) = build([("Worker", 1, 2, 2), ("Light", 0, 1, 2)])
    gs.issue([(w, UnitAction.move(RIGHT))], 1)  # done t=10
    run(gs, 5)
    gs.issue([(light, UnitAction.attack(2, 2))], 0)  # done t=10, after the move
    run(gs, 5)
    assert (w.x, w.y) == (3, 2) and w.hp == 1 and gs.unit_at(3, 2) is w


# ---------------------------------------------------------------- legality
@pytest.mark.parametrize(
    ("case", "expected_wait"),
    [
        ("move into unit", 10),
        ("move into wall", 10),
        ("move off map", 10),
        ("attack diagonal", 5),
        ("attack empty", 5),
        ("attack own", 5),
        ("attack resource", 5),
        ("worker produces Light", 80),
        ("base produces without bank", 50),
        ("harvest while carrying", 20),
        ("harvest a non-resource", 20),
        ("return empty-handed", 10),
        ("return to enemy base", 10),
        ("light harvests", 10),
        ("ranged out of range", 5),
        ("produce into unit", 50),
    ],
)
def test_illegal_orders_become_waits_of_the_same_duration(case, expected_wait):
    """Every kind of illegal order is replaced by NONE(duration of that order)."""
    units = [
        ("Worker", 0, 1, 1, 0),  # 0 empty-handed worker
        ("Worker", 0, 1, 3, 1),  # 1 carrying worker
        ("Base", 0, 2, 3),  # 2 own base (right of worker 1)
        ("Base", 1, 0, 3),  # 3 enemy base (left of worker 1)
        ("Worker", 1, 2, 2),  # 4 enemy worker, diagonal to worker 0
        ("Resource", -1, 0, 1, 5),  # 5 resource left of worker 0
        ("Light", 0, 4, 4),  # 6 own light
        ("Ranged", 0, 5, 0),  # 7 own ranged
    ]
    gs, u = build(units, size=(6, 6), walls=[(1, 0)], banks=(0, 5))
    gs.banks[0] = 5 if case != "base produces without bank" else 0
    utt = gs.utt
    unit, action = {
        "move into unit": (u[1], UnitAction.move(RIGHT)),
        "move into wall": (u[0], UnitAction.move(UP)),
        "move off map": (u[7], UnitAction.move(UP)),
        "attack diagonal": (u[0], UnitAction.attack(2, 2)),
        "attack empty": (u[0], UnitAction.attack(1, 2)),
        "attack own": (u[1], UnitAction.attack(2, 3)),
        "attack resource": (u[0], UnitAction.attack(0, 1)),
        "worker produces Light": (u[0], UnitAction.produce(RIGHT, utt["Light"])),
        "base produces without bank": (u[2], UnitAction.produce(RIGHT, utt["Worker"])),
        "harvest while carrying": (u[1], UnitAction.harvest(UP)),
        "harvest a non-resource": (u[0], UnitAction.harvest(RIGHT)),
        "return empty-handed": (u[0], UnitAction.return_(LEFT)),
        "return to enemy base": (u[1], UnitAction.return_(LEFT)),
        "light harvests": (u[6], UnitAction.harvest(UP)),
        "ranged out of range": (u[7], UnitAction.attack(2, 2)),
        "produce into unit": (u[2], UnitAction.produce(UP, utt["Worker"])),
    }[case]
    assert not gs.can_execute(unit, action)
    gs.issue([(unit, action)], 0)
    a = gs.assignment(unit)
    assert a.action == UnitAction.none(expected_wait) and a.end == expected_wait
    assert gs.resource_usage().positions == set()


@pytest.mark.parametrize(
    ("target", "legal"),
    [
        ((2, 2), True),
        ((3, 0), True),
        ((0, 3), True),
        ((3, 1), False),
        ((2, 3), False),
        ((1, 0), True),
    ],
)
def test_ranged_reach_is_euclidean(target, legal):
    """A ranged unit (range 3) reaches enemies with dx²+dy² <= 9, diagonals included."""
    gs, (r, _) = build([("Ranged", 0, 0, 0), ("Worker", 1, *target)])
    assert gs.can_execute(r, UnitAction.attack(*target)) is legal


def test_melee_reaches_only_orthogonal_neighbours():
    """Range-1 units attack the four orthogonal neighbours, never diagonals."""
    gs, (w, a, b) = build(
        [("Worker", 0, 2, 2), ("Worker", 1, 2, 1), ("Worker", 1, 3, 3)]
    )
    assert gs.can_execute(w, UnitAction.attack(2, 1))
    assert not gs.can_execute(w, UnitAction.attack(3, 3))


def test_legal_actions_java_order():
    """getUnitActions order: attacks, harvests, returns, produces by type then dir, moves, NONE."""
    gs, (w, *_) = build(
        [
            ("Worker", 0, 2, 2, 0),
            ("Resource", -1, 2, 1, 5),
            ("Worker", 1, 3, 2),
            ("Base", 0, 1, 2),
        ],
        banks=(10, 0),
    )
    got = [repr(a) for a in gs.legal_actions(w, 7)]
    assert got == [
        "attack_location(3,2)",
        "harvest(up)",
        "produce(down,Base)",
        "produce(down,Barracks)",
        "move(down)",
        "wait(7)",
    ]


def test_legal_actions_ranged_in_unit_order():
    """A ranged unit's attacks are listed in unit-list order."""
    gs, (e1, r, e2) = build(
        [("Worker", 1, 3, 3), ("Ranged", 0, 1, 1), ("Light", 1, 1, 2)]
    )
    attacks = [a for a in gs.legal_actions(r) if a.type == 5]
    assert attacks == [UnitAction.attack(3, 3), UnitAction.attack(1, 2)]


# ---------------------------------------------------------------- issuing
def test_orders_to_busy_units_are_ignored():
    """A second order to a moving unit is ignored; the first move completes as issued."""
    gs, (w, _) = build([("Worker", 0, 1, 1), ("Worker", 1, 5, 5)])
    gs.issue([(w, UnitAction.move(RIGHT)), (w, UnitAction.move(DOWN))], 0)
    run(gs, 3)
    assert gs.issue([(w, UnitAction.move(DOWN))], 0) is False
    run(gs, 7)
    assert (w.x, w.y) == (2, 1) and gs.time == 10


def test_orders_to_dead_or_neutral_units_are_ignored():
    """Orders for removed units and for resources are skipped silently."""
    gs, (w, r, e) = build(
        [("Worker", 0, 1, 1), ("Resource", -1, 0, 0, 3), ("Worker", 1, 5, 5)]
    )
    gs.remove_unit(w)
    gs.issue([(w, UnitAction.move(RIGHT))])
    gs.issue([(r, UnitAction.none(10))])
    assert gs.assignments == {}


def test_issue_rejects_foreign_units_and_bad_pairs():
    """Naming a player makes foreign units a ValueError; non-pairs are a TypeError."""
    gs, (w, e) = build([("Worker", 0, 1, 1), ("Worker", 1, 5, 5)])
    with pytest.raises(ValueError, match="player 0"):
        gs.issue([(e, UnitAction.none(1))], player=0)
    with pytest.raises(TypeError):
        gs.issue([w], player=0)
    with pytest.raises(TypeError):
        gs.issue([(w, "move")], player=0)


@pytest.mark.parametrize("duration", [-1, 0, 1])
def test_short_waits_end_next_cycle(duration):
    """NONE(-1), NONE(0) and NONE(1) all finish in the next cycle."""
    gs, (w, _) = build([("Worker", 0, 1, 1), ("Worker", 1, 5, 5)])
    gs.issue([(w, UnitAction.none(duration))], 0)
    gs.cycle()
    assert gs.is_idle(w)


# ---------------------------------------------------------------- conflicts
def test_cross_player_same_cell_cancels_both():
    """P0 Light and P1 Worker moving into one cell in one cycle both wait min(8, 10)."""
    gs, (light, worker) = build([("Light", 0, 1, 2), ("Worker", 1, 3, 2)])
    gs.issue([(light, UnitAction.move(RIGHT))], 0)
    gs.issue([(worker, UnitAction.move(LEFT))], 1)
    assert gs.action_of(light) == UnitAction.none(8) == gs.action_of(worker)
    assert gs.free(2, 2)
    run(gs, 8)
    assert (light.x, worker.x) == (1, 3) and gs.is_idle(light) and gs.is_idle(worker)


def test_same_player_same_cell_cancels_both():
    """Two units of one player moving into one cell in one list both wait(10)."""
    gs, (a, b, _) = build(
        [("Worker", 0, 1, 2), ("Worker", 0, 3, 2), ("Worker", 1, 5, 5)]
    )
    gs.issue([(a, UnitAction.move(RIGHT)), (b, UnitAction.move(LEFT))], 0)
    assert gs.action_of(a) == UnitAction.none(10) == gs.action_of(b)


def test_cannot_follow_into_a_vacated_cell():
    """Moving into the cell another unit is leaving this cycle is illegal: wait(10)."""
    gs, (a, b, _) = build(
        [("Worker", 0, 1, 1), ("Worker", 0, 2, 1), ("Worker", 1, 5, 5)]
    )
    gs.issue([(b, UnitAction.move(RIGHT)), (a, UnitAction.move(RIGHT))], 0)
    assert gs.action_of(b) == UnitAction.move(RIGHT)
    assert gs.action_of(a) == UnitAction.none(10)


def test_conflict_with_older_reservation_gives_wait_minus_one():
    """Bank 1: a base produces at t=0; another base producing at t=1 gets NONE(-1)."""
    gs, (b1, b2, _) = build(
        [("Base", 0, 1, 1), ("Base", 0, 4, 4), ("Worker", 1, 0, 5)], banks=(1, 0)
    )
    gs.issue([(b1, UnitAction.produce(RIGHT, gs.utt["Worker"]))], 0)
    gs.cycle()
    assert gs.can_execute(
        b2, UnitAction.produce(LEFT, gs.utt["Worker"])
    )  # legality ignores reservations
    gs.issue([(b2, UnitAction.produce(LEFT, gs.utt["Worker"]))], 0)
    assert gs.action_of(b2) == UnitAction.none(-1)
    gs.cycle()
    assert gs.is_idle(b2) and gs.action_of(b1) == UnitAction.produce(
        RIGHT, gs.utt["Worker"]
    )


def test_move_into_older_reserved_cell_gives_wait_minus_one():
    """A move into a cell an older move already targets becomes NONE(-1)."""
    gs, (a, b, _) = build(
        [("Worker", 0, 1, 1), ("Worker", 0, 3, 1), ("Worker", 1, 5, 5)]
    )
    gs.issue([(a, UnitAction.move(RIGHT))], 0)
    gs.cycle()
    assert not gs.is_action_allowed(b, UnitAction.move(LEFT))
    gs.issue([(b, UnitAction.move(LEFT))], 0)
    assert gs.action_of(b) == UnitAction.none(-1)


def test_two_produces_over_the_bank_cancel_both():
    """Bank 1: two bases producing in one list both become wait(50)."""
    gs, (b1, b2, _) = build(
        [("Base", 0, 1, 1), ("Base", 0, 4, 4), ("Worker", 1, 0, 5)], banks=(1, 0)
    )
    w = gs.utt["Worker"]
    gs.issue([(b1, UnitAction.produce(RIGHT, w)), (b2, UnitAction.produce(LEFT, w))], 0)
    assert gs.action_of(b1) == UnitAction.none(50) == gs.action_of(b2)
    assert gs.resource_usage().resources == [0, 0]


def test_pairwise_cost_check_quirk():
    """Bank 2: three bases each producing a worker pass the pairwise check; only two appear."""
    gs, (b1, b2, b3, _) = build(
        [("Base", 0, 0, 0), ("Base", 0, 3, 0), ("Base", 0, 0, 3), ("Worker", 1, 5, 5)],
        banks=(2, 0),
    )
    w = gs.utt["Worker"]
    gs.issue([(b, UnitAction.produce(RIGHT, w)) for b in (b1, b2, b3)], 0)
    assert all(gs.action_of(b) == UnitAction.produce(RIGHT, w) for b in (b1, b2, b3))
    run(gs, 50)
    assert sum(u.type.name == "Worker" and u.player == 0 for u in gs.units) == 2
    assert gs.banks[0] == 0


def test_cross_player_move_into_produce_cell_cancels_both():
    """P0 produces into a cell that a P1 worker moves into in the same cycle: both wait(10)."""
    gs, (base, worker) = build([("Base", 0, 1, 1), ("Worker", 1, 3, 1)])
    gs.issue([(base, UnitAction.produce(RIGHT, gs.utt["Worker"]))], 0)
    gs.issue([(worker, UnitAction.move(LEFT))], 1)
    assert gs.action_of(base) == UnitAction.none(10) == gs.action_of(worker)


def test_resource_usage_and_allowed_checks():
    """Pending reservations show in resource_usage, free() and is_action_allowed()."""
    gs, (base, w, _) = build(
        [("Base", 0, 1, 1), ("Worker", 0, 3, 1), ("Worker", 1, 5, 5)], banks=(1, 0)
    )
    gs.issue([(base, UnitAction.produce(RIGHT, gs.utt["Worker"]))], 0)
    ru = gs.resource_usage()
    assert ru.positions == {2 + 1 * 6} and ru.resources == [1, 0]
    assert gs.reserved_cells() == frozenset({8})
    assert not gs.free(2, 1) and gs.physically_free(2, 1)
    assert not gs.is_action_allowed(w, UnitAction.move(LEFT))
    assert not gs.is_action_allowed(w, UnitAction.produce(DOWN, gs.utt["Barracks"]))
    assert gs.is_action_allowed(w, UnitAction.move(DOWN))


def test_action_usage_is_what_issuing_reserves():
    """action_usage names the cell and cost an order reserves once issued (every direction)."""
    from innatecoder.envs.microrts.engine import action_usage

    for d in (UP, RIGHT, DOWN, LEFT):
        gs, (worker, base) = build(
            [("Worker", 0, 2, 2), ("Base", 0, 4, 4)], banks=(20, 0)
        )
        for unit, order in (
            (worker, UnitAction.move(d)),
            (base, UnitAction.produce(d, gs.utt["Worker"])),
        ):
            claim = action_usage(gs, unit, order)
            before = gs.resource_usage()
            gs.issue([(unit, order)], 0)
            after = gs.resource_usage()
            assert after.positions - before.positions == claim.positions
            assert [
                a - b for a, b in zip(after.resources, before.resources, strict=True)
            ] == (claim.resources)
    assert action_usage(gs, worker, UnitAction.none(5)).positions == set()


# ---------------------------------------------------------------- game end and limits
def test_winner_and_gameover():
    """Over when at most one player owns units; buildings count, resources do not."""
    gs, (b, r, k) = build(
        [("Worker", 0, 1, 1), ("Resource", -1, 0, 0, 5), ("Barracks", 1, 4, 4)]
    )
    assert not gs.gameover() and gs.winner() == -1
    gs.remove_unit(k)
    assert gs.gameover() and gs.winner() == 0 and gs.done
    gs.remove_unit(b)
    assert gs.gameover() and gs.winner() == -1


@pytest.mark.parametrize("name", MAP_NAMES)
def test_cycle_limit_default_by_height(name):
    """The per-map default draw limit is keyed on map height."""
    gm = load_map(name)
    expected = {8: 3000, 16: 4000, 24: 5000, 32: 6000, 64: 8000}[gm.height]
    assert GameState.from_map(gm).max_cycles == expected


def test_cycle_limit_table_and_override():
    """64 → 8000, other heights 12000; an explicit limit ends the game as a draw."""
    assert default_max_cycles(64) == 8000 and default_max_cycles(10) == 12000
    gs = GameState.from_map(load_map("basesWorkers8x8"), max_cycles=25)
    while not gs.done:
        gs.cycle()
    assert gs.time == 25 and gs.winner() == -1 and not gs.gameover()
    with pytest.raises(ValueError, match="-3"):
        GameState.from_map(load_map("basesWorkers8x8"), max_cycles=-3)


# ---------------------------------------------------------------- state utilities
def test_clone_is_independent():
    """A clone evolves on its own; the original is untouched."""
    gs = GameState.from_map(load_map("basesWorkers8x8"))
    base = next(u for u in gs.units if u.type.name == "Base" and u.player == 0)
    twin = gs.clone()
    tbase = next(u for u in twin.units if u.type.name == "Base" and u.player == 0)
    twin.issue([(tbase, UnitAction.produce(UP, twin.utt["Worker"]))], 0)
    for _ in range(50):
        twin.cycle()
    assert len(twin.units) == len(gs.units) + 1 and gs.time == 0 and gs.is_idle(base)
    assert twin.banks == [4, 5] and gs.banks == [5, 5]


def test_add_unit_errors():
    """Overlapping, off-map and duplicate-id units are refused."""
    gs, (w,) = build([("Worker", 0, 1, 1)])
    utt = gs.utt
    with pytest.raises(ValueError, match="two units"):
        gs.add_unit(Unit(utt["Worker"], 9, 1, 1, 1))
    with pytest.raises(ValueError, match="outside"):
        gs.add_unit(Unit(utt["Worker"], 9, 1, 6, 1))
    with pytest.raises(ValueError, match="repeated unit id 0"):
        gs.add_unit(Unit(utt["Worker"], 0, 1, 2, 2))


def test_random_damage_table_is_seeded():
    """Table 3's random damage is reproducible from the state's seed."""

    def fight(seed):
        gs, (h, b) = build([("Heavy", 0, 1, 1), ("Base", 1, 2, 1)], version=3)
        gs.rng.seed(seed)
        hits = []
        for _ in range(4):
            gs.issue([(h, UnitAction.attack(2, 1))], 0)
            for _ in range(5):
                gs.cycle()
            hits.append(b.hp)
        return hits

    assert fight(3) == fight(3)


def test_next_change_time():
    """Now while anyone is idle, else the earliest completion."""
    gs, (a, b) = build([("Worker", 0, 1, 1), ("Worker", 1, 4, 4)])
    assert gs.next_change_time() == 0
    gs.issue([(a, UnitAction.move(RIGHT))], 0)
    gs.issue([(b, UnitAction.none(4))], 1)
    assert gs.next_change_time() == 4
