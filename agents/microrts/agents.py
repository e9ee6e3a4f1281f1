"""The MicroRTS agents: SHC, InnateCoder, LISS-o, LISS-r with self-play, and FM.

Every agent learns on a map: ``agent.learn("NoWhereToRun9x8", budget, seed, callback)``
returns an :class:`~.policy.RTSPolicy`. A bare number as budget counts games played
(``Budget(500, "games")``); pairs (``"evaluations"``), cycles (``"steps"``) and seconds
work too. The four searchers are one self-play loop (2L by default, IBR or FP) that
differ only in their neighbourhood:

- SHC: the reference mutation (§6.2);
- InnateCoder: with probability ``epsilon`` (0.4) that mutation, else a library
  mutation over options from the foundation model's programs for the map;
- LISS-r: the same over options from as many random programs;
- LISS-o: the same over a library grown online from the programs the driver accepts.

Option set (IC, LISS-r): the answers are parsed tolerantly (what does not parse is
dropped and counted in :attr:`option_report`), duplicates dropped, then one program is
kept per distinct action signature on ``filter_states`` (500) states gathered by playing
those programs against each other on the map; the options are every distinct typed
sub-program of the kept programs, the whole programs included. Those rollout and probe
games are played before the run starts and are not counted in its curve.

Paper: Moraes et al., "InnateCoder: Learning Programmatic Options with Foundation
Models", IJCAI 2025; 2L: Moraes et al., "Choosing Well Your Opponents", IJCAI 2023.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from innatecoder.agents.callbacks import CallbackLike
from innatecoder.agents.innatecoder import load_model_programs
from innatecoder.agents.program_search import make_rngs
from innatecoder.agents.types import Budget, BudgetLike, OptionSetReport, RunInfo
from innatecoder.dsl.ast import Node
from innatecoder.dsl.errors import MutationError
from innatecoder.dsl.microrts.search import MicroLanguage

from .evaluation import Arena
from .options import OptionLibrary, distinct_behaviours
from .policy import RTSPolicy
from .run import SelfPlayMonitor, run_selfplay
from .selfplay import SELFPLAY, make_selfplay

__all__ = [
    "FoundationModelRTS",
    "InnateCoderRTS",
    "LISSOnlineRTS",
    "LISSRandomRTS",
    "SelfPlaySHC",
    "game_budget",
]


def game_budget(budget: BudgetLike) -> Budget:
    """A MicroRTS budget: a bare number (or number string) counts games."""
    if isinstance(budget, Budget | tuple):
        return Budget.coerce(budget)
    return Budget.coerce(budget, "games")


def _map_name(env_or_id: Any) -> str:
    if not isinstance(env_or_id, str) or not env_or_id:
        raise TypeError(
            "MicroRTS agents learn on a map: pass its name (e.g. 'NoWhereToRun9x8') "
            f"or an XML path, got {env_or_id!r}"
        )
    return env_or_id


def _check_texts(programs: Sequence[str] | None) -> list[str] | None:
    if programs is None:
        return None
    if isinstance(programs, str) or not isinstance(programs, Sequence):
        raise TypeError(f"programs must be a list of program texts, got {programs!r}")
    return list(programs)


class _RTSAgent:
    """Shared settings and the ``learn`` skeleton."""

    name = "RTS"

    def __init__(
        self,
        *,
        selfplay: str = "2l",
        corpus: str = "hand",
        programs: Sequence[str] | None = None,
        max_cycles: int | None = None,
    ) -> None:
        if selfplay not in SELFPLAY:
            raise ValueError(f"selfplay must be one of {SELFPLAY}, got {selfplay!r}")
        if not isinstance(corpus, str):
            raise TypeError(f"corpus must be a corpus name, got {corpus!r}")
        self.selfplay = selfplay
        self.corpus = corpus
        self.programs = _check_texts(programs)
        self.max_cycles = max_cycles
        self.option_report: OptionSetReport | None = None

    def _model_programs(self, language: MicroLanguage) -> list[Node]:
        """The model's distinct programs for the map (``programs=`` or the corpus)."""
        if self.programs is not None:
            texts, source = self.programs, "given"
        else:
            texts, source = language.model_answers(language.map_name, self.corpus)
        programs, report = load_model_programs(language, texts, source)
        self.option_report = report
        return programs

    def learn(
        self,
        env_or_id: str,
        budget: BudgetLike,
        seed: int = 0,
        callback: CallbackLike = None,
    ) -> RTSPolicy:
        """Learn on map ``env_or_id`` within ``budget``; the final program as a policy.

        Args:
            env_or_id: A map name (``"NoWhereToRun9x8"``) or a MicroRTS XML map path.
            budget: Games by default (see :func:`game_budget`).
            seed: Seeds every random choice: same seed, same curve (with a budget not
                in seconds).
            callback: Receives ``on_start``/``on_evaluation``/``on_end`` records.
        """
        map_name = _map_name(env_or_id)
        b = game_budget(budget)
        _, rng = make_rngs(seed)
        arena = Arena(map_name, max_cycles=self.max_cycles, seed=int(seed))
        language = MicroLanguage(map_name, max_cycles=arena.max_cycles)
        info = RunInfo(self.name, map_name, int(seed), b)
        monitor = SelfPlayMonitor(b, callback, info, arena.counters)
        self._prepare(language, rng)
        monitor.start()
        program = self._search(language, arena, monitor, rng)
        return RTSPolicy(program, final=monitor.last_final)

    def _prepare(self, language: MicroLanguage, rng: random.Random) -> None:
        """Build what the search needs before the clock starts."""

    def _search(
        self,
        language: MicroLanguage,
        arena: Arena,
        monitor: SelfPlayMonitor,
        rng: random.Random,
    ) -> Node:
        raise NotImplementedError


