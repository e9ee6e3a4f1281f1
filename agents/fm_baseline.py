"""FM: the foundation model's own programs, evaluated as they are, no search.

Paper: Moraes et al., "InnateCoder: Learning Programmatic Options with Foundation
Models", IJCAI 2024 (baseline "FM").
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from innatecoder.agents.innatecoder import (
    check_corpus_name,
    check_model_programs,
    load_model_programs,
)
from innatecoder.agents.program_search import ProgramSearchAgent, RunContext
from innatecoder.agents.types import OptionSetReport
from innatecoder.dsl.karel.search import HAND_CORPUS

__all__ = ["FoundationModelBaseline"]


class FoundationModelBaseline(ProgramSearchAgent):
    """The best of the model's programs, each evaluated once, as written.

    Paper: Moraes et al., IJCAI 2024 (baseline "FM").

    The answers are parsed (rejects counted in ``option_report``), duplicates dropped,
    and the distinct programs evaluated in an order shuffled by the run's seed until the
    budget is spent, every program was evaluated, or one reaches ``target_return``.
    With a budget that covers them all, every seed gives the same final return. If no
    answer parses, ``learn`` raises ``ValueError`` (an empty set would score 0.0).

    Args:
        programs: The model's answers (raw text, either syntax). ``None``: the bundled
            corpus for the env's task.
        corpus: Which bundled corpus, with ``programs=None`` (``"hand"`` or a corpus
            folder's name, as InnateCoder's).
        corpus_variant: ``"more"`` or ``"less"`` information prompt, with ``programs=None``.
        **kwargs: ``language``, ``seeds``, ``make_kwargs``, ``target_return`` (see
            ``ProgramSearchAgent``).
    """

    name = "FM"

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
        self.option_report: OptionSetReport | None = None
        self._candidates: list[Any] = []

    def _prepare(self, env_or_id: Any, rng: Any, gen: Any) -> None:
        if self.programs is not None:
            texts, source = self.programs, "given"
        else:
            texts, source = self.language.model_answers(
                env_or_id, self.corpus, self.corpus_variant
            )
        programs, report = load_model_programs(self.language, texts, source)
        if (
            not programs
        ):  # an empty candidate list would score 0.0, looking like a result
            why = "; ".join(f"{r} (x{n})" for r, n in report.reject_reasons[:3])
            raise ValueError(
                f"FM has nothing to evaluate: none of the {report.answers} programs "
                f"({source}) parses" + (f": {why}" if why else "")
            )
        order = gen.permutation(len(programs)) if programs else []
        self._candidates = [programs[i] for i in order]
        self.option_report = report

    def _search(self, ctx: RunContext) -> None:
        for program in self._candidates:
            if ctx.monitor.exhausted():
                break
            ctx.evaluator.evaluate(program)
