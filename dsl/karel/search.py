"""The Karel DSL as the search agents use it: :class:`KarelLanguage`.

Karel's binding of :class:`innatecoder.dsl.search.SearchLanguage`: the reference's
sampling and syntax mutation with Karel's limits (:mod:`.sampling`), typed sub-programs
on the Karel grammar, the reference's behaviour filter (:mod:`.behaviour`), the bundled
model answers of the foundation-model layer, and evaluation as the mean return over
fixed initial states through :class:`~innatecoder.dsl.karel.evaluation.Evaluator`.

>>> lang = KarelLanguage()
>>> programs, reasons = lang.load(["run { move; turnLeft }", "run { fly }"])
>>> lang.key(programs[0]), len(reasons)
('DEF run m( move turnLeft m)', 1)
>>> lang.limits
Limits(max_depth=4, max_sequence=6, max_tokens=45)
"""

from __future__ import annotations

import random
import re
from collections.abc import Hashable, Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from ..ast import Node
from ..mutation import Limits, mutate, mutate_with
from ..sampling import sample_program
from ..search import Proposal, Score, Scorer, Tracer
from ..subprograms import options_for_slot
from .behaviour import PROBE_MAX_CALLS, behaviour_trace, random_states
from .evaluation import Evaluator
from .language import KAREL_GRAMMAR
from .loading import load_programs
from .policy import ProgramPolicy
from .sampling import MAX_DEPTH, MAX_SEQUENCE, MAX_TOKENS, REGROW_DEPTH, REGROW_SEQUENCE

__all__ = [
    "DEFAULT_SEEDS",
    "HAND_CORPUS",
    "KarelLanguage",
    "check_corpus",
    "corpus_task",
    "karel_corpora",
    "normalise_seeds",
]

#: The reference's fixed initial states: task seeds 0..15.
DEFAULT_SEEDS: tuple[int, ...] = tuple(range(16))

#: Name of the hand-written corpus (``agents/foundation/corpus/<Task>.jsonl``).
HAND_CORPUS = "hand"


def normalise_seeds(seeds: Iterable[int]) -> tuple[int, ...]:
    """Check a list of initial-state seeds and return it as a tuple."""
    out = tuple(seeds)
    if not out:
        raise ValueError("seeds must name at least one initial state")
    for s in out:
        if isinstance(s, bool) or not isinstance(s, int) or s < 0:
            raise ValueError(f"seeds must be non-negative ints, got {s!r}")
    return out


def corpus_task(env_or_id: Any) -> str:
    """The corpus task of a Karel env (dense StairClimber/Maze use the Sparse prompts)."""
    from innatecoder.agents.base import karel_task_of
    from innatecoder.agents.foundation import TASKS

    task = karel_task_of(env_or_id)
    if task in TASKS:
        return task
    if f"{task}Sparse" in TASKS:
        return f"{task}Sparse"
    raise ValueError(
        f"no bundled corpus for Karel task {task!r} (corpus tasks: {', '.join(TASKS)}); "
        "pass programs= (or --options-file)"
    )


def _corpus_dir() -> Path:
    from innatecoder.agents.foundation.corpus import CORPUS_DIR

    return CORPUS_DIR


def karel_corpora() -> tuple[str, ...]:
    """Names of the bundled Karel corpora: ``"hand"``, then every folder of task files.

    A named corpus is a folder ``agents/foundation/corpus/<name>/`` holding
    ``<Task>.jsonl`` recordings for at least one of the paper's Karel tasks.
    """
    from innatecoder.agents.foundation import TASKS

    root = _corpus_dir()
    named = sorted(
        d.name
        for d in root.iterdir()
        if d.is_dir() and any((d / f"{t}.jsonl").is_file() for t in TASKS)
    )
    return (HAND_CORPUS, *named)


def check_corpus(corpus: str) -> str:
    """Return ``corpus`` if it names a bundled Karel corpus; else a ValueError listing them."""
    if not isinstance(corpus, str):
        raise TypeError(f"corpus must be a corpus name (a string), got {corpus!r}")
    names = karel_corpora()
    if corpus not in names:
        raise ValueError(
            f"unknown corpus {corpus!r}; the bundled Karel corpora are "
            f"{', '.join(map(repr, names))}"
        )
    return corpus


