"""Compile Karel trees into fast step-by-step programs that read observations.

A compiled program is a Python generator: it yields an action code, receives the next
observation, and reads perceptions straight from the observation's bytes (one
``tobytes`` per step, only when a perception is asked; the agent is the first 1 byte,
as channels 0–3 come first). Lookup tables per grid shape map the agent's flat index
``dir*H*W + row*W + col`` to the byte of the cell in front, left or right (an off-grid
cell maps to the agent's own byte, which is 1, so it reads "not clear").

Three back ends with identical behaviour (tested against the oracle interpreter):

* ``closure`` (here) — one closure per node, nested generators.
* ``source`` (here) — the whole program as the Python source of one generator
  function with the counters in locals; the fastest per step but ~0.2 ms to build, so
  :class:`~innatecoder.dsl.karel.policy.ProgramPolicy` switches to it only once a
  program has proved long-running.
* ``vm`` (:mod:`~innatecoder.dsl.karel.vm`) — flat instructions run by one generator
  loop; built in microseconds and the cheapest to start, so ``auto`` begins with it.

WHILE guard (DESIGN.md): before each body run the loop looks up the state key
``(epoch, agent index)`` in a set it started empty at this entry; ``epoch`` numbers
the distinct wall/marker grids of the episode, found by one ``memcmp`` against the
previous grid and a dict lookup only when the grid changed (a grid is hashed only once
the episode moves on from it, so an episode whose grid never changes hashes nothing).
Equal keys mean equal observations, so the guard is exact and O(1) per iteration.
"""

from __future__ import annotations

from collections.abc import Callable, Generator, Iterator
from functools import lru_cache
from typing import Any

from ..ast import Node

__all__ = ["Geometry", "geometry", "compile_closures", "compile_source", "StopProgram"]

#: Deepest loop nesting compiled to source (CPython allows 20 nested loop blocks).
_MAX_SOURCE_LOOPS = 18
#: Deepest block nesting compiled to source (CPython allows 100 indentation levels).
_MAX_SOURCE_BLOCKS = 90


class StopProgram(Exception):
    """Raised inside a closure-compiled program when it must stop (budget or guard)."""


class Geometry:
    """Per-shape byte-offset tables for reading perceptions from observation bytes.

    Attributes:
        height, width: grid size.
        hw: cells per channel; a4: bytes of the four heading channels.
        front, left, right: for each agent index, the wall byte of that neighbour
            (the agent's own index when the neighbour is off the grid).
        marker0: for each agent index, the byte of "0 markers" at the agent's cell.
    """

    __slots__ = (
        "height",
        "width",
        "hw",
        "a4",
        "m16",
        "front",
        "left",
        "right",
        "marker0",
    )

    def __init__(self, height: int, width: int):
        self.height, self.width = height, width
        hw = self.hw = height * width
        self.a4 = 4 * hw
        self.m16 = 16 * hw
        steps = ((-1, 0), (0, 1), (1, 0), (0, -1))
        tables: list[list[int]] = [[], [], []]
        marker0 = []
        for a in range(4 * hw):
            d, p = divmod(a, hw)
            r, c = divmod(p, width)
            for table, turn in zip(tables, (0, -1, 1), strict=True):
                dr, dc = steps[(d + turn) % 4]
                rr, cc = r + dr, c + dc
                inside = 0 <= rr < height and 0 <= cc < width
                table.append(4 * hw + rr * width + cc if inside else a)
            marker0.append(5 * hw + p)
        self.front, self.left, self.right = (tuple(t) for t in tables)
        self.marker0 = tuple(marker0)


@lru_cache(maxsize=64)
def geometry(height: int, width: int) -> Geometry:
    """The (memoised) :class:`Geometry` of an ``height`` x ``width`` grid."""
    return Geometry(height, width)


def _no_agent() -> None:
    raise ValueError("observation has no agent (channels 0-3 hold no 1)")


# ---------------------------------------------------------------------------------------
# closure back end


class Runtime:
    """Mutable per-episode state shared by the closures of one program."""

    __slots__ = (
        "obs",
        "b",
        "a",
        "n",
        "limit",
        "geo",
        "epochs",
        "last_grid",
        "last_epoch",
        "pending",
        "n_epochs",
    )

    def __init__(self, obs: Any, limit: int, geo: Geometry):
        self.obs = obs
        self.b: bytes | None = None
        self.a = -1
        self.n = 0
        self.limit = limit
        self.geo = geo
        self.epochs: dict[bytes, int] = {}
        self.last_grid: bytes | None = None
        self.last_epoch = 0
        self.pending = False
        self.n_epochs = 0

    def load(self) -> bytes:
        """Bytes of the current observation, and the agent index."""
        b = self.b = self.obs.tobytes()
        a = self.a = b.find(1)  # channels 0-3 come first: the first 1 is the agent
        if not 0 <= a < self.geo.a4:
            _no_agent()
        return b

    def state_key(self) -> int:
        """The exact state key of the current observation (see module docstring).

        The current grid is entered in ``epochs`` only once the grid changes, so an
        episode whose grid never changes never hashes it.
        """
        b = self.b if self.b is not None else self.load()
        grid = b[self.geo.a4 :]
        if grid != self.last_grid:
            if self.pending:
                self.epochs[self.last_grid] = self.last_epoch  # type: ignore[index]
            epoch = self.epochs.get(grid) if self.epochs else None
            self.pending = epoch is None
            if epoch is None:
                epoch = self.n_epochs
                self.n_epochs += 1
            self.last_grid = grid
            self.last_epoch = epoch
        return self.last_epoch * self.geo.a4 + self.a


