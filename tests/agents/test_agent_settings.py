"""An agent setting the agent does not have is named with the settings it does have."""

from __future__ import annotations

import pytest

from innatecoder.agents.cli import main
from innatecoder.agents.harness.registry import AgentSpec, build_agent


def test_unknown_setting_names_the_agent_and_its_settings():
    """build_agent refuses a misspelt key with a ValueError listing the real ones."""
    with pytest.raises(ValueError, match=r"agent 'shc' has no setting 'kk'") as info:
        build_agent(AgentSpec("shc", {"kk": 3}))
    message = str(info.value)
    assert "'k'" in message and "'best_of_k'" in message  # SHC's own settings
    assert "__init__" not in message  # no Python internals in the message
    assert build_agent(AgentSpec("shc", {"k": 3}))  # a real setting still builds


def test_compare_with_a_misspelt_param_fails_before_any_run(tmp_path, capsys):
    """`--param shc.kk=3` is exit status 2, naming kk, with no run folder written."""
    argv = [
        "karel", "compare", "--tasks", "Harvester", "--agents", "shc",
        "--seeds", "1", "--budget", "5", "--out", str(tmp_path / "out"),
        "--no-progress", "--param", "shc.kk=3",
    ]  # fmt: skip
    assert main(argv) == 2
    assert "agent 'shc' has no setting 'kk'" in capsys.readouterr().err
    assert not (tmp_path / "out" / "runs").exists()
