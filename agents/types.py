"""Shared records and aliases of the agent interface (the role of SB3's ``type_aliases``).

Everything here is a frozen dataclass so callbacks, the harness and third-party agents can
hold on to a record without the search loop changing it under them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal, get_args

__all__ = [
    "BUDGET_UNITS",
    "Budget",
    "BudgetLike",
    "BudgetUnit",
    "LearningCurvePoint",
    "OptionSetReport",
    "RunInfo",
]

#: What a budget counts: programs evaluated (the paper's x axis, which it calls
#: "episodes"), true env episodes, env steps, wall-clock seconds, or MicroRTS games
#: played (a game is an episode: "games" reads the episode counter, so a MicroRTS
#: curve can say what it counts).
BudgetUnit = Literal["evaluations", "episodes", "steps", "seconds", "games"]
BUDGET_UNITS: tuple[str, ...] = get_args(BudgetUnit)


@dataclass(frozen=True)
class Budget:
    """How long an agent may learn.

    Args:
        amount: The limit, in ``unit``; positive.
        unit: One of ``BUDGET_UNITS``.

    Example:
        >>> Budget(1000).unit
        'evaluations'
        >>> Budget.coerce("30s")
        Budget(amount=30.0, unit='seconds')
    """

    amount: float
    unit: BudgetUnit = "evaluations"

    def __post_init__(self) -> None:
        if self.unit not in BUDGET_UNITS:
            raise ValueError(f"budget unit {self.unit!r} is not one of {BUDGET_UNITS}")
        if isinstance(self.amount, bool) or not isinstance(self.amount, int | float):
            raise TypeError(f"budget amount must be a number, got {self.amount!r}")
        if not math.isfinite(self.amount) or self.amount <= 0:
            raise ValueError(
                f"budget amount must be positive and finite, got {self.amount!r}"
            )

    @classmethod
    def coerce(cls, value: BudgetLike, unit: BudgetUnit | None = None) -> Budget:
        """Turn a user's budget into a ``Budget``.

        Accepts a ``Budget``, a number (in ``unit``, evaluations when omitted), a
        ``(amount, unit)`` pair, or a string such as ``"1000"``, ``"500 episodes"``,
        ``"2e4 steps"`` or ``"30s"``.
        """
        if isinstance(value, Budget):
            if unit is not None and unit != value.unit:
                raise ValueError(f"budget {value} is not in {unit!r}")
            return value
        if isinstance(value, tuple):
            if len(value) != 2:
                raise ValueError(f"budget pair must be (amount, unit), got {value!r}")
            return cls(value[0], value[1])
        if isinstance(value, str):
            return cls._parse(value, unit)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise TypeError(
                f"budget must be a Budget, number, pair or string, got {value!r}"
            )
        return cls(value, unit or "evaluations")

    @classmethod
    def _parse(cls, text: str, unit: BudgetUnit | None) -> Budget:
        words = text.strip().lower().replace("_", "").split()
        if len(words) == 1 and words[0].endswith("s") and words[0][:-1]:
            head = words[0][:-1]
            try:
                return cls(float(head), "seconds")
            except ValueError:
                pass
        try:
            amount = float(words[0]) if words else float("nan")
        except ValueError:
            raise ValueError(f"cannot read a budget from {text!r}") from None
        if len(words) > 2:
            raise ValueError(f"cannot read a budget from {text!r}")
        name = words[1] if len(words) == 2 else (unit or "evaluations")
        aliases = {
            "s": "seconds",
            "sec": "seconds",
            "evals": "evaluations",
            "game": "games",
        }
        name = aliases.get(name, name)
        if name not in BUDGET_UNITS:
            raise ValueError(
                f"budget unit {name!r} in {text!r} is not one of {BUDGET_UNITS}"
            )
        if amount.is_integer() and name != "seconds":
            return cls(int(amount), name)  # type: ignore[arg-type]
        return cls(amount, name)  # type: ignore[arg-type]

    def used(
        self, evaluations: int, episodes: int, steps: int, seconds: float
    ) -> float:
        """Return how much of the budget the given counters have spent, in ``unit``."""
        return {
            "evaluations": evaluations,
            "episodes": episodes,
            "steps": steps,
            "seconds": seconds,
            "games": episodes,
        }[self.unit]

    def exhausted(
        self, evaluations: int, episodes: int, steps: int, seconds: float
    ) -> bool:
        """Return whether the counters have reached the limit."""
        return self.used(evaluations, episodes, steps, seconds) >= self.amount

    def __str__(self) -> str:
        amount = int(self.amount) if float(self.amount).is_integer() else self.amount
        return f"{amount} {self.unit}"


#: Anything ``Budget.coerce`` reads.
BudgetLike = Budget | int | float | str | tuple[float, str]


@dataclass(frozen=True)
class LearningCurvePoint:
    """The state of a learning run after one more program evaluation.

    In MicroRTS runs ``evaluations`` are evaluation pairs (candidate, opponent), ``episodes``
    are games and ``steps`` game cycles (``innatecoder.agents.microrts``).

    Args:
        evaluations: Programs evaluated so far (each is one mean over the fixed initial
            states; cached repeats are not counted).
        episodes: Env episodes run so far.
        steps: Env steps taken so far.
        seconds: Wall-clock seconds since the run started.
        best_return: Best mean return found so far (``-inf`` before any evaluation).
        best_program: Canonical text of the best program so far, ``None`` for agents
            without a programmatic policy.
        last_return: Mean return of the candidate just evaluated.
        improved: Whether that candidate became the new best.
    """

    evaluations: int
    episodes: int
    steps: int
    seconds: float
    best_return: float
    best_program: str | None = None
    last_return: float = float("nan")
    improved: bool = False

    def as_row(self) -> dict[str, Any]:
        """Return the point as a flat dict, as the harness writes it to CSV."""
        return {
            "evaluations": self.evaluations,
            "episodes": self.episodes,
            "steps": self.steps,
            "seconds": round(self.seconds, 4),
            "best_return": self.best_return,
            "best_program": self.best_program or "",
        }


@dataclass(frozen=True)
class RunInfo:
    """What a run is about, handed to ``on_start`` before the first evaluation.

    Args:
        agent: Name of the agent class (or the harness name of the agent).
        env_id: Gymnasium id of the env, or the env's class name when given an instance.
        seed: The run's seed.
        budget: The run's budget.
    """

    agent: str
    env_id: str
    seed: int
    budget: Budget


@dataclass(frozen=True)
class OptionSetReport:
    """How an agent's programs became options (or, for FM, candidates).

    Args:
        source: Where the programs came from (``"corpus:<task>/<variant>"``,
            ``"given"``, ``"grammar"``, ``"online"``).
        answers: Texts received.
        parsed: Texts that parsed into a program.
        rejected: Texts that did not.
        reject_reasons: ``(reason, count)`` pairs, most frequent first.
        distinct: Distinct parsed programs.
        kept: Programs left after the behaviour filter.
        options: Typed sub-programs in the option set.
    """

    source: str
    answers: int
    parsed: int
    rejected: int
    reject_reasons: tuple[tuple[str, int], ...]
    distinct: int
    kept: int
    options: int
