"""PassiveAI (Java ``ai.PassiveAI``): never does anything."""

from __future__ import annotations

from ..engine import GameState
from .base import PARKING_DURATION, Bot, PlayerAction, fill_with_nones

__all__ = ["PassiveAI"]


class PassiveAI(Bot):
    """Every idle unit waits NONE(10); a baseline that only tests the opponent's attack."""

    name = "PassiveAI"

    def get_action(self, player: int, state: GameState) -> PlayerAction:  # noqa: D102
        return fill_with_nones([], state, player, PARKING_DURATION)

    def needs_next_cycle(self) -> bool:
        """Never: a call without idle units does nothing."""
        return False

    def repeat_key(self, state: GameState) -> tuple:
        """Always the same: the bot keeps no state."""
        return ()
