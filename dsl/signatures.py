"""Behaviour signatures: what a program does on a fixed list of states.

A signature is one action sequence per state, produced by a language-specific
``runner(program, state) -> tuple``. InnateCoder keeps an option only if it behaves
unlike every option already kept; :func:`dedupe_by_behaviour` does that filter.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Sequence
from typing import Any, TypeVar

__all__ = ["signature", "dedupe_by_behaviour"]

P = TypeVar("P")


def signature(
    program: P, states: Sequence[Any], runner: Callable[[P, Any], Hashable]
) -> tuple[Hashable, ...]:
    """The program's trace on each state, as a hashable tuple."""
    return tuple(runner(program, s) for s in states)


def dedupe_by_behaviour(
    programs: Iterable[P],
    states: Sequence[Any],
    runner: Callable[[P, Any], Hashable],
    mode: str,
) -> list[P]:
    """Drop programs that behave like one kept earlier.

    Args:
        programs: candidates, in priority order (earlier ones win).
        states: the probe states.
        runner: ``runner(program, state)`` returns the program's trace on that state.
        mode: ``"every_state"`` (InnateCoder's filter: a program is dropped if its
            trace equals a kept program's trace on *any one* state, so survivors differ
            on every state; applied state by state, as the reference does: on each
            state the survivors of the previous states are filtered in order) or
            ``"signature"`` (dropped only if equal on all states).

    Raises:
        ValueError: unknown ``mode``.
    """
    if mode not in ("every_state", "signature"):
        raise ValueError(f"mode must be 'every_state' or 'signature', got {mode!r}")
    kept: list[P] = []
    if mode == "signature":
        seen: set[tuple[Hashable, ...]] = set()
        for p in programs:
            sig = signature(p, states, runner)
            if sig not in seen:
                seen.add(sig)
                kept.append(p)
        return kept
    kept = list(programs)
    for state in states:
        seen_here: set[Hashable] = set()
        survivors = []
        for p in kept:
            trace = runner(p, state)
            if trace not in seen_here:
                seen_here.add(trace)
                survivors.append(p)
        kept = survivors
    return kept
