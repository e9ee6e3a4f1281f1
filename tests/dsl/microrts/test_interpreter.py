"""The MicroLanguage interpreter: execution model (§1) and every command/boolean (§2, §3)."""

from __future__ import annotations

import pytest

from innatecoder.dsl.microrts import parse
from innatecoder.dsl.microrts.interpreter import ProgramBot
from innatecoder.envs.microrts.engine import (
    DIRECTION_DOWN,
    DIRECTION_LEFT,
    DIRECTION_RIGHT,
    DIRECTION_UP,
    TYPE_MOVE,
    TYPE_NONE,
    TYPE_PRODUCE,
    UnitAction,
)


def claims(text, state, player=0, seed=0):
    """The claim map after one pass: unit id -> (abstract action class, its fields)."""
    bot = ProgramBot(parse(text), seed)
    bot.plan(player, state)
    out = {}
    for u, aa in bot.actions.items():
        fields = {
            k: getattr(aa, k)
            for k in ("target", "base", "utype", "x", "y", "preference", "kind")
            if hasattr(aa, k)
        }
        if "target" in fields and fields["target"] is not None:
            fields["target"] = fields["target"].id
        if "base" in fields and fields["base"] is not None:
            fields["base"] = fields["base"].id
        if "utype" in fields:
            fields["utype"] = fields["utype"].name
        out[u.id] = (type(aa).__name__, fields)
    return out


def orders(text, state, player=0, seed=0):
    """The orders of one call: unit id -> UnitAction."""
    bot = ProgramBot(parse(text), seed)
    return {u.id: a for u, a in bot.get_action(player, state)}


# Units get ids in reading order (see conftest.build_state).
TWO_WORKERS = [
    "R......",
    ".BWW...",
    ".......",
    "......b",
]


def test_first_claim_wins_and_caps_count_this_pass(make_state):
    """harvest(1) takes the first worker; the second falls through to attack."""
    got = claims("for(Unit u){u.harvest(1) u.attack(Closest)}", make_state(TWO_WORKERS))
    assert got[2][0] == "Harvest" and got[2][1]["target"] == 0
    assert got[3] == ("Attack", {"target": 4})
    assert 1 not in got  # the base can neither harvest nor attack


def test_statement_order_and_nested_loops_set_priority(make_state):
    """for(u){C0 for(u){C1}}: C0 wins on the first unit only, C1 on every later one."""
    state = make_state(TWO_WORKERS)
    got = claims("for(Unit u){u.attack(Closest) for(Unit u){u.harvest(5)}}", state)
    # unit 1 (base) first: attack does not apply; the inner loop gives both workers
    # harvest before the outer loop reaches them
    assert got[2][0] == "Harvest" and got[3][0] == "Harvest"
    got = claims("for(Unit u){u.attack(Closest)} for(Unit u){u.harvest(5)}", state)
    assert got[2][0] == "Attack" and got[3][0] == "Attack"


def test_busy_units_are_claimed_but_not_ordered(make_state):
    """A busy worker takes harvest(1)'s only slot, so the idle one gets NONE(10)."""
    state = make_state(TWO_WORKERS)
    worker = state.units[2]
    assert state.issue([(worker, UnitAction.move(DIRECTION_DOWN))], 0)
    got = claims("for(Unit u){u.harvest(1)}", state)
    assert list(got) == [2]
    out = orders("for(Unit u){u.harvest(1)}", state)
    assert 2 not in out
    assert out[3].type == TYPE_NONE and out[3].parameter == 10
    assert out[1].type == TYPE_NONE  # the idle base too


def test_unclaimed_idle_units_get_none_10(make_state):
    """The empty program parks every idle unit for 10 cycles."""
    out = orders("e", make_state(TWO_WORKERS))
    assert sorted(out) == [1, 2, 3]
    assert all(a.type == TYPE_NONE and a.parameter == 10 for a in out.values())


def test_top_level_commands_and_unit_booleans_are_no_ops(make_state):
    """With no unit bound a command does nothing and a unit boolean is false."""
    state = make_state(TWO_WORKERS)
    assert claims("u.harvest(5) u.attack(Closest)", state) == {}
    got = claims(
        "if(u.isBuilder()) then {for(Unit u){u.attack(Closest)}} "
        "else {for(Unit u){u.harvest(5)}}",
        state,
    )
    assert got[2][0] == "Harvest"


def test_train_caps_totals_and_spends_locally(make_state):
    """train's N caps existing + ordered units; the local bank is spent as it goes."""
    rows = ["R......", ".BW....", ".......", ".B....b"]
    assert sorted(claims("for(Unit u){u.train(Worker,Up,3)}", make_state(rows))) == [
        1,
        3,
    ]
    assert sorted(claims("for(Unit u){u.train(Worker,Up,2)}", make_state(rows))) == [1]
    poor = make_state(rows, banks=(1, 20))
    assert sorted(claims("for(Unit u){u.train(Worker,Up,9)}", poor)) == [1]


