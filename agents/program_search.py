"""What the program-search agents share.

The hill-climbing loop, the option pool of the mixed neighbourhood, and the learned
policy, all written against the :class:`~innatecoder.dsl.search.SearchLanguage`
protocol: the language (Karel's :class:`~innatecoder.dsl.karel.search.KarelLanguage`
by default) is an argument of every agent.

SHC, InnateCoder, LISS-o and LISS-r are one stochastic hill climber with different
neighbourhoods; FM only evaluates. Each lives in its own module and builds on this one.
"""

from __future__ import annotations

import random
from collections.abc import Hashable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from innatecoder.agents.base import env_id_of
from innatecoder.agents.callbacks import CallbackLike, RunMonitor
from innatecoder.agents.evaluation import ProgramEvaluator
from innatecoder.agents.types import Budget, BudgetLike, LearningCurvePoint, RunInfo
from innatecoder.dsl.errors import MutationError
from innatecoder.dsl.karel.sampling import MAX_DEPTH, MAX_SEQUENCE, MAX_TOKENS
from innatecoder.dsl.karel.search import DEFAULT_SEEDS, KarelLanguage
from innatecoder.dsl.search import SearchLanguage

__all__ = [
    "HillClimbingAgent",
    "OptionPool",
    "ProgramSearchAgent",
    "SearchPolicy",
    "make_rngs",
]

#: Give up when this many neighbours in a row were all programs already evaluated
#: (only reachable on degenerate grammars; stops instead of looping forever).
_MAX_STALE_PROPOSALS = 200_000


