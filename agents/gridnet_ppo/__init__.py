"""PPO gridnet for MicroRTS: a deep-RL baseline trained through the suite's env.

* :class:`GridnetPPO` — the agent (``learn(map_name, budget, seed, callback) ->
  GridnetPolicy``), on stable-baselines3's PPO; :class:`GridnetPPORTS` — the same with a
  budget in games and policy snapshots as curve rows (``microrts compare``'s ``ppo``).
* :class:`GridnetPolicy` — the trained network as a ``Policy`` (``act(observation)``);
  :class:`GridnetBot` — the same as an engine bot for ``play_game`` and tournaments.
* :class:`GridnetDistribution` — the batched masked per-cell categorical;
  :class:`GridnetVecEnv` — the vectorised env (bot games and self-play seats).

Importing this package loads torch and stable-baselines3.
"""

from __future__ import annotations

from .agent import GridnetPPO
from .distribution import GridnetDistribution
from .policy import GridnetBot, GridnetPolicy
from .rts_agent import GridnetPPORTS
from .vec_env import GridnetVecEnv

__all__ = [
    "GridnetPPO",
    "GridnetPPORTS",
    "GridnetPolicy",
    "GridnetBot",
    "GridnetDistribution",
    "GridnetVecEnv",
]
