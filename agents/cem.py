"""CEM and CEBS: the cross-entropy method in the latent space of the program VAE.

Paper: Trivedi et al., "Learning to Synthesize Programs as Interpretable and
Generalizable Policies" (LEAPS), NeurIPS 2021; the CEM baseline of Moraes et al.,
"InnateCoder", 2024 (prog_policies' ``LatentCEM_LEAPS``; karel-reference §6).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from innatecoder.agents.base import EnvOrId, env_id_of, karel_task_of
from innatecoder.agents.callbacks import CallbackLike, RunMonitor
from innatecoder.agents.evaluation import (
    DEFAULT_SEEDS,
    ProgramEvaluator,
    normalise_seeds,
)
from innatecoder.agents.program_search import SearchPolicy, make_rngs
from innatecoder.agents.types import Budget, BudgetLike, RunInfo
from innatecoder.dsl.karel.search import KarelLanguage

__all__ = ["CEM", "CEBS", "CEM_SETTINGS", "CEMSettings", "LatentCEM"]


@dataclass(frozen=True)
class CEMSettings:
    """One row of the reference's per-task CEM table.

    Args:
        population: Latent vectors per generation.
        elite_rate: Share of the population kept as elite (at least one vector).
        sigma: Initial standard deviation of the children around the elite.
        exp_decay: Multiply sigma by 0.998 each generation (floor 0.1).
    """

    population: int
    elite_rate: float
    sigma: float
    exp_decay: bool


#: karel-reference §6 (prog_policies ``sample_args/paper/CEM/01..10.json``).
CEM_SETTINGS: dict[str, CEMSettings] = {
    "StairClimberSparse": CEMSettings(32, 0.05, 0.25, True),
    "MazeSparse": CEMSettings(16, 0.1, 0.1, False),
    "TopOff": CEMSettings(64, 0.05, 0.25, False),
    "Harvester": CEMSettings(32, 0.1, 0.5, True),
    "FourCorners": CEMSettings(64, 0.2, 0.5, False),
    "CleanHouse": CEMSettings(32, 0.05, 0.25, True),
    "DoorKey": CEMSettings(32, 0.1, 0.25, False),
    "Seeder": CEMSettings(32, 0.1, 0.25, False),
    "OneStroke": CEMSettings(64, 0.05, 0.5, True),
    "Snake": CEMSettings(32, 0.2, 0.25, False),
}
#: Tasks outside the table (the dense StairClimber and Maze) use their sparse rows.
_ALIASES = {"StairClimber": "StairClimberSparse", "Maze": "MazeSparse"}

_DECAY = 0.998
_SIGMA_FLOOR = 0.1
#: Generations in a row that decode only to programs already evaluated before the
#: search restarts from N(0, I) (otherwise a collapsed population spends no budget).
_MAX_STALE_GENERATIONS = 50


def task_settings(task: str) -> CEMSettings:
    """The reference row for a Karel task name."""
    row = CEM_SETTINGS.get(_ALIASES.get(task, task))
    if row is None:
        raise ValueError(
            f"no CEM settings for Karel task {task!r}; pass population, elite_rate, "
            "sigma and exp_decay explicitly"
        )
    return row


class LatentCEM:
    """The cross-entropy method over VAE latent vectors, each decoded to a program.

    Paper: LEAPS (Trivedi et al., NeurIPS 2021), prog_policies' ``LatentCEM_LEAPS``.

    The first population is drawn from N(0, I); each vector is decoded greedily (the
    grammar mask makes every decode a valid program) and evaluated on the 16 initial
    states. The elite is the best ``int(population * elite_rate)`` vectors (at least
    one). With ``reduce_to_mean`` every child is the elite mean plus sigma times
    N(0, I); otherwise each child perturbs an elite vector drawn uniformly. With
    ``exp_decay`` sigma shrinks by 0.998 per generation, down to 0.1. The search
    restarts from N(0, I) (and sigma from its initial value) when the elite's mean
    return has not improved for ``restart_timeout`` generations (0: never), or when
    50 generations in a row decoded only programs evaluated before. A program text is
    evaluated once per run (repeats cost no budget, as for SHC).

    Settings left as ``None`` come from the reference's row for the task
    (``CEM_SETTINGS``).

    Args:
        population: Vectors per generation.
        elite_rate: Share kept as elite.
        sigma: Initial standard deviation.
        exp_decay: Decay sigma each generation.
        restart_timeout: Generations without elite improvement before a restart.
        reduce_to_mean: Sample children around the elite mean.
        weights: VAE weights file (default: the shipped ones).
        seeds: Initial states of an evaluation.
        make_kwargs: Passed to ``gymnasium.make``.
        target_return: Stop once the best return reaches this (``None``: never).
    """

    name = "LatentCEM"

    def __init__(
        self,
        *,
        population: int | None = None,
        elite_rate: float | None = None,
        sigma: float | None = None,
        exp_decay: bool | None = None,
        restart_timeout: int = 0,
        reduce_to_mean: bool = True,
        weights: str | Path | None = None,
        seeds: Iterable[int] = DEFAULT_SEEDS,
        make_kwargs: Mapping[str, Any] | None = None,
        target_return: float | None = 1.0,
    ) -> None:
        if population is not None and (
            isinstance(population, bool)
            or not isinstance(population, int)
            or population < 1
        ):
            raise ValueError(f"population must be a positive int, got {population!r}")
        if elite_rate is not None and not 0 < elite_rate <= 1:
            raise ValueError(f"elite_rate must be in (0, 1], got {elite_rate!r}")
        if sigma is not None and not sigma > 0:
            raise ValueError(f"sigma must be positive, got {sigma!r}")
        if (
            isinstance(restart_timeout, bool)
            or not isinstance(restart_timeout, int)
            or restart_timeout < 0
        ):
            raise ValueError(
                f"restart_timeout must be a non-negative int, got {restart_timeout!r}"
            )
        self.population = population
        self.elite_rate = elite_rate
        self.sigma = sigma
        self.exp_decay = exp_decay
        self.restart_timeout = restart_timeout
        self.reduce_to_mean = bool(reduce_to_mean)
        self.weights = weights
        self.seeds = normalise_seeds(seeds)
        self.make_kwargs = dict(make_kwargs or {})
        self.target_return = target_return
        self.language = KarelLanguage(seeds=self.seeds, make_kwargs=self.make_kwargs)
        self._vae: Any = None

    def settings_for(self, env_or_id: EnvOrId) -> CEMSettings:
        """The settings a run on ``env_or_id`` uses (given ones over the task's row)."""
        given = (self.population, self.elite_rate, self.sigma, self.exp_decay)
        if None in given:
            row = task_settings(karel_task_of(env_or_id))
            given = tuple(
                row_value if value is None else value
                for value, row_value in zip(
                    given,
                    (row.population, row.elite_rate, row.sigma, row.exp_decay),
                    strict=True,
                )
            )
        return CEMSettings(
            int(given[0]), float(given[1]), float(given[2]), bool(given[3])
        )

    @property
    def vae(self) -> Any:
        """The program VAE (loaded on first use)."""
        if self._vae is None:
            from innatecoder.agents.latent.vae import load_vae

            self._vae = load_vae(self.weights)
        return self._vae

    def learn(
        self,
        env_or_id: EnvOrId,
        budget: BudgetLike,
        seed: int = 0,
        callback: CallbackLike = None,
    ) -> SearchPolicy:
        """Search the latent space within ``budget``; return the best program's policy.

        Args:
            env_or_id: A Karel env or id.
            budget: Program evaluations by default (see ``Budget.coerce``).
            seed: Seeds every random choice.
            callback: Receives ``on_start``/``on_evaluation``/``on_end`` records.
        """
        import torch

        b = Budget.coerce(budget)
        settings = self.settings_for(env_or_id)
        gen, _ = make_rngs(seed)
        vae = self.vae
        info = RunInfo(self.name, env_id_of(env_or_id), int(seed), b)
        monitor = RunMonitor(b, callback, info, self.target_return)
        evaluator = ProgramEvaluator(
            self.language.scorer(env_or_id), monitor, self.language.key
        )
        n_elite = max(1, int(settings.population * settings.elite_rate))
        dim = vae.config.latent
        monitor.start()
        with torch.no_grad():
            pop = gen.standard_normal((settings.population, dim))
            sigma = settings.sigma
            best_elite_mean = float("-inf")
            since_improved = stale = 0
            while not monitor.exhausted():
                before = monitor.evaluations
                programs = vae.decode(torch.as_tensor(pop, dtype=torch.float32))
                rewards = np.full(len(programs), float("-inf"))
                for i, program in enumerate(programs):
                    rewards[i] = evaluator.evaluate(program)
                    if monitor.exhausted():
                        break
                if monitor.exhausted():
                    break
                order = np.argsort(-rewards, kind="stable")[:n_elite]
                elite = pop[order]
                elite_mean = float(rewards[order].mean())
                if elite_mean > best_elite_mean:
                    best_elite_mean, since_improved = elite_mean, 0
                else:
                    since_improved += 1
                stale = stale + 1 if monitor.evaluations == before else 0
                restart = (
                    self.restart_timeout > 0 and since_improved >= self.restart_timeout
                ) or stale >= _MAX_STALE_GENERATIONS
                if restart:
                    pop = gen.standard_normal((settings.population, dim))
                    sigma = settings.sigma
                    best_elite_mean = float("-inf")
                    since_improved = stale = 0
                    continue
                noise = gen.standard_normal((settings.population, dim))
                if self.reduce_to_mean:
                    pop = elite.mean(axis=0) + sigma * noise
                else:
                    parents = gen.integers(0, n_elite, settings.population)
                    pop = elite[parents] + sigma * noise
                if settings.exp_decay:
                    sigma = max(_SIGMA_FLOOR, sigma * _DECAY)
        final = monitor.end()
        return SearchPolicy(self.language, monitor.best_object, final)


class CEM(LatentCEM):
    """InnateCoder's CEM baseline: LEAPS CEM with the reference's per-task rows.

    Paper: Trivedi et al., NeurIPS 2021 (LEAPS); the "CEM" column of Moraes et al.,
    2024. Population, elite rate, sigma and decay per task from ``CEM_SETTINGS``;
    children around the elite mean; no restarts.

    Args:
        **kwargs: Any ``LatentCEM`` argument, overriding the reference row.
    """

    name = "CEM"

    def __init__(self, **kwargs: Any) -> None:
        kwargs.setdefault("restart_timeout", 0)
        kwargs.setdefault("reduce_to_mean", True)
        super().__init__(**kwargs)


class CEBS(LatentCEM):
    """CEBS, the reference's other latent CEM: a wide elite, no mean, restarts.

    Paper: Trivedi et al., NeurIPS 2021 (LEAPS' CEM variants); prog_policies'
    ``sample_args/paper/CEBS``. Population 64, elite rate 0.25, restart after 5
    generations without elite improvement, children around individual elite vectors;
    sigma and its decay from the task's CEM row (the reference gives sigma per task;
    taking the decay from the same row is our reading).

    Args:
        **kwargs: Any ``LatentCEM`` argument.
    """

    name = "CEBS"

    def __init__(self, **kwargs: Any) -> None:
        kwargs.setdefault("population", 64)
        kwargs.setdefault("elite_rate", 0.25)
        kwargs.setdefault("restart_timeout", 5)
        kwargs.setdefault("reduce_to_mean", False)
        super().__init__(**kwargs)
