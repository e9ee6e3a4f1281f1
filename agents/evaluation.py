"""Roll policies and programs out in ``gymnasium.make`` envs on fixed initial states.

An *evaluation* is the mean return of one policy over a fixed list of initial states
(Karel: reset seeds 0..15, the reference's 16 task instances). ``ProgramEvaluator`` adds
the search agents' bookkeeping: one env per run, a cache so a program text is evaluated
once per run, and the budget and callback through a ``RunMonitor``. Episodes are
played by the DSL's :func:`~innatecoder.dsl.karel.evaluation.score`, the one loop
that every evaluation path shares (programs through ``ProgramPolicy.run_episode``).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Mapping
from typing import Any

import gymnasium as gym

from innatecoder.agents.base import EnvOrId, Policy, env_id_of
from innatecoder.agents.callbacks import RunMonitor
from innatecoder.dsl.karel.evaluation import (
    EvaluationResult,
    score,
    skip_inert_wrappers,
)

__all__ = [
    "DEFAULT_SEEDS",
    "EvaluationResult",
    "ProgramEvaluator",
    "evaluate_policy",
    "make_env",
]

#: The reference's fixed initial states: task seeds 0..15.
DEFAULT_SEEDS: tuple[int, ...] = tuple(range(16))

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


def normalise_seeds(seeds: Iterable[int]) -> tuple[int, ...]:
    """Check a list of initial-state seeds and return it as a tuple."""
    out = tuple(seeds)
    if not out:
        raise ValueError("seeds must name at least one initial state")
    for s in out:
        if isinstance(s, bool) or not isinstance(s, int) or s < 0:
            raise ValueError(f"seeds must be non-negative ints, got {s!r}")
    return out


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

    Args:
        env_or_id: The env (or id) to roll out in; one instance serves the whole run.
        monitor: Counts evaluations, episodes and steps, and reports them.
        policy_factory: Builds a fresh ``Policy`` from a program.
        key: Canonical text of a program (the cache key, also what the curve records).
        seeds: Initial states of an evaluation.
        make_kwargs: Passed to ``gymnasium.make`` with an id.
    """

    def __init__(
        self,
        env_or_id: EnvOrId,
        monitor: RunMonitor,
        policy_factory: Callable[[Any], Policy],
        key: Callable[[Any], Hashable],
        seeds: Iterable[int] = DEFAULT_SEEDS,
        make_kwargs: Mapping[str, Any] | None = None,
    ) -> None:
        self.env = make_env(env_or_id, make_kwargs)
        self._rollout_env = skip_inert_wrappers(self.env, DEFAULT_MAX_EPISODE_STEPS)
        self.monitor = monitor
        self.policy_factory = policy_factory
        self.key = key
        self.seeds = normalise_seeds(seeds)
        self.cache: dict[Hashable, float] = {}
        self.cache_hits = 0

    def evaluate(self, program: Any) -> float:
        """Mean return of ``program``; counted and reported only the first time."""
        key = self.key(program)
        cached = self.cache.get(key)
        if cached is not None:
            self.cache_hits += 1
            return cached
        policy = self.policy_factory(program)
        result = score(policy, self._rollout_env, self.seeds, DEFAULT_MAX_EPISODE_STEPS)
        mean = result.mean_return
        self.cache[key] = mean
        self.monitor.report(
            mean,
            result.episodes,
            result.steps,
            program=str(key),
            program_object=program,
        )
        return mean

    @property
    def done(self) -> bool:
        """Whether the run must stop."""
        return self.monitor.exhausted()
