"""The search agents are language-pluggable: any SearchLanguage, Karel by default."""

from __future__ import annotations

import json
import random
from collections.abc import Hashable, Mapping, Sequence
from typing import Any

import pytest

from innatecoder.agents import (
    SHC,
    FoundationModelBaseline,
    InnateCoder,
    LISSOnline,
    LISSRandom,
)
from innatecoder.agents.callbacks import CurveRecorder
from innatecoder.dsl.errors import MutationError
from innatecoder.dsl.karel.search import KarelLanguage
from innatecoder.dsl.search import Score, SearchLanguage

AGENTS = {
    "shc": SHC,
    "ic": InnateCoder,
    "liss-o": LISSOnline,
    "liss-r": LISSRandom,
    "fm": FoundationModelBaseline,
}


class _Echo:
    """A policy that plays its program's digits in turn."""

    def __init__(self, program: tuple[int, ...]) -> None:
        self.program, self.i = program, 0

    def reset(self) -> None:
        self.i = 0

    def act(self, observation: Any) -> int | None:
        if self.i >= len(self.program):
            return None
        self.i += 1
        return self.program[self.i - 1]


class DigitLanguage:
    """A toy language: programs are three digits, the task ``"sum:N"`` wants sum N."""

    name = "digits"
    filter_mode = "signature"

    def load(self, texts: Sequence[str]) -> tuple[list[Any], list[str]]:
        programs, reasons = [], []
        for text in texts:
            parts = text.split()
            if len(parts) == 3 and all(p in "0123456789" for p in parts):
                programs.append(tuple(int(p) for p in parts))
            else:
                reasons.append("not three digits")
        return programs, reasons

    def key(self, program: tuple[int, ...]) -> str:
        return " ".join(map(str, program))

    def sample(self, rng: random.Random) -> tuple[int, ...]:
        return tuple(int(rng.random() * 4) for _ in range(3))

    sample_capped = sample

    def mutate(self, program: tuple[int, ...], rng: random.Random) -> tuple[int, ...]:
        i = int(rng.random() * 3)
        return program[:i] + (int(rng.random() * 10),) + program[i + 1 :]

    def subprograms(self, program: tuple[int, ...]) -> list[tuple[Hashable, Any]]:
        return [("digit", (d,)) for d in program]

    def slot_options(
        self, groups: Mapping[Hashable, Sequence[Any]], slot: Hashable
    ) -> list[Any]:
        return list(groups.get(slot, ()))

    def replace_node(
        self, program: tuple[int, ...], rng: random.Random, propose: Any, max_tries: int
    ) -> tuple[int, ...]:
        for _ in range(max_tries):
            i = int(rng.random() * 3)
            new = propose("digit", program[i : i + 1], rng)
            if new is not None:
                return program[:i] + new + program[i + 1 :]
        raise MutationError("no replacement")

    def behaviour_states(
        self, rng: random.Random, n: int, programs: Sequence[Any] = ()
    ) -> list[int]:
        return list(range(n))

    def tracer(self) -> Any:
        return lambda program, state: program[state % 3]

    def check_corpus(self, corpus: str) -> str:
        if corpus not in ("hand", "toy"):
            raise ValueError(f"no digit corpus {corpus!r}")
        return corpus

    def model_answers(
        self, task: Any, corpus: str = "hand", variant: str = "more"
    ) -> tuple[list[str], str]:
        return ["9 9 9", "9 0 9", "oops"], f"toy:{corpus}/{variant}"

    def policy(self, program: tuple[int, ...]) -> _Echo:
        return _Echo(program)

    def scorer(self, task: Any) -> Any:
        target = int(str(task).split(":")[1])
        return lambda p: Score(1.0 - abs(sum(p) - target) / 27, 1, len(p))


def test_both_languages_satisfy_the_protocol():
    """KarelLanguage and a toy language are SearchLanguages; a string is refused."""
    assert isinstance(KarelLanguage(), SearchLanguage)
    assert isinstance(DigitLanguage(), SearchLanguage)
    with pytest.raises(TypeError, match="SearchLanguage"):
        SHC(language="karel")  # type: ignore[arg-type]


@pytest.mark.parametrize("name", list(AGENTS))
def test_every_agent_searches_a_non_karel_language(name):
    """Each agent finds the toy task's best program with no Karel machinery."""
    kwargs: dict[str, Any] = {"shc": {"k": 30}, "fm": {}}.get(
        name, {"k": 30, "filter_states": 3}
    )
    agent = AGENTS[name](language=DigitLanguage(), **kwargs)
    policy = agent.learn("sum:27", budget=400, seed=1)
    assert policy.text == "9 9 9" and policy.mean_return == 1.0
    policy.reset()
    assert [policy.act(None) for _ in range(4)] == [9, 9, 9, None]