class SelfPlaySHC(_RTSAgent):
    """Self-play hill climbing with the reference mutation (the paper's SHC / 2L).

    Args:
        selfplay: ``"2l"`` (default), ``"ibr"`` or ``"fp"``.
        corpus: Unused by SHC (kept so every MicroRTS agent takes the same settings).
        programs: Unused by SHC.
        climb_budget: Each hill climb's budget, games by default (the reference gives
            each climb 2000 seconds; a game count keeps seeded runs reproducible).
        chain: Mutations per climb round (reference 1000).
        max_cycles: Draw limit of the games (the map height's by default).
    """

    name = "SHC"

    def __init__(
        self,
        *,
        selfplay: str = "2l",
        corpus: str = "hand",
        programs: Sequence[str] | None = None,
        climb_budget: BudgetLike = 1000,
        chain: int = 1000,
        max_cycles: int | None = None,
    ) -> None:
        super().__init__(
            selfplay=selfplay, corpus=corpus, programs=programs, max_cycles=max_cycles
        )
        self.climb_budget = game_budget(climb_budget)
        if isinstance(chain, bool) or not isinstance(chain, int) or chain < 1:
            raise ValueError(f"chain must be a positive int, got {chain!r}")
        self.chain = chain

    def _neighbour(self, language: MicroLanguage) -> Any:
        return language.mutate

    def _on_accept(self, program: Node) -> None:
        """Hook: a program the driver accepted."""

    def _search(
        self,
        language: MicroLanguage,
        arena: Arena,
        monitor: SelfPlayMonitor,
        rng: random.Random,
    ) -> Node:
        driver = make_selfplay(self.selfplay, arena)
        run_selfplay(
            driver,
            self._neighbour(language),
            rng,
            monitor,
            self.climb_budget,
            self.chain,
            self._on_accept,
        )
        monitor.finish(driver)
        return driver.output()


class _MixedAgent(SelfPlaySHC):
    """Self-play over the mixed neighbourhood: syntax with ``epsilon``, else library.

    Args:
        epsilon: Probability of the reference mutation (paper 0.4).
        filter_states: Probe states of the action-signature filter (300–700 in the
            paper's description; 500 here).
        **kwargs: See :class:`SelfPlaySHC`.
    """

    def __init__(
        self, *, epsilon: float = 0.4, filter_states: int = 500, **kwargs: Any
    ) -> None:
        super().__init__(**kwargs)
        if isinstance(epsilon, bool) or not isinstance(epsilon, int | float):
            raise TypeError(f"epsilon must be a number, got {epsilon!r}")
        if not 0.0 <= epsilon <= 1.0:
            raise ValueError(f"epsilon must be in [0, 1], got {epsilon!r}")
        if (
            isinstance(filter_states, bool)
            or not isinstance(filter_states, int)
            or filter_states < 1
        ):
            raise ValueError(
                f"filter_states must be a positive int, got {filter_states!r}"
            )
        self.epsilon = float(epsilon)
        self.filter_states = filter_states
        self.library: OptionLibrary | None = None

    def _options_from(
        self, language: MicroLanguage, programs: list[Node], rng: random.Random
    ) -> int:
        """Filter ``programs`` by action signature, put their sub-programs in the library."""
        self.library = OptionLibrary(language)
        if not programs:
            return 0
        states = language.behaviour_states(rng, self.filter_states, programs)
        kept = distinct_behaviours(programs, states, language.tracer())
        self.library.add(kept)
        return len(kept)

    def _neighbour(self, language: MicroLanguage) -> Any:
        epsilon = self.epsilon

        def neighbour(program: Node, rng: random.Random) -> Node:
            library = self.library
            if library is not None and len(library) and rng.random() >= epsilon:
                try:
                    return library.mutate(program, rng)
                except MutationError:
                    pass
            return language.mutate(program, rng)

        return neighbour

    def _report(self, kept: int) -> None:
        r = self.option_report
        if r is not None:
            self.option_report = replace(r, kept=kept, options=len(self.library or ()))


