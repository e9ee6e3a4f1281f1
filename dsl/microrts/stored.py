"""The reference's stored form (§5.3): a pre-order token list joined by ``;``.

Every statement is wrapped in an explicit ``S`` token, every command in ``C`` and
every boolean in ``B``: ``S;For_S;S;C;Train;Worker;Up;7`` is
``for(Unit u){u.train(Worker,Up,7)}`` and ``S;Empty`` the empty program. This is the
form of the strategies and libraries published with the reference code, so they load
directly. Sequences are read into the right-nested shape of
:func:`~innatecoder.dsl.microrts.language.seq` (same behaviour, same printed form);
a left-nested stored program therefore writes back in that canonical shape.

>>> from innatecoder.dsl.microrts import from_stored, to_stored
>>> p = from_stored("S;For_S;S;S_S;S;C;Harvest;2;S;C;Attack;Closest")
>>> p.to_text()
'for(Unit u){u.harvest(2) u.attack(Closest)}'
>>> to_stored(p)
'S;For_S;S;S_S;S;C;Harvest;2;S;C;Attack;Closest'
"""

from __future__ import annotations

from ..ast import Node
from ..errors import ParseError
from .language import BOOLEANS, COMMANDS, MICRORTS_GRAMMAR, PARAMETER_SYMBOLS, seq

__all__ = ["to_stored", "from_stored"]

_G = MICRORTS_GRAMMAR
_STATEMENTS = ("S_S", "For_S", "If_B_then_S", "If_B_then_S_else_S", "Empty")
_LOWER = {
    name.lower(): name for name in (*_STATEMENTS, *COMMANDS, *BOOLEANS, "S", "C", "B")
}
_VALUES = {
    symbol: {str(v).lower(): v for v in values}
    for symbol, values in PARAMETER_SYMBOLS.items()
}


def to_stored(node: Node) -> str:
    """The stored form of ``node``: a program, a statement, a command or a boolean.

    Commands and statements are written with their ``S`` wrapper (a command is a
    statement), booleans with ``B``, parameters as their value.
    """
    out: list[str] = []
    stack = [node]
    while stack:
        n = stack.pop()
        symbol = n.production.symbol
        name = n.production.name
        if symbol in PARAMETER_SYMBOLS:
            out.append(str(n.production.value))
            continue
        if symbol == "B":
            out += ["B", name]
        elif symbol == "C":
            out += ["S", "C", name]
        else:
            out += ["S", name]
        stack += reversed(n.children)
    return ";".join(out)


class _Reader:
    def __init__(self, text: str):
        self.text = text
        self.tokens: list[tuple[str, int]] = []
        pos = 0
        for raw in text.split(";"):
            token = raw.strip()
            self.tokens.append((token, pos + (len(raw) - len(raw.lstrip()))))
            pos += len(raw) + 1
        while self.tokens and not self.tokens[-1][0]:
            self.tokens.pop()  # a trailing ';' or newline
        self.i = 0

    def error(self, reason: str) -> ParseError:
        i = min(self.i, len(self.tokens) - 1)
        pos = self.tokens[i][1] if self.tokens else 0
        return ParseError(f"stored form, token {i + 1}: {reason}", self.text, pos)

    def take(self, what: str) -> str:
        if self.i >= len(self.tokens):
            raise self.error(f"expected {what}, got end of text")
        token = self.tokens[self.i][0]
        self.i += 1
        return token

    def name(self, what: str) -> str:
        token = self.take(what)
        name = _LOWER.get(token.lower())
        if name is None:
            self.i -= 1
            raise self.error(f"expected {what}, got {token!r}")
        return name

    def expect(self, wrapper: str) -> None:
        if self.name(f"{wrapper!r}") != wrapper:
            self.i -= 1
            raise self.error(f"expected {wrapper!r}, got {self.tokens[self.i][0]!r}")

    def statement(self) -> Node:
        self.expect("S")
        return self.statement_body()

    def statement_body(self) -> Node:
        name = self.name("a statement (S_S, For_S, If_B_then_S, ..., Empty, C)")
        if name == "S_S":
            first = self.statement()
            return seq(first, self.statement())
        if name == "For_S":
            return _G.node("For_S", self.statement())
        if name == "If_B_then_S":
            cond = self.boolean()
            return _G.node(name, cond, self.statement())
        if name == "If_B_then_S_else_S":
            cond = self.boolean()
            then = self.statement()
            return _G.node(name, cond, then, self.statement())
        if name == "Empty":
            return _G.node("Empty")
        if name == "C":
            return self.command()
        self.i -= 1
        raise self.error(f"expected a statement, got {self.tokens[self.i][0]!r}")

    def command(self) -> Node:
        name = self.name("a command (Attack, Build, Harvest, ...)")
        if name not in COMMANDS:
            self.i -= 1
            raise self.error(f"expected a command, got {self.tokens[self.i][0]!r}")
        return _G.node(name, *self.parameters(COMMANDS[name]))

    def boolean(self) -> Node:
        self.expect("B")
        name = self.name("a boolean (HasNumberOfUnits, CanAttack, ...)")
        if name not in BOOLEANS:
            self.i -= 1
            raise self.error(f"expected a boolean, got {self.tokens[self.i][0]!r}")
        return _G.node(name, *self.parameters(BOOLEANS[name]))

    def parameters(self, symbols: tuple[str, ...]) -> list[Node]:
        kids = []
        for symbol in symbols:
            values = PARAMETER_SYMBOLS[symbol]
            token = self.take(f"a {symbol} value")
            value = _VALUES[symbol].get(token.lower())
            if value is None:
                self.i -= 1
                raise self.error(
                    f"{token!r} is not a {symbol} value "
                    f"({', '.join(str(v) for v in values)})"
                )
            kids.append(_G.node(str(value)))
        return kids


def from_stored(text: str) -> Node:
    """Read a tree in the stored form.

    The first token says what it is: ``S`` a statement (a whole program), ``C`` a
    command, ``B`` a boolean. Blanks around tokens and a trailing ``;`` are ignored.

    Raises:
        TypeError: ``text`` is not a string.
        ParseError: the tokens do not form one tree; the message names the token.
    """
    if not isinstance(text, str):
        raise TypeError(f"stored program must be a str, got {type(text).__name__}")
    r = _Reader(text)
    if not r.tokens:
        raise ParseError("stored form: empty text", text, 0)
    try:
        head = r.tokens[0][0].lower()
        if head == "c":
            r.i = 1
            node = r.command()
        elif head == "b":
            node = r.boolean()
        else:
            node = r.statement()
    except RecursionError:
        raise ParseError("stored form nested too deeply to read", text, 0) from None
    if r.i < len(r.tokens):
        raise r.error(f"unexpected {r.tokens[r.i][0]!r} after the end of the tree")
    return node
