"""The reference syntax mutation (prog_policies' ``StochasticHillClimbing2``), on any grammar.

Pick a node uniformly among all nodes but the root, replace it with a fresh node drawn
from its slot's distribution (children regrown under the ``regrow_depth`` and
``regrow_sequence`` caps from depth 1), and keep the result only if the whole program
stays within the :class:`Limits`; otherwise start over from the original program.
Trees are immutable, so a try costs one regrown sub-tree plus the rebuilt root path.
The numbers are each language's (Karel's: regrow depth 2 and sequence 4, limits depth
4, sequence 6 and 45 tokens, in :mod:`innatecoder.dsl.karel.sampling`).
"""

from __future__ import annotations

from collections.abc import Callable

from ._rng import RNGLike, as_rng
from .ast import Node
from .errors import MutationError
from .grammar import Grammar
from .sampling import sample_tree

__all__ = ["Limits", "within_limits", "mutate", "mutate_with"]


class Limits:
    """Size limits a search program must respect (the reference's acceptance test).

    Args:
        max_depth: cap on :attr:`Node.depth`.
        max_sequence: cap on :attr:`Node.max_sequence`.
        max_tokens: cap on :attr:`Node.tokens` (None: no cap).
    """

    __slots__ = ("max_depth", "max_sequence", "max_tokens")

    def __init__(self, max_depth: int, max_sequence: int, max_tokens: int | None):
        for name, cap in (("max_depth", max_depth), ("max_sequence", max_sequence)):
            if not isinstance(cap, int) or cap < 1:
                raise ValueError(f"{name} must be a positive int, got {cap!r}")
        if max_tokens is not None and (
            not isinstance(max_tokens, int) or max_tokens < 1
        ):
            raise ValueError(
                f"max_tokens must be a positive int or None, got {max_tokens!r}"
            )
        self.max_depth = max_depth
        self.max_sequence = max_sequence
        self.max_tokens = max_tokens

    def __repr__(self) -> str:
        return (
            f"Limits(max_depth={self.max_depth}, max_sequence={self.max_sequence}, "
            f"max_tokens={self.max_tokens})"
        )


def within_limits(tree: Node, limits: Limits) -> bool:
    """Whether ``tree`` passes the reference's acceptance test under ``limits``."""
    return (
        tree.depth <= limits.max_depth
        and tree.max_sequence <= limits.max_sequence
        and (limits.max_tokens is None or tree.tokens <= limits.max_tokens)
    )


def mutate_with(
    tree: Node,
    rng: RNGLike | int,
    propose: Callable[[Node, tuple[int, ...], RNGLike], Node | None],
    limits: Limits,
    max_tries: int = 100_000,
) -> Node:
    """Replace one uniformly chosen non-root node with ``propose``'s sub-tree.

    The loop the reference uses for every kind of neighbour: choose a node, ask for a
    replacement, keep the tree if it is within ``limits``, else try again. ``propose``
    gets the tree, the path of the chosen node and the rng, and returns the new
    sub-tree (it must fit that slot) or None to skip this try.

    Raises:
        ValueError: the tree has no node besides the root.
        MutationError: nothing acceptable in ``max_tries`` tries.
    """
    rng = as_rng(rng)
    n = tree.n_nodes
    if n < 2:
        raise ValueError(f"cannot mutate a tree with no child nodes: {tree!r}")
    max_depth, max_seq, max_tok = (
        limits.max_depth,
        limits.max_sequence,
        limits.max_tokens,
    )
    total = tree.tokens
    for _ in range(max_tries):
        path = tree.locate(1 + int(rng.random() * (n - 1)))
        rest = total - tree.at(path).tokens
        if max_tok is not None and rest > max_tok:
            continue  # no replacement can bring the token count down far enough
        new = propose(tree, path, rng)
        if new is None or (max_tok is not None and rest + new.tokens > max_tok):
            continue
        out = tree.replace(path, new)
        if (
            out.depth <= max_depth
            and out.max_sequence <= max_seq
            and (max_tok is None or out.tokens <= max_tok)
        ):
            return out
    raise MutationError(f"no mutation of {tree!r} within {limits} in {max_tries} tries")


def mutate(
    tree: Node,
    rng: RNGLike | int,
    limits: Limits,
    *,
    regrow_depth: int,
    regrow_sequence: int,
    grammar: Grammar | None = None,
    max_tries: int = 100_000,
) -> Node:
    """The reference syntax mutation of ``tree`` (a new tree; ``tree`` is unchanged).

    Args:
        tree: the program to mutate.
        rng: ``random.Random``, numpy ``Generator`` or int seed.
        limits: acceptance limits of the whole mutated program.
        regrow_depth: depth cap for the regrown sub-tree (Karel's reference: 2).
        regrow_sequence: sequence cap for the regrown sub-tree (Karel's reference: 4).
        grammar: defaults to the grammar of the tree's productions.
        max_tries: give up after this many rejected tries.
    """
    grammar = grammar or tree.production.grammar
    if grammar is None:
        raise ValueError("tree has no grammar; pass grammar=")

    def propose(t: Node, path: tuple[int, ...], r: RNGLike) -> Node:
        return sample_tree(grammar, t.slot_at(path), r, regrow_depth, regrow_sequence)

    return mutate_with(tree, rng, propose, limits, max_tries)
