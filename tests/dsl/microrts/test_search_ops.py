"""MicroLanguage sampler (budgets, §6.1) and mutation operators (§6.2)."""

from __future__ import annotations

import random
from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from innatecoder.dsl import MutationError
from innatecoder.dsl.microrts import (
    BOOLEANS,
    COMMANDS,
    RANDOM_POLICY,
    Site,
    apply_site,
    from_stored,
    mutate,
    mutation_sites,
    parse,
    sample_boolean,
    sample_command,
    sample_program,
    sample_statement,
    statements,
    to_stored,
)

SEEDS = st.integers(0, 2**32 - 1)


def well_formed(tree) -> bool:
    """Re-building the tree from its stored form checks every slot and nesting."""
    return from_stored(to_stored(tree)) == tree and all(
        n.children[0].name != "S_S" for n in tree.nodes() if n.name == "S_S"
    )


@settings(max_examples=300, deadline=None)
@given(SEEDS, st.integers(1, 20))
def test_sampler_respects_budget(seed, budget):
    """A program drawn with budget b has size <= b (1 per command, loop, if, boolean)."""
    p = sample_program(random.Random(seed), budget)
    assert p.size <= budget
    assert well_formed(p)


def test_size_counts_what_the_budget_pays_for():
    """size: commands, loops, if nodes and booleans cost 1; e, sequences, values 0."""
    assert parse("e").size == 0
    assert parse("u.train(Worker,Up,5) u.idle()").size == 2
    assert parse("for(u){u.idle()}").size == 2
    assert parse("if(u.canAttack()) then {u.idle()}").size == 3
    assert parse("if(u.canAttack()) then {u.idle()} else {u.moveAway()}").size == 4


@pytest.mark.parametrize(
    "budget,allowed",
    [
        (1, {"C"}),
        (2, {"C", "S_S", "For_S"}),
        (3, {"C", "S_S", "For_S", "If_B_then_S"}),
        (4, {"C", "S_S", "For_S", "If_B_then_S", "If_B_then_S_else_S"}),
    ],
)
def test_root_productions_by_budget(budget, allowed):
    """The root is drawn uniformly from the productions the budget admits."""
    rng = random.Random(budget)
    counts = Counter(
        "C" if (p := sample_statement(rng, budget)).type == "C" else p.name
        for _ in range(3000)
    )
    assert set(counts) == allowed
    for kind in allowed:  # uniform: each near 1/len(allowed)
        assert abs(counts[kind] / 3000 - 1 / len(allowed)) < 0.05


def test_zero_budget_is_empty_and_program_needs_one():
    """Budget 0 (or less) gives e; a whole program needs at least 1."""
    assert sample_statement(random.Random(0), 0).name == "Empty"
    assert sample_statement(random.Random(0), -3).name == "Empty"
    with pytest.raises(ValueError, match="at least 1"):
        sample_program(random.Random(0), 0)
    with pytest.raises(TypeError, match="budget must be an int"):
        sample_program(random.Random(0), 2.5)  # type: ignore[arg-type]


def test_commands_booleans_and_values_are_uniform_and_random_is_never_drawn():
    """Seven commands, fourteen booleans (CanAttack included), Op without Random."""
    rng = random.Random(7)
    commands = Counter(sample_command(rng).name for _ in range(7000))
    booleans = Counter(sample_boolean(rng).name for _ in range(14000))
    assert set(commands) == set(COMMANDS) and set(booleans) == set(BOOLEANS)
    assert min(commands.values()) > 800 and min(booleans.values()) > 800
    ops = {
        n.name
        for _ in range(2000)
        for n in sample_command(rng).nodes()
        if n.type == "Op"
    }
    assert RANDOM_POLICY not in ops and len(ops) == 6


def test_numpy_generator_and_seed_are_accepted():
    """The rng may be a numpy Generator or an int seed; equal seeds, equal programs."""
    assert sample_program(3, 8) == sample_program(3, 8)
    assert sample_program(np.random.default_rng(3), 8).size <= 8


