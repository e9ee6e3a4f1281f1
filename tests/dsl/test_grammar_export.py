"""The GBNF/EBNF export: every sampled program is accepted, every derived string parses."""

from __future__ import annotations

import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from innatecoder.dsl.errors import GrammarError
from innatecoder.dsl.grammar import Grammar, Production, Slot, export_grammar
from innatecoder.dsl.karel import KAREL_GRAMMAR
from innatecoder.dsl.karel import parse as parse_karel
from innatecoder.dsl.karel import sample_program as sample_karel
from innatecoder.dsl.karel.language import BRACE_SURFACE
from innatecoder.dsl.microrts import MICRORTS_GRAMMAR
from innatecoder.dsl.microrts import parse as parse_micro
from innatecoder.dsl.microrts.language import text_surface
from innatecoder.dsl.microrts.sampling import sample_program as sample_micro

from .gbnf_reader import Gbnf

KAREL_EXACT = export_grammar(KAREL_GRAMMAR, BRACE_SURFACE)
KAREL_BOUNDED = export_grammar(
    KAREL_GRAMMAR, BRACE_SURFACE, max_depth=4, max_sequence=6, flexible_space=True
)
MICRO_EXACT = export_grammar(MICRORTS_GRAMMAR, text_surface())
MICRO_FLEX = export_grammar(MICRORTS_GRAMMAR, text_surface(), flexible_space=True)
READERS = {
    name: Gbnf(text)
    for name, text in {
        "karel": KAREL_EXACT,
        "karel-bounded": KAREL_BOUNDED,
        "micro": MICRO_EXACT,
        "micro-flex": MICRO_FLEX,
    }.items()
}
SEEDS = st.integers(0, 2**32 - 1)


def _depth(node) -> int:
    """Summed ``depth`` of depth-adding productions along the deepest path."""
    below = max((_depth(c) for c in node.children), default=0)
    return node.production.depth + below


def _longest_chain(node) -> int:
    """The most statements in one sequence chain anywhere in the tree."""
    best, length, cur = 0, 1, node
    while cur.production.sequence:
        length += 1
        cur = cur.children[1]
    best = length if node.production.sequence else 1
    return max([best, *(_longest_chain(c) for c in node.children)])


@settings(max_examples=40, deadline=None)
@given(SEEDS)
def test_sampled_karel_programs_are_accepted(seed: int) -> None:
    """One-line brace text fits the exact grammar, indented text the flexible one."""
    program = sample_karel(seed)
    assert READERS["karel"].accepts(program.to_brace())
    assert READERS["karel-bounded"].accepts(program.to_brace())
    assert READERS["karel-bounded"].accepts(program.to_brace(indent=2))


@settings(max_examples=40, deadline=None)
@given(SEEDS)
def test_strings_derived_from_karel_grammar_parse(seed: int) -> None:
    """A derivation of the exported text parses back to the same one-line text."""
    text = READERS["karel"].derive(random.Random(seed))
    if text is not None:
        assert parse_karel(text).to_brace() == text


@settings(max_examples=40, deadline=None)
@given(SEEDS)
def test_bounded_karel_grammar_keeps_its_limits(seed: int) -> None:
    """Derivations of the unrolled grammar parse and stay within depth 4, chains of 6."""
    text = READERS["karel-bounded"].derive(random.Random(seed), max_steps=5000)
    assert text is not None  # the unrolled grammar is finite
    program = parse_karel(text)
    assert _depth(program) <= 4
    assert _longest_chain(program) <= 6


@settings(max_examples=40, deadline=None)
@given(SEEDS, st.integers(1, 12))
def test_sampled_microrts_programs_are_accepted(seed: int, budget: int) -> None:
    """The printed form of a sampled MicroLanguage program fits the exported grammar."""
    program = sample_micro(seed, budget)
    assert READERS["micro"].accepts(program.to_text())
    assert READERS["micro-flex"].accepts(program.to_text(indent=2))


@settings(max_examples=40, deadline=None)
@given(SEEDS)
def test_strings_derived_from_microrts_grammar_parse(seed: int) -> None:
    """A derivation of the MicroLanguage export parses back to the same text."""
    text = READERS["micro"].derive(random.Random(seed))
    if text is not None:
        assert parse_micro(text).to_text() == text


def test_xgrammar_reads_the_exports() -> None:
    """xgrammar compiles each export and its matcher agrees on a sample and a non-program."""
    xgr = pytest.importorskip("xgrammar")
    from xgrammar.testing import _is_grammar_accept_string

    for text, good in (
        (KAREL_EXACT, sample_karel(3).to_brace()),
        (KAREL_BOUNDED, sample_karel(4).to_brace(indent=4)),
        (MICRO_EXACT, sample_micro(5, 8).to_text()),
    ):
        grammar = xgr.Grammar.from_ebnf(text)
        assert _is_grammar_accept_string(grammar, good)
        assert not _is_grammar_accept_string(grammar, good + " move(")


def test_dialects_and_errors() -> None:
    """Both dialects name a root; bad templates, dialects and limits are clear errors."""
    assert export_grammar(KAREL_GRAMMAR, BRACE_SURFACE, dialect="ebnf").startswith(
        "root ::= "
    )
    surface = dict(BRACE_SURFACE)
    del surface["WHILE"]
    with pytest.raises(GrammarError, match="no template for production 'WHILE'"):
        export_grammar(KAREL_GRAMMAR, surface)
    surface["WHILE"] = ("WHILE (", 0, ") {", 0, "}")
    with pytest.raises(GrammarError, match="'WHILE' must name each of its 2 slots"):
        export_grammar(KAREL_GRAMMAR, surface)
    with pytest.raises(ValueError, match="dialect must be"):
        export_grammar(KAREL_GRAMMAR, BRACE_SURFACE, dialect="lark")
    with pytest.raises(ValueError, match="max_depth must be a positive int"):
        export_grammar(KAREL_GRAMMAR, BRACE_SURFACE, max_depth=0)
    deep = Grammar(
        "root", [Production("top", "root", (Slot("x"),), depth=2), Production("a", "x")]
    )
    with pytest.raises(GrammarError, match="no program fits max_depth=1"):
        export_grammar(deep, {"top": ("<", 0, ">")}, max_depth=1)
    assert '"<" x' in export_grammar(deep, {"top": ("<", 0, ">")}, max_depth=2)