Cond = Callable[[Runtime], bool]
Runner = Callable[[Runtime], Iterator[int]]


def _perception(code: int) -> Cond:
    if code <= 2:
        attr = ("front", "left", "right")[code]

        def clear(rt: Runtime) -> bool:
            if rt.n >= rt.limit:
                raise StopProgram
            rt.n += 1
            b = rt.b if rt.b is not None else rt.load()
            return b[getattr(rt.geo, attr)[rt.a]] == 0

        return clear
    present = code == 3

    def markers(rt: Runtime) -> bool:
        if rt.n >= rt.limit:
            raise StopProgram
        rt.n += 1
        b = rt.b if rt.b is not None else rt.load()
        geo = rt.geo
        m = geo.marker0[rt.a]
        has = b[m] == 0 and 1 in b[m + geo.hw : geo.m16 : geo.hw]
        return has if present else not has

    return markers


def _cond(node: Node) -> Cond:
    if node.production.name == "not":
        inner = _cond(node.children[0])
        return lambda rt: not inner(rt)
    return _perception(node.production.value)


def _action(code: int) -> Runner:
    def run(rt: Runtime) -> Iterator[int]:
        if rt.n >= rt.limit:
            raise StopProgram
        rt.n += 1
        yield code

    return run


def _stmt(node: Node) -> Runner:
    name = node.production.name
    kids = node.children
    if node.production.symbol == "action":
        return _action(node.production.value)
    if name == "SEQ":
        items: list[tuple[bool, Any]] = []
        while node.production.sequence:
            head = node.children[0]
            items.append(_item(head))
            node = node.children[1]
        items.append(_item(node))
        plan = tuple(items)

        def seq(rt: Runtime) -> Iterator[int]:
            for is_action, x in plan:
                if is_action:
                    if rt.n >= rt.limit:
                        raise StopProgram
                    rt.n += 1
                    yield x
                else:
                    yield from x(rt)

        return seq
    if name == "WHILE":
        cond, body = _cond(kids[0]), _stmt(kids[1])

        def loop(rt: Runtime) -> Iterator[int]:
            seen: set[int] = set()
            while cond(rt):
                key = rt.state_key()
                if key in seen:
                    raise StopProgram
                seen.add(key)
                yield from body(rt)

        return loop
    if name == "REPEAT":
        times, body = kids[0].production.value, _stmt(kids[1])

        def repeat(rt: Runtime) -> Iterator[int]:
            for _ in range(times):
                yield from body(rt)

        return repeat
    if name == "IF":
        cond, body = _cond(kids[0]), _stmt(kids[1])

        def if_(rt: Runtime) -> Iterator[int]:
            if cond(rt):
                yield from body(rt)

        return if_
    if name == "IFELSE":
        cond, yes, no = _cond(kids[0]), _stmt(kids[1]), _stmt(kids[2])

        def ifelse(rt: Runtime) -> Iterator[int]:
            if cond(rt):
                yield from yes(rt)
            else:
                yield from no(rt)

        return ifelse
    raise ValueError(f"not a Karel statement: {node!r}")


def _item(node: Node) -> tuple[bool, Any]:
    if node.production.symbol == "action":
        return True, node.production.value
    return False, _stmt(node)


def _body(program: Node) -> Node:
    if program.production.name == "program":
        return program.children[0]
    if program.production.symbol not in ("statement", "action"):
        raise TypeError(f"expected a Karel program or statement, got a {program.type}")
    return program


def compile_closures(program: Node) -> Runner:
    """Compile to closures: ``runner(runtime)`` is a generator of action codes."""
    cache = program.cache()
    got = cache.get("karel.closures")
    if got is None:
        got = cache["karel.closures"] = _stmt(_body(program))
    return got


# ---------------------------------------------------------------------------------------
# source back end

_HEADER = "def _program(obs, L, FR, LF, RT, MK, A4, HW, M16, epochs, _no_agent):"
_LOAD = (
    "if b is None:",
    "    b = obs.tobytes()",
    "    a = b.find(1)",
    "    if not 0 <= a < A4: _no_agent()",
)
# The live form reads a KarelWorld ``W`` in place of observations: ``b`` is the flat
# view of its tensor (changed in place by each step) and the agent index comes from
# its fields, so a step copies and scans nothing. Sent values are ignored.
_HEADER_LIVE = "def _program(W, L, FR, LF, RT, MK, A4, HW, M16, epochs, _no_agent, WD):"
_LOAD_LIVE = (
    "if b is None:",
    "    b = W._cells",
    "    a = W.direction * HW + W.row * WD + W.col",
)
_PERCEPT = (
    "b[FR[a]] == 0",
    "b[LF[a]] == 0",
    "b[RT[a]] == 0",
    "(b[MK[a]] == 0 and 1 in b[MK[a] + HW:M16:HW])",
    "not (b[MK[a]] == 0 and 1 in b[MK[a] + HW:M16:HW])",
)


