"""The self-play drivers IBR, FP and 2L (microlanguage-reference §7).

A driver keeps the opponent set Ω a candidate is scored against and decides what a
better program changes. The search loop (:func:`run_selfplay`, the reference's
``Algoritmo1``) repeats: ``j = start_point()``, ``c = hill_climb(j)``, and if
``score(c) > score(j)`` under the current Ω, ``update(c)``. Both Ω and the population
start as ``[e]`` (the empty program).

- **IBR** / **FP** (:class:`FictitiousPlay`, ``window`` 1 / 1000): Ω is the last
  ``window`` accepted programs. ``update(c)`` accepts c only if its score against Ω
  beats ``best`` (0.5 at first); then c is pruned and appended (the oldest dropped when
  Ω is full), and ``best`` becomes c's score against the new Ω. Start point and output:
  the last accepted program.
- **2L** (:class:`LocalLearner`): a population P with payoff matrix M (M[i][j] the mean
  result of i against j over both sides, M[i][i] = 0.5). Scoring p also plays p against
  Ω's last member (two-game total L) and records the data point "beats the latest but
  not oᵢ": bit i = L > 1 and p's own two-game total against oᵢ < 1 (DESIGN.md's fix: the
  reference sums a running total, quirk f). ``update(c)`` plays c against P, prunes and
  appends it; every q in P that beats c (two-game total > 1) joins Ω; if none does, Ω is
  rebuilt by greedy set cover over the data points (from Ω's last member) plus c. A
  candidate whose pruned form is already in P is skipped, as [LISS] does. Start point
  and output: the row of M with the largest sum (ties to the later one).

Pruning (:func:`~.pruning.prune`) reads the usage recorded in the games of the update
itself (against Ω for IBR/FP, against P for 2L).
"""

from __future__ import annotations

from collections import Counter

from innatecoder.dsl.ast import Node
from innatecoder.dsl.microrts.interpreter import Usage
from innatecoder.dsl.microrts.language import MICRORTS_GRAMMAR

from .evaluation import Arena
from .pruning import prune

__all__ = [
    "SELFPLAY",
    "FictitiousPlay",
    "LocalLearner",
    "SelfPlay",
    "greedy_cover",
    "make_selfplay",
]

_EMPTY = MICRORTS_GRAMMAR.node("Empty")


class SelfPlay:
    """What every driver offers the search loop.

    Args:
        arena: Plays the games and keeps the counters.
    """

    name = "selfplay"

    def __init__(self, arena: Arena) -> None:
        if not isinstance(arena, Arena):
            raise TypeError(f"arena must be an Arena, got {arena!r}")
        self.arena = arena
        self.omega: list[Node] = [_EMPTY]
        #: The last program accepted (pruned), None before the first.
        self.accepted: Node | None = None

    def score(self, program: Node) -> float:
        """``Σ_{o∈Ω} (g0 + g1) / 2`` (counts one evaluation pair per opponent)."""
        return self.arena.score(program, self.omega)

    def stop_value(self) -> float:
        """The climb's stop threshold, ``|Ω| − 0.1``."""
        return len(self.omega) - 0.1

    def update(self, candidate: Node) -> bool:
        """Take a climb's result into account; whether it was accepted."""
        raise NotImplementedError

    def start_point(self) -> Node:
        """The program the next climb starts from."""
        raise NotImplementedError

    def output(self) -> Node:
        """The program the run would return now."""
        raise NotImplementedError

    def output_value(self) -> float:
        """The output's mean result per opponent, in [0, 1] (what curves record)."""
        raise NotImplementedError


class FictitiousPlay(SelfPlay):
    """IBR (``window=1``) or FP (``window=1000``, the reference's "all of them").

    Args:
        arena: Plays the games.
        window: How many of the last accepted programs Ω keeps.
    """

    def __init__(self, arena: Arena, window: int) -> None:
        super().__init__(arena)
        if isinstance(window, bool) or not isinstance(window, int) or window < 1:
            raise ValueError(f"window must be a positive int, got {window!r}")
        self.window = window
        self.name = "ibr" if window == 1 else "fp"
        self.best = 0.5
        self.last: Node = _EMPTY

    def update(self, candidate: Node) -> bool:
        """Accept ``candidate`` if it beats ``best`` against Ω; prune and append it."""
        usage = Usage()
        value = self.arena.score(candidate, self.omega, usage)
        if value <= self.best:
            return False
        pruned = prune(candidate, usage)
        if len(self.omega) >= self.window:
            self.omega.pop(0)
        self.omega.append(pruned)
        self.best = self.arena.score(pruned, self.omega)
        self.last = self.accepted = pruned
        return True

    def start_point(self) -> Node:
        """The last accepted program."""
        return self.last

    def output(self) -> Node:
        """The last accepted program."""
        return self.last

    def output_value(self) -> float:
        """``best / |Ω|``: its acceptance score against the Ω it joined, per opponent."""
        return self.best / len(self.omega)


