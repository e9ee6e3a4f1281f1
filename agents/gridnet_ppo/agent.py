"""``GridnetPPO``: PPO with a gridnet encoder-decoder on the MicroRTS env, on SB3.

Paper: Huang et al., "Gym-μRTS: Toward Affordable Full Game Real-time Strategy Games
Research with Deep Reinforcement Learning", 2021 (PPO gridnet with invalid-action
masking); Schulman et al., 2017 (PPO). SB3's PPO does the rollouts and the update;
this package adds the masked gridnet distribution (:mod:`.distribution`), the network
(:mod:`.network`), the vectorised env (:mod:`.vec_env`), the suite's budget and curve
records, checkpoints that an interrupted run resumes from, and the trained policy as a
``Policy`` and as an engine bot (:mod:`.policy`).
"""

from __future__ import annotations

import json
import math
import os
from collections import deque
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from innatecoder.agents.callbacks import CallbackLike, RunMonitor
from innatecoder.agents.ppo import check_positive_ints, spent_with_pending
from innatecoder.agents.types import Budget, BudgetLike, RunInfo
from innatecoder.envs.microrts.bots import BOTS, Bot
from innatecoder.envs.microrts.engine import GameMap

from .network import DEFAULT_CHANNELS
from .policy import GridnetPolicy
from .vec_env import SELF_PLAY, GridnetVecEnv

__all__ = ["GridnetPPO"]

_CURVE_HEADER = "steps,episodes,seconds,mean_return,win_rate,games\n"


def _check_fraction(**values: object) -> None:
    for key, value in values.items():
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"{key} must be a number, got {value!r}")
        if not 0 <= value <= 1:
            raise ValueError(f"{key} must be between 0 and 1, got {value!r}")


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


