"""MicroRTS as a PettingZoo ``ParallelEnv`` with the gym-microrts gridnet interface.

=================  ==============================================================
Creation           ``microrts.parallel_env(map_name="basesWorkers8x8")``
Agents             ``player_0``, ``player_1`` (player 0 issues first each cycle)
Action             ``MultiDiscrete([6, 4, 4, 4, 4, 7, 49] * H*W)``: 7 numbers per cell,
                   flat ``(H*W*7,)`` or as rows ``(H*W, 7)``
Observation        ``Dict(planes=(H, W, 29) uint8, resources=(2,) int32,
                   invalid_action_mask=(H*W, 78) int8)``
Single agent       ``microrts.single_agent_env(opponent="WorkerRush")``: a Gymnasium env
AEC forms          ``raw_env(...)``, ``env(...)``
=================  ==============================================================

This module is the PettingZoo adapter only. The game under it (options, spaces, stepping,
rewards, infos) is :class:`~.driver.GameDriver`, shared with the single-agent env
(:mod:`.single_agent`); the observation planes, the mask and the action decoding are in
:mod:`.gridnet`; the state published in the infos is :mod:`.snapshot`.

One env step is one game cycle (or, with ``decision_points=True``, everything up to the
next cycle in which some unit is idle). Each step, both players' gridnet actions are
decoded on the same state, player 0's orders are issued, then player 1's, then the
cycle runs, as in the Java game loop (``rts.Game``).

**Observation.** ``planes`` is gym-microrts' one-hot encoding per cell (hp, resources,
relative owner, type, current action, terrain; :func:`~.gridnet.encode_planes`).
``resources`` is the observer's bank then the opponent's (gym-microrts has no bank
feature). ``invalid_action_mask`` is gym-microrts' 78-wide mask per cell
(:func:`~.gridnet.action_mask`). The key is deliberately not ``"action_mask"``
(PettingZoo would read a flat MultiDiscrete mask wrongly); ``infos[agent]["action_mask"]``
holds the PettingZoo form, a tuple of one int8 array per action dimension, so
``action_space(agent).sample(mask=...)`` draws legal actions.

**Action.** Per cell in row-major order: action type, four directions, produce type and
the relative attack cell (:func:`~.gridnet.decode_action`). Orders are taken in cell
order and one that clashes with pending reservations or an earlier cell's order is
dropped; idle units without an order get NONE(``none_duration``); an illegal order
becomes a wait as long as the action would have taken. An action of another shape
(a transposed ``(7, H*W)`` array, say) raises ``ValueError``; a player's action may be
``None`` or left out (every idle unit waits).

**Reward.** ``reward="winloss"`` (default): +1 to the winner and -1 to the loser when a
player is eliminated, 0 otherwise. ``reward="shaped"``: gym-microrts' six reward
functions weighted by ``reward_weights``; ``infos[agent]["raw_rewards"]`` always holds
the six raw values (its win/loss entry is gym's: -1 to both players when both are wiped
out).

**Infos.** ``infos[agent]["state"]`` is a read-only :class:`~.snapshot.GameSnapshot` of
the full state (units in engine order with id, type, owner, position, hp, resources and
current action; banks; time), the input of programmatic and scripted policies.

**Termination.** ``terminated`` when a player has no units left, ``truncated`` when the
cycle limit (``max_cycles``, per map height by default: 8→3000, 16→4000, 24→5000,
32→6000, 64→8000) is reached; both agents end together.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from gymnasium import spaces
from pettingzoo import ParallelEnv
from pettingzoo.utils import conversions, wrappers

from .driver import RENDER_MODES, GameDriver, check_render_mode, check_seed
from .engine import GameMap, GameState

__all__ = ["MicroRTSParallelEnv", "parallel_env", "raw_env", "env", "AGENTS"]

#: The agents, player 0 first.
AGENTS = ("player_0", "player_1")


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
        info_state: Put the :class:`~.snapshot.GameSnapshot` in the infos.
        none_duration: How long a NONE order, and an idle unit left without an order,
            waits: 1 (gym-microrts) or e.g. 10 (the scripted bots' parking, which lets
            ``decision_points`` skip far more cycles).
        render_mode: ``"rgb_array"``, ``"ansi"`` or ``None``.
    """

    metadata = {
        "name": "microrts_v0",
        "render_modes": list(RENDER_MODES),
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
        check_render_mode(render_mode)
        self._game = GameDriver(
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
        seed = check_seed(seed)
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
        s = self._game.started()
        if not self.agents:
            raise RuntimeError("the game is over: call reset() to start a new one")
        orders = [self._game.decode(i, actions.get(a)) for i, a in enumerate(AGENTS)]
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


def parallel_env(
    map_name: str | GameMap = "basesWorkers8x8",
    utt_version: int = 2,
    max_cycles: int | None = None,
    **kwargs: Any,
) -> MicroRTSParallelEnv:
    """Build the two-player PettingZoo ``ParallelEnv``.

    Args:
        map_name: Shipped map name, XML path or ``GameMap``.
        utt_version: Unit-type table version (2 default, 1 for gym-microrts comparisons).
        max_cycles: Draw limit (per-map default when ``None``).
        **kwargs: Further options of :class:`MicroRTSParallelEnv`.

    Raises:
        TypeError: An ``opponent`` is given: one learner against a scripted bot is a
            Gymnasium env, built by :func:`~.single_agent.single_agent_env`.
    """
    if kwargs.get("opponent") is not None:
        raise TypeError(
            "parallel_env() builds the two-player env and takes no opponent; for one "
            "learner against a scripted bot use "
            f"microrts.single_agent_env(opponent={kwargs['opponent']!r}, ...)"
        )
    kwargs.pop("opponent", None)
    return MicroRTSParallelEnv(map_name, utt_version, max_cycles, **kwargs)


def raw_env(**kwargs: Any) -> Any:
    """The AEC form of the two-player env (``parallel_to_aec``)."""
    return conversions.parallel_to_aec(parallel_env(**kwargs))


def env(**kwargs: Any) -> Any:
    """The AEC form wrapped in PettingZoo's bounds and call-order checks."""
    e = raw_env(**kwargs)
    e = wrappers.AssertOutOfBoundsWrapper(e)
    return wrappers.OrderEnforcingWrapper(e)
