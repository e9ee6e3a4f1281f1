"""CEM and CEBS in the VAE's latent space."""

import pytest

torch = pytest.importorskip("torch")

import innatecoder.envs  # noqa: E402, F401
from innatecoder.agents import CEBS, CEM  # noqa: E402
from innatecoder.agents.cem import CEM_SETTINGS, CEMSettings  # noqa: E402
from innatecoder.agents.program_search import make_rngs  # noqa: E402
from innatecoder.dsl.karel import evaluate  # noqa: E402


def test_cem_takes_the_reference_row_of_the_task():
    """Settings left unset come from karel-reference §6 for the task."""
    assert CEM().settings_for("Karel-Harvester-v0") == CEMSettings(32, 0.1, 0.5, True)
    assert CEM(sigma=0.3).settings_for("Karel-Snake-v0") == CEMSettings(
        32, 0.2, 0.3, False
    )
    assert len(CEM_SETTINGS) == 10


def test_cebs_uses_its_own_population_and_restarts():
    """CEBS: population 64, elite 0.25, restarts after 5, no mean, sigma per task."""
    agent = CEBS()
    s = agent.settings_for("Karel-TopOff-v0")
    assert (s.population, s.elite_rate, s.sigma) == (64, 0.25, 0.25)
    assert agent.restart_timeout == 5 and not agent.reduce_to_mean


def test_bad_settings_are_clear_errors():
    """Out-of-range settings are ValueErrors naming the argument."""
    with pytest.raises(ValueError, match="elite_rate"):
        CEM(elite_rate=1.5)
    with pytest.raises(ValueError, match="population"):
        CEM(population=0)
    with pytest.raises(ValueError, match="no CEM settings"):
        CEM().settings_for("Karel-Nope-v0")


def test_cem_improves_over_its_initial_population():
    """On Harvester a tiny budget beats the best program of the first population."""
    agent = CEM()
    seed = 0
    gen, _ = make_rngs(seed)
    first = gen.standard_normal((32, agent.vae.config.latent))
    programs = agent.vae.decode(torch.as_tensor(first, dtype=torch.float32))
    initial_best = max(
        evaluate(p, "Karel-Harvester-v0").mean_return for p in set(programs)
    )
    policy = agent.learn("Karel-Harvester-v0", budget=150, seed=seed)
    assert policy.final.evaluations <= 150
    assert policy.mean_return > initial_best


def test_cem_curve_counts_sixteen_episodes_per_evaluation():
    """Every evaluation is 16 episodes; the budget in evaluations is respected."""
    points = []
    policy = CEBS().learn("Karel-DoorKey-v0", budget=40, seed=1, callback=points.append)
    assert 0 < policy.final.evaluations <= 40
    assert policy.final.episodes == 16 * policy.final.evaluations
    assert [p.evaluations for p in points] == list(range(1, len(points) + 1))
    assert policy.text is not None and policy.mean_return == policy.final.best_return
