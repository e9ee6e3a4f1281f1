"""The game driver both MicroRTS envs sit on: options, spaces, stepping, rewards, infos.

:class:`GameDriver` validates the env options, builds the spaces once, starts games,
decodes and issues both players' gridnet actions, runs a cycle (or, with
``decision_points``, everything up to the next cycle in which some unit is idle, through
the engine's :func:`~innatecoder.envs.microrts.engine.run_skipping`), and computes the
observations, rewards and infos. The PettingZoo adapter (:mod:`.env`) and the Gymnasium
one (:mod:`.single_agent`) only translate their APIs into calls on it.

**Rewards.** ``"winloss"``: +1 to the winner and -1 to the loser when a player is
eliminated, 0 otherwise (draws included). ``"shaped"``: gym-microrts' six reward
functions (win/loss, harvests and returns issued, workers, buildings, attacks on enemies
and combat units ordered) weighted by ``reward_weights`` (default the ``ppo_gridnet.py``
weights ``[10, 1, 1, 0.2, 1, 4]``); :func:`raw_rewards` computes the issue-time ones.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

from .bots import Bot
from .engine import (
    TYPE_ATTACK_LOCATION,
    TYPE_HARVEST,
    TYPE_PRODUCE,
    TYPE_RETURN,
    Ask,
    GameMap,
    GameState,
    Unit,
    UnitAction,
    make_unit_type_table,
    run_skipping,
)
from .gridnet import (
    ACTION_NVEC,
    CELL_WIDTH,
    NUM_PLANES,
    decode_action,
    observation,
    raw_planes,
)
from .maps import load_map
from .snapshot import GameSnapshot, snapshot

__all__ = [
    "GameDriver",
    "DEFAULT_REWARD_WEIGHTS",
    "RENDER_MODES",
    "check_render_mode",
    "check_seed",
    "raw_rewards",
]

#: gym-microrts ppo_gridnet.py weights of the six raw rewards.
DEFAULT_REWARD_WEIGHTS = (10.0, 1.0, 1.0, 0.2, 1.0, 4.0)
_OFFSETS = np.concatenate([[0], np.cumsum(ACTION_NVEC)[:-1]]).astype(np.int64)


def check_seed(seed: Any) -> int | None:
    """``seed`` as a Python int (numpy integers included), or ``None``.

    Raises:
        TypeError: Not an integer (bools are refused: ``True`` is no seed).
        ValueError: A negative integer (Gymnasium's seeding refuses those too).
    """
    if seed is None:
        return None
    if isinstance(seed, bool | np.bool_) or not isinstance(seed, int | np.integer):
        raise TypeError(
            f"seed must be an int or None, got {type(seed).__name__} {seed!r}"
        )
    if seed < 0:
        raise ValueError(f"seed must be non-negative, got {int(seed)}")
    return int(seed)


RENDER_MODES = ("rgb_array", "ansi")


def check_render_mode(render_mode: str | None) -> None:
    """Refuse a render mode the envs do not have (modes are fixed at construction)."""
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(
            f"render_mode must be one of {RENDER_MODES} or None, got {render_mode!r}"
        )


def raw_rewards(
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


def _asker(player: int, bot: Bot) -> Ask:
    """The :data:`~innatecoder.envs.microrts.engine.Ask` of a scripted opponent."""

    def ask(state: GameState, died: bool, follow_up: bool) -> bool:
        state.issue(bot.get_action(player, state), player)
        return bot.needs_next_cycle()

    return ask


class GameDriver:
    """The game under both envs: options, spaces, state, stepping, observations, infos.

    Each env keeps one and only translates its own API (agents, dicts, AEC) into calls
    on it; the parallel env and the single-agent env share every rule this way.
    """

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
                "invalid_action_mask": spaces.Box(0, 1, (n, CELL_WIDTH), np.int8),
            }
        )
        self._mask_bounds = [
            (c * CELL_WIDTH + int(o), c * CELL_WIDTH + int(o) + k)
            for c in range(n)
            for o, k in zip(_OFFSETS, ACTION_NVEC, strict=True)
        ]
        self.state: GameState | None = None
        self.masks: list[np.ndarray] = []

    def new_state(self, seed: int | None) -> GameState:
        """Start a game on the map (``seed``: an already checked :func:`check_seed`)."""
        utt = make_unit_type_table(self.utt_version)
        self.state = GameState.from_map(
            self.map, utt, max_cycles=self.max_cycles, seed=seed
        )
        return self.state

    def started(self) -> GameState:
        """The running game; a step before the first reset is refused by name."""
        if self.state is None:
            raise RuntimeError("reset() must be called before step()")
        return self.state

    def decode(self, player: int, action: Any) -> list[tuple[Unit, UnitAction]]:
        """``player``'s orders from a gridnet action (``None``: every idle unit waits)."""
        s = self.started()
        if action is None:
            action = np.zeros(self.action_space.shape, np.int64)
        return decode_action(s, player, action, self.none_duration)

    def observe(self) -> tuple[list[dict[str, np.ndarray]], GameSnapshot | None]:
        """Both players' observations (and the shared snapshot)."""
        s = self.state
        assert s is not None
        raw = raw_planes(s)
        obs = [observation(s, p, raw) for p in (0, 1)]
        self.masks = [o["invalid_action_mask"] for o in obs]
        return obs, (snapshot(s) if self.info_state else None)

    def info(self, player: int, snap: GameSnapshot | None, raws: list[float]) -> dict:
        """``player``'s infos: time, raw rewards, snapshot, tuple mask, winner at the end."""
        s = self.state
        assert s is not None
        out: dict[str, Any] = {"time": s.time, "raw_rewards": np.asarray(raws)}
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
            raws.append(raw_rewards(s, p, orders, legal))
        before = len(s.units)
        s.issue(orders0, 0)
        s.issue(orders1, 1)
        s.cycle()
        if self.decision_points:
            # Jump to the next cycle where some unit is idle; a scripted opponent is still
            # asked where that can matter (after a death, or a follow-up it asked for).
            run_skipping(
                s,
                None if opponent is None else _asker(*opponent),
                died=len(s.units) < before,
                follow_up=opponent is not None and opponent[1].needs_next_cycle(),
                stop_when_idle=True,
            )
        if s.gameover():
            w = s.winner()
            for p in (0, 1):
                raws[p][0] = 1.0 if w == p else -1.0
        return raws

    def rewards(self, raws: list[list[float]]) -> list[float]:
        """Both players' rewards for the step that produced ``raws``."""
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
        """The picture ``mode`` asks for (rendering is imported on first use)."""
        from . import rendering

        s = self.state
        if s is None:
            raise RuntimeError("call reset() before render()")
        if mode == "rgb_array":
            return rendering.render_rgb(s)
        if mode == "ansi":
            return rendering.render_ansi(s)
        return None
