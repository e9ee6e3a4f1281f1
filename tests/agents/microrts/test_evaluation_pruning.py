"""MicroRTS evaluation by games (§6.4) and pruning from recorded usage (§6.5)."""

from __future__ import annotations

import pytest

from innatecoder.agents.microrts import Arena, prune
from innatecoder.agents.types import Budget
from innatecoder.dsl.microrts import interpreter, parse
from innatecoder.dsl.microrts.interpreter import ProgramBot, Usage
from innatecoder.dsl.microrts.language import MICRORTS_GRAMMAR
from innatecoder.envs.microrts.bots import make_bot

EMPTY = MICRORTS_GRAMMAR.node("Empty")
ATTACK = parse("for(Unit u){u.attack(Closest)}")
MAP = "basesWorkers8x8"


def passive():
    """A PassiveAI factory."""
    return make_bot("PassiveAI")


def worker_rush():
    """A WorkerRush factory."""
    return make_bot("WorkerRush")


def test_both_sides_are_scored_and_summed():
    """Win/loss per side against constructed opponents; score = sum of pair means."""
    arena = Arena(MAP)
    assert arena.pair(ATTACK, passive) == (1.0, 1.0)
    assert arena.pair(ATTACK, worker_rush) == (0.0, 0.0)
    assert arena.pair(EMPTY, EMPTY) == (0.5, 0.5)  # the cycle limit is a draw
    assert arena.counters.games == 6
    assert arena.score(ATTACK, [passive, worker_rush, EMPTY]) == 2.0
    assert arena.counters.pairs == 3
    assert arena.counters.games == 12
    arena.score(ATTACK, [passive, worker_rush, EMPTY])
    # the two bot pairs are played again; the program pair comes from the cache
    assert arena.counters.games == 16


def test_side_matters_and_self_play_sums_to_one():
    """A program against itself wins exactly one of its two games, or draws both."""
    arena = Arena(MAP)
    g0, g1 = arena.pair(ATTACK, ATTACK)
    assert g0 + g1 == 1.0
    rush = parse(
        "for(Unit u){u.harvest(1) u.train(Worker,EnemyDir,9) u.attack(Closest)}"
    )
    g0, g1 = arena.pair(rush, worker_rush)
    assert (g0, g1) == (0.0, 1.0)  # this rush wins only as player 1


def test_cache_skips_only_deterministic_program_games():
    """Program-vs-program outcomes are reused; Random programs are always played."""
    arena = Arena(MAP)
    arena.pair(ATTACK, EMPTY)
    arena.pair(ATTACK, EMPTY)
    assert arena.counters.games == 2
    random_target = parse("for(Unit u){u.attack(Random)}")
    arena.pair(random_target, EMPTY)
    arena.pair(random_target, EMPTY)
    assert arena.counters.games == 6
    uncached = Arena(MAP, cache=False)
    uncached.pair(ATTACK, EMPTY)
    uncached.pair(ATTACK, EMPTY)
    assert uncached.counters.games == 4


def test_a_program_error_is_a_loss_for_that_program_only(monkeypatch):
    """The program that raises loses; the other side wins; nothing escapes."""

    def boom(p, u):
        raise RuntimeError("broken command")

    monkeypatch.setitem(interpreter._COMMANDS, "MoveAway", boom)
    broken = parse("for(Unit u){u.moveAway()}")
    arena = Arena(MAP)
    assert arena.pair(broken, passive) == (0.0, 0.0)
    assert arena.pair(EMPTY, broken) == (1.0, 1.0)
    out = arena.game(broken, EMPTY, 0)
    assert out.error == "candidate" and out.result == 0.0
    assert arena.game(EMPTY, broken, 1).error == "opponent"


def test_a_program_that_cannot_be_built_loses(monkeypatch):
    """A program whose compilation fails (e.g. nested too deep) loses; no crash."""
    real = interpreter._compile

    def compile_or_fail(node, path=(), usage=None):
        if node.canonical() == "for(Unit u){u.idle()}":
            raise RecursionError("too deep")
        return real(node, path, usage)

    monkeypatch.setattr(interpreter, "_compile", compile_or_fail)
    deep = parse("for(Unit u){u.idle()}")
    arena = Arena(MAP)
    assert arena.pair(deep, EMPTY) == (0.0, 0.0)
    assert arena.pair(EMPTY, deep) == (1.0, 1.0)
    assert arena.counters.games == 4


def test_a_scripted_bot_bug_is_not_hidden():
    """An exception from a scripted opponent (not a program) propagates."""

    class Broken(type(make_bot("PassiveAI"))):
        def get_action(self, player, state):
            raise RuntimeError("bot bug")

    with pytest.raises(RuntimeError, match="bot bug"):
        Arena(MAP).pair(ATTACK, Broken)


