"""Path helpers of the abstraction layer (Java ``ai.abstraction.pathfinding.AStarPathFinding``).

:func:`find_path_in_range` gives the first step of Java's A*, with its tie rules: the
open list pops the lowest f = g + h and, among equal f, the node inserted last;
neighbours are expanded up, right, down, left; the goal test (squared Euclidean distance
to the target at most range²) runs on the popped node; a start that already satisfies it
needs no move. :class:`CycleClaims` holds the cells one cycle's proposals claim and the
blocked map the searches of that cycle share, with caches that never change an answer.
"""

from __future__ import annotations

from ...engine import TYPE_MOVE, GameState, ResourceUsage, Unit, UnitAction
from ...engine.pathfinding import java_divmod
from .. import astar_kernel

__all__ = ["CycleClaims", "find_path_in_range"]

_MOVES = tuple(UnitAction(TYPE_MOVE, d) for d in range(4))


class CycleClaims(ResourceUsage):
    """The cells and bank claimed by one cycle's proposals, plus a map for A*.

    ``blocked`` (built on first use) marks every cell a path may not enter: walls, units,
    cells targeted by pending moves/produces, and the cells claimed so far this cycle;
    :meth:`merge` keeps it up to date. The state must not change while it is in use.
    """

    __slots__ = ("_state", "_blocked", "_padded", "failed", "_labels", "memo")

    def __init__(
        self, state: GameState, memo: dict[tuple, UnitAction | None] | None = None
    ) -> None:
        super().__init__()
        self._state = state
        self._blocked: bytearray | None = None
        self._padded: bytearray | None = None
        #: Path results by (width, blocked map, start, target, range), shared across
        #: cycles by the bot that owns it (``None``: no memo).
        self.memo = memo
        #: (target x, target y, range) -> cells seen by searches that found no path.
        self.failed: dict[tuple[int, int, int], list[bytearray]] = {}
        self._labels: list[int] | None = None

    def labels(self) -> list[int]:
        """Connected-component label per cell of the blocked map (0 = blocked).

        Computed once, on first use; cells blocked later keep their old label. Blocking
        only splits components, so "different components" stays a proof of "no path".
        """
        lab = self._labels
        if lab is None:
            b = self.blocked()
            w = self._state.width
            n = len(b)
            lab = [0] * n
            nxt = 0
            last_col = w - 1
            for s0 in range(n):
                if b[s0] or lab[s0]:
                    continue
                nxt += 1
                lab[s0] = nxt
                stack = [s0]
                pop = stack.pop
                push = stack.append
                while stack:
                    p = pop()
                    x = p % w
                    q = p - w
                    if q >= 0 and not b[q] and not lab[q]:
                        lab[q] = nxt
                        push(q)
                    q = p + w
                    if q < n and not b[q] and not lab[q]:
                        lab[q] = nxt
                        push(q)
                    if x < last_col:
                        q = p + 1
                        if not b[q] and not lab[q]:
                            lab[q] = nxt
                            push(q)
                    if x > 0:
                        q = p - 1
                        if not b[q] and not lab[q]:
                            lab[q] = nxt
                            push(q)
            self._labels = lab
        return lab

    def blocked(self) -> bytearray:
        """One byte per cell, nonzero where a path may not go."""
        b = self._blocked
        if b is None:
            s = self._state
            w = s.width
            b = bytearray(s.terrain)
            n = len(b)
            for u in s.units:
                b[u.x + u.y * w] = 1
            for p in s.reserved_cells():
                if 0 <= p < n:
                    b[p] = 1
            for p in self.positions:
                if 0 <= p < n:
                    b[p] = 1
            self._blocked = b
        return b

    def padded(self) -> bytearray:
        """The blocked map with a blocked border ring, ``(width + 2) * (height + 2)``."""
        pb = self._padded
        if pb is None:
            s = self._state
            w = s.width
            ww = w + 2
            pb = bytearray(_padded_terrain(w, s.height, s.terrain))
            for u in s.units:
                pb[u.x + 1 + (u.y + 1) * ww] = 1
            n = w * s.height
            for group in (s._reserved, self.positions):
                for p in group:
                    if 0 <= p < n:
                        y, x = divmod(p, w)
                        pb[x + 1 + (y + 1) * ww] = 1
            self._padded = pb
        return pb

    def merge(self, other: ResourceUsage) -> None:  # noqa: D102
        super().merge(other)
        b = self._blocked
        pb = self._padded
        if b is not None or pb is not None:
            w = self._state.width
            n = w * self._state.height
            for p in other.positions:
                if 0 <= p < n:
                    if b is not None:
                        b[p] = 1
                    if pb is not None:
                        y, x = divmod(p, w)
                        pb[(y + 1) * (w + 2) + x + 1] = 1


#: (width, height, terrain) -> the terrain with a wall ring around it.
_PADDED_TERRAIN: dict[tuple[int, int, bytes], bytes] = {}


