"""gym-microrts' gridnet interface: observation planes, action mask, action decoding.

**Observation planes** (:func:`encode_planes`), cell ``(y, x)``: hit points (5 one-hot
channels: 0, 1, 2, 3, ≥4), resources carried or left (5: 0..3, ≥4), owner relative to
the observer (3: none, own, enemy), type (8: none, Resource, Base, Barracks, Worker,
Light, Heavy, Ranged), current action (6: none/wait, move, harvest, return, produce,
attack) and terrain (2: free, wall). The board is never rotated.

**Mask** (:func:`action_mask`): 78 entries per cell (action types, move, harvest, return
and produce directions, produce type, the 49 relative attack cells), all zero for cells
without an own idle unit; the union of the unit's legal actions, pending reservations
ignored, as in gym-microrts.

**Action** (:func:`decode_action`): 7 numbers per cell in row-major order (index
``y * W + x``), given flat, shape ``(H*W*7,)``, or as rows, shape ``(H*W, 7)``: action
type (0 NONE, 1 move, 2 harvest, 3 return, 4 produce, 5 attack), move, harvest, return
and produce directions (0 up, 1 right, 2 down, 3 left), produce type id (0..6) and the
attack cell ``(dy + 3) * 7 + (dx + 3)`` relative to the unit. Only the parameter of the
chosen type is read, and only cells holding an idle unit of the acting player. As in
gym-microrts, the orders are taken in cell order and one whose cells or cost clash with
pending reservations or an earlier cell's order is dropped; idle units without an order
get NONE(``none_duration``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .engine import (
    TYPE_ATTACK_LOCATION,
    TYPE_HARVEST,
    TYPE_MOVE,
    TYPE_NONE,
    TYPE_PRODUCE,
    TYPE_RETURN,
    GameState,
    Unit,
    UnitAction,
    action_usage,
)

__all__ = [
    "ACTION_NVEC",
    "CELL_WIDTH",
    "NUM_PLANES",
    "encode_planes",
    "raw_planes",
    "action_mask",
    "observation",
    "decode_action",
    "sample_masked_action",
]

#: Choices per cell: type, move/harvest/return/produce direction, produce type, attack cell.
ACTION_NVEC = (6, 4, 4, 4, 4, 7, 49)
#: Mask entries per cell (78).
CELL_WIDTH = sum(ACTION_NVEC)
#: Where each action component's part of a mask row starts (and, last, its end).
_BOUNDS = np.concatenate([[0], np.cumsum(ACTION_NVEC)]).astype(np.int64)
#: One-hot groups of the observation: hp, resources, owner, type, action, terrain.
_GROUPS = (5, 5, 3, 8, 6, 2)
#: Planes per cell (29).
NUM_PLANES = sum(_GROUPS)
_GROUP_OFF = np.concatenate([[0], np.cumsum(_GROUPS)[:-1]]).astype(np.int64)
_ATTACK_RADIUS = 3  # the 7x7 attack grid
_NONE_ONE = UnitAction(TYPE_NONE, 1)


def raw_planes(state: GameState) -> np.ndarray:
    """Six integer planes per cell (hp, resources, owner+1, type id+1, action, terrain)."""
    n = state.width * state.height
    planes = np.zeros((6, n), dtype=np.int64)
    planes[5] = np.frombuffer(state.terrain, dtype=np.uint8)
    w = state.width
    assignments = state.assignments
    hp, res, own, typ, act = planes[0], planes[1], planes[2], planes[3], planes[4]
    for u in state.units:
        p = u.x + u.y * w
        hp[p] = u.hp
        res[p] = u.resources
        own[p] = u.player + 1
        typ[p] = u.type.id + 1
        a = assignments.get(u)
        if a is not None:
            act[p] = a.action.type
    return planes


def encode_planes(
    state: GameState, player: int, raw: np.ndarray | None = None
) -> np.ndarray:
    """gym-microrts' 29 one-hot planes, shape ``(height, width, 29)`` uint8, for ``player``.

    Args:
        state: The game.
        player: The observer (0 or 1): owner channel 1 is "own", 2 is "enemy".
        raw: Precomputed raw planes (internal: shared between the two observers).
    """
    if raw is None:
        raw = raw_planes(state)
    n = raw.shape[1]
    owner = raw[2]
    rel = np.zeros(n, dtype=np.int64)
    rel[owner == player + 1] = 1
    rel[owner == 2 - player] = 2
    vals = (
        np.minimum(raw[0], 4),
        np.minimum(raw[1], 4),
        rel,
        raw[3],
        raw[4],
        raw[5],
    )
    out = np.zeros((n, NUM_PLANES), dtype=np.uint8)
    idx = np.arange(n)
    for g, v in enumerate(vals):
        out[idx, v + _GROUP_OFF[g]] = 1
    return out.reshape(state.height, state.width, NUM_PLANES)


def action_mask(state: GameState, player: int) -> np.ndarray:
    """gym-microrts' invalid-action mask for ``player``: shape ``(H*W, 78)`` int8.

    Rows of cells without an idle unit of ``player`` are all zero. A row is the union of
    the unit's legal actions (``GameState.legal_actions``), reservations not considered.
    """
    w = state.width
    mask = np.zeros((state.width * state.height, CELL_WIDTH), dtype=np.int8)
    assignments = state.assignments
    for u in state.units:
        if u.player != player or u in assignments:
            continue
        row = mask[u.x + u.y * w]
        for a in state.legal_actions(u, 10):
            t = a.type
            row[t] = 1
            if t == TYPE_MOVE:
                row[6 + a.parameter] = 1
            elif t == TYPE_HARVEST:
                row[10 + a.parameter] = 1
            elif t == TYPE_RETURN:
                row[14 + a.parameter] = 1
            elif t == TYPE_PRODUCE:
                row[18 + a.parameter] = 1
                row[22 + a.unit_type.id] = 1  # type: ignore[union-attr]
            elif t == TYPE_ATTACK_LOCATION:
                dx, dy = a.x - u.x, a.y - u.y
                row[29 + (dy + _ATTACK_RADIUS) * 7 + (dx + _ATTACK_RADIUS)] = 1
    return mask


def observation(
    state: GameState, player: int, raw: np.ndarray | None = None
) -> dict[str, np.ndarray]:
    """The observation ``parallel_env`` gives ``player``: planes, banks (own first), mask.

    One builder for the env and the bridge, so a served policy sees what it trained on.
    """
    return {
        "planes": encode_planes(state, player, raw),
        "resources": np.array(
            [state.banks[player], state.banks[1 - player]], dtype=np.int32
        ),
        "invalid_action_mask": action_mask(state, player),
    }


def sample_masked_action(mask: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A random gridnet action allowed by a ``(H*W, 78)`` mask (vectorised, fast).

    Each component of each cell is drawn uniformly among the values its part of the mask
    allows (0 when it allows none), which is what ``MultiDiscrete.sample(mask=...)`` does
    with the tuple mask, two orders of magnitude faster on big maps.

    Args:
        mask: ``obs["invalid_action_mask"]``.
        rng: The generator to draw from.

    Returns:
        A flat int64 action of ``7 * H*W`` numbers.
    """
    m = np.asarray(mask)
    if m.ndim != 2 or m.shape[1] != CELL_WIDTH:
        raise ValueError(f"mask must have shape (cells, {CELL_WIDTH}), got {m.shape}")
    out = np.zeros((m.shape[0], 7), dtype=np.int64)
    rows = np.flatnonzero(m.any(axis=1))  # cells with an own idle unit
    if rows.size:
        sub = m[rows] > 0
        noise = rng.random(sub.shape)
        noise *= sub
        for g in range(7):
            out[rows, g] = np.argmax(noise[:, _BOUNDS[g] : _BOUNDS[g + 1]], axis=1)
    return out.reshape(-1)


