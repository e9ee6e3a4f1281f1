"""The scripted-bot interface (Java ``ai.core.AI``, reduced to what a game loop needs)."""

from __future__ import annotations

import random
from collections.abc import Hashable

from ..engine import GameState, Unit, UnitAction, UnitType

__all__ = ["Bot", "PlayerAction", "SeededBot", "anyone_idle", "idle_units", "unit_type"]

#: One player's orders for a cycle: ``(unit, action)`` pairs in issue order.
PlayerAction = list[tuple[Unit, UnitAction]]


def anyone_idle(state: GameState) -> bool:
    """Whether some unit of either player has no pending action (can take an order)."""
    return state.has_idle_unit()


def idle_units(player: int, state: GameState) -> list[Unit]:
    """The units of ``player`` with no pending action, in engine order."""
    assignments = state.assignments
    return [u for u in state.units if u.player == player and u not in assignments]


def unit_type(state: GameState, name: str) -> UnitType:
    """The type called ``name`` in the game's own unit-type table."""
    return state.utt[name]


class Bot:
    """A scripted player.

    The game loop calls :meth:`get_action` for both players on the same state every
    cycle (player 0 first), issues player 0's orders, then player 1's, then runs the
    cycle. :meth:`reset` is called before a game starts.
    """

    #: Name used by :func:`~innatecoder.envs.microrts.bots.make_bot` and the CLI.
    name: str = "Bot"

    def __init__(self) -> None:
        pass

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
        super().__init__()
        self._seed = seed
        self.rng = random.Random(seed)

    def reset(self, seed: int | None = None) -> None:
        """Reseed (with ``seed``, or the constructor's seed when omitted)."""
        self.rng = random.Random(self._seed if seed is None else seed)