def test_model_answers_come_from_the_language():
    """InnateCoder's options are the typed sub-programs of the language's answers."""
    agent = InnateCoder(language=DigitLanguage(), k=5, filter_states=3)
    agent.learn("sum:3", budget=3, seed=0)
    report = agent.option_report
    assert report is not None and report.source == "toy:hand/more"
    assert (report.parsed, report.rejected, report.kept) == (2, 1, 2)
    assert sorted(agent.pool.groups["digit"]) == [(0,), (9,)]


@pytest.mark.parametrize("name", ["ic", "liss-r", "fm"])
def test_the_language_checks_the_corpus_name(name):
    """corpus= is checked by the language's own rule when the agent is built."""
    agent = AGENTS[name](language=DigitLanguage(), corpus="toy")
    assert agent.corpus == "toy"
    with pytest.raises(ValueError, match="no digit corpus 'tiny'"):
        AGENTS[name](language=DigitLanguage(), corpus="tiny")
    with pytest.raises(ValueError, match="unknown corpus 'toy'"):
        AGENTS[name](corpus="toy")  # Karel's rule: the bundled Karel corpora


def test_karel_settings_with_another_language_are_refused():
    """Karel's limits and seeds belong on KarelLanguage once language= is given."""
    with pytest.raises(ValueError, match="max_depth.*seeds|seeds.*max_depth"):
        SHC(language=DigitLanguage(), max_depth=3, seeds=[0, 1])
    agent = SHC(language=KarelLanguage(max_depth=3, seeds=[0, 1]))
    assert agent.seeds == (0, 1) and agent.language.limits.max_depth == 3


def test_default_language_equals_an_explicit_karel_language():
    """SHC() and SHC(language=KarelLanguage()) give the same curve for a seed."""
    curves = []
    for agent in (SHC(k=20), SHC(k=20, language=KarelLanguage())):
        recorder = CurveRecorder()
        agent.learn("Karel-Harvester-v0", budget=40, seed=3, callback=recorder)
        curves.append(
            [(p.evaluations, p.steps, p.best_program) for p in recorder.points]
        )
    assert curves[0] == curves[1]


#: Final points of ``innatecoder karel compare --tasks DoorKey --seeds 1 --budget 300``
#: (seed 0), recorded before the search was made language-pluggable.
PINNED = {
    "shc": (
        300,
        4800,
        11168,
        0.09375,
        (
            "DEF run m( WHILE c( frontIsClear c) w( turnRight move pickMarker "
            "turnRight w) IF c( leftIsClear c) i( pickMarker move move pickMarker "
            "i) m)"
        ),
    ),
    "ic": (
        300,
        4800,
        90730,
        0.46875,
        (
            "DEF run m( turnRight REPEAT R=19 r( IF c( markersPresent c) i( "
            "pickMarker i) WHILE c( noMarkersPresent c) w( IFELSE c( frontIsClear "
            "c) i( move i) ELSE e( turnLeft e) w) r) m)"
        ),
    ),
    "liss-o": (
        300,
        4800,
        10294,
        0.0625,
        (
            "DEF run m( IF c( frontIsClear c) i( WHILE c( frontIsClear c) w( move "
            "turnLeft pickMarker pickMarker w) WHILE c( not c( frontIsClear c) c) "
            "w( turnRight putMarker turnRight turnLeft w) i) m)"
        ),
    ),
    "liss-r": (
        300,
        4800,
        14833,
        0.0625,
        (
            "DEF run m( REPEAT R=17 r( IF c( frontIsClear c) i( move pickMarker "
            "move i) r) m)"
        ),
    ),
    "fm": (
        63,
        1008,
        24160,
        0.8125,
        (
            "DEF run m( WHILE c( noMarkersPresent c) w( IFELSE c( frontIsClear c) "
            "i( move i) ELSE e( turnLeft e) w) pickMarker WHILE c( frontIsClear c) "
            "w( move w) turnLeft WHILE c( noMarkersPresent c) w( IFELSE c( "
            "rightIsClear c) i( turnRight move i) ELSE e( IFELSE c( frontIsClear c) "
            "i( move i) ELSE e( turnLeft e) e) w) putMarker m)"
        ),
    ),
}


