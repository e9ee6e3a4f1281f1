"""innatecoder.agents: the agent interface, the program-search agents and the harness.

Every agent has ``learn(env_or_id, budget=, seed=, callback=) -> Policy``; see
``innatecoder.agents.base``. The agent classes load on first access, so importing this
package stays light (no torch, no matplotlib).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from innatecoder.agents.base import Agent, Policy
    from innatecoder.agents.cem import CEBS, CEM
    from innatecoder.agents.fm_baseline import FoundationModelBaseline
    from innatecoder.agents.hprl_ppo import HPRLPPO
    from innatecoder.agents.innatecoder import InnateCoder, LISSOnline, LISSRandom
    from innatecoder.agents.ppo import PPO
    from innatecoder.agents.shc import SHC
    from innatecoder.agents.types import Budget, LearningCurvePoint

#: Public name -> module that defines it.
_LAZY: dict[str, str] = {
    "Agent": "innatecoder.agents.base",
    "Policy": "innatecoder.agents.base",
    "Budget": "innatecoder.agents.types",
    "LearningCurvePoint": "innatecoder.agents.types",
    "SHC": "innatecoder.agents.shc",
    "InnateCoder": "innatecoder.agents.innatecoder",
    "LISSOnline": "innatecoder.agents.innatecoder",
    "LISSRandom": "innatecoder.agents.innatecoder",
    "FoundationModelBaseline": "innatecoder.agents.fm_baseline",
    "CEM": "innatecoder.agents.cem",
    "CEBS": "innatecoder.agents.cem",
    "PPO": "innatecoder.agents.ppo",
    "HPRLPPO": "innatecoder.agents.hprl_ppo",
}

__all__ = [
    "Agent",
    "Budget",
    "CEBS",
    "CEM",
    "FoundationModelBaseline",
    "HPRLPPO",
    "InnateCoder",
    "LISSOnline",
    "LISSRandom",
    "LearningCurvePoint",
    "PPO",
    "Policy",
    "SHC",
]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
