"""Behaviour shared by every bundled agent, on tiny budgets."""

import random

import pytest

from innatecoder.agents import (
    SHC,
    FoundationModelBaseline,
    InnateCoder,
    LISSOnline,
    LISSRandom,
)
from innatecoder.agents.callbacks import CurveRecorder
from innatecoder.agents.evaluation import evaluate_policy
from innatecoder.dsl.karel import ProgramPolicy, sample_program

ENV = "Karel-Harvester-v0"
AGENTS = {
    "shc": lambda: SHC(k=50),
    "ic": lambda: InnateCoder(k=50),
    "liss-o": lambda: LISSOnline(k=20),
    "liss-r": lambda: LISSRandom(k=50),
    "fm": FoundationModelBaseline,
}


@pytest.fixture(scope="module")
def random_best():
    """Best mean return of ten random grammar programs on the same initial states."""
    rng = random.Random(0)
    return max(
        evaluate_policy(ProgramPolicy(sample_program(rng)), ENV).mean_return
        for _ in range(10)
    )


def curve(agent, seed, budget=200, env=ENV):
    rec = CurveRecorder()
    policy = agent.learn(env, budget=budget, seed=seed, callback=rec)
    return policy, [
        (p.evaluations, p.episodes, p.steps, p.best_return, p.best_program)
        for p in rec.points
    ]


@pytest.mark.parametrize("name", AGENTS)
def test_agent_beats_random_programs_on_an_easy_task(name, random_best):
    """Within 300 evaluations every agent beats the best of ten random programs."""
    policy, points = curve(AGENTS[name](), seed=0, budget=300)
    assert policy.final.best_return > random_best
    assert points[-1][3] == pytest.approx(policy.final.best_return)


@pytest.mark.parametrize("name", AGENTS)
def test_fixed_seed_gives_the_same_curve_twice(name):
    """Same seed, same learning curve (counters, returns and programs)."""
    _, a = curve(AGENTS[name](), seed=3)
    _, b = curve(AGENTS[name](), seed=3)
    assert a == b and a


@pytest.mark.parametrize("name", ["shc", "ic", "liss-o", "liss-r"])
def test_different_seeds_give_different_searches(name):
    """Another seed starts from another random program."""
    _, a = curve(AGENTS[name](), seed=1, budget=30)
    _, b = curve(AGENTS[name](), seed=2, budget=30)
    assert a != b


@pytest.mark.parametrize("name", AGENTS)
def test_learned_policy_acts_in_the_env_and_scores_its_return(name):
    """The returned policy, rolled out again, gets the best return the curve reports."""
    policy, _ = curve(AGENTS[name](), seed=0, budget=100)
    again = evaluate_policy(policy, ENV)
    assert again.mean_return == pytest.approx(policy.final.best_return)


@pytest.mark.parametrize(
    ("budget", "counter", "limit"),
    [
        ("160 episodes", "episodes", 160),
        ("400 steps", "steps", 400),
        (25, "evaluations", 25),
    ],
)
def test_budget_units_stop_the_search(budget, counter, limit):
    """Budgets in episodes, steps or evaluations end the run once reached."""
    policy = SHC(k=20, target_return=None).learn(ENV, budget=budget, seed=0)
    used = getattr(policy.final, counter)
    assert used >= limit
    per_eval = {"episodes": 16, "evaluations": 1, "steps": 10_000 * 16}[counter]
    assert used < limit + per_eval


def test_seconds_budget_stops_the_search():
    """A wall-clock budget ends the run shortly after it is spent."""
    policy = SHC(k=20, target_return=None).learn(ENV, budget="0.3s", seed=0)
    assert 0.3 <= policy.final.seconds < 5


def test_identical_programs_are_evaluated_once():
    """A program text met twice costs one evaluation (and is reported once)."""
    from innatecoder.agents.callbacks import RunMonitor
    from innatecoder.agents.evaluation import ProgramEvaluator
    from innatecoder.agents.types import Budget, RunInfo
    from innatecoder.dsl.karel import parse
    from innatecoder.dsl.karel.search import KarelLanguage

    reported = []
    monitor = RunMonitor(Budget(10), reported.append, RunInfo("t", ENV, 0, Budget(10)))
    ev = ProgramEvaluator(KarelLanguage().scorer(ENV), monitor, lambda p: p.canonical())
    a = parse("DEF run m( WHILE c( frontIsClear c) w( pickMarker move w) m)")
    b = parse("run { while (frontIsClear) { pickMarker; move } }")  # same program
    assert ev.evaluate(a) == ev.evaluate(b) > 0
    assert monitor.evaluations == 1 and ev.cache_hits == 1 and len(reported) == 1


def test_callback_false_stops_an_agent():
    """A callback returning False ends learn() after that evaluation."""
    policy = InnateCoder(k=20).learn(
        ENV, budget=1000, seed=0, callback=lambda p: p.evaluations < 7
    )
    assert policy.final.evaluations == 7


def test_target_return_ends_the_search_early():
    """Reaching target_return stops the run before the budget."""
    policy = SHC(k=20, target_return=0.05).learn(ENV, budget=5000, seed=0)
    assert policy.final.best_return >= 0.05
    assert policy.final.evaluations < 5000


@pytest.mark.parametrize(
    ("factory", "error"),
    [
        (lambda: SHC(k=0), ValueError),
        (lambda: SHC(seeds=[]), ValueError),
        (lambda: InnateCoder(epsilon=1.5), ValueError),
        (lambda: InnateCoder(epsilon="high"), TypeError),
        (lambda: InnateCoder(programs="DEF run m( move m)"), TypeError),
        (lambda: InnateCoder(corpus_variant="most"), ValueError),
        (lambda: LISSRandom(n_programs=0), ValueError),
    ],
)
def test_bad_agent_arguments_raise_clear_errors(factory, error):
    """Bad constructor arguments raise ValueError/TypeError naming the value."""
    with pytest.raises(error):
        factory()


def test_bad_env_is_a_value_error():
    """An unknown env id is a ValueError, not a deep traceback."""
    with pytest.raises(ValueError, match="Karel-Nope-v0"):
        SHC().learn("Karel-Nope-v0", budget=5)
