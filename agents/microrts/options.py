"""The option library of the MicroRTS mixed neighbourhood (§8, [LISS] library mutation).

Options are typed sub-programs, every distinct one of the given programs, the whole
programs included (they are statements, so one can stand for a whole candidate). A
library mutation picks a node of the candidate uniformly (the root too) and puts a
random option of a type that fits that slot in its place.

Difference from [LISS]: its library mutation scans the shuffled library for a fragment
of a randomly drawn production class and, for each fragment that does not match, returns
a whole "large" library program instead with probability 1/2, so nearly every library
mutation there replaces the whole program. Here a whole program replaces the candidate
only when the root is the node picked (1 in the candidate's node count), so library
neighbours stay local; and a boolean can be replaced too ([LISS] never changes one).
"""

from __future__ import annotations

import random
from collections.abc import Callable, Hashable, Iterable, Sequence
from typing import Any

from innatecoder.dsl.ast import Node
from innatecoder.dsl.errors import MutationError
from innatecoder.dsl.microrts.search import MicroLanguage

__all__ = ["OptionLibrary", "distinct_behaviours"]

#: Node picks a library mutation tries before giving up (no option fits).
_MAX_TRIES = 50


class OptionLibrary:
    """Typed sub-programs a library mutation draws from.

    Args:
        language: The MicroLanguage binding.
    """

    def __init__(self, language: MicroLanguage) -> None:
        self.language = language
        self.groups: dict[Hashable, list[Node]] = {}
        self._seen: set[Node] = set()
        self._by_slot: dict[Hashable, list[Node]] = {}

    def __len__(self) -> int:
        """Distinct options."""
        return len(self._seen)

    def add(self, programs: Iterable[Node]) -> int:
        """Add every distinct sub-program of ``programs`` (and each whole); how many."""
        added = 0
        for program in programs:
            items = [(program.type, program), *self.language.subprograms(program)]
            for symbol, node in items:
                if node.name == "Empty" or node in self._seen:
                    continue
                self._seen.add(node)
                self.groups.setdefault(symbol, []).append(node)
                added += 1
        if added:
            self._by_slot.clear()
        return added

    def for_slot(self, slot: Hashable) -> list[Node]:
        """Options that may fill ``slot``."""
        got = self._by_slot.get(slot)
        if got is None:
            got = self._by_slot[slot] = self.language.slot_options(self.groups, slot)
        return got

    def mutate(self, program: Node, rng: random.Random) -> Node:
        """A library neighbour of ``program``.

        Raises:
            MutationError: the library is empty or no option fits any node tried.
        """
        if not self._seen:
            raise MutationError("the option library is empty")

        def propose(slot: Hashable, current: Node, r: random.Random) -> Node | None:
            options = self.for_slot(slot)
            if not options:
                return None
            return options[int(r.random() * len(options))]

        return self.language.replace_node(program, rng, propose, _MAX_TRIES)


def distinct_behaviours(
    programs: Sequence[Node],
    states: Sequence[Any],
    trace: Callable[[Node, Any], Hashable],
) -> list[Node]:
    """One program per distinct action signature (the first in order), as [LISS] keeps.

    Same result as comparing whole signatures (``dedupe_by_behaviour(...,
    mode="signature")``), computed by refining groups state by state: a program alone
    in its group already differs from every other, so it is not traced on the later
    states.
    """
    groups: list[list[Node]] = [list(dict.fromkeys(programs))]
    done: list[Node] = []
    for state in states:
        refined: list[list[Node]] = []
        for group in groups:
            split: dict[Hashable, list[Node]] = {}
            for p in group:
                split.setdefault(trace(p, state), []).append(p)
            for part in split.values():
                if len(part) == 1:
                    done.append(part[0])
                else:
                    refined.append(part)
        groups = refined
        if not groups:
            break
    done += [g[0] for g in groups]
    order: dict[Node, int] = {}
    for i, p in enumerate(programs):
        order.setdefault(p, i)
    return sorted(done, key=order.__getitem__)
