"""InnateCoder and its two option ablations, LISS-o and LISS-r.

All three are one mixed-neighbourhood hill climber that differs only in where its
options come from.

Paper: Moraes, Moraes, Lelis et al., "InnateCoder: Learning Programmatic Options with
Foundation Models", IJCAI 2024 (arXiv:2409.12415).
"""

from __future__ import annotations

import random
from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from innatecoder.agents.program_search import HillClimbingAgent, OptionPool
from innatecoder.agents.types import OptionSetReport
from innatecoder.dsl.karel.search import HAND_CORPUS, corpus_task
from innatecoder.dsl.search import SearchLanguage

__all__ = [
    "InnateCoder",
    "LISSOnline",
    "LISSRandom",
    "MixedNeighbourhoodAgent",
    "check_corpus_name",
    "check_model_programs",
    "corpus_task",
    "load_model_programs",
]


def load_model_programs(
    language: SearchLanguage, texts: Sequence[str], source: str
) -> tuple[list[Any], OptionSetReport]:
    """Parse model answers; rejects are counted with their reasons, never fatal.

    Returns:
        The distinct parsed programs in answer order, and a report (``kept`` and
        ``options`` not yet filled in).
    """
    if isinstance(texts, str) or not isinstance(texts, Iterable):
        raise TypeError(f"programs must be a list of program texts, got {texts!r}")
    texts = list(texts)
    for t in texts:
        if not isinstance(t, str):
            raise TypeError(f"programs must be strings, got {t!r}")
    programs, reasons = language.load(texts)
    distinct = list(dict.fromkeys(programs))
    counts = Counter(reasons).most_common()
    report = OptionSetReport(
        source=source,
        answers=len(texts),
        parsed=len(programs),
        rejected=len(reasons),
        reject_reasons=tuple(counts),
        distinct=len(distinct),
        kept=len(distinct),
        options=0,
    )
    return distinct, report


def check_model_programs(
    programs: Sequence[str] | None, corpus_variant: str
) -> list[str] | None:
    """Validate the model-program arguments of IC and FM; a list copy or None (corpus)."""
    if corpus_variant not in ("more", "less"):
        raise ValueError(
            f"corpus_variant must be 'more' or 'less', got {corpus_variant!r}"
        )
    if programs is not None and (
        isinstance(programs, str) or not isinstance(programs, Iterable)
    ):
        raise TypeError(f"programs must be a list of program texts, got {programs!r}")
    return None if programs is None else list(programs)


def check_corpus_name(language: SearchLanguage, corpus: str) -> str:
    """Validate a ``corpus=`` setting now, by the language's own rule.

    IC, LISS-r and FM call it in their constructors (``SearchLanguage.check_corpus``).
    """
    return language.check_corpus(corpus)


