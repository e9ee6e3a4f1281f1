"""The MicroRTS prompt (map description from the file) and the bundled MicroRTS corpus."""

from __future__ import annotations

import json

import pytest

from innatecoder.agents.foundation.corpus.microrts.make_corpus import corpus_answers
from innatecoder.agents.foundation.microrts_corpus import (
    MICRORTS_CORPUS_DIR,
    load_microrts_corpus,
    load_microrts_corpus_recording,
    microrts_corpus_path,
)
from innatecoder.agents.foundation.microrts_prompts import (
    MICRORTS_MAPS,
    build_microrts_prompt,
    describe_map,
)
from innatecoder.agents.foundation.recording import prompt_id
from innatecoder.dsl.microrts import parse_answer


def test_map_description_is_computed_from_the_map_file():
    """Size, bank, bases, workers and resource cells come from the map's units."""
    text = describe_map("basesWorkers24x24")
    assert "24 cells wide and 24 cells tall" in text
    assert (
        "Player 0 starts with 5 resources: 1 Base at (2, 2); 1 Worker at (1, 1)" in text
    )
    assert (
        "Player 1 starts with 5 resources: 1 Base at (21, 21); 1 Worker at (22, 22)"
        in text
    )
    assert "4 resource cells holding 100 resources" in text
    nowhere = describe_map("NoWhereToRun9x8")
    assert "no Worker" in nowhere and "It has no walls." in nowhere
    assert "walls that no unit can enter" in describe_map("BloodBath64x64")


def test_prompt_gives_grammar_without_conditionals_commands_and_guidelines():
    """The prompt holds every command, no if in the grammar, and the <strategy> rule."""
    messages = build_microrts_prompt("BWDistantResources32x32")
    assert [m["role"] for m in messages] == ["system", "user"]
    user = messages[1]["content"]
    for command in (
        "u.build(T, D, N)",
        "u.train(T, D, N)",
        "u.moveToUnit(Tp, Op)",
        "u.attack(Op)",
        "u.harvest(N)",
        "u.attackIfInRange()",
        "u.moveAway()",
    ):
        assert command in user
    grammar = user.split("context-free grammar:")[1].split("How a strategy runs")[0]
    assert "if" not in grammar
    assert "<strategy>" in user and "no if statements" in user


@pytest.mark.parametrize("bad", ["NoWhere", "nowheretorun9x8", "", "maps/x.xml"])
def test_unknown_map_is_a_clear_error_listing_the_maps(bad):
    """An unknown map name raises ValueError naming the shipped maps."""
    with pytest.raises(ValueError, match="shipped maps: NoWhereToRun9x8"):
        build_microrts_prompt(bad)


@pytest.mark.parametrize("map_name", MICRORTS_MAPS)
def test_corpus_has_120_hand_written_answers_for_the_current_prompt(map_name):
    """120 answers per paper map, labelled hand-written, for today's prompt wording."""
    lines = [
        json.loads(x) for x in microrts_corpus_path(map_name).read_text().splitlines()
    ]
    answers = [x for x in lines if x["type"] == "answer"]
    assert len(answers) == 120 == len(load_microrts_corpus(map_name))
    assert {x["source"] for x in answers} == {"hand-written"}
    assert {x["task"] for x in answers} == {map_name}
    recording = load_microrts_corpus_recording(map_name)
    pid = prompt_id(build_microrts_prompt(map_name))
    assert recording.prompts[pid].as_messages() == build_microrts_prompt(map_name)
    assert {a.prompt_id for a in recording.answers} == {pid}


@pytest.mark.parametrize("map_name", MICRORTS_MAPS)
def test_most_answers_parse_into_distinct_strategies(map_name):
    """The tolerant parser reads 80-95% of the answers; at least 90 distinct programs."""
    parsed = set()
    readable = 0
    for answer in load_microrts_corpus(map_name):
        programs, _ = parse_answer(answer)
        readable += bool(programs)
        parsed.update(p.to_text() for p in programs)
    assert 96 <= readable <= 114
    assert len(parsed) >= 90


@pytest.mark.parametrize("map_name", MICRORTS_MAPS)
def test_corpus_files_are_what_the_script_writes(map_name):
    """make_corpus.py reproduces the shipped answers exactly (it is deterministic)."""
    assert [t for _, t in corpus_answers(map_name)] == load_microrts_corpus(map_name)


def test_corpus_readme_says_not_model_output():
    """The corpus README labels the data as written by the project, not by a model."""
    text = (MICRORTS_CORPUS_DIR / "README.md").read_text().lower()
    assert "not model output" in text and "make_corpus.py" in text


def test_unknown_corpus_and_uncovered_map_are_clear_errors(tmp_path):
    """A bad corpus name lists the named corpora; a folder without the map says so."""
    with pytest.raises(
        ValueError, match="unknown MicroRTS corpus 'gpt'.*available: hand"
    ):
        load_microrts_corpus("NoWhereToRun9x8", "gpt")
    (tmp_path / "basesWorkers24x24.jsonl").write_text("")
    with pytest.raises(
        ValueError,
        match="no answers for map 'NoWhereToRun9x8'.*covers basesWorkers24x24",
    ):
        load_microrts_corpus("NoWhereToRun9x8", str(tmp_path))
    with pytest.raises(ValueError, match="shipped maps"):
        load_microrts_corpus("Atlantis", "hand")


def test_a_recorded_file_is_a_corpus(tmp_path):
    """The path of a recording with answers for the map loads like the bundled corpus."""
    source = microrts_corpus_path("NoWhereToRun9x8")
    copy = tmp_path / "model.jsonl"
    copy.write_text("\n".join(source.read_text().splitlines()[:4]) + "\n")
    assert (
        load_microrts_corpus("NoWhereToRun9x8", str(copy))
        == load_microrts_corpus("NoWhereToRun9x8")[:3]
    )
