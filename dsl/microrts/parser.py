"""Parse the MicroLanguage's printed form, as the reference prints it or a model writes it.

The reference has no parser for this form (§5.3, §11 r); this one reads what
:func:`~innatecoder.dsl.microrts.printer.to_text` prints and what a foundation model
writes when asked for a strategy: line breaks and indentation, ``;`` or ``,`` after
statements, ``//``, ``#`` and ``/* */`` comments, a program inside ``<tag>...</tag>``
or a code fence, names in any case or snake_case, ``u.`` left out (or another loop
variable name), ``for(u)`` / ``for (Unit unit)``, a loop body without braces, ``if``
without ``then``, ``else if``, ``u.attackIfInRange()`` (the paper's name for
``u.idle()``), ``Barrack`` for ``Barracks``, and the arguments of a command in any
order (the parameter value sets are disjoint, so ``u.train(Worker,5,EnemyDir)``, the
legacy order, means ``u.train(Worker,EnemyDir,5)``).

Every malformed text raises :class:`~innatecoder.dsl.errors.ParseError` naming the
line, the column and what was expected; numbers must be in the language's set (§5.1).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from typing import NamedTuple

from ..ast import Node
from ..errors import ParseError
from .language import (
    BOOLEANS,
    COMMANDS,
    MICRORTS_GRAMMAR,
    NUMBERS,
    PARAMETER_SYMBOLS,
    seq,
)
from .printer import BOOLEAN_SPELLING, COMMAND_SPELLING

__all__ = ["parse", "parse_fragment", "parse_answer", "find_programs"]

_G = MICRORTS_GRAMMAR
#: Longest number (leading zeros aside) converted to an int; longer is an error.
_MAX_DIGITS = 6


def _norm(name: str) -> str:
    return name.lower().replace("_", "")


_COMMAND_NAMES = {_norm(p): c for c, p in COMMAND_SPELLING.items()}
_COMMAND_NAMES.update({_norm(c): c for c in COMMANDS})
_COMMAND_NAMES["attackifinrange"] = "Idle"
_BOOLEAN_NAMES = {_norm(p): b for b, p in BOOLEAN_SPELLING.items()}
_BOOLEAN_NAMES.update({_norm(b): b for b in BOOLEANS})
_VALUE_NAMES: dict[str, tuple[str, object]] = {
    _norm(str(v)): (symbol, v)
    for symbol, values in PARAMETER_SYMBOLS.items()
    if symbol != "N"
    for v in values
}
_VALUE_NAMES["barrack"] = ("T", "Barracks")
_NUMBER_TEXT = ", ".join(str(n) for n in sorted(NUMBERS))

_TOKEN = re.compile(
    r"""
    (?P<ws>\s+|//[^\n]*|\#[^\n]*|/\*.*?\*/)
  | (?P<id>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<num>\d+)
  | (?P<op>&&|\|\||[&|!])
  | (?P<punct>[{}().,;:])
  | (?P<junk>.)
    """,
    re.X | re.S,
)


class _Tok(NamedTuple):
    kind: str  # id num op punct junk eof
    text: str
    pos: int
    norm: str


def _tokenize(text: str, start: int, end: int) -> list[_Tok]:
    out = []
    for m in _TOKEN.finditer(text, start, end):
        kind = m.lastgroup or "junk"
        if kind == "ws":
            continue
        tok = m.group()
        out.append(_Tok(kind, tok, m.start(), _norm(tok) if kind == "id" else tok))
    out.append(_Tok("eof", "", end, ""))
    return out


def _describe(symbols: Iterable[str]) -> str:
    return ", ".join(symbols) or "no arguments"


class _Parser:
    def __init__(self, text: str, start: int = 0, end: int | None = None):
        self.text = text
        self.toks = _tokenize(text, start, len(text) if end is None else end)
        self.i = 0

    # -- helpers --------------------------------------------------------------------
    def peek(self, k: int = 0) -> _Tok:
        return self.toks[min(self.i + k, len(self.toks) - 1)]

    def error(self, reason: str, tok: _Tok | None = None) -> ParseError:
        return ParseError(reason, self.text, (tok or self.peek()).pos)

    def show(self, tok: _Tok | None = None) -> str:
        t = tok or self.peek()
        return "end of text" if t.kind == "eof" else repr(t.text)

    def is_punct(self, ch: str, k: int = 0) -> bool:
        t = self.peek(k)
        return t.kind == "punct" and t.text == ch

    def is_word(self, word: str, k: int = 0) -> bool:
        t = self.peek(k)
        return t.kind == "id" and t.norm == word

    def expect(self, ch: str, what: str) -> _Tok:
        if not self.is_punct(ch):
            raise self.error(f"expected {ch!r} {what}, got {self.show()}")
        self.i += 1
        return self.toks[self.i - 1]

    def skip_separators(self) -> None:
        while self.is_punct(";") or self.is_punct(","):
            self.i += 1

    def at_end(self) -> bool:
        self.skip_separators()
        return self.peek().kind == "eof"

    # -- statements -------------------------------------------------------------------
    def statements(self, opener: _Tok | None) -> Node:
        """Statements up to ``}`` (``opener`` given, the ``{``) or to the end."""
        items: list[Node] = []
        while True:
            self.skip_separators()
            t = self.peek()
            if t.kind == "eof":
                if opener is not None:
                    raise self.error("missing '}' to close this block", opener)
                break
            if t.kind == "punct" and t.text == "}":
                if opener is None:
                    raise self.error("'}' without a matching '{'")
                break
            items.append(self.statement())
        if not items:
            if opener is None:
                raise self.error("expected a statement, got end of text")
            return _G.node("Empty")
        node = items[-1]
        for s in reversed(items[:-1]):
            node = seq(s, node)
        return node

    def block(self) -> Node:
        """A body: ``{ ... }`` (possibly empty) or a single statement."""
        if self.is_punct("{"):
            opener = self.peek()
            self.i += 1
            body = self.statements(opener)
            self.i += 1
            return body
        if self.peek().kind == "eof":
            raise self.error("expected a block '{ ... }', got end of text")
        return self.statement()

    def statement(self) -> Node:
        t = self.peek()
        if t.kind == "punct" and t.text == "{":
            return self.block()
        if t.kind == "id":
            if t.norm == "for":
                return self.for_loop()
            if t.norm == "if":
                return self.if_statement()
            if t.norm == "else":
                raise self.error("'else' without a matching 'if'")
            if t.norm == "e" and not (self.is_punct("(", 1) or self.is_punct(".", 1)):
                self.i += 1
                return _G.node("Empty")
            return self.call("C")
        raise self.error(f"expected a statement, got {self.show()}")

    def for_loop(self) -> Node:
        self.i += 1
        self.expect("(", "after 'for'")
        words = 0
        while self.peek().kind == "id" and words < 2:
            self.i += 1
            words += 1
        if not self.is_punct(")"):
            raise self.error(
                f"expected 'for(Unit u)', got {self.show()} inside the parentheses"
            )
        self.i += 1
        return _G.node("For_S", self.block())

    def if_statement(self) -> Node:
        self.i += 1
        self.expect("(", "after 'if'")
        cond = self.condition()
        self.expect(")", "to close the condition")
        if self.is_word("then"):
            self.i += 1
        then = self.block()
        if not self.is_word("else"):
            return _G.node("If_B_then_S", cond, then)
        self.i += 1
        other = self.if_statement() if self.is_word("if") else self.block()
        return _G.node("If_B_then_S_else_S", cond, then, other)

    # -- booleans and calls ---------------------------------------------------------------
    def condition(self) -> Node:
        t = self.peek()
        if (t.kind == "op" and t.text == "!") or self.is_word("not"):
            raise self.error("negation is not part of the MicroLanguage")
        if self.is_punct("("):
            self.i += 1
            node = self.condition()
            self.expect(")", "to close the condition")
        else:
            node = self.call("B")
        t = self.peek()
        if t.kind == "op" or (t.kind == "id" and t.norm in ("and", "or")):
            raise self.error(
                f"booleans cannot be combined with {t.text!r} in the MicroLanguage"
            )
        return node

    def call(self, kind: str) -> Node:
        """A command (``kind='C'``) or a boolean (``'B'``), with ``u.`` optional."""
        if self.peek().kind == "id" and self.is_punct(".", 1):
            self.i += 2  # the loop variable, whatever its name
        t = self.peek()
        if t.kind != "id":
            what = "a command" if kind == "C" else "a boolean"
            raise self.error(f"expected {what}, got {self.show()}")
        command = _COMMAND_NAMES.get(t.norm)
        boolean = _BOOLEAN_NAMES.get(t.norm)
        if kind == "C" and command is None:
            if boolean is not None:
                raise self.error(f"boolean {t.text!r} used as a statement")
            raise self.error(
                f"unknown command {t.text!r} (commands: "
                f"{', '.join(COMMAND_SPELLING.values())})"
            )
        if kind == "B" and boolean is None:
            if command is not None:
                raise self.error(f"command {t.text!r} used as a condition")
            raise self.error(
                f"unknown boolean {t.text!r} (booleans: "
                f"{', '.join(BOOLEAN_SPELLING.values())})"
            )
        name = command if kind == "C" else boolean
        assert name is not None
        self.i += 1
        args: list[_Tok] = []
        if self.is_punct("("):
            self.i += 1
            while not self.is_punct(")"):
                a = self.peek()
                if a.kind not in ("id", "num"):
                    raise self.error(
                        f"expected an argument or ')' in {t.text}(...), got {self.show()}"
                    )
                args.append(a)
                self.i += 1
                if self.is_punct(","):
                    self.i += 1
                elif not self.is_punct(")"):
                    raise self.error(
                        f"expected ',' or ')' in {t.text}(...), got {self.show()}"
                    )
            self.i += 1
        params = COMMANDS[name] if kind == "C" else BOOLEANS[name]
        return _G.node(name, *self.arguments(t, params, args))

    def arguments(self, call: _Tok, params: tuple[str, ...], args: list[_Tok]) -> list:
        """Argument nodes in parameter order (any order is accepted: sets are disjoint)."""
        if len(args) != len(params):
            raise self.error(
                f"{call.text} takes {len(params)} argument(s) ({_describe(params)}), "
                f"got {len(args)}",
                call,
            )
        got = [self.value(a) for a in args]
        symbols = [s for s, _ in got]
        if symbols != list(params):
            if sorted(symbols) != sorted(params):
                for a, (s, _), want in zip(args, got, params, strict=True):
                    if s not in params:
                        raise self.error(
                            f"{a.text!r} is a {s}, but {call.text} takes "
                            f"({_describe(params)})",
                            a,
                        )
                    if s != want and symbols.count(s) > 1:
                        raise self.error(f"{call.text} has two {s} arguments", a)
            got = sorted(got, key=lambda sv: params.index(sv[0]))
        return [_G.node(str(v)) for _, v in got]

    def value(self, tok: _Tok) -> tuple[str, object]:
        if tok.kind == "num":
            digits = tok.text.lstrip("0") or "0"
            n = int(digits) if len(digits) <= _MAX_DIGITS else None
            if n not in NUMBERS:
                shown = tok.text if len(tok.text) <= 12 else f"{len(digits)} digits"
                raise self.error(
                    f"number {shown} is not in the MicroLanguage (N is one of "
                    f"{_NUMBER_TEXT})",
                    tok,
                )
            return "N", n
        got = _VALUE_NAMES.get(tok.norm)
        if got is None:
            raise self.error(f"unknown argument {tok.text!r}", tok)
        return got


_TAGGED = re.compile(r"<([A-Za-z][\w-]*)>(.*?)</\1\s*>", re.S)
_FENCED = re.compile(r"```(?:[\w+-]*[ \t]*\n)?(.*?)```", re.S)


def _wrapped_spans(text: str) -> list[tuple[int, int]]:
    """Spans inside tags, else inside code fences, else the whole text."""
    spans = [m.span(2) for m in _TAGGED.finditer(text)]
    if not spans:
        spans = [m.span(1) for m in _FENCED.finditer(text)]
    return spans or [(0, len(text))]


def _parse_span(text: str, start: int, end: int) -> Node:
    p = _Parser(text, start, end)
    try:
        node = p.statements(None)
    except RecursionError:
        raise ParseError("program nested too deeply to parse", text, start) from None
    return node


def parse(text: str) -> Node:
    """Parse one program in the printed form.

    Surrounding tags (``<strategy>...</strategy>``) or one code fence are removed
    first; the rest must be exactly one program.

    Raises:
        TypeError: ``text`` is not a string.
        ParseError: the text is not one valid program; the message says where and why.

    >>> parse("for(Unit u){ u.train(Worker,EnemyDir,5) }").to_text()
    'for(Unit u){u.train(Worker,EnemyDir,5)}'
    >>> parse("for(u) { u.harvest(30) }")
    Traceback (most recent call last):
    ...
    innatecoder.dsl.errors.ParseError: line 1, column 20 (at '30) }'): number 30 ...
    """
    if not isinstance(text, str):
        raise TypeError(f"program text must be a str, got {type(text).__name__}")
    spans = _wrapped_spans(text)
    if len(spans) > 1:
        raise ParseError(
            f"the text holds {len(spans)} programs; use parse_answer", text, 0
        )
    return _parse_span(text, *spans[0])


def parse_fragment(text: str, symbol: str = "S") -> Node:
    """Parse a sub-program of one type (an option): ``S``, ``C``, ``B`` or a parameter.

    Raises:
        ValueError: unknown ``symbol``.
        ParseError: the text is not one fragment of that type.
    """
    if not isinstance(text, str):
        raise TypeError(f"fragment text must be a str, got {type(text).__name__}")
    p = _Parser(text)
    try:
        if symbol == "S":
            return p.statements(None)
        if symbol in ("C", "B"):
            node = p.call(symbol)
        elif symbol in PARAMETER_SYMBOLS:
            tok = p.peek()
            if tok.kind not in ("id", "num"):
                raise p.error(f"expected a {symbol} value, got {p.show()}")
            s, v = p.value(tok)
            if s != symbol:
                raise p.error(f"{tok.text!r} is a {s}, not a {symbol}", tok)
            p.i += 1
            node = _G.node(str(v))
        else:
            raise ValueError(
                f"unknown MicroLanguage symbol {symbol!r}; "
                f"expected one of {sorted(_G.symbols)}"
            )
    except RecursionError:
        raise ParseError("fragment nested too deeply to parse", text, 0) from None
    if not p.at_end():
        raise p.error(f"unexpected {p.show()} after the {symbol}")
    return node


def find_programs(text: str) -> list[tuple[int, int]]:
    """Character spans of the program candidates in a free-text answer."""
    return _wrapped_spans(text)


def parse_answer(text: str) -> tuple[list[Node], list[str]]:
    """Every program in a model answer, and why the other candidates failed.

    Each tagged or fenced block is one candidate; without any, the whole text is.
    """
    if not isinstance(text, str):
        raise TypeError(f"answer must be a str, got {type(text).__name__}")
    programs: list[Node] = []
    errors: list[str] = []
    for start, end in find_programs(text):
        try:
            programs.append(_parse_span(text, start, end))
        except ParseError as e:
            errors.append(str(e))
    return programs, errors
