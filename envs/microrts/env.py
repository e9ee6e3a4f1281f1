"""MicroRTS as a PettingZoo ``ParallelEnv`` with the gym-microrts gridnet interface.

=================  ==============================================================
Creation           ``microrts.parallel_env(map_name="basesWorkers8x8")``
Agents             ``player_0``, ``player_1`` (player 0 issues first each cycle)
Action             ``MultiDiscrete([6, 4, 4, 4, 4, 7, 49] * H*W)``: 7 numbers per cell
Observation        ``Dict(planes=(H, W, 29) uint8, resources=(2,) int32,
                   invalid_action_mask=(H*W, 78) int8)``
Single agent       ``parallel_env(..., opponent="WorkerRush")``: a Gymnasium env
AEC forms          ``raw_env(...)``, ``env(...)``
=================  ==============================================================

One env step is one game cycle (or, with ``decision_points=True``, everything up to the
next cycle in which some unit is idle). Each step, both players' gridnet actions are
decoded on the same state, player 0's orders are issued, then player 1's, then the
cycle runs, as in the Java game loop (``rts.Game``).

**Observation.** ``planes`` is gym-microrts' encoding, cell ``(y, x)``: hit points (5
one-hot channels: 0, 1, 2, 3, ≥4), resources carried or left (5: 0..3, ≥4), owner
relative to the observer (3: none, own, enemy), type (8: none, Resource, Base, Barracks,
Worker, Light, Heavy, Ranged), current action (6: none/wait, move, harvest, return,
produce, attack) and terrain (2: free, wall). The board is never rotated.
``resources`` is the observer's bank then the opponent's (gym-microrts has no bank
feature). ``invalid_action_mask`` is gym-microrts' 78-wide mask per cell (action types,
move, harvest, return and produce directions, produce type, the 49 relative attack cells),
all zero for cells without an own idle unit; it is the union of the unit's legal actions
and ignores pending reservations, as in gym-microrts. The key is deliberately not
``"action_mask"`` (PettingZoo would read a flat MultiDiscrete mask wrongly);
``infos[agent]["action_mask"]`` holds the PettingZoo form, a tuple of one int8 array
per action dimension, so ``action_space(agent).sample(mask=...)`` draws legal actions.

**Action.** Per cell in row-major order (index ``y * W + x``): action type (0 NONE,
1 move, 2 harvest, 3 return, 4 produce, 5 attack), move, harvest, return and produce
directions (0 up, 1 right, 2 down, 3 left), produce type id (0..6) and the attack cell
``(dy + 3) * 7 + (dx + 3)`` relative to the unit. Only the parameter of the chosen type is
read, and only cells holding an idle unit of the acting player. As in gym-microrts, the
orders are taken in cell order and one whose cells or cost clash with pending
reservations or an earlier cell's order is dropped; idle units without an order get
NONE(1); an explicit NONE lasts one cycle; an illegal order becomes a wait as long as
the action would have taken.

**Reward.** ``reward="winloss"`` (default): +1 to the winner and -1 to the loser when a
player is eliminated, 0 otherwise (draws included). ``reward="shaped"``: gym-microrts'
six reward functions (win/loss, harvests and returns issued, workers, buildings, attacks
on enemies and combat units ordered) weighted by ``reward_weights`` (default the
``ppo_gridnet.py`` weights ``[10, 1, 1, 0.2, 1, 4]``); ``infos[agent]["raw_rewards"]``
always holds the six raw values (its win/loss entry is gym's: -1 to both players when
both are wiped out).

**Infos.** ``infos[agent]["state"]`` is a read-only :class:`GameSnapshot` of the full
state (units in engine order with id, type, owner, position, hp, resources and current
action; banks; time), the input of programmatic and scripted policies.

**Termination.** ``terminated`` when a player has no units left, ``truncated`` when the
cycle limit (``max_cycles``, per map height by default: 8→3000, 16→4000, 24→5000,
32→6000, 64→8000) is reached; both agents end together.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import gymnasium
import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv
from pettingzoo.utils import conversions, wrappers

from .bots import Bot, make_bot
from .bots.abstraction import action_usage
from .bots.match import anyone_idle, jump_to_next_completion
from .engine import (
    ACTION_NAMES,
    TYPE_ATTACK_LOCATION,
    TYPE_HARVEST,
    TYPE_MOVE,
    TYPE_NONE,
    TYPE_PRODUCE,
    TYPE_RETURN,
    GameMap,
    GameState,
    Unit,
    UnitAction,
    make_unit_type_table,
)
from .maps import load_map

__all__ = [
    "MicroRTSParallelEnv",
    "MicroRTSGymEnv",
    "GameSnapshot",
    "UnitInfo",
    "ActionInfo",
    "parallel_env",
    "raw_env",
    "env",
    "ACTION_NVEC",
    "NUM_PLANES",
    "DEFAULT_REWARD_WEIGHTS",
    "encode_planes",
    "action_mask",
    "decode_action",
    "sample_masked_action",
]

AGENTS = ("player_0", "player_1")
#: Choices per cell: type, move/harvest/return/produce direction, produce type, attack cell.
ACTION_NVEC = (6, 4, 4, 4, 4, 7, 49)
_CELL_WIDTH = sum(ACTION_NVEC)  # 78 mask entries per cell
_OFFSETS = np.concatenate([[0], np.cumsum(ACTION_NVEC)[:-1]]).astype(np.int64)
#: One-hot groups of the observation: hp, resources, owner, type, action, terrain.
_GROUPS = (5, 5, 3, 8, 6, 2)
NUM_PLANES = sum(_GROUPS)  # 29
_GROUP_OFF = np.concatenate([[0], np.cumsum(_GROUPS)[:-1]]).astype(np.int64)
#: gym-microrts ppo_gridnet.py weights of the six raw rewards.
DEFAULT_REWARD_WEIGHTS = (10.0, 1.0, 1.0, 0.2, 1.0, 4.0)
_ATTACK_RADIUS = 3  # the 7x7 attack grid
_NONE_ONE = UnitAction(TYPE_NONE, 1)


# --------------------------------------------------------------------- snapshots
class ActionInfo(NamedTuple):
    """A unit's pending action.

    Attributes:
        type: Action code (0 NONE ... 5 ATTACK_LOCATION).
        name: ``"wait"``, ``"move"``, ``"harvest"``, ``"return"``, ``"produce"`` or
            ``"attack_location"``.
        parameter: Direction (0 up .. 3 right/down/left), or the wait duration for NONE.
        x: Attack target column (attacks only, else 0).
        y: Attack target row (attacks only, else 0).
        unit_type: Name of the type being produced, else ``None``.
        issued: Cycle the action was issued.
        end: Cycle at which it completes.
    """

    type: int
    name: str
    parameter: int
    x: int
    y: int
    unit_type: str | None
    issued: int
    end: int


class UnitInfo(NamedTuple):
    """One unit as the env publishes it.

    Attributes:
        id: Unit id.
        type: Type name (``"Worker"`` ...).
        type_id: Type id (0 Resource .. 6 Ranged).
        owner: 0 or 1, -1 for resources.
        x: Column.
        y: Row (0 at the top).
        hp: Hit points.
        resources: Carried (workers) or left (resource units).
        action: The pending action, or ``None`` when the unit is idle.
    """

    id: int
    type: str
    type_id: int
    owner: int
    x: int
    y: int
    hp: int
    resources: int
    action: ActionInfo | None


class GameSnapshot(NamedTuple):
    """A read-only picture of the whole game at one cycle.

    Attributes:
        time: The cycle.
        max_cycles: The draw limit.
        width: Map width.
        height: Map height.
        terrain: 0/1 per cell ``x + y * width``.
        banks: Player 0's and player 1's banked resources.
        units: All units in engine order (the order bots break ties with).
        utt_version: The unit-type table version.
    """

    time: int
    max_cycles: int
    width: int
    height: int
    terrain: tuple[int, ...]
    banks: tuple[int, int]
    units: tuple[UnitInfo, ...]
    utt_version: int

    def units_of(self, player: int) -> tuple[UnitInfo, ...]:
        """The units owned by ``player`` (-1: resources), in engine order."""
        return tuple(u for u in self.units if u.owner == player)

    def unit_at(self, x: int, y: int) -> UnitInfo | None:
        """The unit in cell ``(x, y)``, or ``None``."""
        for u in self.units:
            if u.x == x and u.y == y:
                return u
        return None

    def idle_units(self, player: int) -> tuple[UnitInfo, ...]:
        """The units of ``player`` that can take an order now."""
        return tuple(u for u in self.units if u.owner == player and u.action is None)


def snapshot(state: GameState) -> GameSnapshot:
    """Freeze ``state`` into a :class:`GameSnapshot`."""
    assignments = state.assignments
    units = []
    for u in state.units:
        a = assignments.get(u)
        info = None
        if a is not None:
            act = a.action
            info = ActionInfo(
                act.type,
                ACTION_NAMES[act.type],
                act.parameter,
                act.x,
                act.y,
                None if act.unit_type is None else act.unit_type.name,
                a.time,
                a.end,
            )
        units.append(
            UnitInfo(
                u.id,
                u.type.name,
                u.type.id,
                u.player,
                u.x,
                u.y,
                u.hp,
                u.resources,
                info,
            )
        )
    return GameSnapshot(
        state.time,
        state.max_cycles,
        state.width,
        state.height,
        tuple(state.terrain),
        (state.banks[0], state.banks[1]),
        tuple(units),
        state.utt.version,
    )


# --------------------------------------------------------------------- encoding
def _raw_planes(state: GameState) -> np.ndarray:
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
        raw = _raw_planes(state)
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
    mask = np.zeros((state.width * state.height, _CELL_WIDTH), dtype=np.int8)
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


_BOUNDS = np.concatenate([[0], np.cumsum(ACTION_NVEC)]).astype(np.int64)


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
    if m.ndim != 2 or m.shape[1] != _CELL_WIDTH:
        raise ValueError(f"mask must have shape (cells, {_CELL_WIDTH}), got {m.shape}")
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
    """Validate a gridnet action and return it as an ``(n_cells, 7)`` int array."""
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
    if a.size != n_cells * 7:
        raise ValueError(
            f"action must have {n_cells * 7} numbers (7 per cell of the map), got shape {a.shape}"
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


def _raw_rewards(
    state: GameState,
    player: int,
    orders: Sequence[tuple[Unit, UnitAction]],
    legal: list[bool],
) -> list[float]:
    """gym-microrts' six issue-time rewards (win/loss is added after the cycle)."""
    r = [0.0] * 6
    for (_unit, a), ok in zip(orders, legal, strict=True):
        if not ok:
            continue
        t = a.type
        if t == TYPE_HARVEST or t == TYPE_RETURN:
            r[1] += 1.0
        elif t == TYPE_PRODUCE:
            name = a.unit_type.name  # type: ignore[union-attr]
            if name == "Worker":
                r[2] += 1.0
            elif name in ("Base", "Barracks"):
                r[3] += 1.0
            elif name in ("Light", "Heavy", "Ranged"):
                r[5] += 1.0
        elif t == TYPE_ATTACK_LOCATION:
            other = state.unit_at(a.x, a.y)
            if other is not None:
                if other.player == 1 - player:
                    r[4] += 1.0
                elif other.player == player:
                    r[4] -= 1.0
    return r


