"""innatecoder.dsl: domain-agnostic program machinery, one subpackage per language.

Core (any DSL): typed probabilistic grammars (:mod:`.grammar`), immutable trees
(:mod:`.ast`), random sampling (:mod:`.sampling`), the reference syntax mutation
(:mod:`.mutation`), the options that fit a slot (:mod:`.subprograms`) and behaviour
signatures (:mod:`.signatures`). Languages: :mod:`innatecoder.dsl.karel`.
"""

from .ast import Node, Path
from .errors import DSLError, GrammarError, MutationError, ParseError
from .grammar import Grammar, Production, Slot
from .mutation import Limits, mutate, mutate_with, within_limits
from .sampling import grow, sample_program, sample_tree
from .signatures import dedupe_by_behaviour, signature
from .subprograms import options_for_slot

__all__ = [
    "Node",
    "Path",
    "Grammar",
    "Production",
    "Slot",
    "DSLError",
    "GrammarError",
    "MutationError",
    "ParseError",
    "Limits",
    "within_limits",
    "mutate",
    "mutate_with",
    "grow",
    "sample_tree",
    "sample_program",
    "options_for_slot",
    "signature",
    "dedupe_by_behaviour",
]
