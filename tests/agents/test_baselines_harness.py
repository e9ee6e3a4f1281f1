"""The latent and deep-RL baselines through ``karel compare``."""

import pytest

pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

from innatecoder.agents.cli import main  # noqa: E402
from innatecoder.agents.harness.registry import AGENTS, resolve_factory  # noqa: E402


def test_the_four_baselines_are_registered():
    """cem, cebs, ppo and hprl-ppo resolve to their classes."""
    names = {n: resolve_factory(n).__name__ for n in ("cem", "cebs", "ppo", "hprl-ppo")}
    assert names == {"cem": "CEM", "cebs": "CEBS", "ppo": "PPO", "hprl-ppo": "HPRLPPO"}
    assert {"ic", "shc"} <= set(AGENTS)


def test_compare_runs_cem_and_shc_on_one_episode_axis(tmp_path, capsys):
    """`karel compare --agents shc,cem --budget-unit episodes` finishes both runs."""
    argv = [
        "karel", "compare", "--tasks", "Harvester", "--agents", "shc,cem",
        "--seeds", "1", "--budget", "160", "--budget-unit", "episodes",
        "--out", str(tmp_path), "--no-progress", "--x-axis", "episodes",
    ]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "2 runs done" in out and "| Harvester |" in out
    assert (tmp_path / "curves_episodes.png").is_file()