def _as_cells(action: Any, n_cells: int) -> np.ndarray:
    """Validate a gridnet action and return it as an ``(n_cells, 7)`` int array.

    Only the two documented shapes are read, ``(n_cells * 7,)`` and ``(n_cells, 7)``:
    any other array of the right size (a transposed ``(7, n_cells)`` one, say) would be
    read in the wrong order, so it is refused.
    """
    try:
        a = np.asarray(action)
    except Exception:  # noqa: BLE001
        raise TypeError(
            f"action must be an int array, got {type(action).__name__}"
        ) from None
    if a.dtype.kind not in "iu":
        if a.dtype.kind == "f" and np.all(np.mod(a, 1) == 0):
            a = a.astype(np.int64)
        else:
            raise TypeError(f"action must hold integers, got dtype {a.dtype}")
    if a.shape != (n_cells * 7,) and a.shape != (n_cells, 7):
        raise ValueError(
            f"action must have shape ({n_cells * 7},) or ({n_cells}, 7) (7 numbers "
            f"per cell of the map, cells in row-major order), got shape {a.shape}"
        )
    a = a.reshape(n_cells, 7)
    bad = (a < 0) | (a >= np.asarray(ACTION_NVEC))
    if bad.any():
        cell, comp = map(int, np.argwhere(bad)[0])
        raise ValueError(
            f"action component {comp} of cell {cell} is {int(a[cell, comp])}, "
            f"outside 0..{ACTION_NVEC[comp] - 1}"
        )
    return a


def decode_action(
    state: GameState, player: int, action: Any, none_duration: int = 1
) -> list[tuple[Unit, UnitAction]]:
    """Turn a gridnet action into ``player``'s orders (Java ``PlayerAction.fromVectorAction``).

    Cells are read in index order; only cells with an idle unit of ``player`` count; an
    order whose claims clash with pending reservations or earlier orders is dropped; the
    remaining idle units get NONE(``none_duration``), and so does an explicit NONE
    (gym-microrts: 1 cycle; the scripted bots park idle units for 10).
    """
    w = state.width
    cells = _as_cells(action, state.width * state.height)
    assignments = state.assignments
    mine = [u for u in state.units if u.player == player and u not in assignments]
    if not mine:
        return []
    none = _NONE_ONE if none_duration == 1 else UnitAction(TYPE_NONE, none_duration)
    mine.sort(key=lambda u: u.x + u.y * w)
    acc = state.resource_usage()
    types = state.utt.types
    orders: list[tuple[Unit, UnitAction]] = []
    for u in mine:
        c = cells[u.x + u.y * w]
        t = int(c[0])
        if t == TYPE_NONE:
            ua = none
        elif t == TYPE_ATTACK_LOCATION:
            rel = int(c[6])
            ua = UnitAction(
                TYPE_ATTACK_LOCATION,
                -1,
                u.x + rel % 7 - _ATTACK_RADIUS,
                u.y + rel // 7 - _ATTACK_RADIUS,
            )
        elif t == TYPE_PRODUCE:
            ua = UnitAction(TYPE_PRODUCE, int(c[4]), unit_type=types[int(c[5])])
        else:
            ua = UnitAction(t, int(c[t]))
        usage = action_usage(state, u, ua)
        if usage.consistent_with(acc, state):
            acc.merge(usage)
            orders.append((u, ua))
    ordered = {u for u, _ in orders}
    for u in mine:
        if u not in ordered:
            orders.append((u, none))
    return orders