@pytest.mark.parametrize(
    "unit,kind,trains",
    [
        ("B", "Worker", True),
        ("B", "Light", False),
        ("K", "Light", True),
        ("K", "Heavy", True),
        ("K", "Ranged", True),
        ("K", "Worker", False),
        ("B", "Base", False),
        ("W", "Worker", False),
    ],
)
def test_train_pairs(make_state, unit, kind, trains):
    """Bases train workers, barracks train the three fighters, nothing else trains."""
    state = make_state([".....", f"..{unit}..", ".....", "....b"])
    got = claims(f"for(Unit u){{u.train({kind},Up,10)}}", state)
    assert (0 in got) is trains


@pytest.mark.parametrize(
    "direction,expected",
    [
        ("Up", DIRECTION_UP),
        ("Left", DIRECTION_LEFT),
        ("Down", DIRECTION_DOWN),
        ("EnemyDir", DIRECTION_RIGHT),
    ],
)
def test_train_direction_preference(make_state, direction, expected):
    """The direction is a preference that always wins among free neighbours."""
    state = make_state([".....", ".B...", ".....", "....b"])
    out = orders(f"for(Unit u){{u.train(Worker,{direction},5)}}", state)
    assert out[0].type == TYPE_PRODUCE and out[0].parameter == expected


def test_train_blocked_preference_falls_back(make_state):
    """An off-map or blocked preference is -1: the scoring picks a free cell, if any."""
    state = make_state(["B....", "#....", ".....", "....b"])
    out = orders("for(Unit u){u.train(Worker,Up,5)}", state)
    assert out[0].type == TYPE_PRODUCE and out[0].parameter == DIRECTION_RIGHT
    boxed = make_state(["B#...", "#....", ".....", "....b"])
    assert orders("for(Unit u){u.train(Worker,Up,5)}", boxed)[0].type == TYPE_NONE


def test_build_direction_fallback_and_cap(make_state):
    """build goes to the named free neighbour, else the ring search; N caps it."""
    state = make_state(["R....", ".BW..", ".....", "....b"])
    got = claims("for(Unit u){u.build(Barracks,Down,1)}", state)
    assert got[2] == ("Build", {"utype": "Barracks", "x": 2, "y": 2})
    got = claims("for(Unit u){u.build(Barracks,Left,2)}", state)  # Left is the base
    assert got[2][0] == "Build" and (got[2][1]["x"], got[2][1]["y"]) == (1, 0)
    assert claims("for(Unit u){u.build(Base,Down,1)}", state) == {}  # has one base
    assert claims("for(Unit u){u.build(Light,Down,5)}", state) == {}


def test_harvest_needs_resource_and_base(make_state):
    """harvest picks the nearest resource and own base; no base, no claim."""
    state = make_state(["R...R", "..W..", ".B...", "....b"])
    got = claims("for(Unit u){u.harvest(1)}", state)
    assert got[2] == ("Harvest", {"target": 0, "base": 3})
    assert (
        claims("for(Unit u){u.harvest(1)}", make_state(["R....", "..W..", "....b"]))
        == {}
    )


ARMY = [
    "L......",
    ".......",
    "...w...",
    "......h",
    "b......",
]


@pytest.mark.parametrize(
    "policy,target",
    [
        ("Closest", 3),
        ("Farthest", 2),
        ("Strongest", 2),
        ("Weakest", 3),
        ("LessHealthy", 1),
        ("MostHealthy", 2),
    ],
)
def test_attack_target_policies(make_state, policy, target):
    """Op picks the target: Farthest really is the farthest, health is current HP."""
    state = make_state(ARMY)
    # ids: 0 own light (0,0); enemies 1 worker (3,2) d5, 2 heavy (6,3) d9, 3 base (0,4) d4
    state.units[3].hp = 5  # by type HP the base (10) would be the most healthy
    assert claims(f"for(Unit u){{u.attack({policy})}}", state)[0] == (
        "Attack",
        {"target": target},
    )


def test_attack_with_no_enemy_claims_and_orders_nothing(make_state):
    """With no enemy the unit is claimed (counts as attacking) but gets NONE(10)."""
    state = make_state(["L....", "....."])
    got = claims(
        "for(Unit u){u.attack(Closest)} if(HaveQtdUnitsAttacking(1)) then "
        "{for(Unit u){u.moveAway()}}",
        state,
    )
    assert got[0] == ("Claimed", {"kind": "Attack"})
    assert orders("for(Unit u){u.attack(Closest)}", state)[0].type == TYPE_NONE


def test_random_policy_is_seeded(make_state):
    """Random draws one of the six rules from the seeded generator."""
    state = make_state(ARMY)
    text = "for(Unit u){u.attack(Random)}"
    runs = {claims(text, state, seed=s)[0][1]["target"] for s in range(30)}
    assert runs <= {1, 2, 3} and len(runs) > 1
    assert claims(text, state, seed=4) == claims(text, state, seed=4)


def test_idle_only_with_an_enemy_in_range(make_state):
    """u.idle() claims only when an enemy is within attack range."""
    near = make_state(["Lw...", ".....", "....b"])
    assert claims("for(Unit u){u.idle()}", near)[0][0] == "Idle"
    far = make_state(["L.w..", ".....", "....b"])
    assert claims("for(Unit u){u.idle() u.attack(Closest)}", far)[0][0] == "Attack"


