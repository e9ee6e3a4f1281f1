"""Scripted bots and their abstraction layer: A* ties, build sites, training, random bots."""

from __future__ import annotations

import pytest

from innatecoder.envs.microrts.bots import (
    BOTS,
    PassiveAI,
    RandomAI,
    RandomBiasedAI,
    WorkerRush,
    make_bot,
    play_game,
)
from innatecoder.envs.microrts.bots.abstraction import (
    Attack,
    Idle,
    Train,
    find_path_in_range,
)
from innatecoder.envs.microrts.engine import (
    TYPE_ATTACK_LOCATION,
    TYPE_MOVE,
    TYPE_NONE,
    TYPE_PRODUCE,
    GameState,
    ResourceUsage,
    Unit,
    UnitAction,
    make_unit_type_table,
)
from innatecoder.envs.microrts.maps import load_map

UTT = make_unit_type_table(2)


def empty_state(w: int, h: int, walls=(), banks=(5, 5)) -> GameState:
    """An empty w x h map with the given wall cells."""
    terrain = [0] * (w * h)
    for x, y in walls:
        terrain[x + y * w] = 1
    return GameState(UTT, w, h, terrain, banks)


# (w, h, start, target, range, wall, ru-blocked cell) -> first direction (None = no move),
# each measured with Java's AStarPathFinding.findPathToPositionInRange.
ASTAR_CASES = [
    (5, 5, (0, 0), (4, 4), 0, None, None, 2),
    (5, 5, (0, 0), (4, 4), 1, None, None, 2),
    (5, 5, (4, 4), (0, 0), 0, None, None, 3),
    (5, 5, (2, 2), (2, 0), 0, (2, 1), None, 3),
    (5, 5, (2, 2), (0, 2), 0, None, (1, 2), 2),
    (6, 4, (0, 3), (5, 0), 3, None, None, 1),
    (5, 5, (2, 4), (2, 0), 1, (2, 3), (1, 4), 1),
]


@pytest.mark.parametrize("case", ASTAR_CASES)
def test_astar_first_step_matches_java(case):
    """A* picks the same first step as Java (LIFO ties, up/right/down/left, blocked claims)."""
    w, h, (sx, sy), (tx, ty), rng, wall, claimed, expected = case
    state = empty_state(w, h, walls=[wall] if wall else [])
    worker = Unit(UTT["Worker"], 0, 0, sx, sy)
    state.add_unit(worker)
    ru = ResourceUsage([claimed[0] + claimed[1] * w]) if claimed else None
    step = find_path_in_range(state, worker, tx + ty * w, rng, ru)
    assert step is not None and step.type == TYPE_MOVE and step.parameter == expected


def test_astar_in_range_or_unreachable_gives_none():
    """No move when the start is already in range, or when the target cannot be reached."""
    state = empty_state(3, 3, walls=[(1, 0), (1, 1), (1, 2)])
    worker = Unit(UTT["Worker"], 0, 0, 0, 0)
    state.add_unit(worker)
    assert (
        find_path_in_range(state, worker, 1 + 0 * 3, 1, None) is None
    )  # adjacent already
    assert find_path_in_range(state, worker, 2 + 2 * 3, 0, None) is None  # walled off


def test_build_site_ring_order():
    """Build sites are searched ring by ring: top row, right column, bottom row, left column."""
    state = empty_state(6, 6)
    bot = WorkerRush()
    w = 6
    assert (
        bot.find_building_position([], 2, 2, state) == 1 + 1 * w
    )  # top-left of ring 1
    taken = [x + 1 * w for x in (1, 2, 3)]
    assert (
        bot.find_building_position(taken, 2, 2, state) == 3 + 2 * w
    )  # right column next
    state.add_unit(Unit(UTT["Worker"], 1, 0, 3, 2))
    assert bot.find_building_position(taken, 2, 2, state) == 3 + 3 * w
    assert (
        bot.find_building_position([], 0, 0, state) == 1 + 0 * w
    )  # off-map cells skipped


def test_train_prefers_cell_nearest_resource_for_workers_and_enemy_for_fighters():
    """Train scores free neighbours by distance to a resource (workers) or an enemy (others)."""
    state = empty_state(5, 5)
    base = Unit(UTT["Base"], 0, 0, 2, 2)
    state.add_unit(base)
    state.add_unit(Unit(UTT["Resource"], 1, -1, 0, 2, resources=5))
    state.add_unit(Unit(UTT["Worker"], 2, 1, 2, 4))
    a = Train(base, UTT["Worker"]).execute(state, ResourceUsage())
    assert a.type == TYPE_PRODUCE and a.parameter == 3  # left, toward the resource
    barracks = Unit(UTT["Barracks"], 3, 0, 4, 0)
    state.add_unit(barracks)
    t = Train(base, UTT["Light"])
    assert t.execute(state, ResourceUsage()).parameter == 2  # down, toward the enemy
    assert t.completed(state)  # one-shot