class MixedNeighbourhoodAgent(HillClimbingAgent):
    """Hill climbing whose neighbours mix syntax and semantic mutations.

    A neighbour is, with probability ``epsilon``, the reference syntax mutation;
    otherwise a semantic one: a random non-root node is replaced by a random option of a
    type that may fill its slot (same neighbour limits as SHC). With an empty option set
    (or no option fitting) the syntax mutation is used.

    Args:
        epsilon: Probability of a syntax mutation (paper 0.4; reference code 0.2).
        grow_options: Add the sub-programs of every accepted (improving) program to the
            option set, as the reference code does. Off by default.
        behaviour_filter: Keep one program per distinct behaviour before extracting
            options (the reference's filter on generated states).
        filter_states: Probe states of the filter (reference 32).
        option_weighting: ``"distinct"`` (default: each distinct sub-program is one
            option) or ``"occurrences"`` (every node occurrence, as the reference, so
            frequent sub-programs are drawn more often).
        **kwargs: ``k``, ``best_of_k`` and the ``ProgramSearchAgent`` arguments.
    """

    name = "MixedNeighbourhood"

    def __init__(
        self,
        *,
        epsilon: float = 0.4,
        grow_options: bool = False,
        behaviour_filter: bool = True,
        filter_states: int = 32,
        option_weighting: str = "distinct",
        **kwargs: Any,
    ) -> None:
        super().__init__(**kwargs)
        if option_weighting not in OptionPool.WEIGHTINGS:
            raise ValueError(
                f"option_weighting must be one of {OptionPool.WEIGHTINGS}, "
                f"got {option_weighting!r}"
            )
        self.option_weighting = option_weighting
        if isinstance(epsilon, bool) or not isinstance(epsilon, int | float):
            raise TypeError(f"epsilon must be a number in [0, 1], got {epsilon!r}")
        if not 0.0 <= epsilon <= 1.0:
            raise ValueError(f"epsilon must be in [0, 1], got {epsilon!r}")
        if isinstance(filter_states, bool) or not isinstance(filter_states, int):
            raise TypeError(f"filter_states must be an int, got {filter_states!r}")
        if filter_states < 1:
            raise ValueError(f"filter_states must be positive, got {filter_states!r}")
        self.epsilon = float(epsilon)
        self.grow_options = bool(grow_options)
        self.behaviour_filter = bool(behaviour_filter)
        self.filter_states = filter_states
        self.pool = OptionPool(self.language, option_weighting)
        #: How the last run's option set was built (set by ``learn``).
        self.option_report: OptionSetReport | None = None

    # Option set --------------------------------------------------------------------
    def _filter(self, programs: list[Any], rng: random.Random) -> list[Any]:
        """One program per behaviour on generated states (the reference's filter)."""
        if not self.behaviour_filter or len(programs) < 2:
            return programs
        from innatecoder.dsl.signatures import dedupe_by_behaviour

        language = self.language
        states = language.behaviour_states(rng, self.filter_states, programs)
        return dedupe_by_behaviour(
            programs, states, language.tracer(), language.filter_mode
        )

    def _build_options(
        self, programs: list[Any], report: OptionSetReport, rng: random.Random
    ) -> None:
        kept = self._filter(programs, rng)
        self.pool = OptionPool(self.language, self.option_weighting)
        self.pool.add(kept)
        self.option_report = OptionSetReport(
            **{**report.__dict__, "kept": len(kept), "options": len(self.pool)}
        )

    # Neighbourhood -----------------------------------------------------------------
    def _neighbour(self, program: Any, rng: random.Random) -> Any:
        if rng.random() >= self.epsilon and len(self.pool):
            semantic = self.pool.mutate(program, rng)
            if semantic is not None:
                return semantic
        return self.language.mutate(program, rng)

    def _accepted(self, program: Any, mean_return: float) -> None:
        if self.grow_options:
            self.pool.add([program])


class InnateCoder(MixedNeighbourhoodAgent):
    """InnateCoder: hill climbing with options harvested from a foundation model.

    Paper: Moraes et al., "InnateCoder: Learning Programmatic Options with Foundation
    Models", IJCAI 2024.

    The model's answers are parsed (rejects counted in ``option_report``, never fatal),
    filtered by behaviour (on each of ``filter_states`` generated states a program is
    dropped if it emits the same actions as one kept before, as the reference does), and
    every typed sub-program of the survivors becomes an option of the mixed
    neighbourhood (see ``MixedNeighbourhoodAgent``).

    Args:
        programs: The model's answers (raw text, either syntax). ``None``: the bundled
            corpus for the task (``SearchLanguage.model_answers``).
        corpus: Which bundled corpus, with ``programs=None``: ``"hand"`` (the
            hand-written answers) or the name of a corpus folder
            (``agents/foundation/corpus/<name>/``, e.g. a recorded model's answers).
        corpus_variant: ``"more"`` or ``"less"`` information prompt, with ``programs=None``.
        **kwargs: ``epsilon`` (0.4), ``grow_options`` (off), ``behaviour_filter``,
            ``filter_states``, ``k`` (250), ``best_of_k`` and the ``ProgramSearchAgent``
            arguments (``language`` among them).
    """

    name = "InnateCoder"

    def __init__(
        self,
        programs: Sequence[str] | None = None,
        *,
        corpus: str = HAND_CORPUS,
        corpus_variant: str = "more",
        **kwargs: Any,
    ) -> None:
        super().__init__(**kwargs)
        self.programs = check_model_programs(programs, corpus_variant)
        self.corpus = check_corpus_name(self.language, corpus)
        self.corpus_variant = corpus_variant

    def _texts(self, env_or_id: Any) -> tuple[list[str], str]:
        if self.programs is not None:
            return self.programs, "given"
        return self.language.model_answers(env_or_id, self.corpus, self.corpus_variant)

    def _prepare(
        self, env_or_id: Any, rng: random.Random, gen: np.random.Generator
    ) -> None:
        texts, source = self._texts(env_or_id)
        programs, report = load_model_programs(self.language, texts, source)
        self._build_options(programs, report, rng)


