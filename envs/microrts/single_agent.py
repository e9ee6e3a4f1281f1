"""One learner against a scripted bot: MicroRTS as a plain Gymnasium env.

``microrts.single_agent_env(opponent="WorkerRush", map_name=...)`` builds a
:class:`MicroRTSGymEnv`: the observation, action and reward of one agent of the
two-player env (:mod:`.env`), on the same :class:`~.driver.GameDriver`, with the bot
asked on the same state every cycle as in Java's loop. It needs gymnasium, not
pettingzoo.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium
import numpy as np

from .bots import Bot, make_bot
from .driver import RENDER_MODES, GameDriver, check_render_mode, check_seed
from .engine import GameMap, GameState

__all__ = ["MicroRTSGymEnv", "single_agent_env"]


class MicroRTSGymEnv(gymnasium.Env):
    """One learner against a scripted bot (a plain Gymnasium env).

    Same observation, action and reward as one agent of the two-player
    :class:`~.env.MicroRTSParallelEnv`. The bot sees the same state and is asked every
    cycle like the learner, so its play is exactly the Java bot's; ``action_masks()``
    gives the flat boolean mask for sb3-contrib's MaskablePPO.

    Args:
        opponent: A bot name (see :func:`~innatecoder.envs.microrts.bots.make_bot`) or a
            :class:`~innatecoder.envs.microrts.bots.Bot`.
        learner_player: Which side the learner plays (0 moves first each cycle).
        map_name, utt_version, max_cycles, reward, reward_weights, decision_points,
        info_action_mask, info_state, none_duration, render_mode: As for
            :class:`~.env.MicroRTSParallelEnv`.
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 15}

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
        check_render_mode(render_mode)
        if learner_player not in (0, 1):
            raise ValueError(f"learner_player must be 0 or 1, got {learner_player!r}")
        if isinstance(opponent, Bot):
            self.opponent = opponent
        elif isinstance(opponent, str):
            self.opponent = make_bot(opponent)
        else:
            raise TypeError(f"opponent must be a bot name or a Bot, got {opponent!r}")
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
        seed = check_seed(seed)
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
        s = self._game.started()
        if s.done:
            raise RuntimeError("the game is over: call reset() to start a new one")
        me, other = self.learner, 1 - self.learner
        mine = self._game.decode(me, action)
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


def single_agent_env(
    opponent: str | Bot,
    map_name: str | GameMap = "basesWorkers8x8",
    utt_version: int = 2,
    max_cycles: int | None = None,
    **kwargs: Any,
) -> MicroRTSGymEnv:
    """Build the single-agent Gymnasium env: one learner against ``opponent``.

    Args:
        opponent: A bot name (see :func:`~innatecoder.envs.microrts.bots.make_bot`) or
            a :class:`~innatecoder.envs.microrts.bots.Bot`.
        map_name: Shipped map name, XML path or ``GameMap``.
        utt_version: Unit-type table version (2 default, 1 for gym-microrts comparisons).
        max_cycles: Draw limit (per-map default when ``None``).
        **kwargs: Further options of :class:`MicroRTSGymEnv` (``learner_player``,
            ``decision_points``, ...).
    """
    return MicroRTSGymEnv(opponent, map_name, utt_version, max_cycles, **kwargs)