# --------------------------------------------------------------------- the game core
class _Game:
    """Shared core of the parallel and single-agent envs: map, state, stepping, encoding."""

    def __init__(
        self,
        map_name: str | GameMap,
        utt_version: int,
        max_cycles: int | None,
        reward: str,
        reward_weights: Sequence[float] | None,
        decision_points: bool,
        info_action_mask: bool,
        info_state: bool,
        none_duration: int,
    ) -> None:
        if not isinstance(none_duration, int) or none_duration < 1:
            raise ValueError(
                f"none_duration must be a positive int, got {none_duration!r}"
            )
        self.none_duration = none_duration
        if isinstance(map_name, GameMap):
            self.map = map_name
        elif isinstance(map_name, str) or hasattr(map_name, "__fspath__"):
            self.map = load_map(map_name)
        else:
            raise TypeError(
                f"map_name must be a map name, a path or a GameMap, got {map_name!r}"
            )
        if utt_version not in (1, 2, 3):
            raise ValueError(f"utt_version must be 1, 2 or 3, got {utt_version!r}")
        if max_cycles is not None and (
            not isinstance(max_cycles, int) or max_cycles < 1
        ):
            raise ValueError(
                f"max_cycles must be a positive int or None, got {max_cycles!r}"
            )
        if reward not in ("winloss", "shaped"):
            raise ValueError(f"reward must be 'winloss' or 'shaped', got {reward!r}")
        weights = (
            DEFAULT_REWARD_WEIGHTS if reward_weights is None else tuple(reward_weights)
        )
        if len(weights) != 6:
            raise ValueError(f"reward_weights needs 6 numbers, got {reward_weights!r}")
        self.utt_version = utt_version
        self.max_cycles = max_cycles
        self.reward = reward
        self.weights = np.asarray(weights, dtype=np.float64)
        for name, flag in (
            ("decision_points", decision_points),
            ("info_action_mask", info_action_mask),
            ("info_state", info_state),
        ):
            if not isinstance(flag, bool | np.bool_):
                raise TypeError(f"{name} must be True or False, got {flag!r}")
        self.decision_points = bool(decision_points)
        self.info_action_mask = bool(info_action_mask)
        self.info_state = bool(info_state)
        self.width = self.map.width
        self.height = self.map.height
        n = self.width * self.height
        self.action_space = spaces.MultiDiscrete(np.tile(np.array(ACTION_NVEC), n))
        self.observation_space = spaces.Dict(
            {
                "planes": spaces.Box(
                    0, 1, (self.height, self.width, NUM_PLANES), np.uint8
                ),
                "resources": spaces.Box(0, np.iinfo(np.int32).max, (2,), np.int32),
                "invalid_action_mask": spaces.Box(0, 1, (n, _CELL_WIDTH), np.int8),
            }
        )
        self._mask_bounds = [
            (c * _CELL_WIDTH + int(o), c * _CELL_WIDTH + int(o) + k)
            for c in range(n)
            for o, k in zip(_OFFSETS, ACTION_NVEC, strict=True)
        ]
        self.state: GameState | None = None
        self.masks: list[np.ndarray] = []

    def new_state(self, seed: int | None) -> GameState:
        utt = make_unit_type_table(self.utt_version)
        self.state = GameState.from_map(
            self.map, utt, max_cycles=self.max_cycles, seed=seed
        )
        return self.state

    def observe(self) -> tuple[list[dict[str, np.ndarray]], GameSnapshot | None]:
        """Both players' observations (and the shared snapshot)."""
        s = self.state
        assert s is not None
        raw = _raw_planes(s)
        obs = []
        self.masks = []
        for p in (0, 1):
            m = action_mask(s, p)
            self.masks.append(m)
            obs.append(
                {
                    "planes": encode_planes(s, p, raw),
                    "resources": np.array([s.banks[p], s.banks[1 - p]], dtype=np.int32),
                    "invalid_action_mask": m,
                }
            )
        return obs, (snapshot(s) if self.info_state else None)

    def info(
        self, player: int, snap: GameSnapshot | None, raw_rewards: list[float]
    ) -> dict:
        s = self.state
        assert s is not None
        out: dict[str, Any] = {"time": s.time, "raw_rewards": np.asarray(raw_rewards)}
        if snap is not None:
            out["state"] = snap
        if self.info_action_mask:
            flat = self.masks[player].reshape(-1)
            out["action_mask"] = tuple(flat[a:b] for a, b in self._mask_bounds)
        if s.done:
            out["winner"] = s.winner()
        return out

    def step(
        self,
        orders0: list[tuple[Unit, UnitAction]],
        orders1: list[tuple[Unit, UnitAction]],
        opponent: tuple[int, Bot] | None = None,
    ) -> list[list[float]]:
        """Issue both players' orders, run one cycle (and skip when asked).

        Returns:
            The six raw rewards of each player.
        """
        s = self.state
        assert s is not None
        raws = []
        for p, orders in ((0, orders0), (1, orders1)):
            legal = [s.can_execute(u, a) for u, a in orders]
            raws.append(_raw_rewards(s, p, orders, legal))
        before = len(s.units)
        s.issue(orders0, 0)
        s.issue(orders1, 1)
        over = s.cycle()
        if self.decision_points:
            # A scripted opponent is still asked after a death and when its last call
            # asks for a follow-up (exactness, see bots.match); other busy cycles are
            # jumped over.
            follow_up = opponent is not None and opponent[1].needs_next_cycle()
            while not over and s.time < s.max_cycles and not anyone_idle(s):
                died = len(s.units) < before
                before = len(s.units)
                if opponent is not None and (follow_up or died):
                    p, bot = opponent
                    s.issue(bot.get_action(p, s), p)
                    over = s.cycle()
                    follow_up = died and bot.needs_next_cycle()
                else:
                    over = jump_to_next_completion(s)
                    follow_up = False
        if s.gameover():
            w = s.winner()
            for p in (0, 1):
                raws[p][0] = 1.0 if w == p else -1.0
        return raws

    def rewards(self, raws: list[list[float]]) -> list[float]:
        s = self.state
        assert s is not None
        if self.reward == "shaped":
            return [float(np.dot(self.weights, r)) for r in raws]
        if s.gameover():
            w = s.winner()
            if w >= 0:
                return [1.0 if w == 0 else -1.0, 1.0 if w == 1 else -1.0]
        return [0.0, 0.0]

    def render(self, mode: str | None) -> Any:
        from . import rendering

        s = self.state
        if s is None:
            raise RuntimeError("call reset() before render()")
        if mode == "rgb_array":
            return rendering.render_rgb(s)
        if mode == "ansi":
            return rendering.render_ansi(s)
        return None


