"""Random trees from a probabilistic grammar, under size limits the caller gives.

``grow`` follows prog_policies' ``fill_children_of_node``: children are drawn from the
slot's distribution, renormalised after removing depth-adding productions once the
current depth reaches ``max_depth`` and sequence productions once a chain would pass
``max_sequence`` statements. A sequence passes ``current_sequence + 1`` to its
children; any other node restarts the count at 1.
"""

from __future__ import annotations

from ._rng import RNGLike, as_rng
from .ast import Node
from .errors import GrammarError, MutationError
from .grammar import Grammar, Production, Slot

__all__ = ["grow", "sample_tree", "sample_program"]


def grow(
    grammar: Grammar,
    production: Production,
    rng: RNGLike,
    current_depth: int,
    current_sequence: int,
    max_depth: int,
    max_sequence: int,
) -> Node:
    """Build a node of ``production`` and fill its slots at random.

    Args:
        grammar: where the distributions come from.
        production: the node to build.
        rng: anything with ``random()``.
        current_depth: depth of this node, counted as the reference counts it.
        current_sequence: sequence count the reference passes down to this node.
        max_depth: no depth-adding child once ``current_depth >= max_depth``.
        max_sequence: cap on statements per chain.
    """
    kids = []
    is_seq = production.sequence
    allow_depth = current_depth < max_depth
    allow_seq = not (is_seq and current_sequence + 1 >= max_sequence)
    child_seq = current_sequence + 1 if is_seq else 1
    make = grammar.node_class
    for table in production.choices:
        dist = table[allow_depth][allow_seq]
        if dist is None:
            raise GrammarError(
                f"{production.name}: no production fits a child slot here"
            )
        child = dist.draw(rng.random())
        if child.slots:
            kids.append(
                grow(
                    grammar,
                    child,
                    rng,
                    current_depth + child.depth,
                    child_seq,
                    max_depth,
                    max_sequence,
                )
            )
        else:
            kids.append(make(child, (), check=False))
    return make(production, tuple(kids), check=False)


def sample_tree(
    grammar: Grammar,
    slot: Slot | str,
    rng: RNGLike | int,
    max_depth: int,
    max_sequence: int,
) -> Node:
    """A random sub-tree for ``slot``, grown the way the reference grows a mutation.

    The production is drawn from the slot's full distribution; its children are grown
    from ``current_depth=1, current_sequence=0`` with the given caps (Karel's reference
    SHC regrows with ``max_depth=2, max_sequence=4``).
    """
    rng = as_rng(rng)
    if isinstance(slot, str):
        slot = Slot(slot)
    production = grammar.choice(slot).draw(rng.random())
    if not production.slots:
        return grammar.node_class(production, (), check=False)
    return grow(grammar, production, rng, 1, 0, max_depth, max_sequence)


def sample_program(
    grammar: Grammar,
    rng: RNGLike | int,
    max_depth: int,
    max_sequence: int,
    max_tokens: int | None = None,
    max_tries: int = 100_000,
) -> Node:
    """A random whole program.

    The depth and sequence caps hold by construction; with ``max_tokens`` samples are
    drawn until one is within it. (Karel's reference SHC samples its initial and
    restart programs with depth 4, sequence 6 and no token cap.)

    Raises:
        ValueError: a cap is not positive.
        MutationError: no sample fitted ``max_tokens`` within ``max_tries`` draws.
    """
    for name, cap in (("max_depth", max_depth), ("max_sequence", max_sequence)):
        if not isinstance(cap, int) or cap < 1:
            raise ValueError(f"{name} must be a positive int, got {cap!r}")
    if max_tokens is not None and (not isinstance(max_tokens, int) or max_tokens < 1):
        raise ValueError(
            f"max_tokens must be a positive int or None, got {max_tokens!r}"
        )
    rng = as_rng(rng)
    start = grammar.start_production
    for _ in range(max_tries):
        tree = grow(grammar, start, rng, 1, 0, max_depth, max_sequence)
        if max_tokens is None or tree.tokens <= max_tokens:
            return tree
    raise MutationError(f"no program within {max_tokens} tokens in {max_tries} samples")
