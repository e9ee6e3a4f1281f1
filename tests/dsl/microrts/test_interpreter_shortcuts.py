"""The interpreter's shortcuts change no game: busy-player calls, loops over commands."""

from __future__ import annotations

import pytest

from innatecoder.dsl.microrts import interpreter, parse
from innatecoder.dsl.microrts.interpreter import ProgramBot, Usage
from innatecoder.envs.microrts.bots import play_game
from innatecoder.envs.microrts.engine import DIRECTION_DOWN, UnitAction

BUSY = ["W......", ".......", "......w"]


def _count_harvest(monkeypatch) -> list[int]:
    calls: list[int] = []
    real = interpreter._COMMANDS["Harvest"]

    def counted(p, u, n):
        calls.append(u.id)
        real(p, u, n)

    monkeypatch.setitem(interpreter._COMMANDS, "Harvest", counted)
    return calls


def test_a_call_with_no_idle_unit_runs_no_pass(make_state, monkeypatch):
    """Every unit of the player busy: no orders, and the program is not run."""
    calls = _count_harvest(monkeypatch)
    state = make_state(BUSY)
    worker = state.units[0]
    state.issue([(worker, UnitAction.move(DIRECTION_DOWN))], 0)
    bot = ProgramBot(parse("for(Unit u){u.harvest(1)}"))
    assert bot.get_action(0, state) == []
    assert calls == []
    assert bot.get_action(1, state) != []  # player 1's worker is idle
    assert calls == [1]


@pytest.mark.parametrize(
    ("text", "usage"),
    [
        ("for(Unit u){u.harvest(1) u.attack(Random)}", None),
        ("for(Unit u){u.harvest(1)}", Usage()),
    ],
)
def test_random_programs_and_recorded_usage_always_run(
    text, usage, make_state, monkeypatch
):
    """A ``Random`` draw or a usage record would see the skipped pass, so it runs."""
    calls = _count_harvest(monkeypatch)
    state = make_state(BUSY)
    state.issue([(state.units[0], UnitAction.move(DIRECTION_DOWN))], 0)
    assert ProgramBot(parse(text), usage=usage).get_action(0, state) == []
    assert calls == [0]


PROGRAMS = [
    "for(Unit u){u.train(Worker,EnemyDir,6) u.harvest(2) u.attack(Closest)}",
    "for(Unit u){u.build(Barracks,EnemyDir,1) u.train(Light,EnemyDir,6) "
    "u.train(Worker,EnemyDir,3) u.harvest(2) u.attack(Closest)}",
    "for(Unit u){u.harvest(1) u.moveToUnit(Enemy,Closest) u.train(Worker,Up,4)}",
    "for(Unit u){if(u.canHarvest()) then {u.harvest(3)} else {u.attack(Weakest)}} "
    "for(Unit u){u.train(Worker,Left,5) u.moveAway()}",
]


@pytest.mark.parametrize("map_name", ["basesWorkers8x8", "NoWhereToRun9x8"])
def test_games_end_as_without_the_busy_shortcut(map_name):
    """Winner, length and final state are those of bots that run every call."""
    from innatecoder.agents.microrts.evaluation import Arena

    arena = Arena(map_name)
    for a in PROGRAMS:
        for b in PROGRAMS[1:3]:
            ends = []
            for shortcut in (True, False):
                bots = [ProgramBot(parse(a)), ProgramBot(parse(b))]
                for bot in bots:
                    bot._skip_busy = shortcut
                state = arena.new_state()
                r = play_game(state, *bots, skip=True)
                ends.append((r.winner, r.cycles, state.repeat_key()))
            assert ends[0] == ends[1]