class KarelLanguage:
    """The Karel DSL as the search agents use it (a ``SearchLanguage``).

    Args:
        max_depth: Depth cap of random programs and neighbours (reference 4).
        max_sequence: Longest statement chain of random programs and neighbours
            (reference 6).
        max_tokens: Token cap of neighbours and LISS-r's sources (reference 45).
        restart_max_tokens: Token cap of initial and restart programs (reference: none).
        seeds: Initial states of an evaluation (reference: task seeds 0..15).
        make_kwargs: Passed to ``gymnasium.make`` when a scorer is built from an id.
        regrow_depth: Depth cap of the sub-tree a syntax mutation regrows (reference 2).
        regrow_sequence: Sequence cap of that sub-tree (reference 4).
    """

    name = "karel"
    #: The reference filter: a program acting like a kept one on any state is dropped.
    filter_mode = "every_state"

    def __init__(
        self,
        max_depth: int = MAX_DEPTH,
        max_sequence: int = MAX_SEQUENCE,
        max_tokens: int | None = MAX_TOKENS,
        restart_max_tokens: int | None = None,
        *,
        seeds: Iterable[int] = DEFAULT_SEEDS,
        make_kwargs: Mapping[str, Any] | None = None,
        regrow_depth: int = REGROW_DEPTH,
        regrow_sequence: int = REGROW_SEQUENCE,
    ) -> None:
        self.grammar = KAREL_GRAMMAR
        self.limits = Limits(max_depth, max_sequence, max_tokens)
        for what, cap in (
            ("regrow_depth", regrow_depth),
            ("regrow_sequence", regrow_sequence),
        ):
            if isinstance(cap, bool) or not isinstance(cap, int) or cap < 1:
                raise ValueError(f"{what} must be a positive int, got {cap!r}")
        if restart_max_tokens is not None and (
            isinstance(restart_max_tokens, bool)
            or not isinstance(restart_max_tokens, int)
            or restart_max_tokens < 1
        ):
            raise ValueError(
                "restart_max_tokens must be a positive int or None, "
                f"got {restart_max_tokens!r}"
            )
        self.max_depth = max_depth
        self.max_sequence = max_sequence
        self.restart_max_tokens = restart_max_tokens
        self.regrow_depth = regrow_depth
        self.regrow_sequence = regrow_sequence
        self.seeds = normalise_seeds(seeds)
        self.make_kwargs = dict(make_kwargs or {})

    # Parsing and printing ----------------------------------------------------------
    def load(self, texts: Sequence[str]) -> tuple[list[Node], list[str]]:
        """Parse model answers: the good programs, and one short reason per reject."""
        result = load_programs(list(texts))
        return list(result.programs), [_short_reason(r) for r in result.reasons]

    def key(self, program: Node) -> str:
        """Canonical text of a program (cache key and what curves record)."""
        return program.canonical()

    # Random programs and the syntax neighbourhood ----------------------------------
    def sample(self, rng: random.Random) -> Node:
        """A random program, as the reference's initial and restart samples."""
        return sample_program(
            self.grammar,
            rng,
            self.max_depth,
            self.max_sequence,
            self.restart_max_tokens,
        )

    def sample_capped(self, rng: random.Random) -> Node:
        """A random program within the neighbour limits (LISS-r's option sources)."""
        return sample_program(
            self.grammar, rng, self.max_depth, self.max_sequence, self.limits.max_tokens
        )

    def mutate(self, program: Node, rng: random.Random) -> Node:
        """The reference syntax mutation."""
        return mutate(
            program,
            rng,
            self.limits,
            regrow_depth=self.regrow_depth,
            regrow_sequence=self.regrow_sequence,
            grammar=self.grammar,
        )

    # Typed sub-programs and the semantic neighbourhood -----------------------------
    def subprograms(self, program: Node) -> Iterator[tuple[str, Node]]:
        """Every node but the root with its non-terminal type, in pre-order."""
        return ((node.type, node) for path, node in program.iter_nodes() if path)

    def slot_options(
        self, groups: Mapping[Hashable, Sequence[Node]], slot: Any
    ) -> list[Node]:
        """The sub-programs that may fill ``slot`` (type and exclusions checked)."""
        return options_for_slot(groups, self.grammar, slot)  # type: ignore[arg-type]

    def replace_node(
        self, program: Node, rng: random.Random, propose: Proposal, max_tries: int
    ) -> Node:
        """One uniformly chosen non-root node replaced by ``propose``'s choice (limits held)."""

        def fill(tree: Node, path: tuple[int, ...], r: Any) -> Node | None:
            return propose(tree.slot_at(path), tree.at(path), r)

        return mutate_with(program, rng, fill, self.limits, max_tries)

    # Behaviour signature -----------------------------------------------------------
    def behaviour_states(
        self, rng: random.Random, n: int, programs: Sequence[Any] = ()
    ) -> list[Any]:
        """The filter's probe states (the reference's random generator)."""
        return random_states(rng, n)

    def trace(self, program: Node, state: Any) -> tuple[int, ...]:
        """The actions ``program`` emits on a probe state (the filter's signature)."""
        return behaviour_trace(program, state)

    def tracer(self) -> Tracer:
        """``trace`` with one compiled probe policy per program, reused across states."""
        policies: dict[Node, ProgramPolicy] = {}

        def run(program: Node, state: Any) -> tuple[int, ...]:
            policy = policies.get(program)
            if policy is None:
                policy = policies[program] = ProgramPolicy(
                    program, PROBE_MAX_CALLS, backend="closure"
                )
            return behaviour_trace(policy, state)

        return run

    # Model answers -----------------------------------------------------------------
    def check_corpus(self, corpus: str) -> str:
        """Return ``corpus`` if it names a bundled Karel corpus (:func:`check_corpus`)."""
        return check_corpus(corpus)

    def model_answers(
        self, task: Any, corpus: str = HAND_CORPUS, variant: str = "more"
    ) -> tuple[list[str], str]:
        """The bundled answers for the env's task, and their source label.

        ``"hand"`` reads ``agents/foundation/corpus/<Task>.jsonl``; any other name
        ``agents/foundation/corpus/<name>/<Task>.jsonl``.
        """
        from innatecoder.agents.foundation import load_corpus
        from innatecoder.agents.foundation.prompts import check_variant
        from innatecoder.agents.foundation.recording import read_recording

        check_corpus(corpus)
        name = corpus_task(task)
        if corpus == HAND_CORPUS:
            return load_corpus(name, variant), f"corpus:{name}/{variant}"
        check_variant(variant)
        path = _corpus_dir() / corpus / f"{name}.jsonl"
        if not path.is_file():
            raise ValueError(
                f"corpus {corpus!r} has no answers for task {name!r} (no {path})"
            )
        answers = read_recording(path).select(task=name, variant=variant)
        return [a.answer for a in answers], f"corpus:{corpus}:{name}/{variant}"

    # Policies and evaluation -------------------------------------------------------
    def policy(self, program: Node) -> ProgramPolicy:
        """A fresh env policy running ``program``."""
        return ProgramPolicy(program)

    def scorer(self, task: Any) -> Scorer:
        """Mean return over ``seeds`` in the env ``task`` (an env or id), one env kept."""
        from innatecoder.agents.evaluation import make_env

        evaluator = Evaluator(make_env(task, self.make_kwargs), self.seeds)

        def run(program: Node) -> Score:
            result = evaluator(program)
            return Score(result.mean_return, result.episodes, result.steps)

        return run

    def __repr__(self) -> str:
        return (
            f"KarelLanguage({self.limits!r}, restart_max_tokens="
            f"{self.restart_max_tokens}, seeds={len(self.seeds)})"
        )


_POSITION = re.compile(r"^(?:entry \d+: )?line \d+, column \d+ \(at .*?\): ", re.S)
_GOT = re.compile(r",? got .*$", re.S)


def _short_reason(reason: str) -> str:
    """A parse error without its position and offending text, for counting."""
    return _GOT.sub("", _POSITION.sub("", reason)).strip() or reason
