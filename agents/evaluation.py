"""Roll policies and programs out in ``gymnasium.make`` envs on fixed initial states.

An *evaluation* is the mean return of one policy over a fixed list of initial states
(Karel: reset seeds 0..15, the reference's 16 task instances). ``ProgramEvaluator`` adds
the search agents' bookkeeping to a language's scorer (``SearchLanguage.scorer``, for
Karel the DSL's :class:`~innatecoder.dsl.karel.evaluation.Evaluator`): a cache so a
program text is evaluated once per run, and the budget and callback through a
``RunMonitor``. Episodes are played by the DSL's
:func:`~innatecoder.dsl.karel.evaluation.score`, the one loop that every evaluation
path shares (programs through ``ProgramPolicy.run_episode``).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Mapping
from typing import Any

import gymnasium as gym

from innatecoder.agents.base import EnvOrId, Policy, env_id_of
from innatecoder.agents.callbacks import RunMonitor
from innatecoder.dsl.karel.evaluation import EvaluationResult, score
from innatecoder.dsl.karel.search import DEFAULT_SEEDS, normalise_seeds
from innatecoder.dsl.search import Scorer

__all__ = [
    "DEFAULT_SEEDS",
    "EvaluationResult",
    "ProgramEvaluator",
    "evaluate_policy",
    "make_env",
    "normalise_seeds",
]

#: Step cap per episode for policies that never end on their own (programs stop
#: themselves after 10,000 calls, as the reference).
DEFAULT_MAX_EPISODE_STEPS = 10_000


def make_env(
    env_or_id: EnvOrId, make_kwargs: Mapping[str, Any] | None = None
) -> gym.Env:
    """Return ``env_or_id`` itself if it is an env, else ``gymnasium.make(id, **kwargs)``."""
    if isinstance(env_or_id, gym.Env):
        if make_kwargs:
            raise ValueError(
                "make_kwargs can only be given with an env id, not an env instance"
            )
        return env_or_id
    env_id = env_id_of(env_or_id)
    if env_id.startswith("Karel-"):
        import innatecoder.envs  # noqa: F401  (registers the Karel ids)
    try:
        return gym.make(env_id, disable_env_checker=True, **dict(make_kwargs or {}))
    except gym.error.Error as exc:
        raise ValueError(f"cannot make env {env_id!r}: {exc}") from exc


def evaluate_policy(
    policy: Policy,
    env_or_id: EnvOrId,
    seeds: Iterable[int] = DEFAULT_SEEDS,
    make_kwargs: Mapping[str, Any] | None = None,
    max_steps: int = DEFAULT_MAX_EPISODE_STEPS,
) -> EvaluationResult:
    """Mean return of ``policy`` over the initial states ``seeds``."""
    if not callable(getattr(policy, "act", None)) or not callable(
        getattr(policy, "reset", None)
    ):
        raise TypeError(f"policy must have act() and reset(), got {policy!r}")
    env = make_env(env_or_id, make_kwargs)
    return score(policy, env, normalise_seeds(seeds), max_steps)


class ProgramEvaluator:
    """Evaluate candidate programs for a search run, each distinct text once.

    Domain-neutral: the language's scorer plays the program (Karel: episodes from
    fixed initial states; MicroRTS: games against opponents); this adds the cache
    and the run's bookkeeping.

    Args:
        scorer: Scores one program (``SearchLanguage.scorer(task)``).
        monitor: Counts evaluations, episodes and steps, and reports them.
        key: Canonical text of a program (the cache key, also what the curve records).
    """

    def __init__(
        self,
        scorer: Scorer,
        monitor: RunMonitor,
        key: Callable[[Any], Hashable],
    ) -> None:
        if not callable(scorer) or not callable(key):
            raise TypeError(
                f"scorer and key must be callables, got {scorer!r} and {key!r}"
            )
        self.scorer = scorer
        self.monitor = monitor
        self.key = key
        self.cache: dict[Hashable, float] = {}
        self.cache_hits = 0

    def evaluate(self, program: Any) -> float:
        """Score of ``program``; counted and reported only the first time."""
        key = self.key(program)
        cached = self.cache.get(key)
        if cached is not None:
            self.cache_hits += 1
            return cached
        result = self.scorer(program)
        value = result.value
        self.cache[key] = value
        self.monitor.report(
            value,
            result.episodes,
            result.steps,
            program=str(key),
            program_object=program,
        )
        return value

    @property
    def done(self) -> bool:
        """Whether the run must stop."""
        return self.monitor.exhausted()
