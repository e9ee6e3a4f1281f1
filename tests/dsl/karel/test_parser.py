"""Parsing and printing Karel programs: both syntaxes, messy model answers, errors."""

from __future__ import annotations

import random
import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from innatecoder.dsl import ParseError
from innatecoder.dsl.karel import (
    find_programs,
    load_option_file,
    load_programs,
    parse,
    parse_answer,
    parse_fragment,
    sample_program,
)

SEEDS = st.integers(0, 2**32 - 1)


@settings(max_examples=300, deadline=None)
@given(SEEDS)
def test_print_parse_identity_leaps(seed):
    """parse(to_leaps(p)) == p, and the text is the reference's single-spaced form."""
    p = sample_program(random.Random(seed))
    text = p.to_leaps()
    assert parse(text) == p
    assert parse(text).to_leaps() == text
    assert "  " not in text and len(text.split(" ")) == p.tokens


@settings(max_examples=300, deadline=None)
@given(SEEDS, st.sampled_from([None, 2, 4]))
def test_print_parse_identity_brace(seed, indent):
    """parse(to_brace(p)) == p, one-line and indented."""
    p = sample_program(random.Random(seed))
    assert parse(p.to_brace(indent)) == p
    assert parse(p.to_brace(indent)).to_brace(indent) == p.to_brace(indent)


LEAPS = "DEF run m( WHILE c( frontIsClear c) w( move w) m)"
IFELSE_LEAPS = (
    "DEF run m( IFELSE c( markersPresent c) i( move i) ELSE e( putMarker e) m)"
)

# (model-style answer, the LEAPS text of every program it holds)
MESSY = [
    ("run { WHILE (frontIsClear) { move } }", [LEAPS]),
    ("run {\n    WHILE (frontIsClear) {\n        move\n    }\n}\n", [LEAPS]),
    ("run { while (frontIsClear()) { move(); } }", [LEAPS]),
    ("def run() {\n  while (front_is_clear) {\n    move();\n  };\n}", [LEAPS]),
    ("DEF run m( WHILE c( frontIsClear c) w( move w) m)", [LEAPS]),
    ("DEF   run  m(  WHILE c( frontIsClear c) w( move w)\n m)", [LEAPS]),
    ("WHILE (frontIsClear) { move }", [LEAPS]),
    ("<program>run { WHILE (frontIsClear) { move } }</program>", [LEAPS]),
    (
        "Sure! Here it is:\n```\nrun { WHILE (frontIsClear) { move } }\n```\nIt walks.",
        [LEAPS],
    ),
    ("```karel\nrun { WHILE frontIsClear { move } }\n```", [LEAPS]),
    ("run { IF (markersPresent) { move } ELSE { putMarker } }", [IFELSE_LEAPS]),
    ("run { IFELSE (markersPresent) { move } ELSE { putMarker } }", [IFELSE_LEAPS]),
    ("run { IF (not markersPresent) { putMarker } ELSE { move } }", [IFELSE_LEAPS]),
    (
        "run { IFELSE (noMarkersPresent) { putMarker } else { move } }",
        ["DEF run m( IFELSE c( noMarkersPresent c) i( putMarker i) ELSE e( move e) m)"],
    ),
    (
        "run { IF (not (frontIsClear)) { turnLeft } }",
        ["DEF run m( IF c( not c( frontIsClear c) c) i( turnLeft i) m)"],
    ),
    (
        "run { IF (!frontIsClear) { turnLeft } }",
        ["DEF run m( IF c( not c( frontIsClear c) c) i( turnLeft i) m)"],
    ),
    (
        "run { IF not frontIsClear { turnLeft } }",
        ["DEF run m( IF c( not c( frontIsClear c) c) i( turnLeft i) m)"],
    ),
    (
        "run { IF (not not frontIsClear) { turnLeft } }",
        ["DEF run m( IF c( frontIsClear c) i( turnLeft i) m)"],
    ),
    (
        "run { REPEAT R=3 { turnLeft; } move; }",
        ["DEF run m( REPEAT R=3 r( turnLeft r) move m)"],
    ),
    ("run { REPEAT (3) { turnLeft } }", ["DEF run m( REPEAT R=3 r( turnLeft r) m)"]),
    ("run { REPEAT 3 { turnLeft } }", ["DEF run m( REPEAT R=3 r( turnLeft r) m)"]),
    (
        "run { repeat (R = 3) { turn_left() } }",
        ["DEF run m( REPEAT R=3 r( turnLeft r) m)"],
    ),
    ("run { move, turnLeft, move }", ["DEF run m( move turnLeft move m)"]),
    ("run { WHILE (frontIsClear) move }", [LEAPS]),
    (
        "run {\n  // walk to the wall\n  WHILE (frontIsClear) { move }  # done\n}",
        [LEAPS],
    ),
    ("run { /* sweep */ WHILE (frontIsClear) { move } }", [LEAPS]),
    (
        "run { IF (frontIsClear) { move } ELSE IF (leftIsClear) { turnLeft } ELSE { turnRight } }",
        [
            "DEF run m( IFELSE c( frontIsClear c) i( move i) ELSE e( IFELSE c( leftIsClear c) "
            "i( turnLeft i) ELSE e( turnRight e) e) m)"
        ],
    ),
    ("RUN { MOVE; TURNLEFT }", ["DEF run m( move turnLeft m)"]),
    (
        "Program 1:\n<program>run { move }</program>\nProgram 2:\n<program>run { turnLeft }"
        "</program>",
        ["DEF run m( move m)", "DEF run m( turnLeft m)"],
    ),
    (
        "```\nrun { move }\n```\nor\n```\nrun { putMarker }\n```",
        ["DEF run m( move m)", "DEF run m( putMarker m)"],
    ),
    (
        "Two options: run { move } and also run { pickMarker } -- pick one.",
        ["DEF run m( move m)", "DEF run m( pickMarker m)"],
    ),
    (
        "```\nrun { move }\nrun { turnRight }\n```",
        ["DEF run m( move m)", "DEF run m( turnRight m)"],
    ),
]


