"""The ``>>>`` examples in the package's docstrings run and give what they show."""

from __future__ import annotations

import doctest
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Source folders and the import names they install as (pyproject's package-dir).
PACKAGES = ("envs", "dsl", "agents")  # installed as innatecoder.<folder>


def modules_with_examples() -> list[str]:
    """Import names of every package module whose source holds a ``>>>`` example."""
    names = []
    for folder in PACKAGES:
        package = f"innatecoder.{folder}"
        for path in sorted((ROOT / folder).rglob("*.py")):
            if ">>> " not in path.read_text(encoding="utf-8"):
                continue
            parts = path.relative_to(ROOT / folder).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            names.append(".".join((package, *parts)))
    return names


MODULES = modules_with_examples()


def test_examples_are_found():
    """The scan finds the documented modules (it is not silently empty)."""
    assert "innatecoder.dsl.karel" in MODULES and "innatecoder.agents.shc" in MODULES


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name, tmp_path, monkeypatch):
    """Every example of the module passes (run in a scratch folder)."""
    monkeypatch.chdir(tmp_path)  # examples that write files write them here
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    tests = [t for t in finder.find(module, name) if t.examples]
    assert tests, f"{name} has '>>> ' in its source but no docstring example"
    for test in tests:
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} example(s) failed in {name}"
