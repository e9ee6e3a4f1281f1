"""Agent names the harness knows, and how a worker process builds an agent from a spec.

A run is described by an ``AgentSpec`` (a name or an import path plus keyword arguments),
not by an agent object, so it pickles cheaply into worker processes and Ray tasks.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from innatecoder.envs.karel import PAPER_TASKS

__all__ = [
    "AGENTS",
    "KAREL_TASKS",
    "MICRORTS_AGENTS",
    "AgentSpec",
    "build_agent",
    "resolve_factory",
]

#: The ten tasks of the paper's Karel experiment, in its order.
KAREL_TASKS: tuple[str, ...] = PAPER_TASKS

#: Short names of the bundled agents -> import paths of their classes.
AGENTS: dict[str, str] = {
    "ic": "innatecoder.agents.innatecoder:InnateCoder",
    "shc": "innatecoder.agents.shc:SHC",
    "liss-o": "innatecoder.agents.innatecoder:LISSOnline",
    "liss-r": "innatecoder.agents.innatecoder:LISSRandom",
    "fm": "innatecoder.agents.fm_baseline:FoundationModelBaseline",
    "cem": "innatecoder.agents.cem:CEM",
    "cebs": "innatecoder.agents.cem:CEBS",
    "ppo": "innatecoder.agents.ppo:PPO",
    "hprl-ppo": "innatecoder.agents.hprl_ppo:HPRLPPO",
}

#: Short names of the bundled MicroRTS agents (self-play program search and self-play
#: PPO gridnet, learning on a map name with a budget in games) -> import paths of
#: their classes.
MICRORTS_AGENTS: dict[str, str] = {
    "ic": "innatecoder.agents.microrts:InnateCoderRTS",
    "shc": "innatecoder.agents.microrts:SelfPlaySHC",
    "liss-o": "innatecoder.agents.microrts:LISSOnlineRTS",
    "liss-r": "innatecoder.agents.microrts:LISSRandomRTS",
    "fm": "innatecoder.agents.microrts:FoundationModelRTS",
    "ppo": "innatecoder.agents.gridnet_ppo.rts_agent:GridnetPPORTS",
}


@dataclass(frozen=True)
class AgentSpec:
    """How to build one agent.

    Args:
        target: A name from ``AGENTS``, ``"package.module:Class"`` or
            ``"path/to/file.py:Class"`` (any callable returning an agent).
        kwargs: Keyword arguments for the factory.
        label: Name used in file paths, plots and tables (defaults to ``target``'s name).
    """

    target: str
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    label: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.target, str) or not self.target:
            raise ValueError(
                f"agent target must be a non-empty string, got {self.target!r}"
            )
        if not self.label:
            name = self.target.rsplit(":", 1)[-1]
            object.__setattr__(self, "label", name)
        if any(c in self.label for c in "/\\ ") or self.label in {".", ".."}:
            raise ValueError(
                f"agent label {self.label!r} can't be used as a folder name"
            )


def resolve_factory(target: str) -> Any:
    """Return the callable a target names (see ``AgentSpec``)."""
    path = AGENTS.get(target.lower(), target)
    if ":" not in path:
        known = ", ".join(AGENTS)
        raise ValueError(
            f"unknown agent {target!r}: use one of {known}, 'module:Class' or 'file.py:Class'"
        )
    module_name, attr = path.rsplit(":", 1)
    if module_name.endswith(".py"):
        file = Path(module_name).expanduser().resolve()
        if not file.is_file():
            raise ValueError(f"agent file {module_name!r} does not exist")
        key = f"_innatecoder_user_agent_{abs(hash(str(file)))}"
        module = sys.modules.get(key)
        if module is None:
            spec = importlib.util.spec_from_file_location(key, file)
            if spec is None or spec.loader is None:
                raise ValueError(f"cannot import agent file {module_name!r}")
            module = importlib.util.module_from_spec(spec)
            sys.modules[key] = module
            spec.loader.exec_module(module)
    else:
        try:
            module = importlib.import_module(module_name)
        except ImportError as exc:
            raise ValueError(
                f"cannot import agent module {module_name!r}: {exc}"
            ) from exc
    try:
        return getattr(module, attr)
    except AttributeError:
        raise ValueError(f"module {module_name!r} has no attribute {attr!r}") from None


def _settings_of(factory: Any) -> list[str] | None:
    """The keyword settings ``factory`` takes, following ``**kwargs`` up a class's bases.

    ``None`` when they cannot be listed (no signature, or ``**kwargs`` that end
    nowhere known).
    """
    if isinstance(factory, type):
        calls = [c.__init__ for c in factory.__mro__ if "__init__" in vars(c)]
    else:
        calls = [factory]
    names: list[str] = []
    for call in calls:
        try:
            params = inspect.signature(call).parameters.values()
        except (TypeError, ValueError):
            return None
        for p in params:
            if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY) and p.name != "self":
                if p.name not in names:
                    names.append(p.name)
        if not any(p.kind is p.VAR_KEYWORD for p in params):
            return names
    return None


def build_agent(spec: AgentSpec) -> Any:
    """Build the agent a spec describes and check it has a ``learn`` method.

    Raises:
        ValueError: A setting the agent does not take (a misspelt ``--param`` key);
            the message lists the settings it does take.
    """
    factory = resolve_factory(spec.target)
    settings = _settings_of(factory)
    if settings is not None:
        unknown = [k for k in spec.kwargs if k not in settings]
        if unknown:
            raise ValueError(
                f"agent {spec.label!r} has no setting "
                f"{', '.join(map(repr, unknown))}; its settings are "
                f"{', '.join(map(repr, settings))}"
            )
    agent = factory(**dict(spec.kwargs))
    if not callable(getattr(agent, "learn", None)):
        raise TypeError(f"{spec.target!r} built {agent!r}, which has no learn() method")
    return agent
