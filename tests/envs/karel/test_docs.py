"""The generated env reference in docs/ and README.md matches the task docstrings."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]


def load_generator():
    spec = importlib.util.spec_from_file_location(
        "gen_env_docs", ROOT / "docs" / "gen_env_docs.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_env_docs_are_up_to_date():
    """docs/karel-envs.md and the README block equal a fresh generation."""
    gen = load_generator()
    block = gen.render()
    assert (ROOT / "docs" / "karel-envs.md").read_text(encoding="utf-8") == (
        "# Karel environments\n\n" + block
    ), "run: python docs/gen_env_docs.py"
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert f"{gen.START}\n{block}\n{gen.END}" in readme, (
        "run: python docs/gen_env_docs.py"
    )


def test_every_task_is_documented():
    """Each task section carries the fixed headings."""
    from innatecoder.envs import KAREL_ENVS

    block = load_generator().render()
    task_classes = len({spec.entry_point for spec in KAREL_ENVS})  # sparse share one
    for heading in (
        "Initial state",
        "Rewards",
        "Termination",
        "Differences from prog_policies",
    ):
        assert block.count(f"#### {heading}") == task_classes
