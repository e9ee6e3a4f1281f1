"""Sampling, mutation, typed sub-programs and behaviour filtering on Karel trees."""

from __future__ import annotations

import pickle
import random
from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from innatecoder.dsl import Limits, options_for_slot, within_limits
from innatecoder.dsl.karel import (
    GRAMMAR,
    SEARCH_LIMITS,
    behaviour_signature,
    behaviour_trace,
    filter_by_behaviour,
    mutate,
    parse,
    parse_fragment,
    random_states,
    sample_program,
)
from innatecoder.dsl.karel.search import KarelLanguage

SEEDS = st.integers(0, 2**32 - 1)


@settings(max_examples=300, deadline=None)
@given(SEEDS)
def test_samples_respect_reference_limits(seed):
    """initial samples have depth <= 4 and sequences <= 6; the capped variant <= 45 tokens."""
    rng = random.Random(seed)
    p = sample_program(rng)
    assert p.type == "program" and p.depth <= 4 and p.max_sequence <= 6
    q = sample_program(rng, max_tokens=45)
    assert within_limits(q, SEARCH_LIMITS)


def test_sample_distribution_matches_table():
    """top-level statement frequencies follow the reference table (karel-reference §5)."""
    rng = random.Random(0)
    n = 6000
    counts = Counter(_head(sample_program(rng)) for _ in range(n))
    expected = {
        "SEQ": 0.5,
        "action": 0.2,
        "WHILE": 0.15,
        "IF": 0.08,
        "IFELSE": 0.04,
        "REPEAT": 0.03,
    }
    for name, p in expected.items():
        assert abs(counts[name] / n - p) < 0.02, (name, counts[name] / n)
    tokens = [sample_program(rng).tokens for _ in range(3000)]
    over = sum(t > 45 for t in tokens) / len(tokens)
    assert 0.3 < over < 0.46  # the reference measured 38% over 45 tokens


def _head(program):
    node = program.children[0]
    return "action" if node.type == "action" else node.name


@settings(max_examples=300, deadline=None)
@given(SEEDS, st.booleans())
def test_mutation_always_valid_within_limits(seed, capped):
    """every mutant is a grammar-valid program within depth 4, sequence 6, 45 tokens."""
    rng = random.Random(seed)
    p = sample_program(rng, max_tokens=45 if capped else None)
    before = p.to_leaps()
    q = mutate(p, rng)
    assert q.type == "program"
    assert within_limits(q, SEARCH_LIMITS)
    assert q.depth <= 4 and q.max_sequence <= 6 and q.tokens <= 45
    assert parse(q.to_leaps()) == q  # valid in the grammar
    assert p.to_leaps() == before  # the parent is untouched


def test_mutation_regrows_with_reference_caps():
    """mutants differ from their parent and only regrow shallow sub-trees."""
    rng = random.Random(1)
    p = parse("DEF run m( move m)")
    kids = Counter()
    for _ in range(2000):
        q = mutate(p, rng)
        kids[_head(q)] += 1
        assert q.depth <= 3  # program + a regrown tree of depth <= 2
    assert set(kids) == {"SEQ", "action", "WHILE", "IF", "IFELSE", "REPEAT"}


def test_mutation_custom_limits_and_errors():
    """mutate honours given limits and rejects non-Karel input."""
    rng = random.Random(3)
    p = sample_program(rng, max_tokens=30)
    small = Limits(max_depth=2, max_sequence=2, max_tokens=12)
    for _ in range(50):
        assert within_limits(mutate(p, rng, small), small)
    with pytest.raises(TypeError):
        mutate("DEF run m( move m)", rng)  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        Limits(max_depth=0, max_sequence=6, max_tokens=45)
    with pytest.raises(TypeError, match="rng"):
        mutate(p, None)  # type: ignore[arg-type]


def test_mutation_accepts_numpy_generator_and_seed():
    """the rng may be a numpy Generator or an int seed (same seed, same mutant)."""
    p = sample_program(5, max_tokens=45)
    assert within_limits(mutate(p, np.random.default_rng(0)), SEARCH_LIMITS)
    assert mutate(p, 11) == mutate(p, 11)