def test_move_to_unit_enemy_ally_and_adjacent(make_state):
    """moveToUnit walks next to the target; already adjacent leaves u unclaimed."""
    state = make_state(["L...w", ".....", "L...b"])
    got = claims("for(Unit u){u.moveToUnit(Enemy,Closest)}", state)
    assert got[0] == ("Move", {"x": 3, "y": 0})
    got = claims("for(Unit u){u.moveToUnit(Ally,Closest)}", state)
    assert got[0] == ("Move", {"x": 0, "y": 1}) and got[2] == ("Move", {"x": 0, "y": 1})
    adjacent = make_state(["Lw...", ".....", "....b"])
    assert claims("for(Unit u){u.moveToUnit(Enemy,Closest)}", adjacent) == {}


def test_move_away_goes_to_the_farthest_own_base(make_state):
    """moveAway retreats next to the own base farthest away; no base, no claim."""
    state = make_state(["B...W...B", ".........", "........b"])
    got = claims("for(Unit u){u.moveAway()}", state)
    assert got[1][0] == "Move" and (got[1][1]["x"], got[1][1]["y"]) in ((1, 0), (7, 0))
    far_right = make_state(["B.W.....B", ".........", "........b"])
    assert claims("for(Unit u){u.moveAway()}", far_right)[1] == (
        "Move",
        {"x": 7, "y": 0},
    )
    assert claims("for(Unit u){u.moveAway()}", make_state(["..W..", "....b"])) == {}


def test_orders_go_through_the_abstraction_layer(make_state):
    """An attack out of range becomes the first A* step toward the target."""
    out = orders("for(Unit u){u.attack(Closest)}", make_state(["L...w", "....."]))
    assert out[0].type == TYPE_MOVE and out[0].parameter == DIRECTION_RIGHT


BOOLEAN_STATE = [
    "R.......",
    ".BWW....",
    "...l....",
    ".......b",
]


@pytest.mark.parametrize(
    "condition,true_for",
    [
        ("HasNumberOfUnits(Worker,2)", {2, 3}),
        ("HasNumberOfUnits(Worker,3)", set()),
        ("HasLessNumberOfUnits(Worker,3)", {2, 3}),
        ("OpponentHasNumberOfUnits(Light,1)", {2, 3}),
        ("OpponentHasNumberOfUnits(Heavy,1)", set()),
        ("u.HasUnitWithinDistanceFromOpponent(1)", {3}),
        ("u.is(Worker)", {2, 3}),
        ("u.isBuilder()", {2, 3}),
        ("u.canAttack()", {2, 3}),
        ("u.canHarvest()", {2, 3}),
        ("u.HasUnitThatKillsInOneAttack()", set()),
        ("u.OpponentHasUnitThatKillsUnitInOneAttack()", {2, 3}),
        ("u.HasUnitInOpponentRange()", {3}),
        ("u.OpponentHasUnitInPlayerRange()", {3}),
    ],
)
def test_booleans(make_state, condition, true_for):
    """Each boolean on a constructed state (enemy light at (3,2), next to worker 3)."""
    got = claims(
        f"for(Unit u){{if({condition}) then {{u.attack(Closest)}} else {{e}}}}",
        make_state(BOOLEAN_STATE),
    )
    assert set(got) == true_for


def test_claim_reading_booleans_see_this_pass(make_state):
    """HasNumberOfWorkersHarvesting and HasNumberOfUnits read the partial claim map."""
    state = make_state(TWO_WORKERS)
    after = claims(
        "for(Unit u){u.harvest(5)} "
        "if(HasNumberOfWorkersHarvesting(2)) then {for(Unit u){u.train(Worker,Up,9)}}",
        state,
    )
    before = claims(
        "if(HasNumberOfWorkersHarvesting(2)) then {for(Unit u){u.train(Worker,Up,9)}} "
        "for(Unit u){u.harvest(5)}",
        state,
    )
    assert after[1][0] == "Train" and 1 not in before
    counted = claims(
        "for(Unit u){u.train(Worker,Up,9)} "
        "if(HasNumberOfUnits(Worker,3)) then {for(Unit u){u.harvest(1)}}",
        state,
    )
    assert counted[2][0] == "Harvest"  # 2 workers + 1 ordered this pass


def test_hurt_units_and_kill_booleans(make_state):
    """Kill booleans use current HP (enemy side) and max damage (type)."""
    state = make_state(BOOLEAN_STATE)
    state.units[4].hp = 1  # the enemy light is down to 1 HP: a worker kills it
    got = claims(
        "for(Unit u){if(u.HasUnitThatKillsInOneAttack()) then {u.attack(Closest)}}",
        state,
    )
    assert set(got) == {2, 3}


def test_program_bot_rejects_non_programs():
    """ProgramBot needs a statement tree."""
    with pytest.raises(TypeError, match="MicroLanguage statement"):
        ProgramBot("for(Unit u){u.idle()}")  # type: ignore[arg-type]
