"""The domain-agnostic core on a toy arithmetic grammar (no Karel in sight)."""

from __future__ import annotations

import random

import pytest

from innatecoder.dsl import (
    Grammar,
    GrammarError,
    Limits,
    MutationError,
    Node,
    Production,
    Slot,
    dedupe_by_behaviour,
    mutate,
    options_for_slot,
    sample_program,
    sample_tree,
    within_limits,
)


def toy() -> Grammar:
    """expr := add(expr, expr) | neg(atom) | atom ; atom := x | 1 ; root := top(expr)."""
    prods = [
        Production("top", "root", (Slot("expr"),), depth=1, size=0),
        Production(
            "add",
            "expr",
            (Slot("expr", frozenset({"add"})), Slot("expr")),
            0.5,
            sequence=True,
            size=0,
            tokens=0,
        ),
        Production("neg", "expr", (Slot("atom"),), 0.2, depth=1),
        Production("x", "atom", weight=0.7, value="x"),
        Production("one", "atom", weight=0.3, value=1),
    ]
    return Grammar("root", prods, {"expr": {"atom": 0.3}})


def evaluate(node: Node, x: int) -> int:
    """A tiny interpreter used as the behaviour runner."""
    name = node.name
    if name == "top":
        return evaluate(node.children[0], x)
    if name == "add":
        return evaluate(node.children[0], x) + evaluate(node.children[1], x)
    if name == "neg":
        return -evaluate(node.children[0], x)
    return x if name == "x" else 1


def test_grammar_flattens_unit_rules():
    """unit rules spread their weight over the sub-symbol's productions."""
    g = toy()
    probs = {p.name: w for p, w in g.alternatives("expr")}
    assert probs == pytest.approx({"add": 0.5, "neg": 0.2, "x": 0.21, "one": 0.09})
    assert g.accepts_type(Slot("expr"), "atom") and not g.accepts_type(
        Slot("atom"), "expr"
    )
    with pytest.raises(GrammarError, match="duplicate"):
        Grammar("root", [Production("a", "root"), Production("a", "root")])
    with pytest.raises(GrammarError, match="unknown"):
        Grammar("root", [Production("a", "root", (Slot("nope"),))])


def test_nodes_are_checked_and_measured():
    """building checks slot types; measures are computed bottom-up."""
    g = toy()
    x = g.node("x")
    tree = g.node("top", g.node("add", x, g.node("add", g.node("neg", x), x)))
    assert (tree.n_nodes, tree.size, tree.depth, tree.max_sequence) == (7, 4, 2, 3)
    assert tree.canonical() == "top(add(x, add(neg(x), x)))"
    with pytest.raises(GrammarError, match="cannot fill"):
        g.node("add", g.node("add", x, x), x)  # first child may not be an add
    with pytest.raises(GrammarError, match="takes 1"):
        g.node("neg")
    with pytest.raises(GrammarError, match="unknown production"):
        g.node("mul", x, x)


def test_sampling_and_mutation_are_generic():
    """sample_program and mutate work on any grammar, within the limits."""
    g = toy()
    rng = random.Random(0)
    limits = Limits(max_depth=3, max_sequence=3, max_tokens=8)
    for _ in range(200):
        t = sample_program(g, rng, max_depth=3, max_sequence=3)
        assert t.type == "root" and t.depth <= 3 and t.max_sequence <= 3
        m = mutate(t, rng, limits, regrow_depth=2, regrow_sequence=2)
        assert within_limits(m, limits) and m.type == "root"
    assert sample_tree(g, "atom", rng, 2, 2).type == "atom"
    with pytest.raises(MutationError):
        sample_program(g, rng, 3, 3, max_tokens=1, max_tries=20)
    with pytest.raises(ValueError):
        mutate(g.node("x"), rng, limits, regrow_depth=2, regrow_sequence=2)


def test_core_takes_no_language_defaults():
    """The DSL core has no Karel limits: sizes, regrow caps and filter mode are required."""
    import inspect

    from innatecoder.dsl import grow, mutate_with

    g = toy()
    with pytest.raises(TypeError):
        Limits()  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        sample_program(g, random.Random(0))  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        mutate(sample_program(g, 0, 3, 3), 0, Limits(3, 3, 8))  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        dedupe_by_behaviour([], [], evaluate)  # type: ignore[call-arg]
    for function, name in [(grow, "max_depth"), (mutate_with, "limits")]:
        parameter = inspect.signature(function).parameters[name]
        assert parameter.default is inspect.Parameter.empty


def test_slot_options_and_behaviour_dedupe():
    """a slot takes its type and the types under it; dedupe keeps the first equal trace."""
    g = toy()
    x, one = g.node("x"), g.node("one")
    a = g.node("top", g.node("add", x, one))
    b = g.node("top", g.node("add", one, x))
    c = g.node("top", g.node("neg", x))
    groups = {"atom": [x, one], "expr": [a.children[0], c.children[0]]}
    assert options_for_slot(groups, g, Slot("atom")) == [x, one]
    assert options_for_slot(groups, g, Slot("expr")) == [x, one, *groups["expr"]]
    no_add = Slot("expr", frozenset({"add"}))
    assert options_for_slot(groups, g, no_add) == [x, one, c.children[0]]
    states = [0, 2]
    assert dedupe_by_behaviour([a, b, c], states, evaluate, "every_state") == [a, c]
    assert dedupe_by_behaviour([a, b, c], states, evaluate, mode="signature") == [a, c]
    with pytest.raises(ValueError, match="mode"):
        dedupe_by_behaviour([a], states, evaluate, mode="fuzzy")
