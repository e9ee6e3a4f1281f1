"""One module per Karel task; each defines a :class:`~innatecoder.envs.karel.KarelEnv`.

The classes are those named by the entry points of
:data:`~innatecoder.envs.registration.KAREL_ENVS` (the one table of Karel ids), and
load on first access, so ``from innatecoder.envs.karel.tasks import SeederEnv``
imports only the Seeder module.
"""

from __future__ import annotations

import importlib
from typing import Any

from innatecoder.envs.registration import KAREL_ENVS

#: Env class name -> module path, from the registration table.
_MODULES: dict[str, str] = {
    spec.entry_point.partition(":")[2]: spec.entry_point.partition(":")[0]
    for spec in KAREL_ENVS
}

__all__ = sorted(_MODULES)


def __getattr__(name: str) -> Any:
    """Import the task module that defines ``name`` on first use."""
    module = _MODULES.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
