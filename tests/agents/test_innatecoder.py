import random

import pytest

from innatecoder.agents import (
    FoundationModelBaseline,
    InnateCoder,
    LISSOnline,
    LISSRandom,
)
from innatecoder.agents.innatecoder import corpus_task
from innatecoder.agents.program_search import OptionPool
from innatecoder.dsl.karel import parse

ENV = "Karel-Harvester-v0"
GOOD = "DEF run m( WHILE c( frontIsClear c) w( pickMarker move w) m)"
GARBAGE = [
    "I am sorry, I cannot write Karel programs.",
    "",
    "run { move( }",
    "DEF run m( REPEAT R=36 r( move r) m)",
    "<program>DEF run m( IF c( x c) i( move i) m)</program>",
]


def test_garbage_answers_are_rejected_with_counts_and_never_fatal():
    """Unparsable answers are counted by reason; the good ones still give options."""
    agent = InnateCoder([*GARBAGE, GOOD, "run { turnLeft; move; pickMarker }"], k=20)
    policy = agent.learn(ENV, budget=30, seed=0)
    report = agent.option_report
    assert report.answers == 7
    assert report.parsed == 2 and report.rejected == 5
    assert sum(n for _, n in report.reject_reasons) == 5
    assert ("empty answer", 1) in report.reject_reasons
    assert report.options > 0 and len(agent.pool) == report.options
    assert policy.final.evaluations == 30


def test_all_garbage_falls_back_to_syntax_search():
    """With no usable answer the option set is empty and the search still runs."""
    agent = InnateCoder(GARBAGE, k=20)
    policy = agent.learn(ENV, budget=25, seed=0)
    assert agent.option_report.parsed == 0 and agent.option_report.options == 0
    assert policy.final.evaluations == 25


def test_behaviour_filter_keeps_one_program_per_behaviour():
    """Two texts of programs that act alike leave one survivor; off keeps both."""
    same = [
        "DEF run m( turnLeft move m)",
        "DEF run m( turnLeft IFELSE c( frontIsClear c) i( move i) ELSE e( move e) m)",
    ]
    on = InnateCoder(same, k=5)
    on.learn(ENV, budget=2, seed=0)
    off = InnateCoder(same, k=5, behaviour_filter=False)
    off.learn(ENV, budget=2, seed=0)
    assert on.option_report.distinct == 2
    assert off.option_report.kept == 2
    assert on.option_report.kept == 1


def test_semantic_neighbour_puts_an_option_in_place_of_a_node():
    """With epsilon 0, a neighbour is the parent with one node replaced by an option."""
    agent = InnateCoder(
        ["DEF run m( putMarker m)"], k=5, epsilon=0.0, behaviour_filter=False
    )
    agent.learn(ENV, budget=1, seed=0)
    parent = parse("DEF run m( move turnLeft move m)")
    rng = random.Random(0)
    options = [o for group in agent.pool.groups.values() for o in group]
    for _ in range(20):
        child = agent._neighbour(parent, rng)
        assert child != parent
        assert any(
            parent.replace(path, option) == child
            for path, _ in parent.iter_nodes()
            if path
            for option in options
            if agent.language.grammar.accepts(parent.slot_at(path), option.production)
        )


def test_epsilon_one_is_syntax_only():
    """With epsilon 1 the options are never used (the SHC neighbourhood)."""
    agent = InnateCoder(
        ["DEF run m( putMarker m)"], epsilon=1.0, behaviour_filter=False
    )
    agent.learn(ENV, budget=1, seed=0)
    calls = []
    agent.pool.mutate = lambda *a: calls.append(a)  # type: ignore[method-assign]
    rng = random.Random(1)
    for _ in range(20):
        agent._neighbour(parse(GOOD), rng)
    assert not calls


def test_option_pool_types_its_options():
    """Conditions only fill condition slots, statements only statement slots."""
    pool = OptionPool(InnateCoder().language)
    pool.add([parse(GOOD)])
    program = parse("DEF run m( IF c( leftIsClear c) i( turnLeft i) m)")
    for path, _node in program.iter_nodes():
        if not path:
            continue
        for option in pool.for_slot(program.slot_at(path)):
            assert program.replace(path, option) is not None  # GrammarError otherwise


def test_grow_options_adds_accepted_programs():
    """With grow_options the pool grows as the search accepts better programs."""
    agent = InnateCoder([GOOD], k=20, grow_options=True)
    agent.learn(ENV, budget=150, seed=0)
    fixed = InnateCoder([GOOD], k=20)
    fixed.learn(ENV, budget=150, seed=0)
    assert len(agent.pool) > len(fixed.pool) == fixed.option_report.options


