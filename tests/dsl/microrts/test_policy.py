"""Programs as players: full games on every shipped map, the env policy, snapshots."""

from __future__ import annotations

import random

import numpy as np
import pytest

from innatecoder.dsl.microrts import (
    ProgramBot,
    ProgramPolicy,
    encode_orders,
    from_stored,
    parse,
    sample_program,
    state_from_snapshot,
)
from innatecoder.envs import microrts
from innatecoder.envs.microrts.bots import make_bot
from innatecoder.envs.microrts.bots.match import play_game
from innatecoder.envs.microrts.engine import GameState
from innatecoder.envs.microrts.gridnet import decode_action
from innatecoder.envs.microrts.maps import load_map, map_names
from innatecoder.envs.microrts.snapshot import snapshot

#: The IBR strategy published with the reference (microlanguage-reference §5.5).
PUBLISHED_STORED = (
    "S;S_S;S;For_S;S;S_S;S;S_S;S;For_S;S;C;Idle;S;S_S;S;C;MoveToUnit;Ally;Closest;"
    "S;S_S;S;C;Build;Barracks;Right;3;S;For_S;S;C;Harvest;3;S;S_S;S;C;Train;Worker;"
    "Up;7;S;S_S;S;C;Train;Ranged;EnemyDir;10;S;C;MoveToUnit;Enemy;Farthest;S;For_S;"
    "S;If_B_then_S_else_S;B;HasNumberOfUnits;Heavy;25;S;C;MoveToUnit;Enemy;Weakest;"
    "S;For_S;S;C;MoveAway"
)
#: Uses every command, player- and unit-level booleans, nested loops and if-else.
ECONOMY = parse(
    "for(Unit u){u.harvest(2) u.train(Worker,EnemyDir,6) u.build(Barracks,EnemyDir,1) "
    "u.train(Light,EnemyDir,10) u.train(Ranged,Up,3)} "
    "for(Unit u){if(u.HasUnitInOpponentRange()) then {u.idle()} "
    "else {if(HaveQtdUnitsAttacking(3)) then {u.attack(Weakest)} "
    "else {u.moveToUnit(Ally,Closest)}}} "
    "for(Unit u){for(Unit u){u.attack(Closest)}} "
    "if(OpponentHasNumberOfUnits(Heavy,2)) then {for(Unit u){u.moveAway()}}"
)
RUSH = parse(
    "for(Unit u){u.harvest(1) u.train(Worker,Up,4) u.idle() "
    "u.moveToUnit(Enemy,Closest)} for(Unit u){u.attack(Farthest)}"
)


@pytest.mark.parametrize("map_name", map_names())
def test_full_game_on_every_shipped_map(map_name):
    """A program plays LightRush to the end on each map (small maps: WorkerRush too)."""
    games = [(RUSH, make_bot("LightRush"))]
    if load_map(map_name).height <= 16:
        games.append((ECONOMY, make_bot("WorkerRush")))
    for program, opponent in games:
        state = GameState.from_map(load_map(map_name))
        result = play_game(state, ProgramBot(program), opponent, skip=True)
        assert result.winner in (-1, 0, 1)
        assert state.gameover() or state.time == state.max_cycles


def test_skipping_gives_the_same_game():
    """The bot's repeat key and next-cycle flag let the skipping loop stay exact."""
    ends = []
    for skip in (False, True):
        state = GameState.from_map(load_map("basesWorkers8x8"))
        r = play_game(state, ProgramBot(ECONOMY), ProgramBot(RUSH), skip=skip)
        ends.append((r.winner, r.cycles, snapshot(r.state).units))
    assert ends[0] == ends[1]


@pytest.mark.parametrize("map_name", ["basesWorkers8x8", "NoWhereToRun9x8"])
def test_env_game_matches_the_engine_loop(map_name):
    """Through parallel_env (none_duration=10) the game ends as in the engine loop."""
    engine = play_game(
        GameState.from_map(load_map(map_name)), ProgramBot(ECONOMY), ProgramBot(RUSH)
    )
    env = microrts.parallel_env(
        map_name=map_name, none_duration=10, decision_points=True
    )
    _, infos = env.reset(seed=0)
    players = [ProgramPolicy(ECONOMY, 0), ProgramPolicy(RUSH, 1)]
    while env.agents:
        actions = {
            f"player_{p.player}": p.act(infos[f"player_{p.player}"]["state"])
            for p in players
        }
        _, _, _, _, infos = env.step(actions)
    final = infos["player_0"]["state"]
    assert all(p.error is None for p in players)
    assert final.time == engine.cycles
    assert infos["player_0"]["winner"] == engine.winner


