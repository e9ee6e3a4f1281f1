"""The self-play search loop (the reference's ``Algoritmo1``) and its learning curve.

Each step: ``j = driver.start_point()``; ``c = hill_climb(j)`` within the climb's own
budget (and the run's); if ``score(c) > score(j)`` under the current Ω, the driver's
``update(c)``. The run stops when its budget is spent or a callback says so; the climb
that was running still ends with its comparison and update, so a run may pass its budget
by the games of those (a few per member of Ω, or of P for 2L's update).

Curve points (one per program scored): ``evaluations`` = evaluation pairs (§6.4),
``episodes`` = games played, ``steps`` = game cycles, ``best_program`` = the printed form
of the program the run would return now (the driver's output), ``best_return`` = that
program's mean result per opponent in [0, 1] (:meth:`SelfPlay.output_value`),
``last_return`` = the scored program's mean result per opponent of Ω, and ``improved`` =
whether the output changed.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from typing import Any

from innatecoder.agents.callbacks import CallbackLike, RunClock
from innatecoder.agents.types import Budget, LearningCurvePoint, RunInfo
from innatecoder.dsl.ast import Node

from .evaluation import GameCounters
from .hill_climbing import hill_climb
from .selfplay import SelfPlay

__all__ = ["SelfPlayMonitor", "run_selfplay"]

#: Driver steps in a row that play no game end the run (every neighbour cached).
_MAX_IDLE_STEPS = 20
#: Programs scored in a row from the cache alone end a climb (a game budget would
#: never be spent by them).
_MAX_CACHED_SCORES = 2000


class SelfPlayMonitor(RunClock):
    """Spends a budget in games (or pairs, cycles, seconds) and reports curve points.

    Args:
        budget: The run's budget.
        callback: Anything ``as_callback`` accepts.
        info: The run's description.
        counters: The arena's counters.
    """

    def __init__(
        self,
        budget: Budget,
        callback: CallbackLike,
        info: RunInfo,
        counters: GameCounters,
    ) -> None:
        super().__init__(callback, info)
        self.budget = budget
        self.counters = counters
        self.stopped = False
        self._last_output: str | None = None
        #: The final point, once :meth:`finish` ran.
        self.last_final: LearningCurvePoint | None = None

    def spent(self, budget: Budget, since: tuple[int, int, int, float]) -> bool:
        """Whether ``budget`` is spent counting from the counters ``since``."""
        c = self.counters
        pairs, games, cycles, t = since
        return budget.exhausted(
            c.pairs - pairs, c.games - games, c.cycles - cycles, self.seconds - t
        )

    def mark(self) -> tuple[int, int, int, float]:
        """The counters now (for :meth:`spent`)."""
        c = self.counters
        return (c.pairs, c.games, c.cycles, self.seconds)

    def exhausted(self) -> bool:
        """Whether the run must stop."""
        return self.stopped or self.spent(self.budget, (0, 0, 0, 0.0))

    def point(
        self, driver: Any, last_return: float = float("nan")
    ) -> LearningCurvePoint:
        """The run's state as a curve point (``driver``: its output and value)."""
        c = self.counters
        text = driver.output().canonical()
        improved = text != self._last_output
        self._last_output = text
        return LearningCurvePoint(
            evaluations=c.pairs,
            episodes=c.games,
            steps=c.cycles,
            seconds=self.seconds,
            best_return=driver.output_value(),
            best_program=text,
            last_return=last_return,
            improved=improved,
        )

    def report(self, driver: Any, last_return: float) -> None:
        """Send a point after a program was scored."""
        if not self.callback.on_evaluation(self.point(driver, last_return)):
            self.stopped = True

    def finish(self, driver: Any) -> LearningCurvePoint:
        """``on_end`` with the final point; returns it (also kept in ``last_final``)."""
        final = self.last_final = self.point(driver)
        self.callback.on_end(final)
        return final


def run_selfplay(
    driver: SelfPlay,
    neighbour: Callable[[Node, random.Random], Node],
    rng: random.Random,
    monitor: SelfPlayMonitor,
    climb_budget: Budget,
    chain: int = 1000,
    on_accept: Callable[[Node], Any] | None = None,
) -> None:
    """Run the self-play search until ``monitor`` says stop.

    Args:
        driver: IBR, FP or 2L.
        neighbour: One neighbour of a program.
        rng: The run's generator.
        monitor: Budget and curve.
        climb_budget: Each hill climb's own budget (games, pairs, cycles or seconds).
        chain: Mutations per climb round (reference 1000).
        on_accept: Called with each program the driver accepts (pruned).
    """
    cached = [0, -1]  # scores in a row that played no game; games at the last score

    def score(program: Node) -> float:
        value = driver.score(program)
        games = monitor.counters.games
        cached[0] = cached[0] + 1 if games == cached[1] else 0
        cached[1] = games
        monitor.report(driver, value / len(driver.omega))
        return value

    idle = 0
    while not monitor.exhausted():
        since = monitor.mark()
        start = driver.start_point()

        def should_stop(since: tuple[int, int, int, float] = since) -> bool:
            return (
                monitor.exhausted()
                or monitor.spent(climb_budget, since)
                or cached[0] >= _MAX_CACHED_SCORES
            )

        found, _ = hill_climb(
            start,
            score,
            neighbour,
            rng,
            stop_value=driver.stop_value,
            should_stop=should_stop,
            chain=chain,
        )
        if score(found) > score(start) and driver.update(found):
            monitor.report(driver, float("nan"))
            if on_accept is not None and driver.accepted is not None:
                on_accept(driver.accepted)
        idle = idle + 1 if monitor.counters.games == since[1] else 0
        if idle >= _MAX_IDLE_STEPS:
            break
