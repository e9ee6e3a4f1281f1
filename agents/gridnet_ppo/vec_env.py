"""The vectorised MicroRTS env PPO trains in: games against bots and self-play games.

One :class:`GridnetVecEnv` holds ``n_envs`` seats. A bot game is one seat: the learner
against a scripted bot, stepped on the env's own :class:`~innatecoder.envs.microrts.driver.
GameDriver` with the bot asked on the same state every cycle, as in
:class:`~innatecoder.envs.microrts.single_agent.MicroRTSGymEnv`, but encoding only the
learner's view, straight into the policy's integer planes (:mod:`.encoding`; the env's
``observe`` builds both players' one-hot planes, which was most of a step's time). A
self-play game is two seats that share the policy, stepped through the PettingZoo
``ParallelEnv`` API of :func:`~innatecoder.envs.microrts.parallel_env`.

Observations are dicts of the planes and the mask, so SB3's dict rollout buffer keeps
each step's mask with its observation. Finished games restart at once (SB3's
convention): the last observation goes to ``infos[i]["terminal_observation"]``, the
game's return and length to ``infos[i]["episode"]`` and its result for the seat
(+1 win, -1 loss, 0 draw) to ``infos[i]["outcome"]``.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv

from innatecoder.envs.microrts import parallel_env
from innatecoder.envs.microrts.bots import Bot, make_bot
from innatecoder.envs.microrts.driver import GameDriver
from innatecoder.envs.microrts.engine import GameMap
from innatecoder.envs.microrts.env import AGENTS
from innatecoder.envs.microrts.gridnet import action_mask

from .encoding import (
    MASK_KEY,
    PLANES_KEY,
    observation_space,
    planes_from_onehot,
    planes_from_state,
)

__all__ = ["GridnetVecEnv", "SELF_PLAY"]

#: The opponent name that makes a game a self-play game (two seats).
SELF_PLAY = "self"

Obs = tuple[np.ndarray, np.ndarray]


def _outcome(winner: int, seat: int, done: bool) -> float:
    return 0.0 if not done or winner < 0 else (1.0 if winner == seat else -1.0)


class _BotGame:
    """The learner on one seat, a scripted bot on the other."""

    seats = 1

    def __init__(self, driver: GameDriver, bot: Bot, learner: int) -> None:
        self.driver, self.bot, self.me = driver, bot, learner

    def observe(self) -> list[Obs]:
        s = self.driver.state
        assert s is not None
        return [(planes_from_state(s, self.me), action_mask(s, self.me))]

    def reset(self, seed: int) -> list[Obs]:
        self.driver.new_state(seed)
        if hasattr(self.bot, "rng"):
            self.bot.reset(seed=seed + 1)  # type: ignore[call-arg]
        else:
            self.bot.reset()
        return self.observe()

    def step(self, actions: list[np.ndarray]):
        d = self.driver
        s = d.state
        assert s is not None
        me, other = self.me, 1 - self.me
        mine = d.decode(me, actions[0])
        theirs = self.bot.get_action(other, s)
        orders = (mine, theirs) if me == 0 else (theirs, mine)
        raws = d.step(orders[0], orders[1], opponent=(other, self.bot))
        reward = d.rewards(raws)[me]
        over = s.gameover()
        trunc = not over and s.time >= s.max_cycles
        outcome = _outcome(s.winner(), me, over)
        return self.observe(), [reward], over, trunc, [outcome]


class _SelfPlayGame:
    """Both seats of a PettingZoo ``ParallelEnv``, sharing the policy."""

    seats = 2

    def __init__(self, env: Any) -> None:
        self.env = env

    @staticmethod
    def _convert(obs: dict) -> list[Obs]:
        return [
            (planes_from_onehot(obs[a]["planes"]), obs[a]["invalid_action_mask"])
            for a in AGENTS
        ]

    def reset(self, seed: int) -> list[Obs]:
        return self._convert(self.env.reset(seed=seed)[0])

    def step(self, actions: list[np.ndarray]):
        obs, rew, term, trunc, infos = self.env.step(
            dict(zip(AGENTS, actions, strict=True))
        )
        over = bool(term[AGENTS[0]])
        winner = int(infos[AGENTS[0]].get("winner", -1))
        outcomes = [_outcome(winner, i, over) for i in range(2)]
        rewards = [float(rew[a]) for a in AGENTS]
        return self._convert(obs), rewards, over, bool(trunc[AGENTS[0]]), outcomes


def _opponent_list(opponent: str | Bot | Sequence[str | Bot]) -> list[str | Bot]:
    items = [opponent] if isinstance(opponent, str | Bot) else list(opponent)
    if not items:
        raise ValueError("opponent list is empty: name at least one bot or 'self'")
    for o in items:
        if not isinstance(o, str | Bot):
            raise TypeError(f"opponent must be a bot name, a Bot or 'self', got {o!r}")
    return items


class GridnetVecEnv(VecEnv):
    """``n_envs`` MicroRTS seats for SB3's PPO (see the module docstring).

    Args:
        map_name: A shipped map name, an XML path or a ``GameMap``.
        n_envs: Seats; self-play games take two each.
        opponent: A bot name (``make_bot``), a ``Bot``, ``"self"``, or a list of them
            that the games cycle through (a mixture of opponents).
        seed: Seeds the games (each game draws its episode seeds from its own
            generator); SB3's ``seed()`` reseeds before the next reset.
        alternate_sides: The learner plays player 0 in even-numbered bot games and
            player 1 in odd ones (otherwise always player 0).
        **env_kwargs: Env options (``reward``, ``reward_weights``, ``max_cycles``,
            ``utt_version``, ``decision_points``, ``none_duration``).
    """

    def __init__(
        self,
        map_name: str | GameMap,
        n_envs: int,
        opponent: str | Bot | Sequence[str | Bot] = "PassiveAI",
        seed: int = 0,
        alternate_sides: bool = True,
        **env_kwargs: Any,
    ) -> None:
        if isinstance(n_envs, bool) or not isinstance(n_envs, int) or n_envs < 1:
            raise ValueError(f"n_envs must be a positive int, got {n_envs!r}")
        allowed = {
            "reward",
            "reward_weights",
            "max_cycles",
            "utt_version",
            "decision_points",
            "none_duration",
        }
        unknown = sorted(set(env_kwargs) - allowed)
        if unknown:
            raise TypeError(
                f"unknown env option(s) {unknown}; allowed: {sorted(allowed)}"
            )
        opts = {
            "utt_version": 2,
            "max_cycles": None,
            "reward": "winloss",
            "reward_weights": None,
            "decision_points": False,
            "none_duration": 1,
        }
        opts.update(env_kwargs)
        self.games: list[_BotGame | _SelfPlayGame] = []
        self._slots: list[tuple[int, int]] = []  # seat -> (game, seat in game)
        opponents = _opponent_list(opponent)
        k = 0
        while len(self._slots) < n_envs:
            opp = opponents[len(self.games) % len(opponents)]
            if isinstance(opp, str) and opp == SELF_PLAY:
                if n_envs - len(self._slots) < 2:
                    raise ValueError(
                        f"n_envs={n_envs} with opponents {opponents!r} leaves one "
                        "seat for a self-play game, which needs two: change n_envs"
                    )
                game: _BotGame | _SelfPlayGame = _SelfPlayGame(
                    parallel_env(
                        map_name, info_state=False, info_action_mask=False, **opts
                    )
                )
            else:
                driver = GameDriver(
                    map_name,
                    opts["utt_version"],
                    opts["max_cycles"],
                    opts["reward"],
                    opts["reward_weights"],
                    opts["decision_points"],
                    False,
                    False,
                    opts["none_duration"],
                )
                # A given Bot is copied per game: bots keep per-game bookkeeping.
                bot = make_bot(opp) if isinstance(opp, str) else copy.deepcopy(opp)
                side = k % 2 if alternate_sides else 0
                k += 1
                game = _BotGame(driver, bot, side)
            for s in range(game.seats):
                self._slots.append((len(self.games), s))
            self.games.append(game)
        first = self.games[0]
        if isinstance(first, _BotGame):
            h, w = first.driver.height, first.driver.width
            act_space = first.driver.action_space
        else:
            h, w = first.env.observation_space(AGENTS[0])["planes"].shape[:2]
            act_space = first.env.action_space(AGENTS[0])
        self.height, self.width = h, w
        self._rngs = self._make_rngs(seed)
        self._obs: list[list[Obs]] = [[] for _ in self.games]
        self._returns = np.zeros(n_envs)
        self._lengths = np.zeros(n_envs, dtype=np.int64)
        self._t0 = time.perf_counter()
        self._actions: np.ndarray | None = None
        self.render_mode = None
        super().__init__(n_envs, observation_space(h, w), act_space)

    def _make_rngs(self, seed: int) -> list[np.random.Generator]:
        root = np.random.SeedSequence(int(seed))
        return [np.random.default_rng(s) for s in root.spawn(len(self.games))]

    def _episode_seed(self, g: int) -> int:
        return int(self._rngs[g].integers(2**31 - 1))

    def _stack(self) -> dict[str, np.ndarray]:
        planes = np.stack([self._obs[g][s][0] for g, s in self._slots])
        masks = np.stack([self._obs[g][s][1] for g, s in self._slots])
        return {PLANES_KEY: planes, MASK_KEY: masks}

    def reset(self) -> dict[str, np.ndarray]:
        """Start every game (seeded by the last ``seed()`` call, if any)."""
        if self._seeds[0] is not None:
            self._rngs = self._make_rngs(int(self._seeds[0]))
        self._reset_seeds()
        for g, game in enumerate(self.games):
            self._obs[g] = game.reset(self._episode_seed(g))
        self._returns[:] = 0
        self._lengths[:] = 0
        return self._stack()

    def step_async(self, actions: np.ndarray) -> None:
        """Remember the seats' actions, ``(n_envs, H*W*7)``."""
        self._actions = np.asarray(actions)

    def step_wait(self):
        """Step every game once; finished games restart."""
        actions = self._actions
        if actions is None:
            raise RuntimeError("step_async() must be called before step_wait()")
        self._actions = None
        n = self.num_envs
        rewards = np.zeros(n, dtype=np.float32)
        dones = np.zeros(n, dtype=bool)
        infos: list[dict[str, Any]] = [{} for _ in range(n)]
        base = 0
        for g, game in enumerate(self.games):
            seats = range(base, base + game.seats)
            obs, rew, over, trunc, outcomes = game.step([actions[i] for i in seats])
            for j, i in enumerate(seats):
                rewards[i] = rew[j]
                self._returns[i] += rew[j]
                self._lengths[i] += 1
            if over or trunc:
                for j, i in enumerate(seats):
                    dones[i] = True
                    infos[i] = {
                        "terminal_observation": {
                            PLANES_KEY: obs[j][0],
                            MASK_KEY: obs[j][1],
                        },
                        "TimeLimit.truncated": trunc,
                        "outcome": outcomes[j],
                        "episode": {
                            "r": float(self._returns[i]),
                            "l": int(self._lengths[i]),
                            "t": round(time.perf_counter() - self._t0, 6),
                        },
                    }
                    self._returns[i] = 0
                    self._lengths[i] = 0
                obs = game.reset(self._episode_seed(g))
            self._obs[g] = obs
            base += game.seats
        return self._stack(), rewards, dones, infos

    def close(self) -> None:
        """Nothing to release."""

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """An attribute of this env, once per selected seat."""
        return [getattr(self, attr_name, None) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        """Set an attribute of this env (shared by every seat)."""
        setattr(self, attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: Any = None, **kwargs: Any
    ) -> list[Any]:
        """Call a method of this env once per selected seat."""
        fn = getattr(self, method_name)
        return [fn(*method_args, **kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        """No seat is wrapped."""
        return [False for _ in self._get_indices(indices)]