@pytest.mark.parametrize(("answer", "expected"), MESSY)
def test_tolerant_parser_on_messy_answers(answer, expected):
    """model-style answers parse to the intended programs."""
    programs, errors = parse_answer(answer)
    assert [p.to_leaps() for p in programs] == expected
    assert errors == []
    if len(expected) == 1:
        assert (
            parse(answer if "Sure" not in answer else answer.split("```")[1]).to_leaps()
            == (expected[0])
        )


BAD = [
    ("run { WHILE (frontIsClear) { } }", "empty block", 27),
    ("DEF run m( WHILE c( frontIsClear c) w( move m)", "expected 'w)'", 44),
    ("run { move", "missing '}'", 4),
    ("run { jump }", "expected a statement, got 'jump'", 6),
    ("run { IF (frontIsClear and leftIsClear) { move } }", "expected ')'", 23),
    ("run { IF (frontIsBlue) { move } }", "expected a perception", 10),
    ("run { REPEAT R=25 { move } }", "outside 0..19", 13),
    ("run { REPEAT { move } }", "loop count", 13),
    ("run { frontIsClear }", "used as a statement", 6),
    ("run { ELSE { move } }", "ELSE without", 6),
    ("run { IFELSE (frontIsClear) { move } }", "expected ELSE", 37),
    ("run { move } }", "after the end", 13),
    ("", "expected a statement", 0),
]


@pytest.mark.parametrize(("text", "reason", "position"), BAD)
def test_parse_errors_say_where_and_why(text, reason, position):
    """a bad program raises ParseError (a ValueError) with the reason and offset."""
    with pytest.raises(ParseError, match=re.escape(reason)) as info:
        parse(text)
    assert isinstance(info.value, ValueError)
    assert info.value.position == position
    assert "line 1, column" in str(info.value)


def test_parse_rejects_non_text_and_several_programs():
    """parse wants one program as a str."""
    with pytest.raises(TypeError):
        parse(b"run { move }")  # type: ignore[arg-type]
    with pytest.raises(ParseError, match="2 programs"):
        parse("<program>run { move }</program><program>run { move }</program>")


@pytest.mark.parametrize(
    ("text", "symbol", "leaps"),
    [
        ("move turnLeft", "statement", "move turnLeft"),
        (
            "WHILE (frontIsClear) { move }",
            "statement",
            "WHILE c( frontIsClear c) w( move w)",
        ),
        ("putMarker", "action", "putMarker"),
        ("not c( leftIsClear c)", "condition", "not c( leftIsClear c)"),
        ("not leftIsClear", "condition", "not c( leftIsClear c)"),
        ("markersPresent", "perception", "markersPresent"),
        ("R=7", "number", "R=7"),
    ],
)
def test_parse_fragment(text, symbol, leaps):
    """fragments of each type parse and print in LEAPS form."""
    node = parse_fragment(text, symbol)
    assert node.to_leaps() == leaps
    assert parse_fragment(node.to_leaps(), symbol) == node


def test_parse_fragment_type_errors():
    """a fragment of the wrong type or an unknown type is rejected."""
    with pytest.raises(ParseError, match="single action"):
        parse_fragment("move move", "action")
    with pytest.raises(ValueError, match="unknown Karel type"):
        parse_fragment("move", "expression")
    with pytest.raises(ParseError):
        parse_fragment("move", "condition")


