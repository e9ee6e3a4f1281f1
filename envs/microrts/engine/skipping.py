"""Decision-point stepping: run a game, jumping over the cycles in which nobody can act.

A scripted player's call can only matter at a cycle in which some unit of either player
is idle (an order can be given), right after a cycle in which a unit died (its bookkeeping
drops the dead unit), or at the cycle after a call that asked for it (an
abstraction-layer bot drops a one-shot Train at its next call, which changes the order
in which it later proposes actions). In every other cycle no order can be given and a
call on the unchanged state changes nothing, so :func:`run_skipping` jumps straight to
the next cycle in which a pending action completes
(:meth:`~innatecoder.envs.microrts.engine.state.GameState.cycle_to_next_completion`).
The game ends exactly as when every cycle is run with a call.

This is the one implementation of that rule: the bot-vs-bot loop
(:func:`~innatecoder.envs.microrts.bots.play_game` with ``skip=True``) runs a whole game
with it, and the env with ``decision_points=True`` runs it from a learner's decision to
the next cycle where some unit is idle.
"""

from __future__ import annotations

from collections.abc import Callable

from .state import GameState

__all__ = ["Ask", "run_skipping"]

#: ``ask(state, died, follow_up)`` issues the scripted players' orders for this cycle
#: and returns whether one of them needs to be asked at the next cycle too
#: (``Bot.needs_next_cycle``). ``died`` and ``follow_up`` say why it is asked (a unit
#: died in the last cycle; the last call asked for this cycle).
Ask = Callable[[GameState, bool, bool], bool]


def run_skipping(
    state: GameState,
    ask: Ask | None,
    *,
    died: bool = False,
    follow_up: bool = False,
    stop_when_idle: bool = False,
    on_cycle: Callable[[GameState], object] | None = None,
) -> bool:
    """Advance ``state``, asking ``ask`` only at the cycles where asking can matter.

    Each pass either asks (some unit idle, a unit died in the last cycle, or a follow-up
    was asked for) and runs one cycle, or jumps to the next completion. A follow-up is
    kept only from a call made because of an idle unit or a death.

    Args:
        state: The game, advanced in place.
        ask: Issues the scripted players' orders (see :data:`Ask`); ``None`` when there
            is nobody to ask (every stretch is jumped over).
        died: Whether a unit died in the cycle run just before.
        follow_up: Whether the call just before asked for the next cycle.
        stop_when_idle: Return at the first cycle in which some unit is idle instead of
            asking there (the env hands that cycle back to the learner).
        on_cycle: Called with the state after every cycle run and every jump.

    Returns:
        Whether the game is over (:meth:`GameState.gameover`); otherwise the cycle limit
        was reached or, with ``stop_when_idle``, some unit is idle.
    """
    over = state.gameover()
    while not over and state.time < state.max_cycles:
        if stop_when_idle:
            if state.has_idle_unit():
                break
            primary = died
        else:
            primary = died or state.has_idle_unit()
        before = len(state.units)
        if ask is not None and (primary or follow_up):
            follow_up = ask(state, died, follow_up) and primary
            over = state.cycle()
        else:
            over = state.cycle_to_next_completion()
            follow_up = False
        died = len(state.units) < before
        if on_cycle is not None:
            on_cycle(state)
    return over
