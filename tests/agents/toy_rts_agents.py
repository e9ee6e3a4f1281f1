"""MicroRTS agents for harness tests: fixed programs by games played, no search."""

from __future__ import annotations

from innatecoder.agents.callbacks import as_callback
from innatecoder.agents.types import Budget, LearningCurvePoint, RunInfo

RUSH = "for(Unit u){u.harvest(1) u.train(Worker,EnemyDir,4) u.attack(Closest)}"
HARVEST = "for(Unit u){u.harvest(2) u.train(Worker,EnemyDir,3)}"


class ScheduledRTS:
    """Reports ``schedule``'s programs as its output after that many games.

    The score stays the same, so ``improved`` is only set on the first point: the
    harness must still record each change of output program.
    """

    def __init__(self, schedule=((2, "e"), (6, RUSH)), tag: str = "") -> None:
        self.schedule = [(int(g), str(p)) for g, p in schedule]
        self.tag = tag

    def learn(self, env_or_id, budget, seed=0, callback=None):
        budget = Budget.coerce(budget)
        cb = as_callback(callback)
        cb.on_start(RunInfo("scheduled", str(env_or_id), seed, budget))
        point = None
        for i, (games, program) in enumerate(self.schedule):
            if games > budget.amount:
                break
            point = LearningCurvePoint(
                evaluations=i + 1,
                episodes=games,
                steps=games * 100,
                seconds=0.0,
                best_return=0.5,
                best_program=program,
                last_return=0.5,
                improved=i == 0,
            )
            cb.on_evaluation(point)
        cb.on_end(point)
        return program


class SilentRTS:
    """Never calls its callback (a MicroRTS run needs its curve)."""

    def learn(self, env_or_id, budget, seed=0, callback=None):
        return None
