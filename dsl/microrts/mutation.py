"""The reference's mutation operators (microlanguage-reference §6.2).

One mutation: list the mutable *sites* in pre-order, pick one uniformly, apply its
operator with a fresh budget uniform in 1..9. The sites are the reference's
``countNode`` list: every statement position (the reference's ``S`` wrapper), every
sequence, loop and ``if`` node, every command (its ``C`` wrapper) and command with
parameters, every boolean (its ``B`` wrapper) and boolean with parameters except
``is``, plus ``OpponentHasUnitInPlayerRange`` (whose operator changes nothing, as in
the reference). Operators:

- statement position: with probability 0.2 a fresh statement of the budget, else the
  old statement and a fresh one of ``budget // 2`` as a sequence, in either order;
- sequence: with probability 0.9 two fresh sides of ``budget // 2``, else its first
  statement and the rest swapped (the reference meant a swap but put both sides
  back, a no-op neighbour; we swap);
- loop, ``if``, ``if-else``: the whole node drawn afresh with the budget (§6.1);
- command / boolean wrapper: a fresh command / boolean;
- ``train``/``build``: one of the three parameters redrawn; ``attack``, ``harvest``
  and the one-number booleans: their parameter; ``moveToUnit`` and the ``(T, N)``
  booleans: both.

Sequences stay right-nested (:func:`~.language.seq`); the site count of a chain
does not depend on its nesting, so site probabilities are the reference's.

>>> import random
>>> from innatecoder.dsl.microrts import mutate, parse
>>> p = parse("for(Unit u){u.harvest(1)}")
>>> mutate(p, random.Random(1)) != p
True
"""

from __future__ import annotations

from typing import NamedTuple

from .._rng import RNGLike, as_rng
from ..ast import Node, Path
from ..errors import MutationError
from .language import BOOLEANS, COMMANDS, MICRORTS_GRAMMAR, seq
from .sampling import _statement, sample_boolean, sample_command, sample_parameter

__all__ = ["Site", "mutation_sites", "apply_site", "mutate", "MAX_MUTATION_BUDGET"]

#: Mutation budgets are drawn uniformly from ``1..MAX_MUTATION_BUDGET``.
MAX_MUTATION_BUDGET = 9

_G = MICRORTS_GRAMMAR
_COMPOUND = ("S_S", "For_S", "If_B_then_S", "If_B_then_S_else_S")
#: Parameter-less booleans the reference still lists as mutable (no-op operator).
_NOOP_LEAVES = frozenset({"OpponentHasUnitInPlayerRange"})


class Site(NamedTuple):
    """A mutable place: which operator (``kind``) applies to the node at ``path``.

    ``kind`` is ``"S"`` (a statement position), a compound production name
    (``S_S``, ``For_S``, ``If_B_then_S``, ``If_B_then_S_else_S``), ``"C"``, ``"B"``
    or ``"leaf"`` (a command's or boolean's parameters).
    """

    kind: str
    path: Path


def mutation_sites(tree: Node) -> list[Site]:
    """The reference's mutable sites of ``tree``, in pre-order."""
    sites = []
    for path, node in tree.iter_nodes():
        symbol = node.type
        name = node.name
        if symbol in ("S", "C"):
            sites.append(Site("S", path))
            if name in _COMPOUND:
                sites.append(Site(name, path))
            elif symbol == "C":
                sites.append(Site("C", path))
                if COMMANDS[name]:
                    sites.append(Site("leaf", path))
        elif symbol == "B":
            sites.append(Site("B", path))
            if (BOOLEANS[name] and name != "is_Type") or name in _NOOP_LEAVES:
                sites.append(Site("leaf", path))
    return sites


def _redraw(node: Node, rng: RNGLike, which: tuple[int, ...]) -> Node:
    kids = list(node.children)
    for i in which:
        kids[i] = sample_parameter(rng, node.production.slots[i].symbol)
    return _G.node(node.production, *kids)


def _operator(kind: str, node: Node, rng: RNGLike, budget: int) -> Node:
    if kind == "S":
        if rng.random() > 0.8:
            return _statement(rng, budget)
        new = _statement(rng, budget // 2)
        return seq(new, node) if rng.random() > 0.5 else seq(node, new)
    if kind == "S_S":
        if rng.random() < 0.9:
            first = _statement(rng, budget // 2)
            return seq(first, _statement(rng, budget // 2))
        return seq(node.children[1], node.children[0])
    if kind == "For_S":
        return _G.node(kind, _statement(rng, budget - 1))
    if kind == "If_B_then_S":
        return _G.node(kind, sample_boolean(rng), _statement(rng, budget - 2))
    if kind == "If_B_then_S_else_S":
        cond = sample_boolean(rng)
        then = _statement(rng, budget // 2 - 1)
        return _G.node(kind, cond, then, _statement(rng, budget // 2 - 1))
    if kind == "C":
        return sample_command(rng)
    if kind == "B":
        return sample_boolean(rng)
    n = len(node.children)
    if n == 3:  # train, build: one of the three
        return _redraw(node, rng, (int(rng.random() * 3),))
    return _redraw(node, rng, tuple(range(n)))


def _replace(tree: Node, path: Path, new: Node) -> Node:
    """``tree.replace`` that keeps sequences right-nested."""
    if path and path[-1] == 0 and new.name == "S_S":
        parent = tree.at(path[:-1])
        if parent.name == "S_S":
            return _replace(tree, path[:-1], seq(new, parent.children[1]))
    return tree.replace(path, new)


def apply_site(tree: Node, site: Site, rng: RNGLike | int, budget: int) -> Node:
    """``tree`` with ``site``'s operator applied (a new tree; ``tree`` is unchanged)."""
    rng = as_rng(rng)
    new = _operator(site.kind, tree.at(site.path), rng, budget)
    return _replace(tree, site.path, new)


def mutate(
    tree: Node,
    rng: RNGLike | int,
    budget: int | None = None,
    until_changed: bool = True,
    max_tries: int = 1000,
) -> Node:
    """One reference mutation of ``tree``.

    Args:
        tree: a MicroLanguage program (or any statement).
        rng: ``random.Random``, numpy ``Generator`` or an int seed.
        budget: the operator's budget; None draws it uniformly in 1..9 each try.
        until_changed: retry until the tree differs, as [LISS]'s search does
            (False: one try, possibly the same tree, as [LL]).
        max_tries: give up after this many unchanged tries.

    Raises:
        MutationError: no changed tree within ``max_tries`` tries.
    """
    rng = as_rng(rng)
    sites = mutation_sites(tree)
    if not sites:
        raise MutationError(f"nothing to mutate in {tree!r}")
    for _ in range(max_tries):
        site = sites[int(rng.random() * len(sites))]
        b = (
            budget
            if budget is not None
            else 1 + int(rng.random() * MAX_MUTATION_BUDGET)
        )
        out = apply_site(tree, site, rng, b)
        if not until_changed or out != tree:
            return out
    raise MutationError(f"no change to {tree!r} in {max_tries} mutations")
