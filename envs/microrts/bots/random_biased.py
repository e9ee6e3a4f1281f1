"""RandomBiasedAI (Java ``ai.RandomBiasedAI``): random actions, biased to fight and gather."""

from __future__ import annotations

from ..engine import (
    TYPE_ATTACK_LOCATION,
    TYPE_HARVEST,
    TYPE_NONE,
    TYPE_RETURN,
    GameState,
    action_usage,
)
from .base import PlayerAction, SeededBot, idle_units

__all__ = ["RandomBiasedAI"]

_BIASED = (TYPE_ATTACK_LOCATION, TYPE_HARVEST, TYPE_RETURN)


class RandomBiasedAI(SeededBot):
    """Each idle unit samples one legal action: weight 5 for attack/harvest/return, 1 else.

    A sample that clashes with pending reservations or earlier samples of the cycle is
    replaced by NONE(10). Java draws from an unseeded generator; here draws come from
    ``random.Random(seed)``.

    Args:
        seed: Seeds the bot's generator (``reset(seed=...)`` reseeds it).
    """

    name = "RandomBiasedAI"

    def get_action(self, player: int, state: GameState) -> PlayerAction:  # noqa: D102
        idle = idle_units(player, state)
        if not idle:
            return []
        acc = state.resource_usage()
        pa: PlayerAction = []
        rand = self.rng.random
        for u in idle:
            choices = state.legal_actions(u, 10)
            weights = [5.0 if a.type in _BIASED else 1.0 for a in choices]
            none = next(a for a in choices if a.type == TYPE_NONE)
            r = rand() * sum(weights)
            pick = choices[-1]
            for a, wgt in zip(choices, weights, strict=True):
                r -= wgt
                if r < 0:
                    pick = a
                    break
            usage = action_usage(state, u, pick)
            if usage.consistent_with(acc, state):
                acc.merge(usage)
                pa.append((u, pick))
            else:
                pa.append((u, none))
        return pa

    def needs_next_cycle(self) -> bool:
        """Never: a call without idle units does nothing."""
        return False
