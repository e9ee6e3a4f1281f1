"""The reference's stochastic hill climbing for self-play (microlanguage-reference §6.3).

From ``start`` with score ``v``: each round clones the current best into ``nb`` with
score −∞, then runs a greedy chain of up to ``chain`` (1000) mutations: a mutant of
``nb`` that scores better than ``nb`` replaces it (so the first one always does). At the
end of the round ``nb`` becomes the best if it beats ``v``. Rounds go on until the
climb's budget is spent or a scored neighbour passes the stop value (the drivers give
``|Ω| − 0.1``: it wins essentially every game). The start itself meeting the stop value
does not end the climb, as in the reference, whose check follows each neighbour.
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable
from typing import Any

from innatecoder.dsl.errors import MutationError

__all__ = ["hill_climb"]

#: How many failed neighbour draws in a row end the climb (an unmutable program).
_MAX_FAILED_NEIGHBOURS = 100


def hill_climb(
    start: Any,
    score: Callable[[Any], float],
    neighbour: Callable[[Any, random.Random], Any],
    rng: random.Random,
    *,
    stop_value: Callable[[], float],
    should_stop: Callable[[], bool],
    chain: int = 1000,
) -> tuple[Any, float]:
    """Climb from ``start``; return the best program found and its score.

    Args:
        start: The starting program.
        score: Scores a program (each call is one evaluation of the search).
        neighbour: One neighbour of a program; may raise ``MutationError``.
        rng: The run's generator.
        stop_value: The current stop threshold (a neighbour scoring above it ends the
            climb).
        should_stop: Whether the budget is spent (checked after every score).
        chain: Mutations per round (reference 1000).

    Raises:
        ValueError: ``chain`` is not a positive int.
    """
    if isinstance(chain, bool) or not isinstance(chain, int) or chain < 1:
        raise ValueError(f"chain must be a positive int, got {chain!r}")
    best = start
    v = score(start)
    failed = 0
    done = False
    while not done and not should_stop():
        nb, nb_v = best, -math.inf
        for _ in range(chain):
            try:
                candidate = neighbour(nb, rng)
            except MutationError:
                failed += 1
                if failed >= _MAX_FAILED_NEIGHBOURS:
                    done = True
                    break
                continue
            failed = 0
            s = score(candidate)
            if s > nb_v:
                nb, nb_v = candidate, s
            if nb_v > stop_value():
                done = True
            if done or should_stop():
                break
        if nb_v > v:
            best, v = nb, nb_v
    return best, v
