"""A flat-code back end for Karel programs: cheap to build and to start.

Short episodes (most of a search's candidates stop within a few actions) are dominated
by start-up cost, and nested generators or generated source are costly to start or to
build. This back end flattens the tree once into a list of instructions with jump
targets and runs them in one generator loop, with the same perception tables, budget
and exact WHILE guard as :mod:`~innatecoder.dsl.karel.compiler`, and the calling
convention of the ``source`` back end with one more first argument, a one-item list
that receives the number of calls made up to the latest action (``fn(counter, obs, L,
FR, LF, RT, MK, A4, HW, M16, epochs, _no_agent)``; observations are sent in). On
the env's live path two more arguments, a ``KarelWorld`` and its width, make it read
the world's tensor in place instead (nothing sent is read), as the live ``source``
form does.

Instructions are ``(op, x, y, z)`` tuples:

======  ==================  =====================================================
op      name                effect
======  ==================  =====================================================
0       ACT code            count a call, yield the action, read the next obs
1       TEST p, neg, to     count a call, evaluate perception ``p`` (negated if
                            ``neg``); jump to ``to`` when false
2       JUMP to             jump
3       LOOP slot, to       a REPEAT's counter: decrement, or jump out at zero
4       GUARD slot          WHILE guard: stop on a repeated state key
5       COUNT slot, n       set a REPEAT's counter to ``n`` (on loop entry)
6       FORGET slot         empty a WHILE's state history (on loop entry)
7       END                 stop
======  ==================  =====================================================
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from functools import partial
from typing import Any

from ..ast import Node
from .compiler import _body

__all__ = ["compile_vm", "flatten"]

ACT, TEST, JUMP, LOOP, GUARD, COUNT, FORGET, END = range(8)
Code = tuple[tuple[tuple[int, int, int, int], ...], int]


def flatten(program: Node) -> Code:
    """The instruction list of a program or statement and its number of slots."""
    code: list[list[int]] = []
    slots = 0

    def test(cond: Node) -> list[int]:
        neg = cond.production.name == "not"
        p = cond.children[0] if neg else cond
        ins = [TEST, p.production.value, int(neg), -1]
        code.append(ins)
        return ins

    def emit(node: Node) -> None:
        nonlocal slots
        prod = node.production
        kids = node.children
        if prod.symbol == "action":
            code.append([ACT, prod.value, 0, 0])
        elif prod.sequence:
            while node.production.sequence:
                emit(node.children[0])
                node = node.children[1]
            emit(node)
        elif prod.name == "WHILE":
            slot = slots
            slots += 1
            code.append([FORGET, slot, 0, 0])
            top = len(code)
            exit_test = test(kids[0])
            code.append([GUARD, slot, 0, 0])
            emit(kids[1])
            code.append([JUMP, top, 0, 0])
            exit_test[3] = len(code)
        elif prod.name == "REPEAT":
            slot = slots
            slots += 1
            code.append([COUNT, slot, kids[0].production.value, 0])
            top = len(code)
            loop = [LOOP, slot, -1, 0]
            code.append(loop)
            emit(kids[1])
            code.append([JUMP, top, 0, 0])
            loop[2] = len(code)
        elif prod.name == "IF":
            skip = test(kids[0])
            emit(kids[1])
            skip[3] = len(code)
        elif prod.name == "IFELSE":
            skip = test(kids[0])
            emit(kids[1])
            jump = [JUMP, -1, 0, 0]
            code.append(jump)
            skip[3] = len(code)
            emit(kids[2])
            jump[1] = len(code)
        else:
            raise ValueError(f"not a Karel statement: {node!r}")

    emit(_body(program))
    code.append([END, 0, 0, 0])
    return tuple(tuple(i) for i in code), slots  # type: ignore[misc]


def _run(
    code: tuple[tuple[int, int, int, int], ...],
    nslots: int,
    counter: list[int],
    obs: Any,
    L: int,
    FR: tuple[int, ...],
    LF: tuple[int, ...],
    RT: tuple[int, ...],
    MK: tuple[int, ...],
    A4: int,
    HW: int,
    M16: int,
    epochs: dict[bytes, int],
    _no_agent: Callable[[], None],
    W: Any = None,
    WD: int = 0,
) -> Generator[int, Any, None]:
    n = 0
    b: bytes | None = None
    a = -1
    pc = 0
    slots: list[Any] = [None] * nslots
    clear = (FR, LF, RT)
    lastg: bytes | None = None
    lastep = 0
    pending = False
    nep = 0
    while True:
        op, x, y, z = code[pc]
        pc += 1
        if op == ACT:
            if n >= L:
                return
            n += 1
            counter[0] = n
            obs = yield x
            b = None
        elif op == TEST:
            if n >= L:
                return
            n += 1
            if b is None:
                if W is None:
                    b = obs.tobytes()
                    a = b.find(1)
                    if not 0 <= a < A4:
                        _no_agent()
                else:  # live: the world's own tensor, read in place
                    b = W._cells
                    a = W.direction * HW + W.row * WD + W.col
            if x <= 2:
                v = b[clear[x][a]] == 0
            else:
                m = MK[a]
                v = b[m] == 0 and 1 in b[m + HW : M16 : HW]
                if x == 4:
                    v = not v
            if v == bool(y):
                pc = z
        elif op == JUMP:
            pc = x
        elif op == LOOP:
            c = slots[x]
            if c:
                slots[x] = c - 1
            else:
                pc = y
        elif op == GUARD:
            g = b[A4:] if W is None else b[A4:].tobytes()  # type: ignore[index]
            if g != lastg:
                if pending:
                    epochs[lastg] = lastep  # type: ignore[index]
                ep = epochs.get(g) if epochs else None
                pending = ep is None
                if ep is None:
                    ep = nep
                    nep += 1
                lastep = ep
                lastg = g
            key = lastep * A4 + a
            seen = slots[x]
            if key in seen:
                return
            seen.add(key)
        elif op == COUNT:
            slots[x] = y
        elif op == FORGET:
            slots[x] = set()
        else:
            return


def compile_vm(program: Node) -> Callable[..., Generator[int, Any, None]]:
    """A generator function running flat code (signature in the module docstring)."""
    cache = program.cache()
    got = cache.get("karel.vm")
    if got is None:
        got = cache["karel.vm"] = partial(_run, *flatten(program))
    return got
