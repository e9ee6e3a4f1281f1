"""Parse Karel programs in the LEAPS token syntax, the brace syntax, or a mix.

One recursive-descent parser reads both: each construct takes either its LEAPS
brackets (``c( ... c)``, ``w( ... w)``) or parentheses/braces, so it also reads what
foundation models write: line breaks, ``//``, ``#`` and ``/* */`` comments, ``;`` or
``,`` separators, ``IF ... ELSE`` for
IFELSE, ``not (h)``/``not h``/``!h``, ``move()``, ``REPEAT(3)``/``REPEAT 3``/``R=3``,
lower-case or snake_case names, a missing ``run``, a program inside ``<program>`` tags
or a code fence. :func:`parse_answer` finds every program in a free-text answer.

Two rewrites keep trees inside the reference grammar without changing behaviour:
``not not h`` becomes ``h``, and ``IFELSE (not h) A ELSE B`` becomes
``IFELSE (h) B ELSE A`` (the reference grammar gives IFELSE a bare perception).

Every malformed text raises :class:`~innatecoder.dsl.errors.ParseError`: loop counts
must be 0..19, and a count longer than six digits (leading zeros aside) is refused
before any conversion, so thousands of digits cost nothing and never reach ``int``.
"""

from __future__ import annotations

import re
from typing import NamedTuple

from ..errors import ParseError
from .language import ACTIONS, KAREL_GRAMMAR, NUMBERS, PERCEPTIONS, KarelNode

__all__ = ["parse", "parse_fragment", "find_programs", "parse_answer"]

_G = KAREL_GRAMMAR
_P = _G.by_name
_ACTION_NAMES = {a.lower(): a for a in ACTIONS}
_PERCEPTION_NAMES = {p.lower(): p for p in PERCEPTIONS}
_KEYWORDS = {"def", "run", "while", "repeat", "if", "ifelse", "else", "not"}
#: Longest loop count (leading zeros aside) converted to an int; longer is an error
#: at once. Counts are 0..19, so 6 digits leaves room for a clear "outside" message.
_MAX_COUNT_DIGITS = 6

_TOKEN = re.compile(
    r"""
    (?P<ws>\s+|//[^\n]*|\#[^\n]*|/\*.*?\*/)
  | (?P<lb>\b[mcwier]\()
  | (?P<rb>\b[mcwier]\))
  | (?P<rep>\b[Rr]\s*=\s*\d+)
  | (?P<id>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<num>\d+)
  | (?P<punct>[{}();,!:])
  | (?P<junk>.)
    """,
    re.X | re.S,
)


class _Tok(NamedTuple):
    kind: str  # lb rb rep id num punct junk eof
    text: str
    pos: int
    norm: str  # lower-case, underscores removed (ids); the text otherwise


def _tokenize(text: str, start: int, end: int) -> list[_Tok]:
    out = []
    for m in _TOKEN.finditer(text, start, end):
        kind = m.lastgroup or "junk"
        if kind == "ws":
            continue
        tok = m.group()
        norm = tok.lower().replace("_", "") if kind == "id" else tok
        out.append(_Tok(kind, tok, m.start(), norm))
    out.append(_Tok("eof", "", end, ""))
    return out


