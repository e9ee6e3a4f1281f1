"""Roll Karel programs out in ``gymnasium.make`` envs and score them.

An *evaluation* (DESIGN.md) is the mean return of a program over fixed initial states,
seeds 0..15 of the task unless the caller picks others; one episode per seed, the
program run once, the episode over when the program stops or the env terminates.
:class:`Evaluator` keeps one env for many programs (``gymnasium.make`` costs far more
than an episode); :func:`evaluate` is the one-off form, and keeps its env too.
:func:`play_episode` is the one episode loop both use, and the search agents' too.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Hashable, Iterable
from dataclasses import dataclass
from typing import Any, Protocol, TypeGuard

import gymnasium

from ..ast import Node
from .interpreter import MAX_CALLS
from .parser import parse
from .policy import ProgramPolicy

__all__ = [
    "Policy",
    "Rollout",
    "EvaluationResult",
    "rollout",
    "play_episode",
    "score",
    "evaluate",
    "Evaluator",
    "skip_inert_wrappers",
]


class Policy(Protocol):
    """Anything with ``reset()`` and ``act(observation) -> action | None``."""

    def reset(self) -> None:  # noqa: D102
        ...

    def act(self, observation: Any) -> int | None:  # noqa: D102
        ...


@dataclass(frozen=True)
class Rollout:
    """One episode.

    Attributes:
        seed: the reset seed.
        total_return: sum of rewards.
        steps: env steps taken.
        terminated: the env ended the episode (task done, task failure or crash).
        truncated: the env's time limit ended it.
        crashed: ``info["crashed"]`` of the last step.
    """

    seed: int | None
    total_return: float
    steps: int
    terminated: bool
    truncated: bool
    crashed: bool


@dataclass(frozen=True)
class EvaluationResult:
    """The outcome of one evaluation.

    Attributes:
        mean_return: mean of ``returns``.
        returns: return per seed, in seed order.
        seeds: the seeds used.
        episodes: env episodes run (one per seed).
        steps: env steps over all episodes.
    """

    mean_return: float
    returns: tuple[float, ...]
    seeds: tuple[int, ...]
    episodes: int
    steps: int


def rollout(
    policy: Policy,
    env: gymnasium.Env,
    seed: int | None = None,
    max_steps: int | None = None,
) -> Rollout:
    """Run one episode of ``policy`` in ``env`` from ``env.reset(seed=seed)``.

    The episode ends when the env terminates or truncates, when ``act`` returns None
    (a finished program) or, if given, after ``max_steps`` steps (for policies that
    never stop on their own in an env without a time limit).
    """
    obs, info = env.reset(seed=seed)
    policy.reset()
    act = policy.act
    step = env.step
    total = 0.0
    steps = 0
    terminated = truncated = False
    while max_steps is None or steps < max_steps:
        action = act(obs)
        if action is None:
            break
        obs, reward, terminated, truncated, info = step(action)
        total += reward
        steps += 1
        if terminated or truncated:
            break
    return Rollout(
        seed,
        float(total),
        steps,
        bool(terminated),
        bool(truncated),
        bool(info.get("crashed", False)),
    )


def skip_inert_wrappers(env: gymnasium.Env, max_steps: int) -> gymnasium.Env:
    """The innermost env when the wrappers ``gymnasium.make`` added cannot change a rollout.

    ``OrderEnforcing`` and ``PassiveEnvChecker`` only check, and a ``TimeLimit`` of at
    least ``max_steps`` never fires for a program whose budget is ``max_steps`` calls
    (each step is a call); any other wrapper keeps ``env`` as given.
    """
    from gymnasium.wrappers import OrderEnforcing, PassiveEnvChecker, TimeLimit

    inner = env
    while isinstance(inner, gymnasium.Wrapper):
        if isinstance(inner, TimeLimit):
            limit = getattr(inner, "_max_episode_steps", None)
            if limit is not None and limit < max_steps:
                return env
        elif not isinstance(inner, OrderEnforcing | PassiveEnvChecker):
            return env
        inner = inner.env
    return inner


def _resets_by_task_seed(env: gymnasium.Env) -> bool:
    """Whether ``env`` is a bare Karel env, which can skip reseeding on each reset.

    ``reset(options={"task_seed": s})`` gives the very episode of ``reset(seed=s)``
    (same layout, same task RNG) without rebuilding the seeded ``np_random``, which
    costs about as much as a short episode; ``np_random`` plays no part in a Karel
    episode. Wrapped or other envs are reset with ``seed=s`` as usual.
    """
    from innatecoder.envs.karel.env import KarelEnv

    return isinstance(env, KarelEnv)


def _runs_itself(policy: Policy, max_steps: int | None) -> TypeGuard[ProgramPolicy]:
    """Whether ``policy`` is a program whose own loop may play the episode.

    Each step is a call, so a program never outlives its call budget: a step cap at
    or above it cannot cut the episode short.
    """
    return isinstance(policy, ProgramPolicy) and (
        max_steps is None or max_steps >= policy.max_calls
    )


def play_episode(
    policy: Policy,
    env: gymnasium.Env,
    seed: int | None,
    max_steps: int | None = None,
    *,
    by_task_seed: bool = False,
) -> tuple[float, int]:
    """Return and steps of one episode of ``policy`` from reset seed ``seed``.

    The one episode loop of every evaluation (:class:`Evaluator`, :func:`evaluate`
    and the agents' evaluators): a :class:`ProgramPolicy` plays through its
    :meth:`~ProgramPolicy.run_episode`, any other policy through :func:`rollout`;
    both give the same episode. ``by_task_seed`` resets a bare Karel env with
    ``options={"task_seed": seed}`` (see :func:`_resets_by_task_seed`).
    """
    if _runs_itself(policy, max_steps):
        if by_task_seed:
            return policy.run_episode(env, options={"task_seed": seed})
        return policy.run_episode(env, seed)
    episode = rollout(policy, env, seed, max_steps)
    return episode.total_return, episode.steps


def score(
    policy: Policy,
    env: gymnasium.Env,
    seeds: tuple[int, ...],
    max_steps: int | None = None,
) -> EvaluationResult:
    """Evaluate ``policy``: one episode per seed, in ``env`` as given."""
    by_task_seed = _resets_by_task_seed(env)
    if by_task_seed and _runs_itself(policy, max_steps):
        # play_episode's first case, for all seeds at once
        returns, steps = policy.run_episodes(env, seeds)
        return EvaluationResult(
            sum(returns) / len(returns), tuple(returns), seeds, len(seeds), steps
        )
    returns = []
    steps = 0
    for seed in seeds:
        total, n = play_episode(policy, env, seed, max_steps, by_task_seed=by_task_seed)
        returns.append(total)
        steps += n
    return EvaluationResult(
        sum(returns) / len(returns), tuple(returns), seeds, len(seeds), steps
    )


def _as_program(program: Node | str) -> Node:
    if isinstance(program, str):
        return parse(program)
    if not isinstance(program, Node):
        raise TypeError(
            f"program must be a Karel tree or text, got {type(program).__name__}"
        )
    return program


class Evaluator:
    """Evaluate many programs on one env and one list of seeds.

    Args:
        env: a registered id (``"Karel-Harvester-v0"``) or an env instance.
        seeds: reset seeds, one episode each.
        max_calls: program budget.
        backend: compiled-policy back end (see :class:`ProgramPolicy`).
        **make_kwargs: passed to ``gymnasium.make`` (``crashable=False``, sizes).

    Episodes step the env under the wrappers ``gymnasium.make`` added when those cannot
    change a program's rollout (:func:`skip_inert_wrappers`), which saves a tenth of
    the time of short episodes; on a bare Karel env they run on its live observation
    (:meth:`~innatecoder.envs.karel.env.KarelEnv.play_live`: no observation copy and
    no info dict per step), the same episodes at about twice the rate.

    Attributes:
        env: the env as made.
        evaluations, episodes, steps: running totals, for learning-curve axes.
    """

    def __init__(
        self,
        env: str | gymnasium.Env,
        seeds: Iterable[int] = range(16),
        max_calls: int = MAX_CALLS,
        backend: str = "auto",
        **make_kwargs: Any,
    ):
        if isinstance(env, str):
            if env.startswith("Karel-") or ":" not in env:
                import innatecoder.envs  # noqa: F401  (registers the Karel ids)
            env = gymnasium.make(env, **make_kwargs)
        elif make_kwargs:
            raise ValueError(
                f"make_kwargs {sorted(make_kwargs)} need an env id, not an env"
            )
        if not isinstance(env, gymnasium.Env):
            raise TypeError(
                f"env must be an id or a gymnasium.Env, got {type(env).__name__}"
            )
        self.env = env
        self.seeds = tuple(int(s) for s in seeds)
        if not self.seeds:
            raise ValueError("seeds must not be empty")
        self.max_calls = max_calls
        self.backend = backend
        self._step_env = skip_inert_wrappers(env, max_calls)
        self.evaluations = 0
        self.episodes = 0
        self.steps = 0

    def __call__(self, program: Node | str) -> EvaluationResult:
        """Evaluate ``program`` (tree or text) once per seed."""
        policy = ProgramPolicy(_as_program(program), self.max_calls, self.backend)
        result = score(policy, self._step_env, self.seeds)
        self.evaluations += 1
        self.episodes += result.episodes
        self.steps += result.steps
        return result

    def close(self) -> None:
        """Close the env."""
        self.env.close()


#: Evaluators :func:`evaluate` keeps, per thread, most recently used first out last.
_SHARED_EVALUATORS = 8


class _SharedEvaluators(threading.local):
    """One small LRU of :class:`Evaluator` per thread (an env is not thread-safe)."""

    def __init__(self) -> None:
        self.evaluators: OrderedDict[Hashable, Evaluator] = OrderedDict()

    def get(
        self, env_id: str, seeds: tuple[int, ...], make_kwargs: dict[str, Any]
    ) -> Evaluator:
        key = (env_id, seeds, tuple(sorted(make_kwargs.items())))
        try:
            hash(key)
        except TypeError:  # unhashable make kwargs: no sharing
            return Evaluator(env_id, seeds, **make_kwargs)
        ev = self.evaluators.get(key)
        if ev is None:
            ev = self.evaluators[key] = Evaluator(env_id, seeds, **make_kwargs)
            if len(self.evaluators) > _SHARED_EVALUATORS:
                self.evaluators.popitem(last=False)[1].close()
        else:
            self.evaluators.move_to_end(key)
        return ev


_shared = _SharedEvaluators()


def evaluate(
    program: Node | str,
    env_id: str | gymnasium.Env,
    seeds: Iterable[int] = range(16),
    **make_kwargs: Any,
) -> EvaluationResult:
    """Mean return of ``program`` over ``seeds`` in ``gymnasium.make(env_id)``.

    The env made for an id is kept and reused by later calls with the same id, seeds
    and ``make_kwargs`` (a few per thread): making an env and building each seed's
    layout cost ten times a short evaluation, and every evaluation resets the env
    per seed, so a kept env gives the same results as a fresh one. An env instance
    is used as given. :class:`Evaluator` does the same for a run of many programs
    and keeps running totals.

    Example:
        >>> import innatecoder.envs
        >>> evaluate("run { REPEAT R=4 { putMarker move } }", "Karel-Seeder-v0").episodes
        16
    """
    if isinstance(env_id, str):
        return _shared.get(env_id, tuple(int(s) for s in seeds), make_kwargs)(program)
    return Evaluator(env_id, seeds, **make_kwargs)(program)
