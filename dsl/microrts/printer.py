"""Print MicroLanguage trees in the reference's printed form (§5.2).

One line, exactly as the Java ``translate()`` writes it, so printed programs match
the strings published with the reference's logs: statements joined by one space,
``for(Unit u){...}``, ``if(B) then {...}``, ``if(B) then {...} else { ...}`` (the
space after ``else {`` is the reference's), ``e`` for the empty statement. With
``indent`` the same program is laid out one statement a line, which the parser also
reads. Any sub-tree prints (a command, a boolean, a parameter), which is how options
are stored.

>>> from innatecoder.dsl.microrts import parse, to_text
>>> to_text(parse("for(Unit u){ u.harvest(1) u.train(Worker,EnemyDir,5) }"))
'for(Unit u){u.harvest(1) u.train(Worker,EnemyDir,5)}'
"""

from __future__ import annotations

from ..ast import Node
from .language import PLAYER_BOOLEANS, statements

__all__ = ["to_text", "COMMAND_SPELLING", "BOOLEAN_SPELLING"]

#: Printed name of each command (after ``u.``).
COMMAND_SPELLING: dict[str, str] = {
    "Attack": "attack",
    "Build": "build",
    "Harvest": "harvest",
    "Idle": "idle",
    "MoveAway": "moveAway",
    "MoveToUnit": "moveToUnit",
    "Train": "train",
}
#: Printed name of each boolean (unit-level ones take ``u.`` in front).
BOOLEAN_SPELLING: dict[str, str] = {
    "CanAttack": "canAttack",
    "CanHarvest": "canHarvest",
    "HasLessNumberOfUnits": "HasLessNumberOfUnits",
    "HasNumberOfUnits": "HasNumberOfUnits",
    "HasNumberOfWorkersHarvesting": "HasNumberOfWorkersHarvesting",
    "HasUnitInOpponentRange": "HasUnitInOpponentRange",
    "HasUnitThatKillsInOneAttack": "HasUnitThatKillsInOneAttack",
    "HasUnitWithinDistanceFromOpponent": "HasUnitWithinDistanceFromOpponent",
    "HaveQtdUnitsAttacking": "HaveQtdUnitsAttacking",
    "IsBuilder": "isBuilder",
    "is_Type": "is",
    "OpponentHasNumberOfUnits": "OpponentHasNumberOfUnits",
    "OpponentHasUnitInPlayerRange": "OpponentHasUnitInPlayerRange",
    "OpponentHasUnitThatKillsUnitInOneAttack": "OpponentHasUnitThatKillsUnitInOneAttack",
}


def _call(node: Node) -> str:
    """A command or boolean with its arguments."""
    name = node.production.name
    args = ",".join(str(c.production.value) for c in node.children)
    if name in COMMAND_SPELLING:
        return f"u.{COMMAND_SPELLING[name]}({args})"
    prefix = "" if name in PLAYER_BOOLEANS else "u."
    return f"{prefix}{BOOLEAN_SPELLING[name]}({args})"


def _line(node: Node) -> str:
    name = node.production.name
    kids = node.children
    if name == "S_S":
        return " ".join(_line(s) for s in statements(node))
    if name == "For_S":
        return f"for(Unit u){{{_line(kids[0])}}}"
    if name == "If_B_then_S":
        return f"if({_call(kids[0])}) then {{{_line(kids[1])}}}"
    if name == "If_B_then_S_else_S":
        return (
            f"if({_call(kids[0])}) then {{{_line(kids[1])}}} else {{ {_line(kids[2])}}}"
        )
    if name == "Empty":
        return "e"
    if node.production.symbol in ("C", "B"):
        return _call(node)
    return str(node.production.value)


def _lines(node: Node, level: int, out: list[tuple[int, str]]) -> None:
    name = node.production.name
    kids = node.children
    if name == "S_S":
        for s in statements(node):
            _lines(s, level, out)
    elif name == "For_S":
        out.append((level, "for(Unit u){"))
        _lines(kids[0], level + 1, out)
        out.append((level, "}"))
    elif name in ("If_B_then_S", "If_B_then_S_else_S"):
        out.append((level, f"if({_call(kids[0])}) then {{"))
        _lines(kids[1], level + 1, out)
        if len(kids) == 3:
            out.append((level, "} else {"))
            _lines(kids[2], level + 1, out)
        out.append((level, "}"))
    else:
        out.append((level, _line(node)))


def to_text(node: Node, indent: int | None = None) -> str:
    """The printed form of ``node`` (a program or any sub-tree).

    Args:
        node: a MicroLanguage tree.
        indent: None for the reference's one-line form; else spaces per nesting
            level, one statement a line.

    Raises:
        ValueError: ``indent`` is negative.

    >>> from innatecoder.dsl.microrts import parse
    >>> print(to_text(parse("for(Unit u){u.idle() u.attack(Closest)}"), indent=2))
    for(Unit u){
      u.idle()
      u.attack(Closest)
    }
    """
    if indent is not None and (
        isinstance(indent, bool) or not isinstance(indent, int) or indent < 0
    ):
        raise ValueError(f"indent must be a non-negative int or None, got {indent!r}")
    if indent is None or node.type not in ("S", "C"):
        return _line(node)
    out: list[tuple[int, str]] = []
    _lines(node, 0, out)
    return "\n".join(" " * (indent * level) + text for level, text in out)
