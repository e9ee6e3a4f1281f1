"""RandomAI (Java ``ai.RandomAI``): a uniformly random legal action per idle unit."""

from __future__ import annotations

from ..engine import GameState, action_usage
from .base import PlayerAction, SeededBot, idle_units

__all__ = ["RandomAI"]


class RandomAI(SeededBot):
    """Each idle unit draws uniformly from its legal actions (NONE lasting 10 included).

    A draw whose cells or cost clash with pending reservations or earlier draws of the
    same cycle is discarded and another action is drawn (NONE never clashes), as Java's
    ``PlayerActionGenerator.getRandom`` does. Java's generator is unseeded; here the
    draws come from ``random.Random(seed)``, so a seeded game is reproducible.

    Args:
        seed: Seeds the bot's generator (``reset(seed=...)`` reseeds it).
    """

    name = "RandomAI"

    def get_action(self, player: int, state: GameState) -> PlayerAction:  # noqa: D102
        idle = idle_units(player, state)
        if not idle:
            return []
        acc = state.resource_usage()
        pa: PlayerAction = []
        randrange = self.rng.randrange
        for u in idle:
            choices = state.legal_actions(u, 10)
            while True:
                ua = choices.pop(randrange(len(choices)))
                usage = action_usage(state, u, ua)
                if acc.consistent_with(usage, state):
                    acc.merge(usage)
                    pa.append((u, ua))
                    break
        return pa

    def needs_next_cycle(self) -> bool:
        """Never: a call without idle units does nothing."""
        return False
