"""Pruning an accepted program by what it did in its games (``clear()``, reference §6.5).

The usage comes from :class:`~innatecoder.dsl.microrts.interpreter.Usage`, recorded by
the program's bot while it played: which commands claimed a unit, and how often each
``if`` was true and false. Then:

- a command that never claimed a unit becomes ``e`` (Empty);
- ``e`` statements leave their sequence; a sequence left with none is ``e``;
- ``for(u){for(u){S}}`` collapses to ``for(u){S}``, and a loop over ``e`` is ``e``;
- an ``if`` whose branch never ran a used command is ``e``; an ``if`` never false is
  its body;
- an ``if-else`` never false is its then-branch, never true its else-branch; an unused
  branch of one is ``e``.

Difference from the reference: ``moveToUnit`` is pruned like every other command when
it never claimed a unit (the reference starts its flag at ``used = true``, so it is never
pruned, quirk m; an unused command changes nothing in the games that were seen).
"""

from __future__ import annotations

from innatecoder.dsl.ast import Node, Path
from innatecoder.dsl.microrts.interpreter import Usage
from innatecoder.dsl.microrts.language import MICRORTS_GRAMMAR, seq, statements

__all__ = ["prune"]

_G = MICRORTS_GRAMMAR
_EMPTY = _G.node("Empty")


def prune(program: Node, usage: Usage) -> Node:
    """``program`` without the parts ``usage`` shows were never used (a new tree).

    Raises:
        TypeError: ``usage`` is not a Usage.
    """
    if not isinstance(usage, Usage):
        raise TypeError(f"usage must be a Usage, got {usage!r}")
    if not isinstance(program, Node):
        raise TypeError(f"program must be a MicroLanguage tree, got {program!r}")
    return _prune(program, (), usage)


def _is_empty(node: Node) -> bool:
    return node.name == "Empty"


def _prune(node: Node, path: Path, usage: Usage) -> Node:
    name = node.name
    if name == "S_S":
        items = statements(node)
        kept = []
        for i, item in enumerate(items):
            item_path = (
                (*path, *([1] * i), 0) if i < len(items) - 1 else (*path, *([1] * i))
            )
            new = _prune(item, item_path, usage)
            if not _is_empty(new):
                kept.append(new)
        if not kept:
            return _EMPTY
        out = kept[-1]
        for item in reversed(kept[:-1]):
            out = seq(item, out)
        return out
    if name == "For_S":
        body = _prune(node.children[0], (*path, 0), usage)
        if _is_empty(body):
            return _EMPTY
        if body.name == "For_S":
            return body
        return _G.node("For_S", body)
    if name in ("If_B_then_S", "If_B_then_S_else_S"):
        true = usage.true.get(path, 0)
        false = usage.false.get(path, 0)
        then = _prune(node.children[1], (*path, 1), usage) if true else _EMPTY
        if name == "If_B_then_S":
            if _is_empty(then):
                return _EMPTY
            return then if not false else _G.node(name, node.children[0], then)
        other = _prune(node.children[2], (*path, 2), usage) if false else _EMPTY
        if not false:
            return then
        if not true:
            return other
        if _is_empty(then) and _is_empty(other):
            return _EMPTY
        return _G.node(name, node.children[0], then, other)
    if name == "Empty":
        return node
    # a command
    return node if path in usage.used else _EMPTY