_RENDER_MODES = ("rgb_array", "ansi")


def _check_render_mode(render_mode: str | None) -> None:
    if render_mode is not None and render_mode not in _RENDER_MODES:
        raise ValueError(
            f"render_mode must be one of {_RENDER_MODES} or None, got {render_mode!r}"
        )


# --------------------------------------------------------------------- parallel env
class MicroRTSParallelEnv(ParallelEnv):
    """Two-player MicroRTS (see the module docstring for spaces, rewards and infos).

    Args:
        map_name: A shipped map name, a path to an official XML map, or a ``GameMap``.
        utt_version: Unit-type table: 2 (default, competition), 1 (gym-microrts) or 3.
        max_cycles: Draw limit; the per-map default (by height) when ``None``.
        reward: ``"winloss"`` or ``"shaped"``.
        reward_weights: Weights of the six raw rewards for ``"shaped"``.
        decision_points: Advance through cycles in which no unit of either player is idle
            (nothing can be ordered then); the fast path for program evaluation.
        info_action_mask: Put the tuple action mask in the infos.
        info_state: Put the :class:`GameSnapshot` in the infos.
        none_duration: How long a NONE order, and an idle unit left without an order,
            waits: 1 (gym-microrts) or e.g. 10 (the scripted bots' parking, which lets
            ``decision_points`` skip far more cycles).
        render_mode: ``"rgb_array"``, ``"ansi"`` or ``None``.
    """

    metadata = {
        "name": "microrts_v0",
        "render_modes": list(_RENDER_MODES),
        "render_fps": 15,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        map_name: str | GameMap = "basesWorkers8x8",
        utt_version: int = 2,
        max_cycles: int | None = None,
        *,
        reward: str = "winloss",
        reward_weights: Sequence[float] | None = None,
        decision_points: bool = False,
        info_action_mask: bool = True,
        info_state: bool = True,
        none_duration: int = 1,
        render_mode: str | None = None,
    ) -> None:
        _check_render_mode(render_mode)
        self._game = _Game(
            map_name,
            utt_version,
            max_cycles,
            reward,
            reward_weights,
            decision_points,
            info_action_mask,
            info_state,
            none_duration,
        )
        self.render_mode = render_mode
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        self.max_cycles = max_cycles
        self._obs_space = self._game.observation_space
        self._act_space = self._game.action_space

    def observation_space(self, agent: str) -> spaces.Space:
        """The observation space (the same object on every call)."""
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Space:
        """The gridnet action space (the same object on every call)."""
        return self._act_space

    @property
    def state_now(self) -> GameState:
        """The live engine state (mutable: for tools, not for agents)."""
        if self._game.state is None:
            raise RuntimeError("call reset() first")
        return self._game.state

    def reset(self, seed: int | None = None, options: dict | None = None):
        """Start a game on the map; ``seed`` seeds the engine and the action spaces."""
        self._game.max_cycles = self.max_cycles
        self._game.new_state(seed)
        if seed is not None:
            self._act_space.seed(seed)
        self.agents = list(self.possible_agents)
        obs, snap = self._game.observe()
        zero = [0.0] * 6
        infos = {a: self._game.info(i, snap, zero) for i, a in enumerate(AGENTS)}
        return {a: obs[i] for i, a in enumerate(AGENTS)}, infos

    def step(self, actions: dict[str, Any]):
        """Advance one cycle (or to the next decision point) with both players' actions."""
        if not self.agents:
            raise RuntimeError("the game is over: call reset()")
        s = self._game.state
        assert s is not None
        orders = []
        for i, a in enumerate(AGENTS):
            if a not in actions or actions[a] is None:
                zero = np.zeros(self._act_space.shape, np.int64)
                orders.append(decode_action(s, i, zero, self._game.none_duration))
            else:
                orders.append(decode_action(s, i, actions[a], self._game.none_duration))
        raws = self._game.step(orders[0], orders[1])
        rewards = self._game.rewards(raws)
        obs, snap = self._game.observe()
        over = s.gameover()
        trunc = not over and s.time >= s.max_cycles
        agents = list(self.agents)
        out = (
            {a: obs[i] for i, a in enumerate(AGENTS)},
            {a: rewards[i] for i, a in enumerate(AGENTS)},
            {a: over for a in agents},
            {a: trunc for a in agents},
            {a: self._game.info(i, snap, raws[i]) for i, a in enumerate(AGENTS)},
        )
        if over or trunc:
            self.agents = []
        return out

    def render(self) -> Any:
        """An RGB frame (``rgb_array``), a text picture (``ansi``) or ``None``."""
        return self._game.render(self.render_mode)

    def close(self) -> None:
        """Nothing to release (safe to call twice)."""