def test_unit_action_allowed_follows_java_bank_rule():
    """isUnitActionAllowed compares the cost with the bank only when something is reserved."""
    state = empty_state(4, 4, banks=(3, 5))
    worker = Unit(UTT["Worker"], 0, 0, 1, 1)
    state.add_unit(worker)
    build = UnitAction(TYPE_PRODUCE, 2, unit_type=UTT["Barracks"])
    assert state.is_action_allowed(worker, build)  # bank 3 < 5, nothing reserved
    base = Unit(UTT["Base"], 1, 0, 3, 3)
    state.add_unit(base)
    state.issue([(base, UnitAction(TYPE_PRODUCE, 0, unit_type=UTT["Worker"]))], 0)
    assert not state.is_action_allowed(worker, build)  # 1 reserved + 5 > 3
    assert state.is_action_allowed(worker, UnitAction(TYPE_MOVE, 1))


def test_idle_and_attack_abstract_actions():
    """Idle hits the first enemy in range; Attack closes in and completes when the target dies."""
    state = empty_state(5, 1)
    light = Unit(UTT["Light"], 0, 0, 0, 0)
    enemy = Unit(UTT["Worker"], 1, 1, 3, 0)
    state.add_unit(light)
    state.add_unit(enemy)
    assert Idle(light).execute(state, None) is None
    attack = Attack(light, enemy)
    step = attack.execute(state, ResourceUsage())
    assert step.type == TYPE_MOVE and step.parameter == 1
    state.remove_unit(enemy)
    assert attack.completed(state)
    near = Unit(UTT["Worker"], 2, 1, 1, 0)
    state.add_unit(near)
    hit = Idle(light).execute(state, None)
    assert hit.type == TYPE_ATTACK_LOCATION and (hit.x, hit.y) == (1, 0)


def test_passive_parks_every_idle_unit_for_ten_cycles():
    """PassiveAI orders NONE(10) for each idle unit it owns and nothing else."""
    state = GameState.from_map(load_map("basesWorkers8x8"), UTT)
    orders = PassiveAI().get_action(0, state)
    assert [u.player for u, _ in orders] == [0, 0]
    assert all(a.type == TYPE_NONE and a.parameter == 10 for _, a in orders)


@pytest.mark.parametrize("cls", [RandomAI, RandomBiasedAI])
def test_random_bots_are_seeded_and_legal(cls):
    """Random bots replay exactly under one seed and never order an illegal action."""

    def game(seed):
        state = GameState.from_map(load_map("basesWorkers8x8"), UTT, max_cycles=300)
        bot0, bot1 = cls(seed=seed), cls(seed=seed + 1)
        bot0.reset()
        bot1.reset()
        trace = []
        while not state.done:
            for player, bot in ((0, bot0), (1, bot1)):
                orders = bot.get_action(player, state)
                for u, a in orders:
                    assert u.player == player and state.is_idle(u)
                    assert state.can_execute(u, a)
                trace.append([(u.id, repr(a)) for u, a in orders])
                state.issue(orders, player)
            state.cycle()
        return trace, state.time

    assert game(3) == game(3)
    assert game(3) != game(4)


def test_make_bot_names_and_errors():
    """make_bot knows every Java name (case-insensitive, "AI" optional) and rejects others."""
    for name, cls in BOTS.items():
        assert type(make_bot(name)) is cls
        assert type(make_bot(name.lower())) is cls
    assert type(make_bot("passive")) is PassiveAI
    with pytest.raises(ValueError, match="NoSuchBot"):
        make_bot("NoSuchBot")
    with pytest.raises(TypeError):
        make_bot(3)  # type: ignore[arg-type]


def test_every_bot_is_built_the_same_way_and_make_bot_passes_the_seed():
    """Each bot class takes seed=; make_bot's seed gives the random bots their games."""
    for cls in BOTS.values():
        assert type(cls(seed=5)) is cls
    state = GameState.from_map(load_map("basesWorkers8x8"), UTT, max_cycles=300)

    def final(bot):
        s = state.clone()
        r = play_game(s, bot, PassiveAI(), skip=True)
        return r.cycles, [(u.id, u.x, u.y, u.hp) for u in s.units]

    for name, cls in (("RandomAI", RandomAI), ("RandomBiasedAI", RandomBiasedAI)):
        assert final(make_bot(name, seed=3)) == final(cls(seed=3))


def test_play_game_rejects_bad_arguments():
    """play_game names a wrong state or bot argument."""
    state = GameState.from_map(load_map("basesWorkers8x8"), UTT)
    with pytest.raises(TypeError, match="GameState"):
        play_game("map", WorkerRush(), WorkerRush())  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="Bot"):
        play_game(state, WorkerRush(), "LightRush")  # type: ignore[arg-type]