def test_batch_loader_counts_rejects_with_reasons():
    """good programs come back, every bad candidate is one reason, nothing raises."""
    answers = [
        "run { move }",
        "I cannot help with that.",
        "",
        "<program>run { move }</program><program>run { fly }</program>",
        "```\nrun { WHILE (frontIsClear) { } }\n```",
        None,
    ]
    result = load_programs(answers)  # type: ignore[arg-type]
    assert [p.to_leaps() for p in result.programs] == ["DEF run m( move m)"] * 2
    assert result.rejected == 5 == len(result.reasons)
    assert any("fly" in r for r in result.reasons)
    assert any("empty block" in r for r in result.reasons)
    programs, reasons = load_programs(answers, dedupe=True)  # type: ignore[arg-type]
    assert len(programs) == 1 and len(reasons) == 5


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.sampled_from(
            list("{}()<>;,! \n`RrunmciwDEF=0123456789")
            + [
                "move",
                "WHILE",
                "IF",
                "ELSE",
                "not",
                "run ",
                " ",
                "frontIsClear",
                "c(",
                "c)",
                "<program>",
                "</program>",
                "```",
                "REPEAT",
                "R=3",
            ]
        ),
        max_size=40,
    ).map("".join)
)
def test_loader_never_crashes_on_garbage(text):
    """any text yields programs and reasons, never an exception."""
    result = load_programs([text])
    assert all(p.type == "program" for p in result.programs)
    assert find_programs(text) is not None


def test_option_file(tmp_path):
    """option files: either syntax per line, or id,"program" lines; bad lines reported."""
    path = tmp_path / "options.txt"
    path.write_text(
        "# comment\n"
        "DEF run m( move m)\n"
        "\n"
        "run { turnLeft }\n"
        '7,"DEF run m( WHILE c( frontIsClear c) w( move w) m)"\n'
        "abc,run { REPEAT R=2 { putMarker } }\n"
        "run { move, turnLeft }\n"
        '8,"run { fly }"\n'
        "DEF run m( move m)\n",
        encoding="utf-8",
    )
    result = load_option_file(path)
    assert [p.to_leaps() for p in result.programs] == [
        "DEF run m( move m)",
        "DEF run m( turnLeft m)",
        LEAPS,
        "DEF run m( REPEAT R=2 r( putMarker r) m)",
        "DEF run m( move turnLeft m)",
    ]
    assert result.rejected == 1 and "fly" in result.reasons[0]
    with pytest.raises(FileNotFoundError):
        load_option_file(tmp_path / "missing.txt")


@pytest.mark.parametrize(
    "text",
    [
        "REPEAT R=" + "9" * 5000 + " move",  # past Python's int-string limit
        "REPEAT (" + "7" * 5000 + ") { move }",
        "DEF run m( REPEAT R=" + "1" * 40 + " r( move r) m)",
        "REPEAT R=1234567 move",
    ],
)
def test_huge_loop_count_is_a_parse_error(text):
    """A loop count of thousands of digits is a ParseError, not a bare ValueError."""
    with pytest.raises(ParseError, match="outside 0..19"):
        parse(text)
    with pytest.raises(ParseError):
        parse_fragment(text.split(" ", 1)[1].split(" ")[0], "number")
    programs, errors = parse_answer(text)
    assert programs == [] and len(errors) == 1 and "outside" in errors[0]


def test_loop_count_with_leading_zeros_still_parses():
    """Leading zeros do not count towards the digit bound: R=000…03 is R=3."""
    assert parse("REPEAT R=" + "0" * 50 + "3 move").to_leaps() == (
        "DEF run m( REPEAT R=3 r( move r) m)"
    )


_GARBAGE_PIECES = st.sampled_from(
    ["DEF", "run", "m(", "m)", "c(", "c)", "w(", "w)", "r(", "r)", "i(", "i)", "e(",
     "e)", "WHILE", "REPEAT", "IF", "IFELSE", "ELSE", "not", "!", "R=", "R=3",
     "R=" + "9" * 4400, "9" * 4400, "{", "}", "(", ")", ";", ",", ":", "move",
     "frontIsClear", "markersPresent", "<program>", "</program>", "```", "\n", " ",
     "/*", "*/", "//", "#", "\x00", "é", "٣"]
)  # fmt: skip


@settings(max_examples=300, deadline=None)
@given(
    st.one_of(
        st.text(max_size=200),
        st.lists(_GARBAGE_PIECES, max_size=40).map(" ".join),
        st.lists(_GARBAGE_PIECES, max_size=40).map("".join),
    )
)
def test_random_text_raises_only_parse_error(text):
    """Any text either parses or raises ParseError; parse_answer never raises."""
    for read in (parse, *(lambda t, s=s: parse_fragment(t, s) for s in
                         ("statement", "condition", "number", "action"))):  # fmt: skip
        try:
            read(text)
        except ParseError:
            pass
    programs, errors = parse_answer(text)
    assert all(isinstance(e, str) for e in errors)