class _Emitter:
    def __init__(self, live: bool = False) -> None:
        self.lines: list[str] = []
        self.loops = 0
        self.live = live

    def put(self, depth: int, *lines: str) -> None:
        pad = "    " * depth
        self.lines += [pad + line for line in lines]

    def cond(self, node: Node, depth: int) -> None:
        """Emit code leaving the condition's value in ``v``."""
        negate = node.production.name == "not"
        p = node.children[0] if negate else node
        self.put(
            depth, "if n >= L: return", "n += 1", *(_LOAD_LIVE if self.live else _LOAD)
        )
        expr = _PERCEPT[p.production.value]
        self.put(depth, f"v = not ({expr})" if negate else f"v = {expr}")

    def stmt(self, node: Node, depth: int) -> None:
        prod = node.production
        kids = node.children
        if prod.symbol == "action":
            self.put(
                depth,
                "if n >= L: return",
                "n += 1",
                f"yield {prod.value}" if self.live else f"obs = yield {prod.value}",
                "b = None",
            )
        elif prod.sequence:
            while node.production.sequence:
                self.stmt(node.children[0], depth)
                node = node.children[1]
            self.stmt(node, depth)
        elif prod.name == "WHILE":
            self.loops += 1
            seen = f"s{self.loops}"
            self.put(depth, f"{seen} = set()", "while True:")
            self.cond(kids[0], depth + 1)
            self.put(
                depth + 1,
                "if not v: break",
                "g = b[A4:].tobytes()" if self.live else "g = b[A4:]",
                "if g != lastg:",
                "    if pending: epochs[lastg] = lastep",
                "    lastep = epochs.get(g) if epochs else None",
                "    pending = lastep is None",
                "    if pending:",
                "        lastep = nep",
                "        nep += 1",
                "    lastg = g",
                "k = lastep * A4 + a",
                f"if k in {seen}: return",
                f"{seen}.add(k)",
            )
            self.stmt(kids[1], depth + 1)
        elif prod.name == "REPEAT":
            self.loops += 1
            self.put(depth, f"for _r{self.loops} in range({kids[0].production.value}):")
            self.stmt(kids[1], depth + 1)
        elif prod.name == "IF":
            self.cond(kids[0], depth)
            self.put(depth, "if v:")
            self.stmt(kids[1], depth + 1)
        elif prod.name == "IFELSE":
            self.cond(kids[0], depth)
            self.put(depth, "if v:")
            self.stmt(kids[1], depth + 1)
            self.put(depth, "else:")
            self.stmt(kids[2], depth + 1)
        else:
            raise ValueError(f"not a Karel statement: {node!r}")


def _nesting(node: Node) -> tuple[int, int]:
    """(loop nesting, block nesting) of a statement tree."""
    loops = blocks = 0
    for child in node.children:
        cl, cb = _nesting(child)
        loops, blocks = max(loops, cl), max(blocks, cb)
    name = node.production.name
    if name in ("WHILE", "REPEAT"):
        return loops + 1, blocks + 1
    if name in ("IF", "IFELSE"):
        return loops, blocks + 1
    return loops, blocks


def source_of(program: Node, live: bool = False) -> str:
    """The Python source the ``source`` back end compiles (for inspection).

    ``live=True`` gives the form that reads a ``KarelWorld`` in place (see
    :func:`compile_source`).
    """
    em = _Emitter(live)
    em.put(0, _HEADER_LIVE if live else _HEADER)
    em.put(
        1,
        "n = 0",
        "b = None",
        "a = -1",
        "lastg = None",
        "lastep = 0",
        "pending = False",
        "nep = 0",
    )
    em.stmt(_body(program), 1)
    return "\n".join(em.lines) + "\n"


def compile_source(
    program: Node, live: bool = False
) -> Callable[..., Generator[int, Any, None]] | None:
    """Compile to one generator function, or None when nesting is too deep for CPython.

    The function takes ``(obs, L, FR, LF, RT, MK, A4, HW, M16, epochs, _no_agent)``
    and is sent each next observation. With ``live=True`` it takes ``(world, L, ...,
    _no_agent, width)`` instead and reads the world's own tensor between steps (the
    env's live path), so no observation is copied or scanned; the episodes are the
    same.
    """
    cache = program.cache()
    key = "karel.source.live" if live else "karel.source"
    if key in cache:
        return cache[key]
    loops, blocks = _nesting(_body(program))
    fn = None
    if loops <= _MAX_SOURCE_LOOPS and blocks <= _MAX_SOURCE_BLOCKS:
        namespace: dict[str, Any] = {}
        exec(compile(source_of(program, live), "<karel program>", "exec"), namespace)
        fn = namespace["_program"]
    cache[key] = fn
    return fn