@pytest.mark.parametrize("name", list(PINNED))
def test_karel_runs_are_unchanged(name):
    """Seeded Karel runs end exactly where they ended before the refactor."""
    final = AGENTS[name]().learn("Karel-DoorKey-v0", budget=300, seed=0).final
    got = (final.evaluations, final.episodes, final.steps, final.best_return)
    evaluations, episodes, steps, best, program = PINNED[name]
    assert got == (evaluations, episodes, steps, pytest.approx(best))
    assert final.best_program == program


# Corpora ---------------------------------------------------------------------------


@pytest.fixture
def tiny_corpus(tmp_path, monkeypatch):
    """A corpus folder ``tiny`` with two Harvester answers, one of them a solution."""
    from innatecoder.agents.foundation.corpus import CORPUS_DIR
    from innatecoder.dsl.karel import search

    lines = (CORPUS_DIR / "Harvester.jsonl").read_text().splitlines()
    prompt, answer = json.loads(lines[0]), json.loads(lines[1])
    assert prompt["type"] == "prompt" and answer["type"] == "answer"
    texts = [
        "DEF run m( turnRight turnRight WHILE c( frontIsClear c) w( move w) turnRight "
        "REPEAT R=3 r( WHILE c( frontIsClear c) w( pickMarker move w) pickMarker "
        "turnRight move turnRight WHILE c( frontIsClear c) w( pickMarker move w) "
        "pickMarker turnLeft move turnLeft r) m)",
        "run { move }",
    ]
    rows = [prompt] + [
        {**answer, "choice": i, "source": "test", "answer": t}
        for i, t in enumerate(texts)
    ]
    (tmp_path / "tiny").mkdir()
    (tmp_path / "tiny" / "Harvester.jsonl").write_text(
        "".join(json.dumps(r) + "\n" for r in rows)
    )
    (tmp_path / "empty").mkdir()  # no task files: not a Karel corpus
    monkeypatch.setattr(search, "_corpus_dir", lambda: tmp_path)
    return texts


def test_corpus_selects_the_answers(tiny_corpus):
    """corpus="tiny" reads corpus/tiny/<Task>.jsonl; "hand" stays the default."""
    from innatecoder.dsl.karel.search import karel_corpora

    assert karel_corpora() == ("hand", "tiny")
    texts, source = KarelLanguage().model_answers("Karel-Harvester-v0", "tiny")
    assert texts == tiny_corpus and source == "corpus:tiny:Harvester/more"
    ic = InnateCoder(corpus="tiny", k=5)
    ic.learn("Karel-Harvester-v0", budget=2, seed=0)
    assert ic.option_report is not None and ic.option_report.answers == 2
    assert LISSRandom(corpus="tiny")._count("Karel-Harvester-v0") == 2
    fm = FoundationModelBaseline(corpus="tiny", target_return=None)
    fm = fm.learn("Karel-Harvester-v0", 10)
    assert fm.final.evaluations == 2 and fm.mean_return == pytest.approx(1.0)
    assert InnateCoder().corpus == "hand"


def test_unknown_corpus_is_named_with_the_available_ones(tiny_corpus):
    """A corpus that does not exist is a ValueError listing the bundled ones, at once."""
    for agent in (InnateCoder, LISSRandom, FoundationModelBaseline):
        with pytest.raises(ValueError, match=r"unknown corpus 'nope'.*'hand', 'tiny'"):
            agent(corpus="nope")
    with pytest.raises(ValueError, match="no answers for task 'DoorKey'"):
        KarelLanguage().model_answers("Karel-DoorKey-v0", "tiny")


def test_corpus_param_through_the_harness(tiny_corpus, tmp_path, capsys):
    """`--param fm.corpus=tiny` runs on that corpus; an unknown name is exit status 2."""
    from innatecoder.agents.cli import main

    def compare(out: str, corpus: str) -> int:
        return main([
            "karel", "compare", "--tasks", "Harvester", "--agents", "fm,ic",
            "--seeds", "1", "--budget", "5", "--workers", "1", "--no-progress",
            "--out", str(tmp_path / out),
            "--param", f"fm.corpus={corpus}", "--param", f"ic.corpus={corpus}",
            "--param", "fm.target_return=null",
        ])  # fmt: skip

    assert compare("a", "tiny") == 0
    run = json.loads((tmp_path / "a/runs/Harvester/fm/seed_0.json").read_text())
    assert run["summary"]["evaluations"] == 2
    assert run["summary"]["final_return"] == pytest.approx(1.0)
    assert compare("b", "nope") == 2
    assert "unknown corpus 'nope'" in capsys.readouterr().err
    assert not (tmp_path / "b" / "runs").exists()
