"""MicroRTS: a pure-Python engine, the paper's maps, scripted bots and a PettingZoo env.

* :func:`parallel_env` — the two-player PettingZoo ``ParallelEnv`` (agents ``player_0``,
  ``player_1``; gym-microrts gridnet observation, mask and action); :func:`raw_env` /
  :func:`env` give the AEC form.
* :func:`single_agent_env` — ``single_agent_env(opponent="WorkerRush", ...)``, one learner
  against a scripted bot as a Gymnasium env.
* :mod:`~innatecoder.envs.microrts.snapshot` — the read-only game state the envs publish
  (``infos[agent]["state"]``); :mod:`~innatecoder.envs.microrts.gridnet` — the
  observation planes, the mask and the action decoding.
* :mod:`~innatecoder.envs.microrts.bots` — PassiveAI, RandomAI, RandomBiasedAI,
  WorkerRush, LightRush, HeavyRush, RangedRush (:func:`make_bot`, :func:`play_game`).
* :mod:`~innatecoder.envs.microrts.engine` — the game engine (no pettingzoo needed);
  :func:`load_map` / :data:`MAP_NAMES` — the shipped maps and any official XML map.
* :mod:`~innatecoder.envs.microrts.rendering` — RGB and text pictures, GIF files.

Example:
    >>> from innatecoder.envs import microrts
    >>> env = microrts.parallel_env(map_name="NoWhereToRun9x8")
    >>> obs, infos = env.reset(seed=0)
    >>> obs["player_0"]["planes"].shape
    (8, 9, 29)
"""

from __future__ import annotations

from .bots import BOTS, Bot, GameResult, make_bot, play_game
from .engine import GameState, UnitAction, make_unit_type_table
from .gridnet import ACTION_NVEC
from .maps import MAP_NAMES, load_map
from .snapshot import GameSnapshot, UnitInfo

#: Names that need an optional dependency, and which one is missing (filled below).
_MISSING: dict[str, str] = {}
try:
    from .single_agent import MicroRTSGymEnv, single_agent_env
except ImportError as _exc:  # the engine and the bots work without gymnasium
    if _exc.name != "gymnasium":
        raise
    _MISSING.update(dict.fromkeys(("MicroRTSGymEnv", "single_agent_env"), _exc.name))
try:
    from .env import MicroRTSParallelEnv, env, parallel_env, raw_env
except ImportError as _exc:  # ... and without pettingzoo
    if _exc.name not in ("pettingzoo", "gymnasium"):
        raise
    _MISSING.update(
        dict.fromkeys(
            ("MicroRTSParallelEnv", "env", "parallel_env", "raw_env"), _exc.name
        )
    )


def __getattr__(name: str):  # noqa: D103
    if name in _MISSING:
        raise ImportError(
            f"innatecoder.envs.microrts.{name} needs {_MISSING[name]}, "
            "which is not installed"
        )
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "parallel_env",
    "raw_env",
    "env",
    "single_agent_env",
    "MicroRTSParallelEnv",
    "MicroRTSGymEnv",
    "GameSnapshot",
    "UnitInfo",
    "ACTION_NVEC",
    "BOTS",
    "Bot",
    "GameResult",
    "make_bot",
    "play_game",
    "GameState",
    "UnitAction",
    "make_unit_type_table",
    "MAP_NAMES",
    "load_map",
]
