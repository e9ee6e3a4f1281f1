"""Prompts: grammar, guidelines and task text for every task and variant."""

from __future__ import annotations

import pytest

from innatecoder.agents.foundation import (
    GRAMMAR,
    GUIDELINES,
    TASK_DESCRIPTIONS,
    TASKS,
    VARIANTS,
    build_prompt,
    task_description,
)

SYMBOLS = [
    "run",
    "WHILE",
    "REPEAT",
    "IF",
    "ELSE",
    "not",
    "frontIsClear",
    "leftIsClear",
    "rightIsClear",
    "markersPresent",
    "noMarkersPresent",
    "move",
    "turnLeft",
    "turnRight",
    "pickMarker",
    "putMarker",
]


def test_the_ten_paper_tasks_have_both_variants():
    """Each of the ten tasks has a non-empty 'more' and 'less' description."""
    assert len(TASKS) == 10 and set(TASK_DESCRIPTIONS) == set(TASKS)
    for task in TASKS:
        more, less = task_description(task, "more"), task_description(task, "less")
        assert more and less and len(less) < len(more)


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_prompt_holds_grammar_guidelines_and_task(task, variant):
    """The user message carries the CFG, the guidelines and that task's text."""
    messages = build_prompt(task, variant)
    assert [m["role"] for m in messages] == ["system", "user"]
    user = messages[1]["content"]
    assert GRAMMAR in user and GUIDELINES in user
    assert TASK_DESCRIPTIONS[task][variant] in user
    other = "less" if variant == "more" else "more"
    assert TASK_DESCRIPTIONS[task][other] not in user


def test_grammar_gives_the_brace_syntax_and_explains_every_symbol():
    """Every DSL symbol appears in a grammar rule and in an explanation line."""
    rules, _, explained = GRAMMAR.partition("What each symbol means:")
    assert "run { s }" in rules and "REPEAT R=n { s }" in rules
    assert "IF (b) { s } ELSE { s }" in rules and "not (h)" in rules
    assert "0 to 19" in rules
    lines = [x for x in explained.splitlines() if x.startswith("- ")]
    for symbol in SYMBOLS:
        assert symbol in rules, symbol
        assert any(symbol in line.split(":")[0] for line in lines), symbol


def test_guidelines_state_the_four_paper_rules():
    """At most 8 lines, start with run, no '...', answer in program tags."""
    assert "at most 8 lines" in GUIDELINES
    assert "start with `run`" in GUIDELINES
    assert "`...`" in GUIDELINES
    assert "<program>" in GUIDELINES and "</program>" in GUIDELINES


def test_grammar_example_is_itself_a_valid_program():
    """The example program shown to the model parses with the project's parser."""
    karel = pytest.importorskip("innatecoder.dsl.karel")
    example = GRAMMAR.strip().splitlines()[-1].strip()
    assert example.startswith("run {")
    karel.parse(example)


@pytest.mark.parametrize(
    "task, variant, error",
    [
        ("Maze", "more", ValueError),
        ("Seeder", "most", ValueError),
        (3, "more", TypeError),
    ],
)
def test_bad_task_or_variant_is_a_clear_error(task, variant, error):
    """Unknown tasks or variants raise, naming the bad value."""
    with pytest.raises(error, match=str(task) if error is TypeError else "unknown"):
        build_prompt(task, variant)


def test_a_task_name_in_the_wrong_case_gets_a_suggestion():
    """'seeder' is refused with a pointer to 'Seeder'."""
    with pytest.raises(ValueError, match="did you mean 'Seeder'"):
        build_prompt("seeder")
