"""Which sub-programs may fill a slot: the typing rule of every semantic mutation.

A language's ``subprograms`` lists the typed sub-programs of a program (the raw
material of options); the option pools group them by type, and ask
:func:`options_for_slot` which of them fit a slot of the grammar (of the slot's type or one
that stands for it through unit rules, and made by no production the slot excludes).
"""

from __future__ import annotations

from .ast import Node
from .grammar import Grammar, Slot

__all__ = ["options_for_slot"]


def options_for_slot(
    groups: dict[str, list[Node]], grammar: Grammar, slot: Slot
) -> list[Node]:
    """The sub-trees of ``groups`` (``{type: [sub-tree, ...]}``) that may fill ``slot``.

    Types are taken in sorted order, each group in its own order; the slot's type and
    exclusions are checked (:meth:`Grammar.accepts`).
    """
    out: list[Node] = []
    for symbol in sorted(grammar.symbols_under(slot.symbol)):
        out += [
            n for n in groups.get(symbol, ()) if grammar.accepts(slot, n.production)
        ]
    return out
