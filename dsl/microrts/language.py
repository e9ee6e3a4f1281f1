"""The MicroLanguage: its typed grammar (microlanguage-reference §2, §3, §5) and node class.

The paper's grammar is declared on the shared core: ``S`` (statements), ``C``
(commands, a kind of statement: ``S := C``), ``B`` (booleans) and the parameter
symbols ``T`` (unit type), ``N`` (number), ``D`` (direction), ``Op`` (target policy)
and ``Tp`` (target player). Production names are the reference's stored-form names
(``S_S``, ``For_S``, ``Train``, ``is_Type``, ...), so the stored form is read and
written without a lookup table.

Sequences are kept right-nested (a sequence's first statement is never a sequence,
as in Karel's grammar): the printed form joins statements with spaces and cannot tell
``(a b) c`` from ``a (b c)``, and both run the same, so :func:`seq` rotates any
left-nested pair. A node's ``size`` is the budget the reference sampler spends on it
(§6.1): 1 per command, loop and boolean, 1 per ``if`` node, 0 for sequences, ``e``
and parameters, so a tree sampled with budget ``b`` has ``size <= b``.
"""

from __future__ import annotations

from typing import Any

from ..ast import Node
from ..grammar import Grammar, Production, Slot

__all__ = [
    "UNIT_TYPES",
    "NUMBERS",
    "DIRECTIONS",
    "TARGET_POLICIES",
    "RANDOM_POLICY",
    "TARGET_PLAYERS",
    "COMMANDS",
    "BOOLEANS",
    "PLAYER_BOOLEANS",
    "PARAMETER_SYMBOLS",
    "MICRORTS_GRAMMAR",
    "MicroNode",
    "seq",
    "statements",
    "text_surface",
]

#: Unit types ``T`` (§5.1, the reference's list order).
UNIT_TYPES: tuple[str, ...] = ("Base", "Barracks", "Worker", "Ranged", "Light", "Heavy")
#: Numbers ``N`` (§5.1, the reference's list order; all sampled uniformly).
NUMBERS: tuple[int, ...] = (100, 50, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 15, 20, 10, 25)
#: Directions ``D``.
DIRECTIONS: tuple[str, ...] = ("Right", "Left", "Up", "Down", "EnemyDir")
#: Target policies ``Op`` the sampler draws from.
TARGET_POLICIES: tuple[str, ...] = (
    "Strongest",
    "Weakest",
    "Closest",
    "Farthest",
    "LessHealthy",
    "MostHealthy",
)
#: Accepted by the interpreter (and the parsers), never sampled (§2.1).
RANDOM_POLICY = "Random"
#: Target players ``Tp``.
TARGET_PLAYERS: tuple[str, ...] = ("Ally", "Enemy")

#: Commands ``C`` and their parameter symbols, in the sampler's order (§2).
COMMANDS: dict[str, tuple[str, ...]] = {
    "Attack": ("Op",),
    "Build": ("T", "D", "N"),
    "Harvest": ("N",),
    "Idle": (),
    "MoveAway": (),
    "MoveToUnit": ("Tp", "Op"),
    "Train": ("T", "D", "N"),
}
#: Booleans ``B`` and their parameter symbols, in the sampler's order (§3).
BOOLEANS: dict[str, tuple[str, ...]] = {
    "CanAttack": (),
    "CanHarvest": (),
    "HasLessNumberOfUnits": ("T", "N"),
    "HasNumberOfUnits": ("T", "N"),
    "HasNumberOfWorkersHarvesting": ("N",),
    "HasUnitInOpponentRange": (),
    "HasUnitThatKillsInOneAttack": (),
    "HasUnitWithinDistanceFromOpponent": ("N",),
    "HaveQtdUnitsAttacking": ("N",),
    "IsBuilder": (),
    "is_Type": ("T",),
    "OpponentHasNumberOfUnits": ("T", "N"),
    "OpponentHasUnitInPlayerRange": (),
    "OpponentHasUnitThatKillsUnitInOneAttack": (),
}
#: Booleans about the player (printed without ``u.``; meaningful with no unit bound).
PLAYER_BOOLEANS: frozenset[str] = frozenset(
    {
        "HasNumberOfUnits",
        "HasLessNumberOfUnits",
        "OpponentHasNumberOfUnits",
        "HaveQtdUnitsAttacking",
        "HasNumberOfWorkersHarvesting",
    }
)
#: Values of each parameter symbol (``Op`` includes the never-sampled Random).
PARAMETER_SYMBOLS: dict[str, tuple[Any, ...]] = {
    "T": UNIT_TYPES,
    "N": NUMBERS,
    "D": DIRECTIONS,
    "Op": (*TARGET_POLICIES, RANDOM_POLICY),
    "Tp": TARGET_PLAYERS,
}

