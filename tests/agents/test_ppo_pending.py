"""The SB3 hooks' budget check that counts episodes and steps not yet reported."""

from innatecoder.agents.callbacks import RunMonitor
from innatecoder.agents.ppo import spent_with_pending
from innatecoder.agents.types import Budget, RunInfo


def _monitor(budget: Budget) -> RunMonitor:
    return RunMonitor(budget, None, RunInfo("PPO", "env", 0, budget), None)


def test_pending_steps_count_towards_a_step_budget() -> None:
    """Reported and unreported steps together spend a step budget."""
    m = _monitor(Budget(100, "steps"))
    m.steps = 60
    assert not spent_with_pending(m, 0, 39)
    assert spent_with_pending(m, 0, 40)


def test_pending_episodes_count_towards_an_episode_budget() -> None:
    """Reported and unreported episodes together spend an episode budget."""
    m = _monitor(Budget(10, "episodes"))
    m.episodes = 7
    assert not spent_with_pending(m, 2, 10**6)
    assert spent_with_pending(m, 3, 0)