@settings(max_examples=150, deadline=None)
@given(st.lists(SEEDS, min_size=1, max_size=4))
def test_subprograms_reparse_with_their_type(seeds):
    """every sub-program of the option pools re-parses to itself, of its listed type."""
    language = KarelLanguage()
    for program in (sample_program(random.Random(s)) for s in seeds):
        for symbol, node in language.subprograms(program):
            assert symbol != "program" and node.type == symbol
            again = parse_fragment(node.to_leaps(), symbol)
            assert again == node and again.type == symbol
            assert parse_fragment(node.to_brace(), symbol) == node


def test_subprograms_count_and_slots():
    """every non-root node is listed, in pre-order; options_for_slot honours slot rules."""
    p = parse(
        "DEF run m( IFELSE c( frontIsClear c) i( move i) ELSE e( move turnLeft e) "
        "WHILE c( not c( frontIsClear c) c) w( move w) m)"
    )
    listed = list(KarelLanguage().subprograms(p))
    assert [node for _, node in listed] == [node for path, node in p.iter_nodes()][1:]
    groups: dict[str, list] = {}
    for symbol, node in listed:
        groups.setdefault(symbol, []).append(node)
    assert {n.to_leaps() for n in groups["action"]} == {"move", "turnLeft"}
    ifelse_path = (0, 0)
    assert p.at(ifelse_path).name == "IFELSE"
    cond_slot = p.at(ifelse_path).production.slots[0]
    assert {n.type for n in options_for_slot(groups, GRAMMAR, cond_slot)} == {
        "perception"
    }
    seq_head = GRAMMAR.by_name["SEQ"].slots[0]
    assert all(n.name != "SEQ" for n in options_for_slot(groups, GRAMMAR, seq_head))


def test_tree_sharing_hash_and_pickle():
    """replace shares untouched sub-trees; equal trees hash equal; trees pickle."""
    p = parse("DEF run m( WHILE c( frontIsClear c) w( move w) turnLeft m)")
    path = p.locate(p.n_nodes - 1)
    assert p.at(path).name == "turnLeft"
    q = p.replace(path, parse_fragment("putMarker", "action"))
    assert q.children[0].children[0] is p.children[0].children[0]
    assert q != p and hash(parse(p.to_brace())) == hash(p)
    assert pickle.loads(pickle.dumps(q)) == q
    assert [n for _, n in p.iter_nodes()] == p.nodes()
    assert [p.at(p.locate(i)) for i in range(p.n_nodes)] == p.nodes()
    from innatecoder.dsl import GrammarError

    with pytest.raises(GrammarError, match="cannot fill"):
        p.replace(path, parse_fragment("frontIsClear", "perception"))


def test_behaviour_filter_drops_lookalikes():
    """programs with the same trace on a probe state are dropped (earlier ones win)."""
    states = random_states(random.Random(0), 8)
    assert all(s.shape[1] == s.shape[2] and 6 <= s.shape[1] <= 12 for s in states)
    a = parse("run { move }")
    b = parse("run { REPEAT R=1 { move } }")
    c = parse("run { turnLeft move }")
    d = parse("run { WHILE (frontIsClear) { move } }")
    kept = filter_by_behaviour([a, b, c, d], states)
    assert kept[:2] == [a, c] and b not in kept
    assert len(behaviour_signature(d, states)) == 8
    assert (
        len(
            behaviour_trace(
                parse("run { REPEAT R=19 { REPEAT R=19 { turnLeft } } }"), states[0]
            )
        )
        == 101
    )  # the reference's 100-call budget still makes (and emits) the 101st call


def test_behaviour_signature_on_env_seeds():
    """signatures can be taken on env seeds; the budget bounds each trace."""
    import gymnasium

    import innatecoder.envs  # noqa: F401

    env = gymnasium.make("Karel-Harvester-v0")
    prog = parse("run { WHILE (frontIsClear) { pickMarker move } turnLeft }")
    sig = behaviour_signature(prog, [0, 1, 2], env=env)
    assert len(sig) == 3 and all(t[:2] == (3, 0) for t in sig)
    short = behaviour_signature(prog, [0], max_calls=5, env=env)
    assert short == ((3, 0, 3),)  # perception, pick, move, perception, pick: 5 calls
    env.close()