class GridnetPPO:
    """PPO gridnet on a MicroRTS map, against scripted bots or in self-play.

    Paper: Huang et al., 2021 (gym-microrts PPO gridnet); SB3's PPO.

    Each of ``n_envs`` seats is a game against ``opponent`` (a bot name, a ``Bot``, a
    list cycled through, or ``"self"``: self-play, two seats per game sharing the
    policy). Budget: env steps (seats' steps, SB3's ``num_timesteps``), episodes or
    seconds. Every ``eval_interval`` steps a curve point reports the mean return and
    the win rate of the training games finished since the last point (``nan`` when
    none finished); with ``checkpoint_dir`` the model, the policy (``policy.pt``), the
    counters, the seconds spent and ``curve.csv`` are written there at each point, and
    ``learn`` called again with the same folder and settings continues the run, its
    clock (curve and budget in seconds) from the seconds saved (RNG streams restart, so
    a resumed run is not bit-identical to an unbroken one).

    Args:
        opponent: Who the learner plays (see above).
        n_envs: Seats.
        n_steps: Steps per seat per rollout.
        batch_size: Minibatch size.
        n_epochs: Passes over each rollout.
        learning_rate: Adam's learning rate.
        gamma: Discount.
        gae_lambda: GAE's lambda.
        clip_range: PPO's ratio clip.
        ent_coef: Entropy bonus (on the joint entropy summed over cells).
        vf_coef: Value-loss weight.
        max_grad_norm: Gradient clip.
        channels: Encoder channels per level (each further level halves the map).
            ``(8, 16, 32)`` trains 8x8 maps 1.2-1.5x faster per CPU second; its
            learning was not shown to match (docs/microrts-ppo.md, Speed).
        reward: ``"winloss"`` (default) or ``"shaped"`` (gym-microrts' weighted six).
        reward_weights: Weights of the shaped reward (gym-microrts' by default).
        decision_points: Skip cycles in which no unit can be ordered (one step per
            decision; faster games, the same rules).
        max_cycles: The game's draw limit (per-map default when ``None``).
        utt_version: Unit-type table (2 default, 1 as gym-microrts).
        eval_interval: Steps between curve points (and checkpoints).
        checkpoint_dir: Folder of the run's checkpoints (``None``: none).
        device: ``"auto"`` (a GPU where there is one), ``"cpu"``, ``"cuda"``, ...
    """

    name = "GridnetPPO"

    def __init__(
        self,
        *,
        opponent: str | Bot | Sequence[str | Bot] = "PassiveAI",
        n_envs: int = 8,
        n_steps: int = 128,
        batch_size: int = 256,
        n_epochs: int = 4,
        learning_rate: float = 2.5e-4,
        gamma: float = 0.99,
        gae_lambda: float = 0.95,
        clip_range: float = 0.1,
        ent_coef: float = 0.01,
        vf_coef: float = 0.5,
        max_grad_norm: float = 0.5,
        channels: Sequence[int] = DEFAULT_CHANNELS,
        reward: str = "winloss",
        reward_weights: Sequence[float] | None = None,
        decision_points: bool = True,
        max_cycles: int | None = None,
        utt_version: int = 2,
        eval_interval: int = 10_000,
        checkpoint_dir: str | Path | None = None,
        device: str = "auto",
    ) -> None:
        check_positive_ints(
            n_envs=n_envs,
            n_steps=n_steps,
            batch_size=batch_size,
            n_epochs=n_epochs,
            eval_interval=eval_interval,
        )
        if n_envs * n_steps < 2:
            raise ValueError("n_envs * n_steps must be at least 2 (one rollout)")
        if batch_size > n_envs * n_steps:
            raise ValueError(
                f"batch_size {batch_size} exceeds a rollout's n_envs * n_steps = "
                f"{n_envs * n_steps}"
            )
        _check_fraction(gamma=gamma, gae_lambda=gae_lambda, clip_range=clip_range)
        for key, value in (
            ("learning_rate", learning_rate),
            ("ent_coef", ent_coef),
            ("vf_coef", vf_coef),
            ("max_grad_norm", max_grad_norm),
        ):
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"{key} must be a number, got {value!r}")
            if (
                not math.isfinite(value)
                or value < 0
                or (key == "learning_rate" and value == 0)
            ):
                raise ValueError(
                    f"{key} must be a finite positive number, got {value!r}"
                )
        chans = tuple(channels) if not isinstance(channels, str) else ()
        if not chans or any(
            isinstance(c, bool) or not isinstance(c, int) or c < 1 for c in chans
        ):
            raise ValueError(
                f"channels must be a non-empty sequence of positive ints, got {channels!r}"
            )
        opponents = [opponent] if isinstance(opponent, str | Bot) else list(opponent)
        for o in opponents:
            if isinstance(o, str) and o != SELF_PLAY and o not in BOTS:
                raise ValueError(
                    f"unknown opponent {o!r}; choose one of {sorted(BOTS)} or "
                    f"{SELF_PLAY!r}"
                )
        if not isinstance(device, str):
            raise TypeError(f"device must be a string such as 'auto', got {device!r}")
        self.opponent = opponent
        self.n_envs = n_envs
        self.n_steps = n_steps
        self.batch_size = batch_size
        self.n_epochs = n_epochs
        self.learning_rate = float(learning_rate)
        self.gamma = float(gamma)
        self.gae_lambda = float(gae_lambda)
        self.clip_range = float(clip_range)
        self.ent_coef = float(ent_coef)
        self.vf_coef = float(vf_coef)
        self.max_grad_norm = float(max_grad_norm)
        self.channels = chans
        self.env_kwargs = {
            "reward": reward,
            "reward_weights": None if reward_weights is None else list(reward_weights),
            "decision_points": decision_points,
            "max_cycles": max_cycles,
            "utt_version": utt_version,
        }
        self.eval_interval = eval_interval
        self.checkpoint_dir = None if checkpoint_dir is None else Path(checkpoint_dir)
        self.device = device

    def make_env(self, map_name: str | GameMap, seed: int) -> GridnetVecEnv:
        """The vectorised training env (also used by the benchmark)."""
        return GridnetVecEnv(
            map_name, self.n_envs, self.opponent, seed=seed, **self.env_kwargs
        )

    def build_model(self, map_name: str | GameMap, seed: int) -> Any:
        """The untrained SB3 PPO model in its vectorised env."""
        import stable_baselines3 as sb3
        from stable_baselines3.common.logger import Logger

        from .network import GridnetActorCritic

        model = sb3.PPO(
            GridnetActorCritic,
            self.make_env(map_name, seed),
            n_steps=self.n_steps,
            batch_size=self.batch_size,
            n_epochs=self.n_epochs,
            learning_rate=self.learning_rate,
            gamma=self.gamma,
            gae_lambda=self.gae_lambda,
            clip_range=self.clip_range,
            ent_coef=self.ent_coef,
            vf_coef=self.vf_coef,
            max_grad_norm=self.max_grad_norm,
            policy_kwargs={"channels": self.channels},
            seed=int(seed),
            device=self.device,
            verbose=0,
        )
        # SB3's default logger makes an empty folder in the temp dir on every learn().
        model.set_logger(Logger(folder=None, output_formats=[]))
        return model

    def _run_key(self, map_name: str | GameMap, seed: int) -> dict[str, Any]:
        o = self.opponent
        opponents = [o] if isinstance(o, str | Bot) else list(o)
        return {
            "agent": self.name,
            "map": map_name.name if isinstance(map_name, GameMap) else str(map_name),
            "seed": int(seed),
            "opponent": [o if isinstance(o, str) else repr(o) for o in opponents],
            "n_envs": self.n_envs,
            "n_steps": self.n_steps,
            "channels": list(self.channels),
            **self.env_kwargs,
        }

    def learn(
        self,
        map_name: str | GameMap,
        budget: BudgetLike,
        seed: int = 0,
        callback: CallbackLike = None,
    ) -> GridnetPolicy:
        """Train within ``budget`` and return the final policy.

        Args:
            map_name: A shipped map name, an XML map path or a ``GameMap``.
            budget: Env steps (a plain number), or e.g. ``"200 episodes"``, ``"60s"``.
            seed: Seeds the network, the games and SB3's sampling.
            callback: Receives ``on_start``/``on_evaluation``/``on_end`` records.

        Raises:
            ValueError: A budget in evaluations (PPO has none), or a checkpoint folder
                that holds another run.
        """
        import stable_baselines3 as sb3

        b = Budget.coerce(budget, "steps") if not isinstance(budget, Budget) else budget
        if b.unit == "evaluations":
            raise ValueError(
                f"GridnetPPO's budget is in steps, episodes or seconds, got {b}"
            )
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise ValueError(f"seed must be a non-negative int, got {seed!r}")
        name = map_name.name if isinstance(map_name, GameMap) else str(map_name)
        info = RunInfo(self.name, f"microrts:{name}", int(seed), b)
        monitor = RunMonitor(b, callback, info, target_return=None)
        model = self.build_model(map_name, seed)
        key = self._run_key(map_name, seed)
        d = self.checkpoint_dir
        seconds = 0.0
        if d is not None and (d / "state.json").is_file():
            state = json.loads((d / "state.json").read_text())
            if state.get("key") != key:
                raise ValueError(
                    f"checkpoint in {d} belongs to another run ({state.get('key')}); "
                    "use another checkpoint_dir"
                )
            venv = self.make_env(map_name, int(seed) + int(state["num_timesteps"]))
            model = sb3.PPO.load(d / "model.zip", env=venv, device=self.device)
            from stable_baselines3.common.logger import Logger

            model.set_logger(Logger(folder=None, output_formats=[]))
            monitor.evaluations, monitor.episodes, monitor.steps = state["counters"]
            seconds = self._resumed_seconds(state)
        final = self._train(model, monitor, key, seconds)
        policy = GridnetPolicy(_copy_net(model.policy.net), seed=int(seed), final=final)
        return policy

    def _resumed_seconds(self, state: dict[str, Any]) -> float:
        """The seconds a checkpoint's run had spent (0 where its state has none)."""
        return float(state.get("seconds", 0.0))

    def _train(
        self, model: Any, monitor: RunMonitor, key: dict[str, Any], seconds: float
    ) -> Any:
        """Train until the budget is spent, the clock starting at ``seconds``."""
        from stable_baselines3.common.callbacks import BaseCallback as SB3Callback

        agent = self

        class _Hook(SB3Callback):
            def __init__(self) -> None:
                super().__init__()
                self.episodes = self.steps = 0
                self.returns: list[float] = []
                self.outcomes: deque[float] = deque()

            def _on_step(self) -> bool:
                dones = self.locals["dones"]
                self.steps += len(dones)
                for done, inf in zip(dones, self.locals["infos"], strict=True):
                    if done:
                        self.episodes += 1
                        self.returns.append(float(inf["episode"]["r"]))
                        self.outcomes.append(float(inf["outcome"]))
                spent = spent_with_pending(monitor, self.episodes, self.steps)
                if self.steps >= agent.eval_interval or spent:
                    self.report()
                return not monitor.exhausted()

            def report(self) -> None:
                mean = float(np.mean(self.returns)) if self.returns else float("nan")
                games = len(self.outcomes)
                wins = sum(1 for o in self.outcomes if o > 0)
                rate = wins / games if games else float("nan")
                monitor.report(mean, self.episodes, self.steps)
                agent._checkpoint(self.model, monitor, key, mean, rate, games)
                self.episodes = self.steps = 0
                self.returns = []
                self.outcomes = deque()

        hook = _Hook()
        monitor.start(seconds)
        if not monitor.exhausted():
            model.learn(
                total_timesteps=10**12, callback=hook, reset_num_timesteps=False
            )
            if hook.steps:
                hook.report()
        return monitor.end()

    def _checkpoint(
        self,
        model: Any,
        monitor: RunMonitor,
        key: dict[str, Any],
        mean: float,
        rate: float,
        games: int,
    ) -> None:
        d = self.checkpoint_dir
        if d is None:
            return
        d.mkdir(parents=True, exist_ok=True)
        model.save(d / "model.tmp.zip")
        os.replace(d / "model.tmp.zip", d / "model.zip")
        GridnetPolicy(_copy_net(model.policy.net)).save(d / "policy.tmp.pt")
        os.replace(d / "policy.tmp.pt", d / "policy.pt")
        curve = d / "curve.csv"
        if not curve.is_file():
            curve.write_text(_CURVE_HEADER)
        with curve.open("a") as f:
            f.write(
                f"{monitor.steps},{monitor.episodes},{monitor.seconds:.1f},"
                f"{mean:.4f},{rate:.4f},{games}\n"
            )
        state = {
            "key": key,
            "counters": [monitor.evaluations, monitor.episodes, monitor.steps],
            "seconds": monitor.seconds,
            "num_timesteps": int(model.num_timesteps),
        }
        _write_atomic(d / "state.json", json.dumps(state) + "\n")


def _copy_net(net: Any) -> Any:
    """A CPU copy of the network, detached from the training model."""
    import copy

    return copy.deepcopy(net).cpu()
