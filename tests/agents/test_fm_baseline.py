import pytest

from innatecoder.agents import FoundationModelBaseline

ENV = "Karel-Harvester-v0"


def test_fm_with_no_parsable_program_refuses_to_run():
    """FM given only garbage raises a ValueError with the reasons instead of scoring 0.0."""
    agent = FoundationModelBaseline(programs=["not a program", "run { fly }"])
    with pytest.raises(
        ValueError, match="none of the 2 programs .* parses: expected a statement"
    ):
        agent.learn(ENV, budget=5, seed=0)


def test_fm_evaluates_the_programs_that_parse():
    """One good program among rejects is evaluated; the rejects are counted."""
    good = "DEF run m( WHILE c( frontIsClear c) w( pickMarker move w) m)"
    agent = FoundationModelBaseline(programs=["not a program", good])
    policy = agent.learn(ENV, budget=5, seed=0)
    assert policy.text == good
    assert agent.option_report.rejected == 1
