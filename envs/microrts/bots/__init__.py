"""Scripted MicroRTS bots that play exactly as the Java ones (``ai.*``, ``ai.abstraction.*``).

Use :func:`make_bot` to build one by its Java class name and :func:`play_game` to play
two of them against each other.

Example:
    >>> from innatecoder.envs.microrts.bots import make_bot, play_game
    >>> from innatecoder.envs.microrts.engine import GameState
    >>> from innatecoder.envs.microrts.maps import load_map
    >>> state = GameState.from_map(load_map("basesWorkers8x8"))
    >>> result = play_game(state, make_bot("WorkerRush"), make_bot("LightRush"), skip=True)
    >>> result.winner, result.cycles          # as in the Java engine
    (0, 195)
"""

from __future__ import annotations

from .abstraction import AbstractionLayerAI
from .base import Bot, PlayerAction
from .heavy_rush import HeavyRush
from .light_rush import LightRush
from .match import GameResult, play_game
from .passive import PassiveAI
from .random_ai import RandomAI
from .random_biased import RandomBiasedAI
from .ranged_rush import RangedRush
from .worker_rush import WorkerRush

__all__ = [
    "Bot",
    "PlayerAction",
    "AbstractionLayerAI",
    "PassiveAI",
    "RandomAI",
    "RandomBiasedAI",
    "WorkerRush",
    "LightRush",
    "HeavyRush",
    "RangedRush",
    "BOTS",
    "make_bot",
    "GameResult",
    "play_game",
]

#: Bot classes by their Java class name.
BOTS: dict[str, type[Bot]] = {
    "PassiveAI": PassiveAI,
    "RandomAI": RandomAI,
    "RandomBiasedAI": RandomBiasedAI,
    "WorkerRush": WorkerRush,
    "LightRush": LightRush,
    "HeavyRush": HeavyRush,
    "RangedRush": RangedRush,
}


def make_bot(name: str, seed: int | None = None) -> Bot:
    """Build a bot by name (case-insensitive; ``"Passive"`` works for ``"PassiveAI"``).

    Args:
        name: One of :data:`BOTS`.
        seed: Seed of the random bots (every bot takes it; the deterministic ones
            ignore it).

    Raises:
        ValueError: Unknown name.
    """
    if not isinstance(name, str):
        raise TypeError(f"bot name must be a string, got {name!r}")
    key = name.strip().lower()
    for cls_name, cls in BOTS.items():
        if key in (cls_name.lower(), cls_name.lower().removesuffix("ai")):
            return cls(seed=seed)
    raise ValueError(f"unknown bot {name!r}; choose one of {', '.join(BOTS)}")