class _Parser:
    def __init__(self, text: str, start: int = 0, end: int | None = None):
        self.text = text
        self.toks = _tokenize(text, start, len(text) if end is None else end)
        self.i = 0

    # -- helpers ----------------------------------------------------------------
    def peek(self, k: int = 0) -> _Tok:
        return self.toks[min(self.i + k, len(self.toks) - 1)]

    def error(self, reason: str, tok: _Tok | None = None) -> ParseError:
        tok = tok or self.peek()
        return ParseError(reason, self.text, tok.pos)

    def is_punct(self, ch: str, k: int = 0) -> bool:
        t = self.peek(k)
        return t.kind == "punct" and t.text == ch

    def is_kw(self, kw: str, k: int = 0) -> bool:
        t = self.peek(k)
        return t.kind == "id" and t.norm == kw

    def expect_punct(self, ch: str, what: str) -> None:
        if not self.is_punct(ch):
            raise self.error(f"expected {ch!r} {what}, got {self._show()}")
        self.i += 1

    def _show(self) -> str:
        t = self.peek()
        return "end of text" if t.kind == "eof" else repr(t.text)

    def skip_empty_call(self) -> None:
        if self.is_punct("(") and self.is_punct(")", 1):
            self.i += 2

    # -- program ----------------------------------------------------------------
    def program(self, strict: bool) -> KarelNode:
        """A whole program; ``strict`` demands that nothing but separators follows."""
        if self.is_kw("def"):
            self.i += 1
            if not self.is_kw("run"):
                raise self.error(f"expected 'run' after DEF, got {self._show()}")
        if self.is_kw("run"):
            self.i += 1
            self.skip_empty_call()
            if self.is_punct(":"):
                self.i += 1
        t = self.peek()
        if t.kind == "lb" or (t.kind == "punct" and t.text == "{"):
            body = self.block(None)
        else:
            body = self.statements(None)
        while self.is_punct(";") or self.is_punct(","):
            self.i += 1
        if strict and self.peek().kind != "eof":
            raise self.error(f"unexpected {self._show()} after the end of the program")
        return _G.node_class(_P["program"], (body,))

    # -- statements ---------------------------------------------------------------
    def statements(self, close: str | None, opener: _Tok | None = None) -> KarelNode:
        """Statements up to, not including, ``close`` (``'w)'``, ``'}'``; None: end)."""
        items: list[KarelNode] = []
        start = opener or self.peek()
        while True:
            while self.is_punct(";") or self.is_punct(","):
                self.i += 1
            t = self.peek()
            if t.kind == "eof":
                if close is not None:
                    raise self.error(f"missing {close!r} to close the block", start)
                break
            if close is not None and t.text == close and t.kind in ("rb", "punct"):
                break
            if t.kind == "rb" or (t.kind == "punct" and t.text == "}"):
                want = f"{close!r} to close the block" if close else "a statement"
                raise self.error(f"expected {want}, got {t.text!r}")
            items.append(self.statement())
        if not items:
            if close is None:
                raise self.error(f"expected a statement, got {self._show()}")
            raise self.error("empty block: a block needs at least one statement", start)
        node = items[-1]
        for s in reversed(items[:-1]):
            node = _G.node_class(_P["SEQ"], (s, node))
        return node

    def block(self, letter: str | None) -> KarelNode:
        """A body: ``x( ... x)``, ``{ ... }`` or a single statement."""
        t = self.peek()
        if t.kind == "lb":
            if letter is not None and t.text[0] != letter and t.text[0] in "mc":
                raise self.error(
                    f"expected '{letter}(' to open the block, got {t.text!r}"
                )
            self.i += 1
            body = self.statements(t.text[0] + ")", t)
            self.i += 1
            return body
        if t.kind == "punct" and t.text == "{":
            self.i += 1
            body = self.statements("}", t)
            self.i += 1
            return body
        if t.kind == "eof":
            raise self.error("expected a block, got end of text")
        return self.statement()

    def statement(self) -> KarelNode:
        t = self.peek()
        if t.kind == "id":
            kw = t.norm
            if kw in _ACTION_NAMES:
                self.i += 1
                self.skip_empty_call()
                return _G.node_class(_P[_ACTION_NAMES[kw]], ())
            if kw == "while":
                self.i += 1
                cond = self.condition()
                return _G.node_class(_P["WHILE"], (cond, self.block("w")))
            if kw == "repeat":
                self.i += 1
                count = self.count()
                return _G.node_class(_P["REPEAT"], (count, self.block("r")))
            if kw in ("if", "ifelse"):
                self.i += 1
                cond = self.condition()
                then = self.block("i")
                if self.is_kw("else"):
                    self.i += 1
                    return _ifelse(cond, then, self.block("e"))
                if kw == "ifelse":
                    raise self.error(
                        f"expected ELSE after the IFELSE branch, got {self._show()}"
                    )
                return _G.node_class(_P["IF"], (cond, then))
            if kw == "else":
                raise self.error("ELSE without a matching IF")
            if kw in _PERCEPTION_NAMES:
                raise self.error(f"perception {t.text!r} used as a statement")
        if t.kind == "eof":
            raise self.error("expected a statement, got end of text")
        raise self.error(f"expected a statement, got {t.text!r}")

    # -- conditions -------------------------------------------------------------------
    def condition(self) -> KarelNode:
        """A condition in ``c( ... c)``, in parentheses, or bare."""
        t = self.peek()
        if t.kind == "lb" and t.text == "c(":
            self.i += 1
            node = self.cond_expr()
            if not (self.peek().kind == "rb" and self.peek().text == "c)"):
                raise self.error(
                    f"expected 'c)' to close the condition, got {self._show()}"
                )
            self.i += 1
            return node
        if self.is_punct("("):
            self.i += 1
            node = self.cond_expr()
            self.expect_punct(")", "to close the condition")
            return node
        return self.cond_expr()

    def cond_expr(self) -> KarelNode:
        t = self.peek()
        if (t.kind == "id" and t.norm == "not") or (
            t.kind == "punct" and t.text == "!"
        ):
            self.i += 1
            return _negate(self.condition())
        if t.kind == "id" and t.norm in _PERCEPTION_NAMES:
            self.i += 1
            self.skip_empty_call()
            return _G.node_class(_P[_PERCEPTION_NAMES[t.norm]], ())
        if (t.kind == "punct" and t.text == "(") or (t.kind == "lb" and t.text == "c("):
            return self.condition()
        if t.kind == "id" and t.norm in ("and", "or", "true", "false"):
            raise self.error(f"{t.text!r} is not part of the Karel DSL")
        raise self.error(
            f"expected a perception (frontIsClear, ...), got {self._show()}"
        )

    # -- numbers --------------------------------------------------------------------
    def count(self) -> KarelNode:
        t = self.peek()
        if self.is_punct("("):
            self.i += 1
            node = self.count()
            self.expect_punct(")", "after the loop count")
            return node
        if t.kind in ("rep", "num"):
            digits = t.text.split("=")[-1].strip().lstrip("0") or "0"
            span = f"{NUMBERS.start}..{NUMBERS.stop - 1}"
            if len(digits) > _MAX_COUNT_DIGITS:
                # Never int() it: Python refuses over 4300 digits, and it is no count.
                raise self.error(
                    f"loop count of {len(digits)} digits is outside {span}"
                )
            n = int(digits)
            if n not in NUMBERS:
                raise self.error(f"loop count {n} is outside {span}")
            self.i += 1
            return _G.node_class(_P[f"R={n}"], ())
        raise self.error(f"expected a loop count like R=3, got {self._show()}")