class InnateCoderRTS(_MixedAgent):
    """InnateCoder: options from the foundation model's programs for the map.

    Args:
        programs: The model's answers (raw text); ``None``: the bundled corpus.
        corpus: Which bundled corpus (``"hand"``: the hand-written one).
        **kwargs: ``epsilon``, ``filter_states`` and the :class:`SelfPlaySHC` settings.
    """

    name = "InnateCoder"

    def _prepare(self, language: MicroLanguage, rng: random.Random) -> None:
        programs = self._model_programs(language)
        self._report(self._options_from(language, programs, rng))


class LISSRandomRTS(_MixedAgent):
    """LISS-r: options from as many random programs (§6.1) as the model's set has."""

    name = "LISS-r"

    def _prepare(self, language: MicroLanguage, rng: random.Random) -> None:
        n = len(self._model_programs(language))
        randoms = list(dict.fromkeys(language.sample(rng) for _ in range(n)))
        self.option_report = OptionSetReport("grammar", n, n, 0, (), len(randoms), 0, 0)
        self._report(self._options_from(language, randoms, rng))


class LISSOnlineRTS(_MixedAgent):
    """LISS-o: a library grown from the programs the self-play driver accepts."""

    name = "LISS-o"

    def _prepare(self, language: MicroLanguage, rng: random.Random) -> None:
        self.library = OptionLibrary(language)
        self.option_report = OptionSetReport("online", 0, 0, 0, (), 0, 0, 0)

    def _on_accept(self, program: Node) -> None:
        if self.library is not None:
            self.library.add([program])


class FoundationModelRTS(_RTSAgent):
    """FM: the best of the model's programs for the map, no search.

    "Best" is decided by a round robin among the distinct parsed programs: every pair
    plays both sides (the unordered pairs in rounds, so every program has played
    about as many games when the budget ends), and the output is the program with the
    highest mean result over its games so far (the first in answer order on ties).

    Args:
        selfplay: Accepted and checked for a uniform interface; FM plays no self-play.
        corpus: Which bundled corpus.
        programs: The model's answers; ``None``: the bundled corpus.
        max_cycles: Draw limit of the games.

    Raises:
        ValueError: (from ``learn``) no answer parses.
    """

    name = "FM"

    def _search(
        self,
        language: MicroLanguage,
        arena: Arena,
        monitor: SelfPlayMonitor,
        rng: random.Random,
    ) -> Node:
        programs = self._model_programs(language)
        if not programs:
            r = self.option_report
            why = (
                ""
                if r is None
                else "; ".join(f"{x} (x{n})" for x, n in r.reject_reasons[:3])
            )
            raise ValueError(
                "FM has nothing to evaluate: none of the programs parses"
                + (f": {why}" if why else "")
            )
        board = _RoundRobin(programs)
        n = len(programs)
        for k in range(1, n // 2 + 1):
            for i in range(n):
                j = (i + k) % n
                if k == n - k and i > j:
                    continue  # the opposite pairs of an even n come up twice
                if monitor.exhausted():
                    break
                g0, g1 = arena.pair(programs[i], programs[j])
                arena.counters.pairs += 1
                board.add(i, j, g0 + g1)
                monitor.report(board, (g0 + g1) / 2)
        monitor.finish(board)
        return board.output()


class _RoundRobin:
    """FM's scoreboard, shaped like a self-play driver for the monitor."""

    def __init__(self, programs: list[Node]) -> None:
        self.programs = programs
        self.points = [0.0] * len(programs)
        self.games = [0] * len(programs)
        self.omega = programs

    def add(self, i: int, j: int, total: float) -> None:
        self.points[i] += total
        self.points[j] += 2 - total
        self.games[i] += 2
        self.games[j] += 2

    def _means(self) -> list[float]:
        return [
            p / g if g else 0.5 for p, g in zip(self.points, self.games, strict=True)
        ]

    def output(self) -> Node:
        means = self._means()
        return self.programs[means.index(max(means))]

    def output_value(self) -> float:
        return max(self._means())