def _padded_terrain(w: int, h: int, terrain: bytes) -> bytes:
    """The terrain with a wall ring around it, built once per map."""
    key = (w, h, terrain)
    pt = _PADDED_TERRAIN.get(key)
    if pt is None:
        ww = w + 2
        buf = bytearray(b"\x01") * (ww * (h + 2))
        for y in range(h):
            o = (y + 1) * ww + 1
            buf[o : o + w] = terrain[y * w : y * w + w]
        if len(_PADDED_TERRAIN) >= 64:
            _PADDED_TERRAIN.clear()
        pt = _PADDED_TERRAIN[key] = bytes(buf)
    return pt


def _separated(
    claims: CycleClaims, w: int, h: int, sx: int, sy: int, tx: int, ty: int, rng: int
) -> bool:
    """Whether no neighbour of the start shares a component with a free goal cell."""
    lab = claims.labels()
    start = sx + sy * w
    mine = set()
    if sy > 0:
        mine.add(lab[start - w])
    if sx < w - 1:
        mine.add(lab[start + 1])
    if sy < h - 1:
        mine.add(lab[start + w])
    if sx > 0:
        mine.add(lab[start - 1])
    mine.discard(0)
    if not mine:
        return True
    r2 = rng * rng
    for y in range(max(0, ty - rng), min(h, ty + rng + 1)):
        dy2 = (y - ty) * (y - ty)
        for x in range(max(0, tx - rng), min(w, tx + rng + 1)):
            if (x - tx) * (x - tx) + dy2 <= r2 and lab[x + y * w] in mine:
                return False
    return True


def find_path_in_range(
    state: GameState, unit: Unit, target_pos: int, rng: int, ru: ResourceUsage | None
) -> UnitAction | None:
    """First step of Java ``AStarPathFinding.findPathToPositionInRange``.

    Args:
        state: The game.
        unit: The unit to move (its own cell is never tested for being free).
        target_pos: Target cell index ``x + y * width`` (Java arithmetic for odd values).
        rng: Goal radius: any cell with squared Euclidean distance to the target at most
            ``rng ** 2`` is a goal (0 = the target itself, 1 = orthogonally adjacent).
        ru: Cells already claimed this cycle, treated as blocked (may be ``None``).

    Returns:
        A MOVE toward the goal, or ``None`` when no path exists or the unit already
        satisfies the goal.
    """
    w = state.width
    tx, ty = java_divmod(target_pos, w)
    sx, sy = unit.x, unit.y
    if (sx - tx) * (sx - tx) + (sy - ty) * (sy - ty) <= rng * rng:
        return None
    claims = ru if isinstance(ru, CycleClaims) and ru._state is state else None
    memo = claims.memo if claims is not None else None
    if memo is None:
        return _search_path(state, sx, sy, tx, ty, rng, ru, claims)
    # The search reads nothing but the blocked map, the map size, the start, the
    # target and the range, so an equal key gives the same answer.
    key = (w, bytes(claims.padded()), sx + sy * w, target_pos, rng)  # type: ignore[union-attr]
    try:
        return memo[key]
    except KeyError:
        pass
    if len(memo) >= _MEMO_LIMIT:
        memo.clear()
    found = memo[key] = _search_path(state, sx, sy, tx, ty, rng, ru, claims)
    return found


def _compiled() -> bool:
    """Whether the bots' search runs compiled (numba)."""
    return astar_kernel.bucket_astar_uses_compiled()


#: Entries a bot's path memo may hold before it is emptied.
_MEMO_LIMIT = 1 << 14


def _search_path(
    state: GameState,
    sx: int,
    sy: int,
    tx: int,
    ty: int,
    rng: int,
    ru: ResourceUsage | None,
    claims: CycleClaims | None,
) -> UnitAction | None:
    """The A* of :func:`find_path_in_range` for a start not yet in range."""
    w = state.width
    h = state.height
    if claims is None:
        claims = CycleClaims(state)
        if ru is not None:
            claims.positions |= ru.positions
        failed = None
    else:
        failed = claims.failed
    # Padded coordinates: a blocked border ring, so no neighbour needs a bounds test.
    ww = w + 2
    start = sx + 1 + (sy + 1) * ww
    key = (tx, ty, rng)
    # The component labels (a flood fill in Python) prove "no path" faster than the
    # Python search, but not faster than the compiled one.
    if failed and not _compiled() and _separated(claims, w, h, sx, sy, tx, ty, rng):
        return None
    if failed is not None and key in failed:
        # Cells seen by a failed search to the same goal (earlier this cycle) are either
        # blocked or lead nowhere; blocked cells only grow. A start whose every neighbour
        # is such a cell has no path either.
        up, right, down, left = start - ww, start + 1, start + ww, start - 1
        for prev in failed[key]:
            if prev[up] and prev[right] and prev[down] and prev[left]:
                return None
    d, seen = astar_kernel.bucket_astar(
        claims.padded(), ww, start, tx + 1, ty + 1, rng * rng
    )
    if d >= 0:
        return _MOVES[d]
    if failed is not None:
        failed.setdefault(key, []).append(seen)
    return None