def _busy_view(snap):
    """Units with who is busy until when (what the interpreter reads of actions)."""
    return [
        (u[:8], None if u.action is None else (u.action.issued, u.action.end))
        for u in snap.units
    ]


def test_snapshot_round_trip_keeps_pending_actions():
    """Rebuilt states hold the same units, busy spans, reservations and bank claims."""
    state = GameState.from_map(load_map("basesWorkers16x16A"))
    bots = (ProgramBot(ECONOMY), ProgramBot(RUSH))
    checked = 0
    while not state.gameover() and state.time < 400:
        for p, bot in enumerate(bots):
            state.issue(bot.get_action(p, state), p)
        if state.time % 37 == 0:
            snap = snapshot(state)
            rebuilt = state_from_snapshot(snap)
            assert _busy_view(snapshot(rebuilt)) == _busy_view(snap)
            assert snapshot(rebuilt)._replace(units=()) == snap._replace(units=())
            assert rebuilt.reserved_cells() == state.reserved_cells()
            assert (
                rebuilt.resource_usage().resources == state.resource_usage().resources
            )
            checked += 1
        state.cycle()
    assert checked >= 10


def test_encoded_orders_decode_to_the_same_orders():
    """encode_orders is the inverse of the env's gridnet decoding for program orders."""
    state = GameState.from_map(load_map("basesWorkers8x8"))
    bot = ProgramBot(ECONOMY)
    for _ in range(200):
        orders = bot.get_action(0, state)
        decoded = decode_action(
            state, 0, encode_orders(orders, state.width, state.height), 10
        )
        assert sorted((u.id, repr(a)) for u, a in decoded) == sorted(
            (u.id, repr(a)) for u, a in orders
        )
        state.issue(orders, 0)
        state.cycle()


def test_program_error_loses_only_that_game(monkeypatch):
    """A program that raises is disqualified: all its units wait; reset clears it."""
    env = microrts.parallel_env(map_name="basesWorkers8x8")
    _, infos = env.reset(seed=0)
    policy = ProgramPolicy(RUSH, 0)

    def broken(player, state):
        raise RuntimeError("boom")

    monkeypatch.setattr(policy.bot, "get_action", broken)
    action = policy.act(infos["player_0"]["state"])
    assert isinstance(policy.error, RuntimeError)
    assert action.shape == (64, 7) and not action.any()
    policy.reset()
    assert policy.error is None


def test_policy_argument_errors():
    """Bad players and observations other than the snapshot are refused clearly."""
    with pytest.raises(ValueError, match="player must be 0 or 1"):
        ProgramPolicy(RUSH, 2)
    with pytest.raises(TypeError, match="GameSnapshot"):
        ProgramPolicy(RUSH, 0).act(np.zeros(3))


def test_sampled_programs_play_whole_games():
    """Random programs (top-level commands included) play to the end without error."""
    rng = random.Random(11)
    for _ in range(20):
        program = sample_program(rng, 9)
        state = GameState.from_map(load_map("basesWorkers8x8"))
        result = play_game(
            state, ProgramBot(program, seed=1), ProgramBot(RUSH), skip=True
        )
        assert state.gameover() or result.cycles == state.max_cycles


def test_published_strategy_plays():
    """The reference's published strategy (§5.5), read from its stored form, plays."""
    program = from_stored(PUBLISHED_STORED)
    state = GameState.from_map(load_map("basesWorkers16x16A"))
    result = play_game(state, ProgramBot(program), make_bot("WorkerRush"), skip=True)
    assert result.winner in (-1, 0, 1) and result.cycles > 0


def test_random_target_policy_is_reproducible():
    """A program drawing Random gives the same game for the same seed."""
    program = parse("for(Unit u){u.harvest(1) u.train(Worker,Up,5) u.attack(Random)}")
    ends = set()
    for _ in range(2):
        state = GameState.from_map(load_map("basesWorkers8x8"))
        r = play_game(state, ProgramBot(program, seed=3), ProgramBot(RUSH), skip=True)
        ends.add((r.winner, r.cycles, snapshot(r.state).units))
    assert len(ends) == 1
