"""The Karel DSL: its typed grammar (karel-reference §3, §5) and its node class.

Types: ``program``, ``statement``, ``action`` (a kind of statement), ``condition``,
``perception`` (a kind of condition) and ``number``. Probabilities are
prog_policies' ``KarelDSL`` table; slot rules are its ``prod_rules``: a sequence's
first statement is not a sequence, and the condition of IFELSE and the operand of
``not`` are bare perceptions.
"""

from __future__ import annotations

from typing import Any

from ..ast import Node
from ..grammar import Grammar, Production, Slot

__all__ = [
    "ACTIONS",
    "PERCEPTIONS",
    "NUMBERS",
    "KAREL_GRAMMAR",
    "BRACE_SURFACE",
    "KarelNode",
    "Program",
]

#: Action names by env action code (the env's ``Discrete(5)`` order).
ACTIONS: tuple[str, ...] = ("move", "turnLeft", "turnRight", "pickMarker", "putMarker")
#: Perception names, by the code the compiler uses.
PERCEPTIONS: tuple[str, ...] = (
    "frontIsClear",
    "leftIsClear",
    "rightIsClear",
    "markersPresent",
    "noMarkersPresent",
)
#: The loop counts the grammar allows (``R=0`` skips the body).
NUMBERS: range = range(20)

_ACTION_WEIGHTS = {
    "move": 0.5,
    "turnLeft": 0.15,
    "turnRight": 0.15,
    "putMarker": 0.1,
    "pickMarker": 0.1,
}
_PERCEPTION_WEIGHTS = {
    "frontIsClear": 0.5,
    "leftIsClear": 0.15,
    "rightIsClear": 0.15,
    "markersPresent": 0.1,
    "noMarkersPresent": 0.1,
}

_STATEMENT = Slot("statement")
_CONDITION = Slot("condition")
_PERCEPTION = Slot("perception")


class KarelNode(Node):
    """A Karel syntax-tree node; the canonical string is the LEAPS token text."""

    __slots__ = ()

    def _render_canonical(self) -> str:
        from .printer import to_leaps

        return to_leaps(self)

    def to_leaps(self) -> str:
        """LEAPS token syntax (``DEF run m( ... m)`` for a whole program)."""
        return self.canonical()

    def to_brace(self, indent: int | None = None) -> str:
        """Brace syntax (``run { ... }``); ``indent`` spaces per level for multi-line."""
        from .printer import to_brace

        return to_brace(self, indent)

    def __str__(self) -> str:
        return self.canonical()

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (self.canonical(), self.type))


def _rebuild(text: str, symbol: str) -> KarelNode:
    from .parser import parse_fragment

    return parse_fragment(text, symbol)


#: A whole program is a :class:`KarelNode` whose type is ``"program"``.
Program = KarelNode


def _build() -> Grammar:
    prods = [
        Production("program", "program", (_STATEMENT,), depth=1, size=0, tokens=4),
        Production(
            "WHILE", "statement", (_CONDITION, _STATEMENT), 0.15, depth=1, tokens=5
        ),
        Production(
            "REPEAT", "statement", (Slot("number"), _STATEMENT), 0.03, depth=1, tokens=3
        ),
        Production(
            "SEQ",
            "statement",
            (Slot("statement", frozenset({"SEQ"})), _STATEMENT),
            0.5,
            size=0,
            tokens=0,
            sequence=True,
        ),
        Production(
            "IF", "statement", (_CONDITION, _STATEMENT), 0.08, depth=1, tokens=5
        ),
        Production(
            "IFELSE",
            "statement",
            (_PERCEPTION, _STATEMENT, _STATEMENT),
            0.04,
            depth=1,
            tokens=8,
        ),
        Production("not", "condition", (_PERCEPTION,), 0.1, tokens=3),
    ]
    prods += [
        Production(a, "action", weight=_ACTION_WEIGHTS[a], value=i)
        for i, a in enumerate(ACTIONS)
    ]
    prods += [
        Production(p, "perception", weight=_PERCEPTION_WEIGHTS[p], value=i)
        for i, p in enumerate(PERCEPTIONS)
    ]
    prods += [
        Production(f"R={n}", "number", weight=1 / len(NUMBERS), value=n)
        for n in NUMBERS
    ]
    units = {"statement": {"action": 0.2}, "condition": {"perception": 0.9}}
    return Grammar("program", prods, units, node_class=KarelNode)


#: The Karel grammar every Karel tree is built from.
KAREL_GRAMMAR: Grammar = _build()

#: How each production is spelled in the one-line brace syntax (``to_brace``), for
#: :func:`innatecoder.dsl.grammar.export_grammar`; terminals are spelled as their names.
BRACE_SURFACE: dict[str, tuple[str | int, ...]] = {
    "program": ("run { ", 0, " }"),
    "WHILE": ("WHILE (", 0, ") { ", 1, " }"),
    "REPEAT": ("REPEAT ", 0, " { ", 1, " }"),
    "SEQ": (0, " ", 1),
    "IF": ("IF (", 0, ") { ", 1, " }"),
    "IFELSE": ("IF (", 0, ") { ", 1, " } ELSE { ", 2, " }"),
    "not": ("not (", 0, ")"),
}
