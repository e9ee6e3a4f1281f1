"""What a program search needs from a language: the :class:`SearchLanguage` protocol.

The search agents (SHC, InnateCoder, LISS-o, LISS-r, FM, and the self-play drivers)
are written against this protocol only, so one search serves every DSL. A language
binding supplies parsing and printing (``load``/``key``), random programs
(``sample``/``sample_capped``), the syntax mutation (``mutate``), typed sub-programs
and the node replacement a semantic mutation makes (``subprograms``, ``slot_options``,
``replace_node``), the behaviour signature InnateCoder filters options by
(``behaviour_states``/``tracer``), the bundled model answers and the names of their
corpora (``model_answers``/``check_corpus``), and
how a program is turned into a policy and scored (``policy``/``scorer``).

Nothing here assumes an environment: a Karel evaluation is the mean return over fixed
initial states, a MicroRTS one the score of games against opponents; both come back as
a :class:`Score`. Karel's binding is :class:`innatecoder.dsl.karel.search.KarelLanguage`.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

__all__ = ["Proposal", "Score", "Scorer", "SearchLanguage", "Tracer"]


@dataclass(frozen=True)
class Score:
    """The outcome of scoring one program.

    Attributes:
        value: What the search maximises (Karel: mean return over the initial states;
            MicroRTS: mean game score, 1 win, 0.5 draw, 0 loss).
        episodes: Episodes or games played for it (counted in the learning curve).
        steps: Env steps or game cycles over those episodes.
    """

    value: float
    episodes: int
    steps: int


#: Scores a program on the task a :meth:`SearchLanguage.scorer` was built for.
Scorer = Callable[[Any], Score]

#: ``tracer(program, state)``: the program's behaviour on a probe state (hashable).
Tracer = Callable[[Any, Any], Hashable]

#: ``propose(slot, current, rng)``: a sub-program for ``slot`` in place of ``current``,
#: or ``None`` to skip this try (see :meth:`SearchLanguage.replace_node`).
Proposal = Callable[[Hashable, Any, random.Random], Any]


@runtime_checkable
class SearchLanguage(Protocol):
    """A DSL as the search agents use it.

    Programs are immutable and hashable; equal programs have equal ``key``. Every
    method that draws at random takes the run's ``random.Random``, so a run is
    reproducible from its seed. Errors in model text are never fatal: ``load`` reports
    them as reasons.

    Attributes:
        name: Short name of the language (``"karel"``, ``"microrts"``), for messages.
        filter_mode: How InnateCoder's behaviour filter compares traces:
            ``"every_state"`` (drop a program that acts like a kept one on any probe
            state, Karel's reference) or ``"signature"`` (drop it only if it acts the
            same on all of them); see :func:`innatecoder.dsl.dedupe_by_behaviour`.
    """

    name: str
    filter_mode: str

    # Parsing and printing ----------------------------------------------------------
    def load(self, texts: Sequence[str]) -> tuple[list[Any], list[str]]:
        """Parse model answers: the programs that parse, and one short reason per reject."""
        ...

    def key(self, program: Any) -> str:
        """Canonical text of ``program``: the evaluation cache key and the curve's record."""
        ...

    # Random programs and the syntax neighbourhood ----------------------------------
    def sample(self, rng: random.Random) -> Any:
        """A random program: the search's initial and restart programs."""
        ...

    def sample_capped(self, rng: random.Random) -> Any:
        """A random program within the neighbour limits (LISS-r's option sources)."""
        ...

    def mutate(self, program: Any, rng: random.Random) -> Any:
        """One syntax-mutation neighbour of ``program`` (``program`` is unchanged)."""
        ...

    # Typed sub-programs and the semantic neighbourhood -----------------------------
    def subprograms(self, program: Any) -> Iterable[tuple[Hashable, Any]]:
        """Every sub-program of ``program`` but the whole, with its type, in pre-order.

        Repeats are kept (an option pool weighting by occurrence counts them).
        """
        ...

    def slot_options(
        self, groups: Mapping[Hashable, Sequence[Any]], slot: Hashable
    ) -> list[Any]:
        """The sub-programs of ``groups`` (``{type: [sub-program, ...]}``) that fit ``slot``."""
        ...

    def replace_node(
        self, program: Any, rng: random.Random, propose: Proposal, max_tries: int
    ) -> Any:
        """A copy of ``program`` with one random node replaced by ``propose``'s choice.

        The language picks the node, calls ``propose(slot, node, rng)`` and keeps the
        result only if it is within the neighbour limits; it tries again (a fresh node)
        when ``propose`` returns ``None`` or the result is too large.

        Raises:
            MutationError: nothing acceptable within ``max_tries`` tries.
            ValueError: ``program`` has no node that can be replaced.
        """
        ...

    # Behaviour signature (InnateCoder's option filter) ------------------------------
    def behaviour_states(
        self, rng: random.Random, n: int, programs: Sequence[Any] = ()
    ) -> list[Any]:
        """``n`` probe states for the filter.

        ``programs`` are the candidates being filtered, for languages whose probe
        states are gathered by running them (MicroRTS); Karel ignores them.
        """
        ...

    def tracer(self) -> Tracer:
        """A function giving a program's behaviour on a probe state (hashable)."""
        ...

    # Model answers -----------------------------------------------------------------
    def check_corpus(self, corpus: str) -> str:
        """Return ``corpus`` if this language can read answers from it.

        The agents call it in their constructors, so a bad ``corpus=`` fails before a
        run starts rather than when the answers are first read.

        Raises:
            TypeError: ``corpus`` is not a corpus name (a non-empty string).
            ValueError: no such corpus; the message lists what exists.
        """
        ...

    def model_answers(
        self, task: Any, corpus: str = "hand", variant: str = "more"
    ) -> tuple[list[str], str]:
        """The bundled foundation-model answers for ``task``, and a label of their source.

        Args:
            task: What the search runs on (a Karel env or id, a MicroRTS map).
            corpus: Which bundled corpus (``"hand"``: the hand-written one).
            variant: Which prompt's answers (``"more"`` or ``"less"`` information).

        Raises:
            ValueError: no such corpus, or none for ``task``; the message lists what exists.
        """
        ...

    # Policies and evaluation -------------------------------------------------------
    def policy(self, program: Any) -> Any:
        """A fresh policy running ``program`` (what a search returns to its caller)."""
        ...

    def scorer(self, task: Any) -> Scorer:
        """A function scoring programs on ``task``; it may keep an env between calls.

        ``task`` is whatever the language evaluates on: a Karel env or env id, a
        MicroRTS map with its opponents. Evaluation settings (initial states, opponents,
        game lengths) belong to the language object, not to this call.
        """
        ...
