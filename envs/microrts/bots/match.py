"""Bot-vs-bot games with the Java game loop (``rts.Game.start``), optionally skipping.

Each cycle: both bots see the same state and return their orders (player 0 first), player
0's orders are issued, then player 1's, then the cycle runs. The loop stops at game over
or when ``time`` reaches the state's ``max_cycles`` (a draw).

With ``skip=True`` the bots are asked only at the cycles where asking can matter: when
some unit of either player is idle, when a unit died in the previous cycle, and at the
cycle right after such a call when a bot says it needs it (:meth:`Bot.needs_next_cycle`:
an abstraction-layer bot drops the one-shot actions it completed in a call at its next
call, which changes its bookkeeping order). The engine's
:func:`~innatecoder.envs.microrts.engine.run_skipping` applies that rule (the env's
``decision_points`` use it too) and jumps over every other cycle. The game ends exactly
as without skipping (same winner, length and final state).

Skipping also spots a game that has settled into a cycle: stalemates where every unit
only waits, as when the map keeps the armies apart or the economy has run dry. At each
call made while every pending action is a wait, the loop records the game's
:meth:`~GameState.repeat_key`, both bots' :meth:`~Bot.repeat_key` and its own flags. When
the same record comes back ``p`` cycles later, the whole system (game and bots) repeats
with period ``p``, so the loop moves the clock ahead by as many whole periods as fit
before the cycle limit (:meth:`~GameState.shift_time`) and plays the rest. A bot whose
key is ``None`` (the random bots) turns this off.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ..engine import TYPE_NONE, GameState, run_skipping
from .base import Bot

__all__ = ["GameResult", "play_game"]


@dataclass(frozen=True)
class GameResult:
    """How a game ended.

    Attributes:
        winner: 0 or 1, or -1 for a draw (cycle limit, or both players wiped out).
        cycles: The game time at the end.
        decisions: How many cycles the bots were asked for orders.
        state: The final state.
    """

    winner: int
    cycles: int
    decisions: int
    state: GameState


def _all_waiting(state: GameState) -> bool:
    """Whether every pending action is a NONE (the precondition for a repeat check)."""
    for a in state.assignments.values():
        if a.action.type != TYPE_NONE:
            return False
    return True


def play_game(
    state: GameState,
    bot0: Bot,
    bot1: Bot,
    *,
    skip: bool = False,
    reset: bool = True,
    on_cycle: Callable[[GameState], object] | None = None,
) -> GameResult:
    """Play ``bot0`` (player 0) against ``bot1`` (player 1) from ``state`` to the end.

    Args:
        state: The starting state; it is advanced in place.
        bot0: Player 0.
        bot1: Player 1.
        skip: Jump over cycles where nothing can be ordered, and over whole periods of
            a game that repeats itself (same result, faster).
        reset: Call both bots' ``reset()`` first.
        on_cycle: Called with the state after every cycle that ran (with ``skip``,
            after each jump too), e.g. to record frames.

    Returns:
        The :class:`GameResult`.
    """
    if not isinstance(state, GameState):
        raise TypeError(f"state must be a GameState, got {type(state).__name__}")
    for b in (bot0, bot1):
        if not isinstance(b, Bot):
            raise TypeError(f"bots must be Bot instances, got {b!r}")
    if reset:
        bot0.reset()
        bot1.reset()
    decisions = 0
    if not skip:
        over = state.gameover()
        while not over and state.time < state.max_cycles:
            _issue_both(state, bot0, bot1)
            decisions += 1
            over = state.cycle()
            if on_cycle is not None:
                on_cycle(state)
        return GameResult(state.winner(), state.time, decisions, state)
    # repeat key -> cycle it was seen at; None once a repeat was used (or can't be)
    seen: dict[tuple, int] | None = {}

    def ask(s: GameState, died: bool, follow_up: bool) -> bool:
        nonlocal seen, decisions
        if seen is not None and _all_waiting(s):
            seen = _skip_periods(s, bot0, bot1, seen, (died, follow_up))
        decisions += 1
        _issue_both(s, bot0, bot1)
        return bot0.needs_next_cycle() or bot1.needs_next_cycle()

    run_skipping(state, ask, died=True, on_cycle=on_cycle)  # the first cycle is asked
    return GameResult(state.winner(), state.time, decisions, state)


def _issue_both(state: GameState, bot0: Bot, bot1: Bot) -> None:
    """Ask both bots on the same state, then issue P0's orders, then P1's (Java's loop)."""
    pa0 = bot0.get_action(0, state)
    pa1 = bot1.get_action(1, state)
    # an empty order list issues nothing
    if pa0:
        state.issue(pa0, 0)
    if pa1:
        state.issue(pa1, 1)


def _skip_periods(
    state: GameState, bot0: Bot, bot1: Bot, seen: dict[tuple, int], flags: tuple
) -> dict[tuple, int] | None:
    """Record this call's repeat key; on a repeat, shift the clock by whole periods.

    Returns:
        The record to keep using, or ``None`` when repeats are no longer looked for
        (a bot or the engine cannot say, or the periods were skipped).
    """
    k_state = state.repeat_key()
    k0 = bot0.repeat_key(state)
    k1 = bot1.repeat_key(state)
    if k_state is None or k0 is None or k1 is None:
        return None
    key = (k_state, k0, k1, flags)
    now = state.time
    first = seen.get(key)
    if first is None:
        seen[key] = now
        return seen
    period = now - first
    periods = (state.max_cycles - 1 - now) // period
    if periods > 0:
        state.shift_time(periods * period)
        bot0.shift_time(periods * period)
        bot1.shift_time(periods * period)
    return None