def test_cycle_claims_caches_never_change_a_path():
    """A* with the per-cycle caches (blocked map, failed searches, components) is exact."""
    import random

    from innatecoder.envs.microrts.bots.abstraction import CycleClaims

    rng = random.Random(7)
    for _ in range(60):
        w, h = rng.randint(3, 9), rng.randint(3, 9)
        walls = [(x, y) for x in range(w) for y in range(h) if rng.random() < 0.25]
        state = empty_state(w, h, walls=walls)
        cells = [(x, y) for x in range(w) for y in range(h) if (x, y) not in walls]
        rng.shuffle(cells)
        units = []
        for i, (x, y) in enumerate(cells[: max(1, len(cells) // 4)]):
            u = Unit(UTT["Worker"], i, i % 2, x, y)
            state.add_unit(u)
            units.append(u)
        claims = CycleClaims(state)
        plain = ResourceUsage()
        for _ in range(25):
            u = rng.choice(units)
            target = rng.randrange(w * h)
            r = rng.choice((0, 1, 1, 3))
            fast = find_path_in_range(state, u, target, r, claims)
            slow = find_path_in_range(
                state, u, target, r, ResourceUsage(plain.positions)
            )
            assert fast == slow
            if rng.random() < 0.3:
                extra = ResourceUsage([rng.randrange(w * h)])
                claims.merge(extra)
                plain.merge(extra)


def test_path_memo_agrees_with_the_engine_search():
    """Bots' memoised A* gives the engine's independent A* answer on changing maps.

    One memo serves maps of one size whose walls and units change between queries that
    share start, target and range, so a memo keyed on too little returns stale paths.
    """
    import random

    from innatecoder.envs.microrts.bots.abstraction import CycleClaims
    from innatecoder.envs.microrts.engine.pathfinding import astar_first_step

    rng = random.Random(11)
    memo: dict = {}
    w = h = 6
    for _ in range(80):
        walls = [
            (x, y)
            for x in range(w)
            for y in range(h)
            if (x, y) not in ((0, 0), (5, 5)) and rng.random() < 0.25
        ]
        state = empty_state(w, h, walls=walls)
        worker = Unit(UTT["Worker"], 0, 0, 0, 0)
        state.add_unit(worker)
        free = [(x, y) for x in range(w) for y in range(h) if (x, y) not in walls]
        for i, (x, y) in enumerate(rng.sample(free[1:-1], 3), start=1):
            state.add_unit(Unit(UTT["Worker"], i, 1, x, y))
        for target, r in ((5 + 5 * w, 0), (5 + 5 * w, 1), (3 + 2 * w, 1)) * 2:
            expected = astar_first_step(state, worker, target, r)
            got = find_path_in_range(state, worker, target, r, CycleClaims(state, memo))
            assert got == expected
    assert memo


@pytest.mark.parametrize(
    ("map_name", "p0", "p1", "max_asked"),
    [
        ("NoWhereToRun9x8", "WorkerRush", "LightRush", 150),  # 576 calls without it
        ("basesWorkers8x8", "HeavyRush", "HeavyRush", 200),
        ("NoWhereToRun9x8", "PassiveAI", "PassiveAI", 5),
        ("NoWhereToRun9x8", "RangedRush", "RangedRush", 200),
    ],
)
def test_skipping_repeating_periods_lands_on_the_same_final_state(
    map_name, p0, p1, max_asked
):
    """A stalemate is skipped a period at a time: same end state, pending actions included."""
    results = []
    for skip in (True, False):
        state = GameState.from_map(load_map(map_name), UTT)
        results.append(play_game(state, make_bot(p0), make_bot(p1), skip=skip))
    fast, full = results
    assert fast.cycles == full.cycles == fast.state.max_cycles
    assert fast.state.repeat_key() == full.state.repeat_key()
    assert fast.decisions <= max_asked < full.decisions


def test_random_bots_turn_period_skipping_off():
    """A bot with no repeat key (RandomAI) turns the period jump off; same end as without."""
    state = GameState.from_map(load_map("NoWhereToRun9x8"), UTT, max_cycles=400)
    bot = RandomAI(seed=3)
    assert bot.repeat_key(state) is None
    fast = play_game(state, RandomAI(seed=3), PassiveAI(), skip=True)
    full = play_game(
        GameState.from_map(load_map("NoWhereToRun9x8"), UTT, max_cycles=400),
        RandomAI(seed=3),
        PassiveAI(),
    )
    assert fast.state.repeat_key() == full.state.repeat_key()
    assert fast.cycles == full.cycles == 400
