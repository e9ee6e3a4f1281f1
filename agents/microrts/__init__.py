"""MicroRTS program search: evaluation by games, HC, pruning, 2L/IBR/FP, the agents.

>>> from innatecoder.agents.microrts import SelfPlaySHC
>>> agent = SelfPlaySHC(selfplay="2l", climb_budget=20)
>>> policy = agent.learn("NoWhereToRun9x8", budget=40, seed=0)  # doctest: +SKIP
>>> policy.text  # doctest: +SKIP
'for(Unit u){...}'

See ``docs/microrts-search.md``.
"""

from .agents import (
    FoundationModelRTS,
    InnateCoderRTS,
    LISSOnlineRTS,
    LISSRandomRTS,
    SelfPlaySHC,
    game_budget,
)
from .evaluation import Arena, GameCounters, GameOutcome
from .hill_climbing import hill_climb
from .options import OptionLibrary
from .policy import RTSPolicy
from .pruning import prune
from .run import SelfPlayMonitor, run_selfplay
from .selfplay import (
    SELFPLAY,
    FictitiousPlay,
    LocalLearner,
    SelfPlay,
    greedy_cover,
    make_selfplay,
)

__all__ = [
    "Arena",
    "FictitiousPlay",
    "FoundationModelRTS",
    "GameCounters",
    "GameOutcome",
    "InnateCoderRTS",
    "LISSOnlineRTS",
    "LISSRandomRTS",
    "LocalLearner",
    "OptionLibrary",
    "RTSPolicy",
    "SELFPLAY",
    "SelfPlay",
    "SelfPlayMonitor",
    "SelfPlaySHC",
    "game_budget",
    "greedy_cover",
    "hill_climb",
    "make_selfplay",
    "prune",
    "run_selfplay",
]
