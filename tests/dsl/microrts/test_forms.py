"""MicroLanguage printed and stored forms: round trips, model-style text, errors."""

from __future__ import annotations

import pickle
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from innatecoder.dsl import GrammarError, ParseError
from innatecoder.dsl.microrts import (
    MICRORTS_GRAMMAR,
    from_stored,
    parse,
    parse_answer,
    parse_fragment,
    sample_program,
    seq,
    statements,
    to_stored,
    to_text,
)

SEEDS = st.integers(0, 2**32 - 1)
BUDGETS = st.integers(1, 14)

#: The IBR strategy published with the reference (microlanguage-reference §5.5).
PUBLISHED_STORED = (
    "S;S_S;S;For_S;S;S_S;S;S_S;S;For_S;S;C;Idle;S;S_S;S;C;MoveToUnit;Ally;Closest;"
    "S;S_S;S;C;Build;Barracks;Right;3;S;For_S;S;C;Harvest;3;S;S_S;S;C;Train;Worker;"
    "Up;7;S;S_S;S;C;Train;Ranged;EnemyDir;10;S;C;MoveToUnit;Enemy;Farthest;S;For_S;"
    "S;If_B_then_S_else_S;B;HasNumberOfUnits;Heavy;25;S;C;MoveToUnit;Enemy;Weakest;"
    "S;For_S;S;C;MoveAway"
)
PUBLISHED_TEXT = (
    "for(Unit u){for(Unit u){u.idle()} u.moveToUnit(Ally,Closest) "
    "u.build(Barracks,Right,3) for(Unit u){u.harvest(3)} u.train(Worker,Up,7) "
    "u.train(Ranged,EnemyDir,10) u.moveToUnit(Enemy,Farthest)} for(Unit u){"
    "if(HasNumberOfUnits(Heavy,25)) then {u.moveToUnit(Enemy,Weakest)} else { "
    "for(Unit u){u.moveAway()}}}"
)

#: Strategies written for these tests in the stored form, with their printed form.
OWN_STRATEGIES = [
    ("S;Empty", "e"),
    ("S;For_S;S;C;Harvest;2", "for(Unit u){u.harvest(2)}"),
    (
        "S;For_S;S;S_S;S;C;Train;Worker;EnemyDir;4;S;S_S;S;C;Harvest;1;"
        "S;C;Attack;Closest",
        "for(Unit u){u.train(Worker,EnemyDir,4) u.harvest(1) u.attack(Closest)}",
    ),
    (
        "S;S_S;S;For_S;S;C;Build;Barracks;Down;1;S;For_S;S;If_B_then_S;B;"
        "is_Type;Light;S;C;MoveToUnit;Enemy;LessHealthy",
        "for(Unit u){u.build(Barracks,Down,1)} "
        "for(Unit u){if(u.is(Light)) then {u.moveToUnit(Enemy,LessHealthy)}}",
    ),
    (
        "S;If_B_then_S_else_S;B;OpponentHasNumberOfUnits;Heavy;2;S;For_S;S;C;"
        "MoveAway;S;For_S;S;S_S;S;C;Idle;S;C;Train;Ranged;Left;100",
        "if(OpponentHasNumberOfUnits(Heavy,2)) then {for(Unit u){u.moveAway()}} "
        "else { for(Unit u){u.idle() u.train(Ranged,Left,100)}}",
    ),
]


@settings(max_examples=300, deadline=None)
@given(SEEDS, BUDGETS)
def test_printed_round_trip(seed, budget):
    """parse(to_text(p)) == p for sampled programs, and printing is stable."""
    p = sample_program(random.Random(seed), budget)
    text = to_text(p)
    assert parse(text) == p
    assert to_text(parse(text)) == text


@settings(max_examples=150, deadline=None)
@given(SEEDS, BUDGETS, st.sampled_from([0, 2, 4]))
def test_indented_round_trip(seed, budget, indent):
    """The multi-line layout parses back to the same tree."""
    p = sample_program(random.Random(seed), budget)
    assert parse(to_text(p, indent=indent)) == p


@settings(max_examples=300, deadline=None)
@given(SEEDS, BUDGETS)
def test_stored_round_trip(seed, budget):
    """from_stored(to_stored(p)) == p, and the text uses only ';'-joined tokens."""
    p = sample_program(random.Random(seed), budget)
    text = to_stored(p)
    assert from_stored(text) == p
    assert to_stored(from_stored(text)) == text
    assert text.startswith("S;") and " " not in text


@pytest.mark.parametrize("stored,text", OWN_STRATEGIES)
def test_own_stored_strategies(stored, text):
    """Strategies written in the stored form read, print and write back exactly."""
    p = from_stored(stored)
    assert to_text(p) == text
    assert to_stored(p) == stored
    assert parse(text) == p