def test_bad_arguments_are_clear_errors():
    """Unknown map, bad side, bad seed: errors that name the value."""
    with pytest.raises(ValueError, match="unknown map 'Nowhere'"):
        Arena("Nowhere")
    with pytest.raises(ValueError, match="side must be 0 or 1"):
        Arena(MAP).game(ATTACK, EMPTY, 2)
    with pytest.raises(TypeError, match="seed must be an int"):
        Arena(MAP, seed="x")


def test_max_cycles_follow_the_map_height():
    """DESIGN.md's cycle limits by map height, overridable."""
    assert Arena(MAP).max_cycles == 3000
    assert Arena("basesWorkers24x24").max_cycles == 5000
    assert Arena(MAP, max_cycles=700).max_cycles == 700


def test_games_budget_unit_reads_the_episode_counter():
    """'games' is a budget unit; it counts episodes (a game is an episode)."""
    b = Budget.coerce("500 games")
    assert b == Budget(500, "games")
    assert b.used(3, 7, 11, 0.5) == 7
    assert Budget.coerce("1 game").unit == "games"


def _usage_of(program, opponent_factory=passive):
    usage = Usage()
    arena = Arena(MAP, cache=False)
    arena.pair(program, opponent_factory, usage)
    return usage


def test_unused_commands_and_never_false_ifs_are_pruned():
    """A command that never claimed goes; an always-true if becomes its body."""
    program = parse(
        "for(Unit u){u.build(Base,Up,0) u.attack(Closest)} "
        "for(Unit u){u.moveToUnit(Ally,Closest)} "
        "if(HasNumberOfUnits(Base,0)) then {for(Unit u){u.harvest(1)}}"
    )
    usage = _usage_of(program)
    pruned = prune(program, usage)
    # build with cap 0 never applies; moveToUnit never claims a unit the attack holds
    # (pruned here, unlike the reference); the if is always true, its harvest never
    # claims (every worker is attacking)
    assert pruned.canonical() == "for(Unit u){u.attack(Closest)}"


def test_pruning_rules_on_recorded_usage():
    """Each §6.5 rule on a hand-made usage record."""
    program = parse(
        "for(Unit u){for(Unit u){if(u.CanHarvest()) then {u.harvest(1)} "
        "else {u.attack(Closest)}}}"
    )
    # paths: for () > for (0,) > if-else (0,0) > harvest (0,0,1), attack (0,0,2)
    usage = Usage()
    usage.used |= {(0, 0, 1), (0, 0, 2)}
    usage.true[(0, 0)] = 3
    usage.false[(0, 0)] = 2
    assert prune(program, usage).canonical() == (
        "for(Unit u){if(u.canHarvest()) then {u.harvest(1)} else { u.attack(Closest)}}"
    )
    never_true = Usage()
    never_true.used.add((0, 0, 2))
    never_true.false[(0, 0)] = 4
    assert prune(program, never_true).canonical() == "for(Unit u){u.attack(Closest)}"
    never_false = Usage()
    never_false.used.add((0, 0, 1))
    never_false.true[(0, 0)] = 4
    assert prune(program, never_false).canonical() == "for(Unit u){u.harvest(1)}"
    assert prune(program, Usage()).name == "Empty"


def test_if_with_unused_body_and_sequences_collapse():
    """An if whose body never ran a used command is e; e leaves sequences."""
    program = parse(
        "if(HasNumberOfUnits(Worker,1)) then {for(Unit u){u.idle()}} "
        "for(Unit u){u.harvest(1)} for(Unit u){u.idle()}"
    )
    # paths: if (0,), its for (0, 1), idle (0, 1, 0); for (1, 0) > harvest (1, 0, 0);
    # last for (1, 1) > idle (1, 1, 0)
    usage = Usage()
    usage.true[(0,)] = 5
    usage.false[(0,)] = 1
    usage.used.add((1, 0, 0))
    assert prune(program, usage).canonical() == "for(Unit u){u.harvest(1)}"


def test_usage_hook_records_claims_and_branches():
    """ProgramBot(usage=) marks claiming commands and counts both if outcomes."""
    program = parse(
        "for(Unit u){if(u.is(Worker)) then {u.harvest(1)} else {u.train(Worker,Up,9)}}"
    )
    usage = _usage_of(program)
    assert (0, 1) in usage.used  # harvest
    assert (0, 2) in usage.used  # train at the base
    assert usage.true[(0,)] > 0 and usage.false[(0,)] > 0
    with pytest.raises(TypeError, match="usage must be a Usage"):
        ProgramBot(program, usage={})
    with pytest.raises(TypeError, match="usage must be a Usage"):
        prune(program, None)