# --------------------------------------------------------------------- single agent
class MicroRTSGymEnv(gymnasium.Env):
    """One learner against a scripted bot (a plain Gymnasium env).

    Same observation, action and reward as one agent of :class:`MicroRTSParallelEnv`.
    The bot sees the same state and is asked every cycle like the learner, so its play
    is exactly the Java bot's; ``action_masks()`` gives the flat boolean mask for
    sb3-contrib's MaskablePPO.

    Args:
        opponent: A bot name (see :func:`~innatecoder.envs.microrts.bots.make_bot`) or a
            :class:`~innatecoder.envs.microrts.bots.Bot`.
        learner_player: Which side the learner plays (0 moves first each cycle).
        map_name, utt_version, max_cycles, reward, reward_weights, decision_points,
        info_action_mask, info_state, none_duration, render_mode: As for
            :class:`MicroRTSParallelEnv`.
    """

    metadata = {"render_modes": list(_RENDER_MODES), "render_fps": 15}

    def __init__(
        self,
        opponent: str | Bot,
        map_name: str | GameMap = "basesWorkers8x8",
        utt_version: int = 2,
        max_cycles: int | None = None,
        *,
        learner_player: int = 0,
        reward: str = "winloss",
        reward_weights: Sequence[float] | None = None,
        decision_points: bool = False,
        info_action_mask: bool = False,
        info_state: bool = True,
        none_duration: int = 1,
        render_mode: str | None = None,
    ) -> None:
        _check_render_mode(render_mode)
        if learner_player not in (0, 1):
            raise ValueError(f"learner_player must be 0 or 1, got {learner_player!r}")
        if isinstance(opponent, Bot):
            self.opponent = opponent
        elif isinstance(opponent, str):
            self.opponent = make_bot(opponent)
        else:
            raise TypeError(f"opponent must be a bot name or a Bot, got {opponent!r}")
        self._game = _Game(
            map_name,
            utt_version,
            max_cycles,
            reward,
            reward_weights,
            decision_points,
            info_action_mask,
            info_state,
            none_duration,
        )
        self.learner = learner_player
        self.render_mode = render_mode
        self.observation_space = self._game.observation_space
        self.action_space = self._game.action_space

    @property
    def state_now(self) -> GameState:
        """The live engine state (mutable: for tools, not for agents)."""
        if self._game.state is None:
            raise RuntimeError("call reset() first")
        return self._game.state

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start a game; ``seed`` seeds the engine, the spaces and a random opponent."""
        super().reset(seed=seed)
        self._game.new_state(seed)
        if seed is not None:
            self.action_space.seed(seed)
        if hasattr(self.opponent, "rng"):
            self.opponent.reset(seed=int(self.np_random.integers(2**31)))  # type: ignore[call-arg]
        else:
            self.opponent.reset()
        obs, snap = self._game.observe()
        return obs[self.learner], self._game.info(self.learner, snap, [0.0] * 6)

    def step(self, action: Any):
        """One cycle (or up to the next decision point) against the bot."""
        s = self._game.state
        if s is None or s.done:
            raise RuntimeError("call reset() first (the game is over or not started)")
        me, other = self.learner, 1 - self.learner
        mine = decode_action(s, me, action, self._game.none_duration)
        theirs = self.opponent.get_action(other, s)
        orders = (mine, theirs) if me == 0 else (theirs, mine)
        raws = self._game.step(orders[0], orders[1], opponent=(other, self.opponent))
        reward = self._game.rewards(raws)[me]
        obs, snap = self._game.observe()
        over = s.gameover()
        trunc = not over and s.time >= s.max_cycles
        return obs[me], reward, over, trunc, self._game.info(me, snap, raws[me])

    def action_masks(self) -> np.ndarray:
        """Flat boolean mask (``sum(nvec)`` per cell) of the learner's legal choices."""
        if self._game.state is None:
            raise RuntimeError("call reset() first")
        return self._game.masks[self.learner].reshape(-1).astype(bool)

    def render(self) -> Any:
        """An RGB frame (``rgb_array``), a text picture (``ansi``) or ``None``."""
        return self._game.render(self.render_mode)

    def close(self) -> None:
        """Nothing to release (safe to call twice)."""