def make_rngs(seed: int) -> tuple[np.random.Generator, random.Random]:
    """The run's numpy ``Generator`` and a fast ``random.Random`` stream drawn from it.

    All randomness of a run comes from ``numpy.random.default_rng(seed)``; the DSL's
    sampling and mutation draw from a ``random.Random`` seeded from that generator,
    which is about ten times faster per draw.
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise TypeError(f"seed must be an int, got {seed!r}")
    gen = np.random.default_rng(int(seed))
    return gen, random.Random(int(gen.integers(0, 2**63 - 1)))


class SearchPolicy:
    """The policy a search agent returns: its best program, run through the env API.

    Attributes:
        program: The best program found.
        text: Its canonical text.
        mean_return: Its mean return on the evaluation states.
        final: The run's final learning-curve point.
    """

    def __init__(
        self, language: SearchLanguage, program: Any, final: LearningCurvePoint
    ) -> None:
        self.program = program
        self.text = None if program is None else language.key(program)
        self.mean_return = final.best_return
        self.final = final
        self._policy = None if program is None else language.policy(program)

    def reset(self) -> None:
        """Restart the program from its first statement."""
        if self._policy is not None:
            self._policy.reset()

    def act(self, observation: Any) -> int | None:
        """Next action of the program, ``None`` once it has ended."""
        if self._policy is None:
            return None
        return self._policy.act(observation)

    def __repr__(self) -> str:
        return f"SearchPolicy({self.text!r}, mean_return={self.mean_return:.4f})"


class OptionPool:
    """Typed sub-programs a semantic mutation can put in place of a node.

    Options are grouped by their type (the language's ``subprograms``); the options
    that fit a slot (``slot_options``) are cached and rebuilt lazily when the pool
    grows. ``add`` takes every sub-program of each given program (the root excluded),
    InnateCoder's option set.

    Args:
        language: The language binding.
        weighting: ``"distinct"`` (each distinct sub-program once, drawn uniformly) or
            ``"occurrences"`` (every node occurrence, as the reference's
            ``get_all_nodes()``, so frequent sub-programs are drawn more often).
    """

    WEIGHTINGS = ("distinct", "occurrences")

    def __init__(self, language: SearchLanguage, weighting: str = "distinct") -> None:
        if weighting not in self.WEIGHTINGS:
            raise ValueError(
                f"option weighting must be one of {self.WEIGHTINGS}, got {weighting!r}"
            )
        self.language = language
        self.weighting = weighting
        self.groups: dict[Hashable, list[Any]] = {}
        self._seen: set[Any] = set()
        self._size = 0
        self._by_slot: dict[Any, list[Any]] = {}

    def __len__(self) -> int:
        """Options in the pool (node occurrences with ``"occurrences"``)."""
        return self._size

    @property
    def distinct(self) -> int:
        """Distinct sub-programs in the pool."""
        return len(self._seen)

    def add(self, programs: Iterable[Any]) -> int:
        """Add the sub-programs of ``programs``; return how many options were added."""
        added = 0
        every = self.weighting == "occurrences"
        groups, seen = self.groups, self._seen
        for program in programs:
            for kind, node in self.language.subprograms(program):
                if every or node not in seen:
                    seen.add(node)
                    groups.setdefault(kind, []).append(node)
                    added += 1
        if added:
            self._size += added
            self._by_slot.clear()
        return added

    def for_slot(self, slot: Any) -> list[Any]:
        """Options that may fill ``slot`` (the language checks type and exclusions)."""
        got = self._by_slot.get(slot)
        if got is None:
            got = self._by_slot[slot] = self.language.slot_options(self.groups, slot)
        return got

    def mutate(
        self, program: Any, rng: random.Random, max_tries: int = 200
    ) -> Any | None:
        """Replace a random node with a random option of its type; ``None`` if none fits."""
        if not self._seen:
            return None

        def propose(slot: Any, current: Any, r: random.Random) -> Any | None:
            options = self.for_slot(slot)
            if not options:
                return None
            choice = options[int(r.random() * len(options))]
            return None if choice == current else choice

        try:
            return self.language.replace_node(program, rng, propose, max_tries)
        except (MutationError, ValueError):
            return None


def _task_name(task: Any) -> str:
    """The run record's env id: a gymnasium id, or the text of another task."""
    try:
        return env_id_of(task)
    except TypeError:
        return str(task)


@dataclass(frozen=True)
class RunContext:
    monitor: RunMonitor
    evaluator: ProgramEvaluator
    rng: random.Random
    gen: np.random.Generator


class ProgramSearchAgent:
    """Shared constructor and ``learn`` skeleton of the program-search agents.

    Args:
        language: The DSL searched (a ``SearchLanguage``); ``None``: Karel, built from
            the Karel arguments below. A given language carries its own limits and
            evaluation settings, so those arguments must then keep their defaults.
        seeds: Initial states of an evaluation (reference: task seeds 0..15).
        make_kwargs: Passed to ``gymnasium.make`` (e.g. ``{"crashable": False}``).
        target_return: Stop once the best return reaches this (reference 1.0; ``None``:
            spend the whole budget).
        max_depth: Depth cap of neighbours (reference 4).
        max_sequence: Sequence cap of neighbours (reference 6).
        max_tokens: Token cap of neighbours (reference 45).
        restart_max_tokens: Token cap of initial/restart programs (reference: none).
    """

    #: Name in ``RunInfo`` records.
    name = "ProgramSearch"

    def __init__(
        self,
        *,
        language: SearchLanguage | None = None,
        seeds: Iterable[int] = DEFAULT_SEEDS,
        make_kwargs: Mapping[str, Any] | None = None,
        target_return: float | None = 1.0,
        max_depth: int = MAX_DEPTH,
        max_sequence: int = MAX_SEQUENCE,
        max_tokens: int | None = MAX_TOKENS,
        restart_max_tokens: int | None = None,
    ) -> None:
        if target_return is not None and (
            isinstance(target_return, bool)
            or not isinstance(target_return, int | float)
        ):
            raise TypeError(
                f"target_return must be a number or None, got {target_return!r}"
            )
        self.target_return = target_return
        if language is None:
            language = KarelLanguage(
                max_depth,
                max_sequence,
                max_tokens,
                restart_max_tokens,
                seeds=seeds,
                make_kwargs=make_kwargs,
            )
        else:
            if not isinstance(language, SearchLanguage):
                raise TypeError(
                    "language must implement innatecoder.dsl.search.SearchLanguage, "
                    f"got {language!r}"
                )
            karel_args = {
                "seeds": (tuple(seeds), DEFAULT_SEEDS),
                "make_kwargs": (make_kwargs or None, None),
                "max_depth": (max_depth, MAX_DEPTH),
                "max_sequence": (max_sequence, MAX_SEQUENCE),
                "max_tokens": (max_tokens, MAX_TOKENS),
                "restart_max_tokens": (restart_max_tokens, None),
            }
            given = [
                k for k, (value, default) in karel_args.items() if value != default
            ]
            if given:
                raise ValueError(
                    f"{', '.join(given)} set the default Karel language; with "
                    f"language= given, set them on the language ({language!r}) instead"
                )
        self.language = language
        #: The Karel evaluation settings (``None`` for another language).
        self.seeds: tuple[int, ...] | None = getattr(language, "seeds", None)
        self.make_kwargs: dict[str, Any] = dict(getattr(language, "make_kwargs", {}))

    def learn(
        self,
        env_or_id: Any,
        budget: BudgetLike,
        seed: int = 0,
        callback: CallbackLike = None,
    ) -> SearchPolicy:
        """Search within ``budget`` and return the best program as a policy.

        Args:
            env_or_id: What the language scores programs on: for Karel an env or id
                (``"Karel-Seeder-v0"``).
            budget: Program evaluations by default (see ``Budget.coerce``).
            seed: Seeds every random choice: the same seed gives the same curve.
            callback: Receives ``on_start``/``on_evaluation``/``on_end`` records.
        """
        b = Budget.coerce(budget)
        gen, rng = make_rngs(seed)
        info = RunInfo(self.name, _task_name(env_or_id), int(seed), b)
        monitor = RunMonitor(b, callback, info, self.target_return)
        evaluator = ProgramEvaluator(
            self.language.scorer(env_or_id), monitor, self.language.key
        )
        self._prepare(env_or_id, rng, gen)
        monitor.start()
        self._search(RunContext(monitor, evaluator, rng, gen))
        final = monitor.end()
        return SearchPolicy(self.language, monitor.best_object, final)

    def _prepare(
        self, env_or_id: Any, rng: random.Random, gen: np.random.Generator
    ) -> None:
        """Build what the search needs before the clock starts (options, programs)."""

    def _search(self, ctx: RunContext) -> None:
        raise NotImplementedError


class HillClimbingAgent(ProgramSearchAgent):
    """The reference stochastic hill climber over a pluggable neighbourhood.

    From a random program, build up to ``k`` neighbours and move to the first strictly
    better one (or, with ``best_of_k``, evaluate all ``k`` and move to the best if it is
    better); at a local optimum restart from a fresh random program.

    Args:
        k: Neighbours per step (reference code 250; the paper's variant 1000).
        best_of_k: Evaluate all ``k`` neighbours and take the best (the paper's variant).
        **kwargs: See ``ProgramSearchAgent``.
    """

    def __init__(self, *, k: int = 250, best_of_k: bool = False, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        if isinstance(k, bool) or not isinstance(k, int) or k < 1:
            raise ValueError(f"k must be a positive int, got {k!r}")
        self.k = k
        self.best_of_k = bool(best_of_k)

    # Hooks for the variants --------------------------------------------------------
    def _neighbour(self, program: Any, rng: random.Random) -> Any:
        """One neighbour of ``program`` (syntax mutation here)."""
        return self.language.mutate(program, rng)

    def _accepted(self, program: Any, mean_return: float) -> None:
        """Called when the climb moves to a better program."""

    def _local_optimum(self, program: Any, mean_return: float) -> None:
        """Called when a climb ends at a local optimum (before the restart)."""

    # The loop ----------------------------------------------------------------------
    def _search(self, ctx: RunContext) -> None:
        monitor, evaluate, rng = ctx.monitor, ctx.evaluator.evaluate, ctx.rng
        stale = 0
        while not monitor.exhausted():
            current = self.language.sample(rng)
            before = monitor.evaluations
            value = evaluate(current)
            while not monitor.exhausted():
                move = self._step(current, value, ctx)
                if move is None:
                    break
                current, value = move
                self._accepted(current, value)
            if monitor.evaluations == before:
                stale += self.k
                if stale > _MAX_STALE_PROPOSALS:
                    monitor.stopped = True
            else:
                stale = 0
            self._local_optimum(current, value)

    def _step(
        self, current: Any, value: float, ctx: RunContext
    ) -> tuple[Any, float] | None:
        monitor, evaluate, rng = ctx.monitor, ctx.evaluator.evaluate, ctx.rng
        best: tuple[Any, float] | None = None
        for _ in range(self.k):
            neighbour = self._neighbour(current, rng)
            r = evaluate(neighbour)
            if r > value and (best is None or r > best[1]):
                best = (neighbour, r)
                if not self.best_of_k:
                    return best
            if monitor.exhausted():
                break
        return best