def test_sites_follow_the_reference_list():
    """Sites: S wrapper per statement, compound nodes, C/B wrappers, leaves with params."""
    p = parse(
        "for(u){u.idle() u.harvest(2)} "
        "if(u.is(Worker)) then {u.moveAway()} else {e} "
        "if(u.OpponentHasUnitInPlayerRange()) then {u.attack(Closest)}"
    )
    kinds = Counter(s.kind for s in mutation_sites(p))
    # statements: 2 top-level S_S nodes, for, its S_S, idle, harvest, if-else,
    # moveAway, e, if, attack -> 11 S wrappers
    assert kinds["S"] == 11
    assert kinds["S_S"] == 3 and kinds["For_S"] == 1
    assert kinds["If_B_then_S_else_S"] == 1 and kinds["If_B_then_S"] == 1
    assert kinds["C"] == 4  # idle, harvest, moveAway, attack
    assert kinds["B"] == 2
    # harvest and attack have parameters; is(T) does not count; the no-op boolean does
    assert kinds["leaf"] == 3


def test_site_counts_do_not_depend_on_nesting():
    """A published left-nested chain has as many sites as its right-nested reading."""
    left = "S;S_S;S;S_S;S;C;Idle;S;C;MoveAway;S;C;Harvest;1"
    right = "S;S_S;S;C;Idle;S;S_S;S;C;MoveAway;S;C;Harvest;1"
    # the stored tokens are the reference's countNode list plus parameters
    assert len(mutation_sites(from_stored(left))) == len(
        mutation_sites(from_stored(right))
    )
    assert len(mutation_sites(from_stored(right))) == 5 + 2 + 3 + 1


def test_statement_operator_inserts_or_resamples():
    """The S operator keeps the old statement beside a fresh one (p 0.8) or resamples."""
    p = parse("u.harvest(2)")
    rng = random.Random(0)
    kept = 0
    for _ in range(2000):
        out = apply_site(p, Site("S", ()), rng, 4)
        assert out.size <= p.size + 4
        chain = statements(out)
        kept += len(chain) > 1 and p in (chain[0], chain[-1])
    assert abs(kept / 2000 - 0.8) < 0.05


def test_sequence_operator_swaps():
    """The sequence operator's 10% branch really swaps (the reference's is a no-op)."""
    p = parse("u.idle() u.moveAway() u.harvest(1)")
    rng = random.Random(1)
    outs = Counter(apply_site(p, Site("S_S", ()), rng, 4) for _ in range(2000))
    swapped = parse("u.moveAway() u.harvest(1) u.idle()")
    assert abs(outs[swapped] / 2000 - 0.1) < 0.03


def test_train_operator_changes_one_parameter():
    """train/build redraw exactly one of their three parameters."""
    p = parse("u.train(Worker,Up,5)")
    rng = random.Random(2)
    for _ in range(300):
        out = apply_site(p, Site("leaf", ()), rng, 5)
        assert out.name == "Train"
        changed = [a != b for a, b in zip(out.children, p.children, strict=True)]
        assert sum(changed) <= 1


def test_compound_operators_use_the_budget():
    """for / if / if-else are redrawn whole with the operator's budget."""
    rng = random.Random(3)
    for kind, text in [
        ("For_S", "for(u){u.idle()}"),
        ("If_B_then_S", "if(u.canAttack()) then {u.idle()}"),
        ("If_B_then_S_else_S", "if(u.canAttack()) then {u.idle()} else {e}"),
    ]:
        for budget in range(1, 10):
            out = apply_site(parse(text), Site(kind, ()), rng, budget)
            assert out.name == kind
            assert out.size <= max(budget, 2 if kind == "For_S" else 4)


@settings(max_examples=200, deadline=None)
@given(SEEDS, st.integers(1, 12))
def test_mutations_give_valid_changed_programs(seed, budget):
    """Mutants are well-formed, right-nested, and differ from the parent."""
    rng = random.Random(seed)
    p = sample_program(rng, budget)
    for _ in range(5):
        q = mutate(p, rng)
        assert q != p and well_formed(q)
        p = q


def test_mutate_from_empty_and_single_try():
    """The empty program mutates (its S site); until_changed=False makes one try."""
    empty = parse("e")
    assert mutate(empty, 0) != empty
    rng = random.Random(5)
    p = parse("if(u.OpponentHasUnitInPlayerRange()) then {u.idle()}")
    outs = {mutate(p, rng, until_changed=False) for _ in range(300)}
    assert p in outs  # the no-op leaf operator is one of its sites


def test_mutate_gives_up_clearly():
    """No change within max_tries is a MutationError."""
    p = parse("if(u.OpponentHasUnitInPlayerRange()) then {u.idle()}")
    site = Site("leaf", (0,))
    assert site in mutation_sites(p)
    assert apply_site(p, site, 0, 3) == p
    with pytest.raises(MutationError):
        mutate(parse("for(u){u.idle()}"), 0, max_tries=0)