def _negate(node: KarelNode) -> KarelNode:
    if node.production.name == "not":
        return node.children[0]  # type: ignore[return-value]
    return _G.node_class(_P["not"], (node,))


def _ifelse(cond: KarelNode, then: KarelNode, other: KarelNode) -> KarelNode:
    if cond.production.name == "not":
        cond, then, other = cond.children[0], other, then  # type: ignore[assignment]
    return _G.node_class(_P["IFELSE"], (cond, then, other))


_TAGGED = re.compile(r"<program>(.*?)</program>", re.I | re.S)
_FENCED = re.compile(r"```(?:[\w+-]*[ \t]*\n)?(.*?)```", re.S)


def _wrapped_spans(text: str) -> list[tuple[int, int]]:
    """Spans inside ``<program>`` tags, else inside code fences, else the whole text."""
    spans = [m.span(1) for m in _TAGGED.finditer(text)]
    if not spans:
        spans = [m.span(1) for m in _FENCED.finditer(text)]
    return spans or [(0, len(text))]


def parse(text: str) -> KarelNode:
    """Parse one program in either syntax.

    Surrounding ``<program>`` tags or one code fence are removed first; the rest must
    be exactly one program (``DEF run m( ... m)``, ``run { ... }``, or bare statements).

    Raises:
        TypeError: ``text`` is not a string.
        ParseError: the text is not one valid program; the message says where and why.
    """
    if not isinstance(text, str):
        raise TypeError(f"program text must be a str, got {type(text).__name__}")
    spans = _wrapped_spans(text)
    if len(spans) > 1:
        raise ParseError(
            f"the text holds {len(spans)} programs; use parse_answer", text, 0
        )
    start, end = spans[0]
    try:
        return _Parser(text, start, end).program(strict=True)
    except RecursionError:
        raise ParseError("program nested too deeply to parse", text, start) from None


