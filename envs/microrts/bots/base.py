"""The scripted-bot interface (Java ``ai.core.AI``, reduced to what a game loop needs)."""

from __future__ import annotations

import random
from collections.abc import Hashable

from ..engine import TYPE_NONE, GameState, Unit, UnitAction

__all__ = [
    "Bot",
    "PlayerAction",
    "SeededBot",
    "PARKING_DURATION",
    "fill_with_nones",
    "idle_units",
]

#: One player's orders for a cycle: ``(unit, action)`` pairs in issue order.
PlayerAction = list[tuple[Unit, UnitAction]]

#: NONE duration given to idle units that received no order (Java ``fillWithNones(.., 10)``).
PARKING_DURATION = 10


def idle_units(player: int, state: GameState) -> list[Unit]:
    """The units of ``player`` with no pending action, in engine order."""
    assignments = state.assignments
    return [u for u in state.units if u.player == player and u not in assignments]


def fill_with_nones(
    actions: PlayerAction,
    state: GameState,
    player: int,
    duration: int = PARKING_DURATION,
) -> PlayerAction:
    """Give NONE(``duration``) to every idle unit of ``player`` not yet in ``actions``."""
    ordered = {u for u, _ in actions} if actions else ()
    assignments = state.assignments
    none = None
    for u in state.units:
        if u.player == player and u not in assignments and u not in ordered:
            if none is None:
                none = UnitAction(TYPE_NONE, duration)
            actions.append((u, none))
    return actions


class Bot:
    """A scripted player.

    The game loop calls :meth:`get_action` for both players on the same state every
    cycle (player 0 first), issues player 0's orders, then player 1's, then runs the
    cycle. :meth:`reset` is called before a game starts.

    Every bot is built the same way, ``cls(seed=...)`` (what
    :func:`~innatecoder.envs.microrts.bots.make_bot` does); only bots that draw random
    numbers (:class:`SeededBot`) use the seed, the deterministic ones ignore it.

    Args:
        seed: Seed of a bot's random choices (``None``: unseeded or not random).
    """

    #: Name used by :func:`~innatecoder.envs.microrts.bots.make_bot` and the CLI.
    name: str = "Bot"

    def __init__(self, seed: int | None = None) -> None:
        del seed  # a deterministic bot has nothing to seed

    def reset(self) -> None:
        """Forget everything about the previous game."""

    def get_action(self, player: int, state: GameState) -> PlayerAction:
        """The orders of ``player`` for this cycle (never mutate ``state``)."""
        raise NotImplementedError

    def needs_next_cycle(self) -> bool:
        """Whether the last call left bookkeeping that the next call must see.

        Game loops that skip cycles in which nobody can act still ask the bot at the
        cycle after a call when this is true; a bot whose calls change nothing on an
        unchanged state returns False. The safe default is True.
        """
        return True

    def repeat_key(self, state: GameState) -> Hashable | None:
        """The bot's own state, for spotting a game that has settled into a cycle.

        Two calls that see equal :meth:`GameState.repeat_key` values and return equal
        keys here must give the same orders and leave equal keys behind. Unit
        references are named by id and times are taken relative to ``state.time``.
        ``None`` (the default) means the bot cannot tell, and no cycle is ever assumed.
        """
        return None

    def shift_time(self, cycles: int) -> None:
        """The game loop moved the clock ``cycles`` ahead (see :meth:`repeat_key`)."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class SeededBot(Bot):
    """A bot that draws from its own ``random.Random``, seeded for reproducible games.

    Args:
        seed: Seeds the bot's generator (``reset(seed=...)`` reseeds it).
    """

    def __init__(self, seed: int | None = None) -> None:
        super().__init__(seed)
        self._seed = seed
        self.rng = random.Random(seed)

    def reset(self, seed: int | None = None) -> None:
        """Reseed (with ``seed``, or the constructor's seed when omitted)."""
        self.rng = random.Random(self._seed if seed is None else seed)