def test_published_strategy_loads():
    """The reference's published strategy reads to the printed form derived in §5.5."""
    p = from_stored(PUBLISHED_STORED)
    assert to_text(p) == PUBLISHED_TEXT
    assert parse(PUBLISHED_TEXT) == p
    # Its first loop body is a left-nested pair; it is read right-nested.
    assert len(statements(p.children[0].children[0])) == 7
    assert from_stored(to_stored(p)) == p


def test_stored_reader_is_lenient_about_blanks():
    """Blanks around tokens, a trailing ';' and other case are accepted."""
    assert from_stored(" S ; for_s;S;C;harvest; 2 ;\n") == parse("for(u){u.harvest(2)}")


def test_stored_fragments():
    """Command and boolean fragments read from their C and B wrappers."""
    assert to_text(from_stored("C;Train;Worker;Up;7")) == "u.train(Worker,Up,7)"
    assert to_text(from_stored("B;HasNumberOfUnits;Heavy;25")) == (
        "HasNumberOfUnits(Heavy,25)"
    )
    assert to_stored(from_stored("B;CanAttack")) == "B;CanAttack"


@pytest.mark.parametrize(
    "bad,needle",
    [
        ("", "empty"),
        ("S", "end of text"),
        ("S;For_S", "end of text"),
        ("S;C;Fly", "command"),
        ("S;C;Harvest;30", "not a N value"),
        ("S;C;Train;Worker;Sideways;1", "not a D value"),
        ("S;If_B_then_S;S;Empty", "expected 'B'"),
        ("S;Empty;S;Empty", "after the end"),
        ("S;B;CanAttack", "statement"),
        ("Harvest;2", "expected 'S'"),
    ],
)
def test_stored_errors(bad, needle):
    """Malformed stored text raises ParseError naming the problem."""
    with pytest.raises(ParseError, match=needle):
        from_stored(bad)


MODEL_ANSWERS = [
    # line breaks, ';' after statements, a code fence with a language tag
    (
        "Here is a strategy:\n```java\nfor (Unit u) {\n    u.harvest(2);\n"
        "    u.train(Worker, EnemyDir, 5);\n    u.attack(Closest);\n}\n```\nGood luck!",
        "for(Unit u){u.harvest(2) u.train(Worker,EnemyDir,5) u.attack(Closest)}",
    ),
    # tags, comments, the paper's attackIfInRange, no 'u.'
    (
        "<strategy>\nfor(Unit u){ // defend first\n  attackIfInRange()\n"
        "  u.moveToUnit(Enemy, Strongest) # then push\n}\n</strategy>",
        "for(Unit u){u.idle() u.moveToUnit(Enemy,Strongest)}",
    ),
    # snake_case, other case, loop variable named unit, legacy argument order
    (
        "for (Unit unit) { unit.Build(Barrack, 1, Up); unit.move_away() }",
        "for(Unit u){u.build(Barracks,Up,1) u.moveAway()}",
    ),
    # conditionals without 'then', else-if, body without braces
    (
        "for(u) if (u.is_type(Worker)) u.harvest(1) "
        "else if (u.canAttack()) { u.attack(Weakest) } else { }",
        "for(Unit u){if(u.is(Worker)) then {u.harvest(1)} else { "
        "if(u.canAttack()) then {u.attack(Weakest)} else { e}}}",
    ),
    # top-level commands are kept (the interpreter treats them as no-ops)
    ("u.harvest(1)\nu.idle()", "u.harvest(1) u.idle()"),
]


@pytest.mark.parametrize("answer,text", MODEL_ANSWERS)
def test_model_style_text(answer, text):
    """Text in the style a foundation model writes parses to the intended program."""
    assert to_text(parse(answer)) == text


def test_parse_answer_collects_every_block():
    """parse_answer reads each fenced block and reports the ones that fail."""
    answer = (
        "```\nfor(Unit u){u.harvest(1)}\n```\nor\n```\nfor(Unit u){u.fly()}\n```\n"
        "or\n```\nfor(Unit u){u.attack(Closest)}\n```"
    )
    programs, errors = parse_answer(answer)
    assert [to_text(p) for p in programs] == [
        "for(Unit u){u.harvest(1)}",
        "for(Unit u){u.attack(Closest)}",
    ]
    assert len(errors) == 1 and "unknown command 'fly'" in errors[0]
    with pytest.raises(ParseError, match="3 programs"):
        parse(answer)


