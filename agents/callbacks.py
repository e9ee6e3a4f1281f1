"""Learning-run callbacks in SB3's shape, fed typed frozen records.

Hooks: ``on_start(info)``, ``on_evaluation(point)`` (return ``False`` to stop the run) and
``on_end(point)``. A ``callback=`` argument may be ``None``, a plain function of a
``LearningCurvePoint``, a list of either, or a ``BaseCallback``; ``as_callback`` normalises
it once. ``RunMonitor`` is the counter every agent here uses to spend a budget and report
progress, and third-party agents can use it too.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable

from innatecoder.agents.types import Budget, LearningCurvePoint, RunInfo

__all__ = [
    "BaseCallback",
    "CallbackLike",
    "CallbackList",
    "CurveRecorder",
    "FunctionCallback",
    "RunClock",
    "RunMonitor",
    "as_callback",
]


#: Returns summed from fractions (1/36 per marker) may land a rounding error below 1.0.
_TARGET_TOLERANCE = 1e-9


class BaseCallback:
    """Base class: override the ``_on_*`` methods; the public hooks call them."""

    def on_start(self, info: RunInfo) -> None:
        """Called once before the first evaluation."""
        self._on_start(info)

    def on_evaluation(self, point: LearningCurvePoint) -> bool:
        """Called after every program evaluation; ``False`` stops the run."""
        return self._on_evaluation(point) is not False

    def on_end(self, point: LearningCurvePoint) -> None:
        """Called once when the run ends, with its final state."""
        self._on_end(point)

    def _on_start(self, info: RunInfo) -> None:
        """Hook for subclasses."""

    def _on_evaluation(self, point: LearningCurvePoint) -> bool | None:
        """Hook for subclasses; ``False`` stops the run."""
        return True

    def _on_end(self, point: LearningCurvePoint) -> None:
        """Hook for subclasses."""


class FunctionCallback(BaseCallback):
    """Call ``fn(point)`` after every evaluation; a ``False`` result stops the run."""

    def __init__(self, fn: Callable[[LearningCurvePoint], bool | None]) -> None:
        if not callable(fn):
            raise TypeError(f"callback function must be callable, got {fn!r}")
        self.fn = fn

    def _on_evaluation(self, point: LearningCurvePoint) -> bool | None:
        return self.fn(point)


class CallbackList(BaseCallback):
    """Several callbacks run in order; any ``False`` stops the run (all still see it)."""

    def __init__(self, callbacks: Iterable[BaseCallback]) -> None:
        self.callbacks = list(callbacks)

    def _on_start(self, info: RunInfo) -> None:
        for cb in self.callbacks:
            cb.on_start(info)

    def _on_evaluation(self, point: LearningCurvePoint) -> bool:
        results = [cb.on_evaluation(point) for cb in self.callbacks]
        return all(results)

    def _on_end(self, point: LearningCurvePoint) -> None:
        for cb in self.callbacks:
            cb.on_end(point)


class CurveRecorder(BaseCallback):
    """Keep the learning curve: the first point, every improvement and the final point.

    Attributes:
        info: The ``RunInfo`` of the run, once started.
        points: Recorded points in order.
        final: The final point, once the run ended.
    """

    def __init__(self) -> None:
        self.info: RunInfo | None = None
        self.points: list[LearningCurvePoint] = []
        self.final: LearningCurvePoint | None = None

    def _on_start(self, info: RunInfo) -> None:
        self.info = info
        self.points = []
        self.final = None

    def _on_evaluation(self, point: LearningCurvePoint) -> bool:
        if point.improved or not self.points:
            self.points.append(point)
        return True

    def _on_end(self, point: LearningCurvePoint) -> None:
        self.final = point


#: What a ``callback=`` argument accepts.
CallbackLike = (
    BaseCallback
    | Callable[[LearningCurvePoint], bool | None]
    | Iterable[BaseCallback | Callable[[LearningCurvePoint], bool | None]]
    | None
)


def as_callback(callback: CallbackLike) -> BaseCallback:
    """Normalise a ``callback=`` argument into one ``BaseCallback``."""
    if callback is None:
        return BaseCallback()
    if isinstance(callback, BaseCallback):
        return callback
    if callable(callback):
        return FunctionCallback(callback)
    if isinstance(callback, Iterable) and not isinstance(callback, str | bytes):
        return CallbackList(as_callback(cb) for cb in callback)
    raise TypeError(
        f"callback must be None, a BaseCallback, a function or a list of them, got {callback!r}"
    )


class RunClock:
    """A run's wall clock and its ``on_start``: what every run monitor begins with.

    Args:
        callback: Anything ``as_callback`` accepts.
        info: The run's description, passed to ``on_start``.
    """

    def __init__(self, callback: CallbackLike, info: RunInfo) -> None:
        self.callback = as_callback(callback)
        self.info = info
        self._t0 = time.perf_counter()

    @property
    def seconds(self) -> float:
        """Wall-clock seconds since ``start``."""
        return time.perf_counter() - self._t0

    def start(self, offset: float = 0.0) -> None:
        """Start the clock and call ``on_start``.

        Args:
            offset: Seconds already on the clock: a run resumed from a checkpoint goes
                on from the time it had spent (its curve and time budget continue).
        """
        if isinstance(offset, bool) or not isinstance(offset, int | float):
            raise TypeError(f"offset must be a number of seconds, got {offset!r}")
        if not 0.0 <= offset < float("inf"):
            raise ValueError(f"offset must be finite and >= 0 seconds, got {offset!r}")
        self._t0 = time.perf_counter() - offset
        self.callback.on_start(self.info)


class RunMonitor(RunClock):
    """Spend a budget, track the best program and report every evaluation.

    An agent calls ``start()`` once, ``report(...)`` after each evaluation (the result says
    whether to go on) and ``end()`` once.

    Args:
        budget: The run's budget.
        callback: Anything ``as_callback`` accepts.
        info: The run's description, passed to ``on_start``.
        target_return: Stop as soon as the best return reaches this value (``None``: never).
    """

    def __init__(
        self,
        budget: Budget,
        callback: CallbackLike,
        info: RunInfo,
        target_return: float | None = 1.0,
    ) -> None:
        super().__init__(callback, info)
        self.budget = budget
        self.target_return = target_return
        self.evaluations = 0
        self.episodes = 0
        self.steps = 0
        self.best_return = float("-inf")
        self.best_program: str | None = None
        self.best_object: object = None
        self.stopped = False

    def exhausted(self) -> bool:
        """Whether the run must stop (budget spent, target reached or a callback said so)."""
        if self.stopped:
            return True
        target = self.target_return
        if target is not None and self.best_return >= target - _TARGET_TOLERANCE:
            return True
        return self.budget.exhausted(
            self.evaluations, self.episodes, self.steps, self.seconds
        )

    def point(
        self, last_return: float = float("nan"), improved: bool = False
    ) -> LearningCurvePoint:
        """The current state as a record."""
        return LearningCurvePoint(
            evaluations=self.evaluations,
            episodes=self.episodes,
            steps=self.steps,
            seconds=self.seconds,
            best_return=self.best_return,
            best_program=self.best_program,
            last_return=last_return,
            improved=improved,
        )

    def report(
        self,
        mean_return: float,
        episodes: int,
        steps: int,
        program: str | None = None,
        program_object: object = None,
    ) -> bool:
        """Count one evaluation and report it; returns whether the run may go on.

        Args:
            mean_return: The candidate's mean return.
            episodes: Episodes the evaluation ran.
            steps: Env steps the evaluation took.
            program: Canonical text of the candidate.
            program_object: The candidate itself (kept for the best, so the agent can build
                its final policy from it).
        """
        self.evaluations += 1
        self.episodes += episodes
        self.steps += steps
        improved = mean_return > self.best_return
        if improved:
            self.best_return = mean_return
            self.best_program = program
            self.best_object = program_object
        if not self.callback.on_evaluation(self.point(mean_return, improved)):
            self.stopped = True
        return not self.exhausted()

    def end(self) -> LearningCurvePoint:
        """Call ``on_end`` with the final state and return it."""
        final = self.point()
        self.callback.on_end(final)
        return final
