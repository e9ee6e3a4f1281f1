"""The foundation package re-exports its modules' public names, MicroRTS ones included."""

from __future__ import annotations

import subprocess
import sys

import pytest

import innatecoder.agents.foundation as foundation
from innatecoder.agents.foundation import microrts_corpus, microrts_prompts


@pytest.mark.parametrize(
    ("module", "name"),
    [
        (microrts_prompts, "build_microrts_prompt"),
        (microrts_prompts, "MICRORTS_MAPS"),
        (microrts_corpus, "load_microrts_corpus"),
        (microrts_corpus, "load_microrts_corpus_recording"),
        (microrts_corpus, "microrts_corpus_path"),
    ],
)
def test_microrts_names_are_exported(module, name):
    """Each MicroRTS prompt/corpus function is in the package's __all__ as the same object."""
    assert name in foundation.__all__
    assert getattr(foundation, name) is getattr(module, name)


def test_every_exported_name_exists():
    """Every name in __all__ resolves (no stale entries)."""
    missing = [name for name in foundation.__all__ if not hasattr(foundation, name)]
    assert missing == []


def test_microrts_modules_import_first_without_a_cycle():
    """Importing a MicroRTS foundation module first, in a fresh process, works."""
    code = (
        "import innatecoder.agents.foundation.microrts_corpus as c; "
        "from innatecoder.agents.foundation import build_microrts_prompt; "
        "print(len(c.load_microrts_corpus('NoWhereToRun9x8')))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "120"