@pytest.mark.parametrize(
    "bad,needle",
    [
        ("", "expected a statement"),
        ("for(Unit u){u.harvest(30)}", "number 30 is not in the MicroLanguage"),
        ("for(Unit u){u.harvest(" + "9" * 5000 + ")}", "5000 digits"),
        ("for(Unit u){u.fly()}", "unknown command 'fly'"),
        ("for(Unit u){u.train(Worker,EnemyDir)}", r"takes 3 argument\(s\)"),
        ("for(Unit u){u.train(Worker,Closest,5)}", "'Closest' is a Op"),
        ("for(Unit u){u.train(Worker,Up,Down)}", "two D arguments"),
        ("for(Unit u){u.harvest(1)", "missing '}'"),
        ("u.idle() }", "without a matching"),
        ("if(u.canAttack() && u.isBuilder()) then {u.idle()}", "cannot be combined"),
        ("if(!u.canAttack()) then {u.idle()}", "negation"),
        ("if(u.idle()) then {u.idle()}", "command 'idle' used as a condition"),
        ("for(Unit u){u.canAttack()}", "boolean 'canAttack' used as a statement"),
        ("else {u.idle()}", "'else' without"),
        ("for(Unit u){u.attack(Sideways)}", "unknown argument 'Sideways'"),
        ("for(Unit u) u.idle() @", "expected a statement"),
    ],
)
def test_parse_errors(bad, needle):
    """Malformed text raises ParseError whose message says what was wrong."""
    with pytest.raises(ParseError, match=needle):
        parse(bad)


def test_parse_error_names_line_and_column():
    """The message locates the problem in multi-line text."""
    with pytest.raises(ParseError, match=r"line 3, column 7 \(at .jump"):
        parse("for(Unit u){\n  u.harvest(1)\n    u.jump()\n}")


def test_deep_nesting_is_a_parse_error():
    """Nesting past Python's recursion limit is a ParseError, not a RecursionError."""
    with pytest.raises(ParseError, match="too deeply"):
        parse("for(Unit u){" * 5000 + "}" * 5000)
    with pytest.raises(ParseError, match="too deeply"):
        from_stored("S;For_S;" * 5000 + "S;Empty")


def test_parse_refuses_non_strings():
    """A non-string program is a TypeError naming the type."""
    with pytest.raises(TypeError, match="bytes"):
        parse(b"for(Unit u){}")  # type: ignore[arg-type]


_PIECES = [*"(){}.;,: \n", "for", "Unit", "u", "if", "then", "else", "e", "S", "C"]
_PIECES += ["B", "S_S", "For_S", "Empty", "harvest", "Train", "Worker", "Up", "5"]
_PIECES += ["30", "HasNumberOfUnits", "is", "```", "<a>", "</a>", "//", "&&"]
TEXT = st.lists(st.sampled_from(_PIECES) | st.characters(), max_size=40).map("".join)


@settings(max_examples=400, deadline=None)
@given(TEXT)
def test_garbage_raises_only_parse_error(text):
    """Any text either parses to a tree or raises ParseError, never anything else."""
    for reader in (parse, from_stored, lambda t: parse_fragment(t, "B")):
        try:
            tree = reader(text)
        except ParseError:
            continue
        assert tree.production.grammar is MICRORTS_GRAMMAR


@settings(max_examples=200, deadline=None)
@given(SEEDS, BUDGETS, st.integers(0, 40))
def test_mangled_programs_raise_only_parse_error(seed, budget, cut):
    """Sampled programs with a character dropped parse or raise ParseError."""
    text = to_text(sample_program(random.Random(seed), budget))
    i = cut % len(text)
    mangled = text[:i] + text[i + 1 :]
    try:
        parse(mangled)
    except ParseError:
        pass


@pytest.mark.parametrize(
    "text,symbol,printed",
    [
        ("u.harvest(3) u.idle()", "S", "u.harvest(3) u.idle()"),
        ("u.attackIfInRange()", "C", "u.idle()"),
        ("HasNumberOfUnits(Worker, 2)", "B", "HasNumberOfUnits(Worker,2)"),
        ("Barracks", "T", "Barracks"),
        ("25", "N", "25"),
        ("Random", "Op", "Random"),
    ],
)
def test_fragments(text, symbol, printed):
    """Options of each type parse with parse_fragment."""
    node = parse_fragment(text, symbol)
    assert to_text(node) == printed
    assert node.type == symbol or (symbol == "S" and node.type in ("S", "C"))


def test_fragment_errors():
    """A fragment of the wrong type, or an unknown type, is refused clearly."""
    with pytest.raises(ParseError, match="is a D, not a T"):
        parse_fragment("Up", "T")
    with pytest.raises(ParseError, match="after the C"):
        parse_fragment("u.idle() u.idle()", "C")
    with pytest.raises(ValueError, match="unknown MicroLanguage symbol"):
        parse_fragment("u.idle()", "X")


def test_sequences_stay_right_nested():
    """seq rotates a left-nested pair; the grammar refuses a raw one."""
    a, b, c = (parse(t) for t in ("u.idle()", "u.moveAway()", "u.harvest(1)"))
    left = seq(seq(a, b), c)
    assert left == seq(a, seq(b, c))
    assert statements(left) == [a, b, c]
    with pytest.raises(GrammarError):
        MICRORTS_GRAMMAR.node("S_S", seq(a, b), c)


def test_trees_pickle():
    """Trees pickle through the stored form (process pools send them)."""
    p = from_stored(PUBLISHED_STORED)
    assert pickle.loads(pickle.dumps(p)) == p
