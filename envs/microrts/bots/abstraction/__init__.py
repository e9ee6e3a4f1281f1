"""The abstraction layer under every scripted rush bot (Java ``ai.abstraction``).

Split as the Java package is: the abstract actions one per module (:mod:`.move`,
:mod:`.attack` with Idle, :mod:`.harvest`, :mod:`.train`, :mod:`.build`, on the interface
in :mod:`.abstract_action`), the AI base that translates them every cycle
(:mod:`.layer`), the A* path helpers (:mod:`.pathfinding`) and the unit queries the rush
bots share (:mod:`.census`).

Everything follows the Java code of Farama-Foundation/MicroRTS (``AbstractionLayerAI``,
``Move``, ``Attack``, ``Harvest``, ``Train``, ``Build``, ``Idle``, ``AStarPathFinding``),
including its tie rules, so that games between these bots end exactly as in Java.
"""

from __future__ import annotations

from ..base import PARKING_DURATION, fill_with_nones
from .abstract_action import AbstractAction
from .attack import Attack, Idle
from .build import Build
from .census import Census, closest_enemy
from .harvest import Harvest
from .layer import AbstractionLayerAI
from .move import Move
from .pathfinding import CycleClaims, find_path_in_range
from .train import Train

__all__ = [
    "AbstractionLayerAI",
    "AbstractAction",
    "Move",
    "Attack",
    "Harvest",
    "Train",
    "Build",
    "Idle",
    "find_path_in_range",
    "CycleClaims",
    "fill_with_nones",
    "PARKING_DURATION",
    "closest_enemy",
    "Census",
]
