"""Typed probabilistic grammars: the domain-agnostic description of a DSL.

A grammar is a set of non-terminal *symbols* (``"statement"``, ``"condition"``, ...).
Each symbol has weighted alternatives: a :class:`Production` (a node kind, with typed
child :class:`Slot` s) or another symbol (a unit rule, e.g. ``statement := action``),
so an ``action`` node can fill a ``statement`` slot. A node's *type* is the symbol
its production belongs to. Sampling and mutation read the weights from here; the
language packages (``innatecoder.dsl.karel``) only declare their grammar and syntax.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from itertools import accumulate
from typing import TYPE_CHECKING, Any

from .errors import GrammarError

if TYPE_CHECKING:
    from .ast import Node

__all__ = ["Slot", "Production", "Grammar", "TemplateItem", "export_grammar"]


@dataclass(frozen=True)
class Slot:
    """A child position: which symbol it takes, minus some productions.

    Attributes:
        symbol: the non-terminal the child must derive from.
        exclude: production names not allowed here (e.g. a sequence's first child
            may not itself be a sequence).
    """

    symbol: str
    exclude: frozenset[str] = frozenset()


@dataclass(frozen=True, eq=False)
class Production:
    """One node kind of a grammar.

    Attributes:
        name: unique name (also the node's label in canonical strings).
        symbol: the non-terminal this production belongs to (the node's type).
        slots: typed child positions.
        weight: probability among the alternatives of ``symbol``.
        depth: how much the node adds to the tree depth (1 for loops/branches).
        size: how much the node adds to the tree size.
        tokens: how many tokens the node itself prints in the canonical syntax.
        sequence: True for the binary "statement followed by statement" node.
        value: payload of a terminal (an action code, a number).
    """

    name: str
    symbol: str
    slots: tuple[Slot, ...] = ()
    weight: float = 1.0
    depth: int = 0
    size: int = 1
    tokens: int = 1
    sequence: bool = False
    value: Any = None
    index: int = field(default=-1, compare=False)
    choices: tuple[Any, ...] = field(default=(), compare=False, repr=False)
    grammar: Grammar | None = field(default=None, compare=False, repr=False)

    def __repr__(self) -> str:
        return f"Production({self.name!r}: {self.symbol})"


class _Choice:
    """A precomputed categorical distribution over productions."""

    __slots__ = ("productions", "cumulative", "total")

    def __init__(self, pairs: Sequence[tuple[Production, float]]):
        self.productions = tuple(p for p, _ in pairs)
        self.cumulative = list(accumulate(w for _, w in pairs))
        self.total = self.cumulative[-1] if self.cumulative else 0.0

    def draw(self, u: float) -> Production:
        i = bisect_right(self.cumulative, u * self.total)
        return self.productions[min(i, len(self.productions) - 1)]


class Grammar:
    """A typed probabilistic context-free grammar.

    Args:
        start: the symbol of whole programs.
        productions: every production (their ``index`` is assigned here).
        units: unit rules, ``{symbol: {sub_symbol: weight}}``: ``sub_symbol`` can
            stand wherever ``symbol`` is asked for, with that share of probability.
        node_class: the :class:`~innatecoder.dsl.ast.Node` subclass trees are built of.

    Raises:
        GrammarError: a production name repeats, or a slot names an unknown symbol.
    """

    def __init__(
        self,
        start: str,
        productions: Iterable[Production],
        units: Mapping[str, Mapping[str, float]] | None = None,
        node_class: type[Node] | None = None,
    ):
        from .ast import Node

        prods: list[Production] = []
        for i, p in enumerate(productions):
            if p.grammar is not None:
                raise GrammarError(
                    f"production {p.name!r} already belongs to a grammar"
                )
            object.__setattr__(p, "index", i)
            object.__setattr__(p, "grammar", self)
            prods.append(p)
        self.start = start
        self.productions: tuple[Production, ...] = tuple(prods)
        self.by_name: dict[str, Production] = {}
        for p in prods:
            if p.name in self.by_name:
                raise GrammarError(f"duplicate production name {p.name!r}")
            self.by_name[p.name] = p
        self.units = {s: dict(u) for s, u in (units or {}).items()}
        self.node_class: type[Node] = node_class or Node
        self.symbols = frozenset(p.symbol for p in prods) | frozenset(self.units)
        for p in prods:
            for s in p.slots:
                if s.symbol not in self.symbols:
                    raise GrammarError(f"{p.name}: slot symbol {s.symbol!r} is unknown")
        self._flat: dict[str, tuple[tuple[Production, float], ...]] = {}
        self._accepts: dict[Slot, frozenset[str]] = {}
        self._choices: dict[tuple[Slot, bool, bool], _Choice] = {}
        self.start_production = self.alternatives(start)[0][0]
        for p in prods:  # per slot: [allow_depth][allow_sequence] -> distribution
            table = []
            for slot in p.slots:
                table.append(
                    tuple(
                        tuple(self._choice_or_none(slot, d, q) for q in (False, True))
                        for d in (False, True)
                    )
                )
            object.__setattr__(p, "choices", tuple(table))

    def _choice_or_none(self, slot: Slot, allow_depth: bool, allow_seq: bool) -> Any:
        try:
            return self.choice(slot, allow_depth, allow_seq)
        except GrammarError:
            return None

    def alternatives(self, symbol: str) -> tuple[tuple[Production, float], ...]:
        """Every production ``symbol`` can become, with its total probability."""
        got = self._flat.get(symbol)
        if got is not None:
            return got
        if symbol not in self.symbols:
            raise GrammarError(f"unknown symbol {symbol!r}")
        own = [(p, p.weight) for p in self.productions if p.symbol == symbol]
        sub = self.units.get(symbol, {})
        total = sum(w for _, w in own) + sum(sub.values())
        pairs = [(p, w / total) for p, w in own]
        for sub_symbol, w in sub.items():
            pairs += [(p, q * w / total) for p, q in self.alternatives(sub_symbol)]
        self._flat[symbol] = tuple(pairs)
        return self._flat[symbol]

    def symbols_under(self, symbol: str) -> frozenset[str]:
        """``symbol`` and every symbol that can stand for it through unit rules."""
        out = {symbol}
        for sub in self.units.get(symbol, {}):
            out |= self.symbols_under(sub)
        return frozenset(out)

    def accepts(self, slot: Slot, production: Production) -> bool:
        """Whether a node made by ``production`` may fill ``slot``."""
        names = self._accepts.get(slot)
        if names is None:
            names = frozenset(
                p.name
                for p, _ in self.alternatives(slot.symbol)
                if p.name not in slot.exclude
            )
            self._accepts[slot] = names
        return production.name in names

    def accepts_type(self, slot: Slot, symbol: str) -> bool:
        """Whether some node of type ``symbol`` may fill ``slot``."""
        return symbol in self.symbols_under(slot.symbol)

    def choice(
        self, slot: Slot, allow_depth: bool = True, allow_sequence: bool = True
    ) -> _Choice:
        """The distribution over productions for ``slot``, renormalised.

        Args:
            slot: the child position.
            allow_depth: False removes productions with ``depth > 0`` (at the depth cap).
            allow_sequence: False removes sequence productions (at the sequence cap).
        """
        key = (slot, allow_depth, allow_sequence)
        got = self._choices.get(key)
        if got is None:
            pairs = [
                (p, w)
                for p, w in self.alternatives(slot.symbol)
                if p.name not in slot.exclude
                and (allow_depth or p.depth == 0)
                and (allow_sequence or not p.sequence)
            ]
            if not pairs:
                raise GrammarError(f"no production left for slot {slot}")
            got = self._choices[key] = _Choice(pairs)
        return got

    def node(self, production: Production | str, *children: Node) -> Node:
        """Build a checked node (see :class:`~innatecoder.dsl.ast.Node`)."""
        if isinstance(production, str):
            try:
                production = self.by_name[production]
            except KeyError:
                raise GrammarError(f"unknown production {production!r}") from None
        return self.node_class(production, children)

    def __repr__(self) -> str:
        return f"Grammar(start={self.start!r}, {len(self.productions)} productions)"


#: One item of a surface template: literal text, or the index of a child slot.
TemplateItem = str | int

_GBNF_ESCAPES = {'"': '\\"', "\\": "\\\\", "\n": "\\n", "\t": "\\t", "\r": "\\r"}


def _literal(text: str) -> str:
    return '"' + "".join(_GBNF_ESCAPES.get(c, c) for c in text) + '"'


def _rule_name(text: str) -> str:
    """A GBNF-safe rule name (llama.cpp allows letters, digits and ``-`` only)."""
    out = "".join(c if c.isascii() and c.isalnum() else "-" for c in text)
    return "-".join(part for part in out.split("-") if part) or "r"


class _Exporter:
    """Writes a grammar's rules in the GBNF/EBNF that llama.cpp and xgrammar read."""

    def __init__(
        self,
        grammar: Grammar,
        surface: Mapping[str, Sequence[TemplateItem]],
        max_depth: int | None,
        max_sequence: int | None,
        flexible_space: bool,
    ):
        self.grammar = grammar
        self.surface = surface
        self.max_depth = max_depth
        self.max_sequence = max_sequence
        self.flexible_space = flexible_space
        self.rules: dict[str, str] = {}
        self.names: dict[tuple[Any, ...], str] = {}
        self.used_names: set[str] = {"root", "ws", "ows"}
        self.uses_ws = False
        for p in grammar.productions:
            template = surface.get(p.name)
            if template is None:
                if p.slots:
                    raise GrammarError(
                        f"surface has no template for production {p.name!r}"
                    )
                continue
            slots = [i for i in template if isinstance(i, int)]
            if sorted(slots) != list(range(len(p.slots))):
                raise GrammarError(
                    f"template of {p.name!r} must name each of its {len(p.slots)} "
                    f"slots once, got {slots}"
                )

    def _fresh(self, key: tuple[Any, ...], base: str) -> str:
        name = _rule_name(base)
        stem, k = name, 2
        while name in self.used_names:
            name, k = f"{stem}-{k}", k + 1
        self.used_names.add(name)
        self.names[key] = name
        return name

    def _text(self, text: str) -> str:
        if not self.flexible_space or " " not in text:
            return _literal(text)
        parts = []
        for k, piece in enumerate(text.split(" ")):
            if k and (not parts or parts[-1] != "ws"):
                parts.append("ws")
                self.uses_ws = True
            if piece:
                parts.append(_literal(piece))
        return " ".join(parts)

    def symbol(self, slot: Slot, depth: int, seq: int) -> str | None:
        """The rule for ``slot`` with ``depth`` depth and ``seq`` statements left."""
        key = ("symbol", slot.symbol, slot.exclude, depth, seq)
        if key in self.names:
            return self.names[key]
        base = slot.symbol
        if slot.exclude:
            base += "-no-" + "-".join(sorted(slot.exclude))
        if self.max_depth is not None:
            base += f"-d{depth}"
        if self.max_sequence is not None:
            base += f"-s{seq}"
        name = self._fresh(key, base)
        alternatives = []
        for p, _ in self.grammar.alternatives(slot.symbol):
            if p.name in slot.exclude:
                continue
            if self.max_depth is not None and p.depth > depth:
                continue
            if p.sequence and self.max_sequence is not None and seq <= 1:
                continue
            body = self.production(p, depth, seq)
            if body is not None and body not in alternatives:
                alternatives.append(body)
        if not alternatives:
            del self.names[key]
            return None
        self.rules[name] = " | ".join(alternatives)
        return name

    def production(self, p: Production, depth: int, seq: int) -> str | None:
        """The text of ``p`` (a literal for a terminal, else a rule of its own)."""
        template = self.surface.get(p.name)
        if template is None:
            return _literal(p.name)
        key = ("production", p.name, depth, seq)
        if key in self.names:
            return self.names[key]
        base = p.name
        if self.max_depth is not None:
            base += f"-d{depth}"
        if self.max_sequence is not None:
            base += f"-s{seq}"
        name = self._fresh(key, base)
        self.rules[name] = ""  # reserved while the children are written
        inner_depth = depth - p.depth if self.max_depth is not None else 0
        fresh = self.max_sequence if self.max_sequence is not None else 0
        rest = seq - 1 if self.max_sequence is not None else 0
        parts = []
        for item in template:
            if isinstance(item, str):
                if item:
                    parts.append(self._text(item))
                continue
            slot = p.slots[item]
            if p.sequence and item == len(p.slots) - 1:
                child = self.symbol(slot, inner_depth, rest)
            else:
                child = self.symbol(slot, inner_depth, fresh)
            if child is None:
                del self.rules[name], self.names[key]
                return None
            parts.append(child)
        if self.flexible_space:  # optional whitespace where the template has none
            spaced: list[str] = []
            for part in parts:
                if spaced and "ws" not in (spaced[-1], part):
                    spaced.append("ows")
                    self.uses_ws = True
                spaced.append(part)
            parts = spaced
        self.rules[name] = " ".join(parts) or '""'
        return name


def export_grammar(
    grammar: Grammar,
    surface: Mapping[str, Sequence[TemplateItem]],
    *,
    dialect: str = "gbnf",
    max_depth: int | None = None,
    max_sequence: int | None = None,
    flexible_space: bool = False,
) -> str:
    """``grammar`` as a GBNF (llama.cpp) or EBNF (xgrammar) text for constrained decoding.

    The rules come from the grammar's own productions, slots, exclusions and unit
    rules, so there is no second copy of the language to keep in step; ``surface``
    only says how each production is spelled.

    Args:
        grammar: the DSL.
        surface: ``{production name: template}``; a template is a sequence of literal
            strings and slot indices (``("WHILE (", 0, ") { ", 1, " }")``). A
            terminal without one is spelled as its name; a production with slots
            must have one naming each slot once.
        dialect: ``"gbnf"`` (llama.cpp's server ``grammar`` field) or ``"ebnf"``
            (xgrammar's ``Grammar.from_ebnf``, which vLLM also takes). The two
            read the same notation; rule names use only letters, digits and ``-``.
        max_depth: if given, no path from the root passes more than this many
            depth-adding productions (their ``depth`` summed, the start counted):
            the grammar is unrolled per level, which keeps a model from nesting
            without end.
        max_sequence: if given, at most this many statements in one chain.
        flexible_space: False spells the surface's spaces exactly (one line, the
            printers' form); True lets any run of spaces, tabs and newlines stand
            for each space, and allows one between any two items of a template
            (the indented printed forms, what the parsers read).

    Raises:
        GrammarError: a template is missing or malformed, or the limits leave no
            program.
        ValueError: an unknown dialect or a limit below 1.

    >>> g = Grammar("e", [Production("neg", "e", (Slot("e"),)), Production("x", "e")])
    >>> print(export_grammar(g, {"neg": ("-(", 0, ")")}), end="")
    root ::= e
    neg ::= "-(" e ")"
    e ::= neg | "x"
    """
    if dialect not in ("gbnf", "ebnf"):
        raise ValueError(f"dialect must be 'gbnf' or 'ebnf', got {dialect!r}")
    for label, limit in (("max_depth", max_depth), ("max_sequence", max_sequence)):
        if limit is not None and (
            isinstance(limit, bool) or not isinstance(limit, int) or limit < 1
        ):
            raise ValueError(f"{label} must be a positive int or None, got {limit!r}")
    ex = _Exporter(grammar, surface, max_depth, max_sequence, flexible_space)
    top = ex.symbol(
        Slot(grammar.start),
        max_depth if max_depth is not None else 0,
        max_sequence if max_sequence is not None else 0,
    )
    if top is None:
        raise GrammarError(
            f"no program fits max_depth={max_depth}, max_sequence={max_sequence}"
        )
    lines = [f"root ::= {top}"]
    lines += [f"{name} ::= {body}" for name, body in ex.rules.items()]
    if ex.uses_ws:
        lines.append("ws ::= [ \\t\\n]+")
        lines.append("ows ::= [ \\t\\n]*")
    return "\n".join(lines) + "\n"