# --------------------------------------------------------------------- factories
def parallel_env(
    map_name: str | GameMap = "basesWorkers8x8",
    utt_version: int = 2,
    max_cycles: int | None = None,
    opponent: str | Bot | None = None,
    **kwargs: Any,
) -> MicroRTSParallelEnv | MicroRTSGymEnv:
    """Build the two-player ParallelEnv, or with ``opponent`` a single-agent Gymnasium env.

    Args:
        map_name: Shipped map name, XML path or ``GameMap``.
        utt_version: Unit-type table version (2 default, 1 for gym-microrts comparisons).
        max_cycles: Draw limit (per-map default when ``None``).
        opponent: ``None`` for two players; a bot name or ``Bot`` for a single-agent env.
        **kwargs: Further options of :class:`MicroRTSParallelEnv` /
            :class:`MicroRTSGymEnv`.
    """
    if opponent is None:
        return MicroRTSParallelEnv(map_name, utt_version, max_cycles, **kwargs)
    return MicroRTSGymEnv(opponent, map_name, utt_version, max_cycles, **kwargs)


def raw_env(**kwargs: Any):
    """The AEC form of the two-player env (``parallel_to_aec``)."""
    if kwargs.get("opponent") is not None:
        raise ValueError("the AEC form has two players; leave opponent=None")
    kwargs.pop("opponent", None)
    return conversions.parallel_to_aec(MicroRTSParallelEnv(**kwargs))


def env(**kwargs: Any):
    """The AEC form wrapped in PettingZoo's bounds and call-order checks."""
    e = raw_env(**kwargs)
    e = wrappers.AssertOutOfBoundsWrapper(e)
    return wrappers.OrderEnforcingWrapper(e)