_S = Slot("S")
_B = Slot("B")


class MicroNode(Node):
    """A MicroLanguage node; its canonical string is the reference's printed form."""

    __slots__ = ()

    def _render_canonical(self) -> str:
        from .printer import to_text

        return to_text(self)

    def to_text(self, indent: int | None = None) -> str:
        """The printed form (``for(Unit u){...}``); ``indent`` spaces a level."""
        from .printer import to_text

        return to_text(self, indent)

    def to_stored(self) -> str:
        """The reference's stored ``;`` form (``S;For_S;S;C;Harvest;1``)."""
        from .stored import to_stored

        return to_stored(self)

    def __str__(self) -> str:
        return self.canonical()

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (self.to_stored(),))


def _rebuild(text: str) -> MicroNode:
    from .stored import from_stored

    return from_stored(text)


def _build() -> Grammar:
    prods = [
        Production(
            "S_S",
            "S",
            (Slot("S", frozenset({"S_S"})), _S),
            size=0,
            tokens=0,
            sequence=True,
        ),
        Production("For_S", "S", (_S,), depth=1),
        Production("If_B_then_S", "S", (_B, _S), depth=1),
        Production("If_B_then_S_else_S", "S", (_B, _S, _S), depth=1),
        # Only a zero budget makes the reference sampler write ``e``.
        Production("Empty", "S", weight=0.0, size=0),
    ]
    prods += [
        Production(name, "C", tuple(Slot(s) for s in params))
        for name, params in COMMANDS.items()
    ]
    prods += [
        Production(name, "B", tuple(Slot(s) for s in params))
        for name, params in BOOLEANS.items()
    ]
    for symbol, values in PARAMETER_SYMBOLS.items():
        prods += [
            Production(
                str(v),
                symbol,
                weight=0.0 if v == RANDOM_POLICY else 1.0,
                size=0,
                value=v,
            )
            for v in values
        ]
    # S -> C is one of the five productions the sampler draws uniformly (b >= 4).
    return Grammar("S", prods, {"S": {"C": 1.0}}, node_class=MicroNode)


#: The MicroLanguage grammar every MicroRTS tree is built from.
MICRORTS_GRAMMAR: Grammar = _build()

_SEQ = MICRORTS_GRAMMAR.by_name["S_S"]


def seq(first: Node, second: Node) -> MicroNode:
    """``first`` then ``second`` as one right-nested sequence (``S_S``).

    A sequence as ``first`` is rotated into the chain: ``seq(seq(a, b), c)`` is
    ``seq(a, seq(b, c))``, which runs the same and prints the same.

    Raises:
        GrammarError: an argument is not a statement.
    """
    node = second
    for item in reversed(statements(first)):
        node = MICRORTS_GRAMMAR.node(_SEQ, item, node)
    return node  # type: ignore[return-value]


def statements(node: Node) -> list[Node]:
    """The statements of a (right-nested) sequence chain, in order."""
    out = []
    while node.production is _SEQ:
        out.append(node.children[0])
        node = node.children[1]
    out.append(node)
    return out


def text_surface() -> dict[str, tuple[str | int, ...]]:
    """How each production is spelled in the one-line printed form (``to_text``).

    For :func:`innatecoder.dsl.grammar.export_grammar`; parameter values are spelled
    as their production names. Built on call: the spellings live in the printer.
    """
    from .printer import BOOLEAN_SPELLING, COMMAND_SPELLING

    surface: dict[str, tuple[str | int, ...]] = {
        "S_S": (0, " ", 1),
        "For_S": ("for(Unit u){", 0, "}"),
        "If_B_then_S": ("if(", 0, ") then {", 1, "}"),
        "If_B_then_S_else_S": ("if(", 0, ") then {", 1, "} else { ", 2, "}"),
        "Empty": ("e",),
    }
    calls = [(c, "u." + COMMAND_SPELLING[c], p) for c, p in COMMANDS.items()]
    calls += [
        (b, ("" if b in PLAYER_BOOLEANS else "u.") + BOOLEAN_SPELLING[b], p)
        for b, p in BOOLEANS.items()
    ]
    for name, spelled, params in calls:
        items: list[str | int] = [spelled + "("]
        for i in range(len(params)):
            items += [","] * (i > 0) + [i]
        surface[name] = (*items, ")")
    return surface