class LISSOnline(MixedNeighbourhoodAgent):
    """LISS-o: the same search with no foundation model, options learned online.

    Paper: Moraes et al., IJCAI 2024 (ablation "LISS-o").

    The option set starts empty (so the first climb uses syntax mutations only) and
    grows with every sub-program of the best program of each completed hill-climbing
    run (each local optimum before a restart).

    Args:
        **kwargs: As ``MixedNeighbourhoodAgent``.
    """

    name = "LISS-o"

    def _prepare(
        self, env_or_id: Any, rng: random.Random, gen: np.random.Generator
    ) -> None:
        self.pool = OptionPool(self.language, self.option_weighting)
        self.option_report = OptionSetReport("online", 0, 0, 0, (), 0, 0, 0)

    def _local_optimum(self, program: Any, mean_return: float) -> None:
        self.pool.add([program])
        r = self.option_report
        if r is not None:
            self.option_report = replace(
                r, distinct=r.distinct + 1, kept=r.kept + 1, options=len(self.pool)
            )


class LISSRandom(MixedNeighbourhoodAgent):
    """LISS-r: options from programs sampled from the grammar instead of a model.

    Paper: Moraes et al., IJCAI 2024 (ablation "LISS-r").

    Samples as many programs as InnateCoder has model programs (``n_programs``, or the
    number of parsed programs in the bundled corpus of the env's task), each within the
    neighbour limits, then filters and extracts options exactly as InnateCoder does.

    Args:
        n_programs: How many programs to sample (``None``: as many as the corpus gives
            InnateCoder for this task).
        corpus: Bundled corpus whose size sets ``n_programs`` when it is ``None``
            (``"hand"`` or a corpus folder's name, as InnateCoder's).
        corpus_variant: Its prompt variant (``"more"`` or ``"less"``).
        **kwargs: As ``MixedNeighbourhoodAgent``.
    """

    name = "LISS-r"

    def __init__(
        self,
        *,
        n_programs: int | None = None,
        corpus: str = HAND_CORPUS,
        corpus_variant: str = "more",
        **kwargs: Any,
    ) -> None:
        super().__init__(**kwargs)
        if n_programs is not None and (
            isinstance(n_programs, bool)
            or not isinstance(n_programs, int)
            or n_programs < 1
        ):
            raise ValueError(
                f"n_programs must be a positive int or None, got {n_programs!r}"
            )
        if corpus_variant not in ("more", "less"):
            raise ValueError(
                f"corpus_variant must be 'more' or 'less', got {corpus_variant!r}"
            )
        self.n_programs = n_programs
        self.corpus = check_corpus_name(self.language, corpus)
        self.corpus_variant = corpus_variant

    def _count(self, env_or_id: Any) -> int:
        if self.n_programs is not None:
            return self.n_programs
        texts, _ = self.language.model_answers(
            env_or_id, self.corpus, self.corpus_variant
        )
        programs, _ = self.language.load(texts)
        return max(1, len(programs))

    def _prepare(
        self, env_or_id: Any, rng: random.Random, gen: np.random.Generator
    ) -> None:
        n = self._count(env_or_id)
        programs = [self.language.sample_capped(rng) for _ in range(n)]
        distinct = list(dict.fromkeys(programs))
        report = OptionSetReport(
            "grammar", n, n, 0, (), len(distinct), len(distinct), 0
        )
        self._build_options(distinct, report, rng)
