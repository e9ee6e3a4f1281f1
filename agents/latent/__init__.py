"""The LEAPS-style program embedding: a VAE whose latent space CEM, CEBS and HPRL search.

Importing this package does not import torch; the model loads on first use
(``load_vae()``), from the weights shipped in ``weights/`` unless a path is given.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

__all__ = [
    "ProgramCodec",
    "ProgramVAE",
    "VAEConfig",
    "WeightsError",
    "default_weights_path",
    "load_vae",
]

_LAZY = {
    "ProgramCodec": "innatecoder.agents.latent.codec",
    "ProgramVAE": "innatecoder.agents.latent.vae",
    "VAEConfig": "innatecoder.agents.latent.vae",
    "WeightsError": "innatecoder.agents.latent.vae",
    "load_vae": "innatecoder.agents.latent.vae",
}


def default_weights_path() -> Path:
    """The shipped weights file (``weights/vae.pt`` beside this module)."""
    return Path(__file__).resolve().parent / "weights" / "vae.pt"


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