def parse_fragment(text: str, symbol: str = "statement") -> KarelNode:
    """Parse a sub-program of a given type (an option): a statement, condition, number.

    Args:
        text: the fragment in either syntax (``move turnLeft``, ``not c( h c)``, ``R=3``).
        symbol: the type to read: ``program``, ``statement``, ``action``, ``condition``,
            ``perception`` or ``number``.

    Raises:
        ValueError: unknown ``symbol``.
        ParseError: the text is not a fragment of that type.
    """
    if not isinstance(text, str):
        raise TypeError(f"fragment text must be a str, got {type(text).__name__}")
    if symbol == "program":
        return parse(text)
    p = _Parser(text)
    try:
        if symbol in ("statement", "action"):
            node = p.statements(None)
        elif symbol in ("condition", "perception"):
            node = p.condition()
        elif symbol == "number":
            node = p.count()
        else:
            raise ValueError(f"unknown Karel type {symbol!r}")
    except RecursionError:
        raise ParseError("fragment nested too deeply to parse", text, 0) from None
    if p.peek().kind != "eof":
        raise p.error(f"unexpected {p._show()} after the {symbol}")
    if symbol in ("action", "perception") and node.type != symbol:
        raise ParseError(f"expected a single {symbol}, got a {node.type}", text, 0)
    return node


def _program_starts(p: _Parser) -> list[int]:
    """Token indices where a program header (``DEF run``, ``run {``, ``run m(``) begins."""
    starts = []
    toks = p.toks
    for i, t in enumerate(toks):
        if t.kind != "id":
            continue
        if t.norm == "def" and toks[i + 1].kind == "id" and toks[i + 1].norm == "run":
            starts.append(i)
        elif t.norm == "run" and not (i > 0 and toks[i - 1].norm == "def"):
            nxt = toks[i + 1]
            if nxt.kind == "lb" or (nxt.kind == "punct" and nxt.text in "{(:"):
                starts.append(i)
    return starts


def find_programs(text: str) -> list[tuple[int, int]]:
    """Character spans of the program candidates in a free-text answer."""
    out = []
    for start, end in _wrapped_spans(text):
        p = _Parser(text, start, end)
        starts = _program_starts(p)
        if not starts:
            out.append((start, end))
            continue
        bounds = [p.toks[i].pos for i in starts] + [end]
        out += list(zip(bounds[:-1], bounds[1:], strict=True))
    return out


def parse_answer(text: str) -> tuple[list[KarelNode], list[str]]:
    """Every program in a model answer, and the reasons the other candidates failed.

    Text between programs (prose, a closing remark) is ignored once a program header
    is found; without any header a candidate must be bare statements.
    """
    if not isinstance(text, str):
        raise TypeError(f"answer must be a str, got {type(text).__name__}")
    programs: list[KarelNode] = []
    errors: list[str] = []
    for start, end in find_programs(text):
        p = _Parser(text, start, end)
        headed = bool(_program_starts(p))
        try:
            programs.append(p.program(strict=not headed))
        except ParseError as e:
            errors.append(str(e))
        except RecursionError:
            errors.append("program nested too deeply to parse")
    return programs, errors