def greedy_cover(points: Counter[tuple[bool, ...]], first: int) -> list[int]:
    """2L's opponent choice: a greedy set cover of the data points, from ``first``.

    Each round weighs index i by the counts of the points whose bit i is set, stops when
    every weight is 0, else takes the heaviest index (the first of equal ones) and drops
    the points it covers.

    Returns:
        The chosen indices of Ω, ``first`` first, in the order chosen.
    """
    chosen = [first]
    left = {p: n for p, n in points.items() if any(p)}
    while left:
        width = len(next(iter(left)))
        weights = [sum(n for p, n in left.items() if p[i]) for i in range(width)]
        top = max(weights)
        if top == 0:
            break
        i = weights.index(top)
        chosen.append(i)
        left = {p: n for p, n in left.items() if not p[i]}
    return chosen


class LocalLearner(SelfPlay):
    """2L: opponents chosen from a population by who beats whom.

    Attributes:
        population: P, in order of acceptance (``e`` first).
        payoff: M, ``payoff[i][j]`` the mean result of P[i] against P[j].
        points: The data points since the last update (bit vector -> count).
    """

    name = "2l"

    def __init__(self, arena: Arena) -> None:
        super().__init__(arena)
        self.population: list[Node] = [_EMPTY]
        self.payoff: list[list[float]] = [[0.5]]
        self.points: Counter[tuple[bool, ...]] = Counter()
        self._keys = {_EMPTY.canonical()}

    def score(self, program: Node) -> float:
        """Score against Ω, recording the "beats the latest but not oᵢ" data point."""
        arena = self.arena
        l0, l1 = arena.pair(program, self.omega[-1])
        beats_latest = l0 + l1 > 1
        total = 0.0
        bits = []
        for opponent in self.omega:
            g0, g1 = arena.pair(program, opponent)
            arena.counters.pairs += 1
            total += g0 + g1
            bits.append(beats_latest and g0 + g1 < 1)
        self.points[tuple(bits)] += 1
        return total / 2

    def update(self, candidate: Node) -> bool:
        """Add ``candidate`` to P (pruned), then choose the next Ω."""
        usage = Usage()
        row = []
        for q in self.population:
            g0, g1 = self.arena.pair(candidate, q, usage)
            row.append((g0 + g1) / 2)
        pruned = prune(candidate, usage)
        key = pruned.canonical()
        if key in self._keys:
            self.points.clear()
            return False
        self._keys.add(key)
        for i, value in enumerate(row):
            self.payoff[i].append(1.0 - value)
        self.payoff.append([*row, 0.5])
        self.population.append(pruned)
        self.accepted = pruned
        stronger = [
            q for i, q in enumerate(self.population) if self.payoff[i][-1] > 0.5
        ]
        if stronger:
            self.omega.extend(stronger)
        else:
            chosen = greedy_cover(self.points, len(self.omega) - 1)
            self.omega = [self.omega[i] for i in chosen] + [pruned]
        self.points.clear()
        return True

    def _best_row(self) -> int:
        sums = [sum(row) for row in self.payoff]
        top = max(sums)
        return max(i for i, s in enumerate(sums) if s == top)

    def start_point(self) -> Node:
        """The population member with the largest payoff row sum (later on ties)."""
        return self.population[self._best_row()]

    def output(self) -> Node:
        """The population member with the largest payoff row sum (later on ties)."""
        return self.start_point()

    def output_value(self) -> float:
        """The output's mean result against the whole population."""
        row = self.payoff[self._best_row()]
        return sum(row) / len(row)


#: The drivers by name.
SELFPLAY = ("2l", "ibr", "fp")


def make_selfplay(name: str, arena: Arena) -> SelfPlay:
    """The driver called ``name`` (``"2l"``, ``"ibr"`` or ``"fp"``).

    Raises:
        ValueError: an unknown name.
    """
    if name == "2l":
        return LocalLearner(arena)
    if name == "ibr":
        return FictitiousPlay(arena, 1)
    if name == "fp":
        return FictitiousPlay(arena, 1000)
    raise ValueError(f"selfplay must be one of {SELFPLAY}, got {name!r}")
