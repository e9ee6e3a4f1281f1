"""The reference's budget-based random programs (microlanguage-reference §6.1).

A statement drawn with budget ``b`` is ``e`` when ``b < 1``; otherwise it is drawn
uniformly from the productions the budget admits: ``{C}`` at 1, ``{C, S S, for}``
at 2, ``{C, S S, for, if}`` at 3, all five (``if-else`` too) from 4. A sequence gives
both sides ``b // 2``, a loop its body ``b - 1``, an ``if`` its body ``b - 2``, an
``if-else`` each branch ``b // 2 - 1``. Commands are uniform over the seven, booleans
over the fourteen (``CanAttack`` included, as the reference's sampler does), every
parameter uniform over its set (``Random`` is never drawn). So a tree drawn with
budget ``b`` has ``size <= b`` (see :mod:`.language`).

>>> import random
>>> from innatecoder.dsl.microrts import sample_program
>>> p = sample_program(random.Random(0), budget=6)
>>> p.size <= 6
True
"""

from __future__ import annotations

from .._rng import RNGLike, as_rng
from ..ast import Node
from .language import (
    BOOLEANS,
    COMMANDS,
    DIRECTIONS,
    MICRORTS_GRAMMAR,
    NUMBERS,
    TARGET_PLAYERS,
    TARGET_POLICIES,
    UNIT_TYPES,
    seq,
)

__all__ = [
    "DEFAULT_BUDGET",
    "sample_program",
    "sample_statement",
    "sample_command",
    "sample_boolean",
    "sample_parameter",
]

#: Budget of :func:`sample_program` by default: the largest a mutation draws (§6.2).
DEFAULT_BUDGET = 9

_G = MICRORTS_GRAMMAR
#: What the sampler draws each parameter from (``Random`` excluded).
_SAMPLED = {
    "T": UNIT_TYPES,
    "N": NUMBERS,
    "D": DIRECTIONS,
    "Op": TARGET_POLICIES,
    "Tp": TARGET_PLAYERS,
}
_COMMAND_NAMES = tuple(COMMANDS)
_BOOLEAN_NAMES = tuple(BOOLEANS)
#: Productions open to each budget (the reference's ``sorteiaFilho`` order).
_BY_BUDGET = (
    (),
    ("C",),
    ("C", "S_S", "For_S"),
    ("C", "S_S", "For_S", "If_B_then_S"),
    ("C", "S_S", "For_S", "If_B_then_S", "If_B_then_S_else_S"),
)


def _pick(rng: RNGLike, items: tuple) -> object:
    return items[int(rng.random() * len(items))]


def _check_budget(budget: int) -> None:
    if isinstance(budget, bool) or not isinstance(budget, int):
        raise TypeError(f"budget must be an int, got {budget!r}")


def sample_parameter(rng: RNGLike | int, symbol: str) -> Node:
    """A uniformly drawn value node for ``symbol`` (``T``, ``N``, ``D``, ``Op``, ``Tp``).

    Raises:
        ValueError: ``symbol`` is not a parameter symbol.
    """
    if symbol not in _SAMPLED:
        raise ValueError(
            f"{symbol!r} is not a parameter symbol ({', '.join(_SAMPLED)})"
        )
    return _G.node(str(_pick(as_rng(rng), _SAMPLED[symbol])))


def _call(rng: RNGLike, name: str) -> Node:
    production = _G.by_name[name]
    kids = [_G.node(str(_pick(rng, _SAMPLED[s.symbol]))) for s in production.slots]
    return _G.node_class(production, tuple(kids), check=False)


def sample_command(rng: RNGLike | int) -> Node:
    """A command uniform over the seven, with uniform parameters."""
    rng = as_rng(rng)
    return _call(rng, _pick(rng, _COMMAND_NAMES))  # type: ignore[arg-type]


def sample_boolean(rng: RNGLike | int) -> Node:
    """A boolean uniform over the fourteen, with uniform parameters."""
    rng = as_rng(rng)
    return _call(rng, _pick(rng, _BOOLEAN_NAMES))  # type: ignore[arg-type]


def _statement(rng: RNGLike, budget: int) -> Node:
    choices = _BY_BUDGET[min(max(budget, 0), 4)]
    if not choices:
        return _G.node("Empty")
    kind = _pick(rng, choices)
    if kind == "C":
        return sample_command(rng)
    if kind == "S_S":
        first = _statement(rng, budget // 2)
        return seq(first, _statement(rng, budget // 2))
    if kind == "For_S":
        return _G.node("For_S", _statement(rng, budget - 1))
    cond = sample_boolean(rng)
    if kind == "If_B_then_S":
        return _G.node(kind, cond, _statement(rng, budget - 2))
    then = _statement(rng, budget // 2 - 1)
    return _G.node(kind, cond, then, _statement(rng, budget // 2 - 1))


def sample_statement(rng: RNGLike | int, budget: int) -> Node:
    """A random statement drawn with ``budget`` (``e`` when ``budget < 1``).

    Raises:
        TypeError: ``budget`` is not an int.
    """
    _check_budget(budget)
    return _statement(as_rng(rng), budget)


def sample_program(rng: RNGLike | int, budget: int = DEFAULT_BUDGET) -> Node:
    """A random whole program (a statement) drawn with ``budget``.

    Args:
        rng: ``random.Random``, numpy ``Generator`` or an int seed.
        budget: the reference's size budget, at least 1.

    Raises:
        TypeError: ``budget`` is not an int.
        ValueError: ``budget < 1`` (the only program it allows is ``e``).
    """
    _check_budget(budget)
    if budget < 1:
        raise ValueError(f"budget must be at least 1, got {budget}")
    return _statement(as_rng(rng), budget)
