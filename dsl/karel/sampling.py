"""Random Karel programs and the reference syntax mutation, on the Karel grammar."""

from __future__ import annotations

from .._rng import RNGLike
from ..mutation import Limits
from ..mutation import mutate as _mutate
from ..sampling import sample_program as _sample_program
from .language import KAREL_GRAMMAR, KarelNode

__all__ = [
    "MAX_DEPTH",
    "MAX_SEQUENCE",
    "MAX_TOKENS",
    "REGROW_DEPTH",
    "REGROW_SEQUENCE",
    "SEARCH_LIMITS",
    "sample_program",
    "mutate",
]

#: The reference search's size limits (karel-reference): depth 4, longest sequence 6,
#: 45 tokens. Random programs obey the first two; neighbours all three.
MAX_DEPTH = 4
MAX_SEQUENCE = 6
MAX_TOKENS = 45
#: Caps of the sub-tree the syntax mutation regrows in place of a node.
REGROW_DEPTH = 2
REGROW_SEQUENCE = 4

#: The limits every SHC neighbour must respect: depth 4, sequence 6, 45 tokens.
SEARCH_LIMITS = Limits(MAX_DEPTH, MAX_SEQUENCE, MAX_TOKENS)


def sample_program(
    rng: RNGLike | int,
    max_depth: int = MAX_DEPTH,
    max_sequence: int = MAX_SEQUENCE,
    max_tokens: int | None = None,
) -> KarelNode:
    """A random Karel program from the reference distribution.

    The defaults give the reference SHC's initial and restart programs (no token cap:
    about 38% exceed 45 tokens); ``max_tokens=45`` gives the capped variant of
    ``ProgrammaticSpace.initialize_individual``.

    Args:
        rng: ``random.Random``, ``numpy.random.Generator`` or an int seed.
        max_depth: depth cap (Program and each loop/branch count 1).
        max_sequence: most statements in one sequence.
        max_tokens: LEAPS token cap, or None.
    """
    return _sample_program(KAREL_GRAMMAR, rng, max_depth, max_sequence, max_tokens)  # type: ignore[return-value]


def mutate(
    program: KarelNode, rng: RNGLike | int, limits: Limits | None = None
) -> KarelNode:
    """The reference SHC neighbour of ``program`` (``program`` itself is unchanged).

    A uniformly chosen non-root node is replaced by a sub-tree regrown with depth 2 and
    sequence 4, until the whole program is within ``limits`` (default
    :data:`SEARCH_LIMITS`).
    """
    if not isinstance(program, KarelNode):
        raise TypeError(f"program must be a Karel tree, got {type(program).__name__}")
    return _mutate(  # type: ignore[return-value]
        program,
        rng,
        limits or SEARCH_LIMITS,
        regrow_depth=REGROW_DEPTH,
        regrow_sequence=REGROW_SEQUENCE,
        grammar=KAREL_GRAMMAR,
    )