def test_liss_o_starts_empty_and_learns_options_from_local_optima():
    """LISS-o's options are the sub-programs of each finished climb's best."""
    agent = LISSOnline(k=5)
    agent.learn(ENV, budget=120, seed=0)
    assert agent.option_report.kept >= 2  # several climbs ended
    assert agent.option_report.options == len(agent.pool) > 0


def test_liss_r_samples_as_many_programs_as_asked():
    """LISS-r builds its options from n grammar programs (filtered like IC's)."""
    agent = LISSRandom(n_programs=12, k=10)
    agent.learn(ENV, budget=5, seed=0)
    report = agent.option_report
    assert report.source == "grammar" and report.answers == 12
    assert 1 <= report.kept <= report.distinct <= 12 and report.options > 0


def test_liss_r_defaults_to_the_corpus_size():
    """Without n_programs LISS-r samples as many programs as IC parses from the corpus."""
    ic = InnateCoder(k=5)
    ic.learn(ENV, budget=1, seed=0)
    r = LISSRandom(k=5)
    r.learn(ENV, budget=1, seed=0)
    assert r.option_report.answers == ic.option_report.parsed


def test_corpus_task_maps_dense_variants_and_rejects_unknown():
    """Dense StairClimber uses the Sparse prompts; a non-Karel id is a ValueError."""
    assert corpus_task("Karel-StairClimber-v0") == "StairClimberSparse"
    assert corpus_task("Karel-Seeder-v0") == "Seeder"
    with pytest.raises(ValueError):
        corpus_task("CartPole-v1")


def test_fm_is_the_best_of_the_given_programs():
    """FM evaluates each distinct parsed program once and keeps the best."""
    bad = "DEF run m( putMarker m)"
    agent = FoundationModelBaseline([bad, GOOD, GOOD, "nonsense"], target_return=None)
    policy = agent.learn(ENV, budget=100, seed=0)
    assert policy.final.evaluations == 2
    assert policy.text == parse(GOOD).canonical()
    assert agent.option_report.rejected == 1 and agent.option_report.distinct == 2


def test_fm_stops_at_the_budget():
    """With fewer evaluations than programs FM stops at the budget."""
    programs = [f"DEF run m( REPEAT R={i} r( pickMarker move r) m)" for i in range(10)]
    policy = FoundationModelBaseline(programs, target_return=None).learn(ENV, 4, seed=0)
    assert policy.final.evaluations == 4


def test_option_pool_keeps_each_sub_program_once_in_first_seen_order():
    """'distinct' files every non-root sub-tree once, by type, in first-seen order."""
    a = parse("DEF run m( IF c( frontIsClear c) i( move i) turnLeft m)")
    b = parse("DEF run m( turnLeft move putMarker m)")
    pool = OptionPool(InnateCoder().language)
    assert pool.add([a, b, a]) == len(pool) == pool.distinct
    assert len(pool) == len({n for p in (a, b) for n in p.nodes() if n not in (a, b)})
    actions = [n.to_leaps() for n in pool.groups["action"]]
    assert actions == ["move", "turnLeft", "putMarker"]
    assert "program" not in pool.groups
    assert pool.add([b]) == 0


def test_occurrence_weighting_keeps_repeated_sub_programs():
    """'occurrences' keeps every node (as the reference), 'distinct' each sub-program once."""
    programs = [parse("DEF run m( move move turnLeft m)"), parse("DEF run m( move m)")]
    language = InnateCoder().language
    distinct = OptionPool(language)
    distinct.add(programs)
    every = OptionPool(language, "occurrences")
    every.add(programs)
    assert every.distinct == distinct.distinct == len(distinct)
    assert len(every) == sum(p.n_nodes - 1 for p in programs) > len(distinct)
    moves = [o for o in every.groups["action"] if o.canonical() == "move"]
    assert len(moves) == 3
    with pytest.raises(ValueError, match="weighting"):
        InnateCoder(option_weighting="some")


def test_occurrence_weighted_search_is_deterministic():
    """IC with reference-style option weighting still gives the same curve per seed."""
    runs = [
        InnateCoder([GOOD], k=20, option_weighting="occurrences")
        .learn(ENV, 40, seed=5)
        .final
        for _ in range(2)
    ]
    assert runs[0].best_program == runs[1].best_program
    assert runs[0].best_return == runs[1].best_return
