"""PPO on the raw Karel env: a thin layer over stable-baselines3.

Paper: Schulman et al., "Proximal Policy Optimization Algorithms", 2017; the deep-RL
baseline of the Karel programmatic-RL papers (LEAPS, HPRL). SB3 does the learning; this
module adds what the suite needs: a features extractor for 8x8..14x22 grids of 16
channels (SB3's NatureCNN needs 36x36 or more), the suite's budget units, learning-curve
records scored on the 16 task seeds, checkpoints, and a ``Policy`` with ``reset``/``act``.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from innatecoder.agents.base import EnvOrId, env_id_of
from innatecoder.agents.callbacks import CallbackLike, RunMonitor
from innatecoder.agents.evaluation import DEFAULT_SEEDS, make_env, normalise_seeds
from innatecoder.agents.types import Budget, BudgetLike, LearningCurvePoint, RunInfo

__all__ = [
    "PPO",
    "PPOPolicy",
    "SB3Trainer",
    "check_positive_ints",
    "checkpointed_evaluations",
    "episode_budget",
    "spent_with_pending",
    "small_grid_cnn",
]

#: Episodes one program evaluation stands for (16 initial states).
EPISODES_PER_EVALUATION = 16


def episode_budget(budget: Budget) -> Budget:
    """The budget a deep-RL agent spends: evaluations become 16 episodes each."""
    if budget.unit == "evaluations":
        return Budget(budget.amount * EPISODES_PER_EVALUATION, "episodes")
    return budget


def check_positive_ints(**values: object) -> None:
    """Raise ``ValueError`` naming the first setting that is not a positive int."""
    for key, value in values.items():
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"{key} must be a positive int, got {value!r}")


def spent_with_pending(monitor: RunMonitor, episodes: int, steps: int) -> bool:
    """Whether ``monitor``'s budget is spent once a hook's unreported counts are added.

    SB3 hooks report to the monitor only at curve points, so between them the
    episodes and steps they have seen since must be counted here.
    """
    return monitor.budget.exhausted(
        monitor.evaluations,
        monitor.episodes + episodes,
        monitor.steps + steps,
        monitor.seconds,
    )


def _run_folder(root: str | Path, env_id: str, seed: int) -> Path:
    """The checkpoint folder of one (env, seed) run under ``root``."""
    return Path(root) / re.sub(r"[^\w.-]", "_", f"{env_id}-seed{int(seed)}")


def checkpointed_evaluations(
    checkpoint_dir: str | Path | None, env_or_id: EnvOrId, seed: int
) -> int | None:
    """Curve points already behind the run's checkpoint (``None``: no checkpoint).

    The harness keeps that many rows of an interrupted run's CSV and appends the
    resumed run's points after them.
    """
    if checkpoint_dir is None:
        return None
    state = _run_folder(checkpoint_dir, env_id_of(env_or_id), seed) / "state.json"
    if not state.is_file():
        return None
    try:
        return int(json.loads(state.read_text())["counters"][0])
    except (OSError, ValueError, KeyError, IndexError, TypeError) as exc:
        raise ValueError(f"checkpoint state {state} is damaged: {exc}") from None


def small_grid_cnn() -> type:
    """The features extractor class for Karel's (16, H, W) grids (NatureCNN needs 36x36).

    Two 3x3 same-padding convolutions (each cell then sees the 5x5 square around it),
    read two ways: at the robot's cell (channels 0-3 mark it, one-hot by heading) and
    averaged over the map; a linear layer over both. A Karel policy reacts to what is
    around the robot wherever it stands, and reading the robot's cell gives that one
    set of weights for every position; the first version flattened the map into a
    linear layer (a weight per cell and channel, 2-5x the stock MLP's time per step)
    and learned nothing on Harvester in 60k steps. No layer grows with the grid.
    """
    import torch
    from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
    from torch import nn

    class SmallGridCNN(BaseFeaturesExtractor):
        """3x3 convolutions, read at the robot's cell and averaged, then a linear layer.

        Args:
            observation_space: A ``(C, H, W)`` box whose first four channels mark the
                robot's cell (Karel's observation).
            features_dim: Output size.
            channels: Width of the convolutions.
            layers: 3x3 convolutions in a row (the robot's cell sees ``2 * layers + 1``
                cells across).
        """

        def __init__(
            self,
            observation_space: gym.spaces.Box,
            features_dim: int = 64,
            channels: int = 16,
            layers: int = 2,
        ) -> None:
            super().__init__(observation_space, features_dim)
            shape = observation_space.shape
            if len(shape) != 3 or shape[0] < 4:
                raise ValueError(
                    "SmallGridCNN needs (C, H, W) observations whose first 4 channels "
                    f"mark the robot's cell (Karel's), got shape {shape}"
                )
            check_positive_ints(channels=channels, layers=layers)
            convs: list[nn.Module] = []
            for i in range(layers):
                convs += [
                    nn.Conv2d(shape[0] if i == 0 else channels, channels, 3, padding=1),
                    nn.ReLU(),
                ]
            self.conv = nn.Sequential(*convs)
            self.head = nn.Sequential(nn.Linear(2 * channels, features_dim), nn.ReLU())
            self._channels_last = False

        def forward(self, observations: torch.Tensor) -> torch.Tensor:
            # Channels-last convolutions are about a third faster here (oneDNN). The
            # weights turn channels-last on the first call, after SB3's orthogonal
            # init (which cannot write such weights) and before any optimiser step.
            if not self._channels_last:
                self.conv.to(memory_format=torch.channels_last)
                self._channels_last = True
            x = observations.float().contiguous(memory_format=torch.channels_last)
            f = self.conv(x)
            b, c, h, w = f.shape
            # Both readouts as one product over the cells (rows: the robot's cell,
            # the mean); elementwise products and two reductions cost as much as
            # the convolutions in a training batch.
            robot = x[:, :4].sum(dim=1).reshape(b, 1, h * w)
            read = torch.cat([robot, robot.new_full(robot.shape, 1.0 / (h * w))], 1)
            cells = f.permute(0, 2, 3, 1).reshape(b, h * w, c)
            return self.head(torch.bmm(read, cells).reshape(b, 2 * c))

    return SmallGridCNN


class PPOPolicy:
    """A trained SB3 model as a suite ``Policy`` (greedy actions).

    Attributes:
        model: The SB3 model (its weights are the best measured ones).
        final: The run's final learning-curve point.
        mean_return: Best mean return measured on the evaluation seeds.
    """

    def __init__(self, model: Any, final: LearningCurvePoint) -> None:
        self.model = model
        self.final = final
        self.mean_return = final.best_return

    def reset(self) -> None:
        """Nothing to forget: the policy is a function of the observation."""

    def act(self, observation: Any) -> int:
        """The most likely action for ``observation`` (``predict(deterministic=True)``).

        Calls the policy network directly: SB3's ``predict`` adds about a third to
        each call in checks, and a scored episode may take 10,000 calls.
        """
        import torch

        with torch.no_grad():
            x = torch.as_tensor(np.asarray(observation)[None])
            return int(self.model.policy.get_distribution(x).mode()[0])


class SB3Trainer:
    """Run an SB3 model under a suite budget, scoring it on fixed seeds as it learns.

    Every ``eval_interval`` env steps the current policy is scored on the evaluation
    seeds (not counted in the budget: it is the learning curve's measurement, like the
    harness's final score); the score is reported as one curve point that carries the
    training episodes and steps spent since the last one. The best-scoring weights are
    kept, and a checkpoint is written at each point when a folder is given.

    Args:
        name: Agent name in the run records.
        env_or_id: The env (or id) the run is about.
        budget: The run's budget (evaluations count as 16 episodes each).
        seed: The run's seed.
        callback: The suite callback.
        target_return: Stop once the measured return reaches this.
        measure: Scores a model on the evaluation seeds.
        eval_interval: Env steps between measurements.
        checkpoint_dir: Root folder of the checkpoints (None: none); a run writes
            ``model.zip``, ``best.zip`` and ``state.json`` in ``<env id>-seed<seed>/``
            there, so one folder serves a whole sweep.
        steps_of: Env steps one vector-env step took (HPRL's steps run whole programs).
    """

    def __init__(
        self,
        name: str,
        env_or_id: EnvOrId,
        budget: BudgetLike,
        seed: int,
        callback: CallbackLike,
        target_return: float | None,
        measure: Callable[[Any], float],
        eval_interval: int,
        checkpoint_dir: str | Path | None,
        steps_of: Callable[[Any], int] | None = None,
    ) -> None:
        b = Budget.coerce(budget)
        self.info = RunInfo(name, env_id_of(env_or_id), int(seed), b)
        self.monitor = RunMonitor(episode_budget(b), callback, self.info, target_return)
        self.measure = measure
        self.eval_interval = eval_interval
        self.checkpoint_dir = None
        if checkpoint_dir is not None:
            self.checkpoint_dir = _run_folder(
                checkpoint_dir, self.info.env_id, self.info.seed
            )
        self.steps_of = steps_of
        self.best_params: Any = None
        self._resumed_seconds = 0.0

    def _state_key(self) -> dict[str, Any]:
        return {
            "agent": self.info.agent,
            "env_id": self.info.env_id,
            "seed": self.info.seed,
            "budget": str(self.info.budget),
        }

    def resume(self, model: Any, load: Callable[[Path], Any]) -> Any:
        """The checkpointed model of this same run if there is one, else ``model``."""
        d = self.checkpoint_dir
        if d is None or not (d / "state.json").is_file():
            return model
        try:
            state = json.loads((d / "state.json").read_text())
        except ValueError as exc:
            raise ValueError(
                f"checkpoint state {d / 'state.json'} is damaged: {exc}"
            ) from None
        if state.get("key") != self._state_key():
            raise ValueError(
                f"checkpoint in {d} belongs to another run ({state.get('key')}); "
                "use another checkpoint_dir"
            )
        model = load(d / "model.zip")
        m = self.monitor
        m.evaluations, m.episodes, m.steps = state["counters"]
        m.best_return = state["best_return"]
        self._resumed_seconds = float(state.get("seconds", 0.0))
        if (d / "best.zip").is_file():
            self.best_params = load(d / "best.zip").get_parameters()
        return model

    def _checkpoint(self, model: Any, improved: bool) -> None:
        d = self.checkpoint_dir
        if d is None:
            return
        d.mkdir(parents=True, exist_ok=True)
        # Written aside, then moved in (state last): a run killed while saving
        # keeps its previous, consistent checkpoint.
        names = ["model"] + (["best"] if improved else [])
        for name in names:
            model.save(d / f"{name}.next.zip")
        m = self.monitor
        state = {
            "key": self._state_key(),
            "counters": [m.evaluations, m.episodes, m.steps],
            "best_return": m.best_return,
            "seconds": m.seconds,
            "num_timesteps": int(model.num_timesteps),
        }
        (d / "state.next.json").write_text(json.dumps(state) + "\n")
        for name in names:
            os.replace(d / f"{name}.next.zip", d / f"{name}.zip")
        os.replace(d / "state.next.json", d / "state.json")

    def run(self, model: Any) -> LearningCurvePoint:
        """Train ``model`` until the budget is spent; leave it with the best weights."""
        from stable_baselines3.common.callbacks import BaseCallback as SB3Callback
        from stable_baselines3.common.logger import Logger

        trainer = self
        monitor = self.monitor

        class _Hook(SB3Callback):
            def __init__(self) -> None:
                super().__init__()
                self.episodes = 0
                self.steps = 0
                self.since = 0

            def _on_step(self) -> bool:
                done = self.locals["dones"]
                self.episodes += int(np.sum(done))
                if trainer.steps_of is None:
                    n = len(done)
                else:
                    n = sum(trainer.steps_of(i) for i in self.locals["infos"])
                self.steps += n
                self.since += len(done)
                spent = spent_with_pending(monitor, self.episodes, self.steps)
                if self.since >= trainer.eval_interval or spent:
                    self.report()
                return not monitor.exhausted()

            def report(self) -> None:
                score = trainer.measure(self.model)
                improved = score > monitor.best_return
                monitor.report(score, self.episodes, self.steps)
                if improved:
                    trainer.best_params = self.model.get_parameters()
                trainer._checkpoint(self.model, improved)
                self.episodes = self.steps = self.since = 0

        hook = _Hook()
        # SB3's default logger makes an empty folder in the temp dir on every learn().
        model.set_logger(Logger(folder=None, output_formats=[]))
        monitor.start(self._resumed_seconds)
        if not monitor.exhausted():
            model.learn(
                total_timesteps=10**12, callback=hook, reset_num_timesteps=False
            )
            if hook.since:
                hook.report()
        if self.best_params is not None:
            model.set_parameters(self.best_params)
        return monitor.end()


def measure_vector(
    model: Any,
    envs: list[gym.Env],
    seeds: tuple[int, ...],
    max_steps: int,
    prepare: Callable[[np.ndarray], Sequence[Any]] | None = None,
) -> float:
    """Mean return of ``model``'s greedy policy, one episode per seed, batched.

    ``prepare`` turns the batch of the policy's actions into what the envs step on
    (HPRL-PPO: decodes the latents in one batch).
    """
    obs = np.stack([e.reset(seed=s)[0] for e, s in zip(envs, seeds, strict=True)])
    returns = np.zeros(len(envs))
    live = list(range(len(envs)))
    for _ in range(max_steps):
        actions, _ = model.predict(obs[live], deterministic=True)
        if prepare is not None:
            actions = prepare(actions)
        still = []
        for i, a in zip(live, actions, strict=True):
            o, r, term, trunc, _ = envs[i].step(a)
            returns[i] += float(r)
            obs[i] = o
            if not (term or trunc):
                still.append(i)
        live = still
        if not live:
            break
    return float(returns.mean())


class PPO:
    """Stable-baselines3 PPO on the raw Karel env, scored like every other agent.

    Paper: Schulman et al., 2017 (PPO); SB3's implementation.

    The policy sees the (16, H, W) observation through ``SmallGridCNN`` and picks one of
    the five actions. Training runs ``n_envs`` copies of the env in a ``DummyVecEnv``
    (random initial states, not the 16 evaluation seeds). Budget: every env episode and
    step of training counts; ``evaluations`` are converted at 16 episodes each. The
    curve's points are greedy scores on the 16 evaluation seeds every ``eval_interval``
    steps (capped at ``eval_max_steps`` steps per episode); the policy returned has the
    best-scoring weights. Defaults are one setting for all tasks (SB3's PPO defaults
    with a shorter rollout, a wider batch and an entropy bonus, which ran fastest here).

    Args:
        n_envs: Parallel envs.
        n_steps: Steps per env per rollout.
        batch_size: Minibatch size.
        n_epochs: Passes over each rollout.
        learning_rate: Adam learning rate.
        gamma: Discount.
        ent_coef: Entropy bonus.
        features_dim: Output size of the features extractor.
        conv_layers: 3x3 convolutions of the extractor (1 is faster on big grids and
            learned Harvester about half as fast per step as 2).
        eval_interval: Training steps between curve points.
        eval_max_steps: Step cap of a curve-point episode.
        seeds: Initial states of the curve's scores.
        make_kwargs: Passed to ``gymnasium.make``.
        target_return: Stop once a score reaches this (``None``: never).
        checkpoint_dir: Root folder of checkpoints: each run writes one in
            ``<env id>-seed<seed>/`` at every curve point and ``learn`` resumes from it
            when called again for the same run (``--param ppo.checkpoint_dir=DIR``
            in ``karel compare``).
    """

    name = "PPO"

    def __init__(
        self,
        *,
        n_envs: int = 8,
        n_steps: int = 256,
        batch_size: int = 256,
        n_epochs: int = 4,
        learning_rate: float = 3e-4,
        gamma: float = 0.99,
        ent_coef: float = 0.01,
        features_dim: int = 64,
        conv_layers: int = 2,
        eval_interval: int = 10_000,
        eval_max_steps: int = 1_000,
        seeds: Iterable[int] = DEFAULT_SEEDS,
        make_kwargs: Mapping[str, Any] | None = None,
        target_return: float | None = 1.0,
        checkpoint_dir: str | Path | None = None,
    ) -> None:
        check_positive_ints(
            n_envs=n_envs,
            n_steps=n_steps,
            batch_size=batch_size,
            n_epochs=n_epochs,
            features_dim=features_dim,
            conv_layers=conv_layers,
            eval_interval=eval_interval,
            eval_max_steps=eval_max_steps,
        )
        self.n_envs = n_envs
        self.n_steps = n_steps
        self.batch_size = batch_size
        self.n_epochs = n_epochs
        self.learning_rate = learning_rate
        self.gamma = gamma
        self.ent_coef = ent_coef
        self.features_dim = features_dim
        self.conv_layers = conv_layers
        self.eval_interval = eval_interval
        self.eval_max_steps = eval_max_steps
        self.seeds = normalise_seeds(seeds)
        self.make_kwargs = dict(make_kwargs or {})
        self.target_return = target_return
        self.checkpoint_dir = checkpoint_dir

    def _env_fn(self, env_or_id: EnvOrId) -> Callable[[], gym.Env]:
        if isinstance(env_or_id, gym.Env):
            raise TypeError(
                "PPO trains in several copies of the env: pass an env id, not an instance"
            )
        env_id = env_id_of(env_or_id)
        kwargs = self.make_kwargs

        def build() -> gym.Env:
            return make_env(env_id, kwargs)

        return build

    def checkpointed_evaluations(self, env_or_id: EnvOrId, seed: int) -> int | None:
        """Curve points behind this run's checkpoint (``None``: none); see the harness."""
        return checkpointed_evaluations(self.checkpoint_dir, env_or_id, seed)

    def build_model(self, env_or_id: EnvOrId, seed: int) -> Any:
        """The untrained SB3 model in its vector env (also used by the benchmark)."""
        import stable_baselines3 as sb3
        from stable_baselines3.common.env_util import make_vec_env
        from stable_baselines3.common.vec_env import DummyVecEnv

        venv = make_vec_env(
            self._env_fn(env_or_id),
            n_envs=self.n_envs,
            seed=int(seed),
            vec_env_cls=DummyVecEnv,
        )
        return sb3.PPO(
            "CnnPolicy",
            venv,
            n_steps=self.n_steps,
            batch_size=self.batch_size,
            n_epochs=self.n_epochs,
            learning_rate=self.learning_rate,
            gamma=self.gamma,
            ent_coef=self.ent_coef,
            policy_kwargs={
                "features_extractor_class": small_grid_cnn(),
                "features_extractor_kwargs": {
                    "features_dim": self.features_dim,
                    "layers": self.conv_layers,
                },
                "normalize_images": False,
                "net_arch": [],  # the policy and value heads read the features
            },
            seed=int(seed),
            device="cpu",
            verbose=0,
        )

    def learn(
        self,
        env_or_id: EnvOrId,
        budget: BudgetLike,
        seed: int = 0,
        callback: CallbackLike = None,
    ) -> PPOPolicy:
        """Train within ``budget`` and return the best-scoring policy.

        Args:
            env_or_id: A Karel env id (``"Karel-Harvester-v0"``).
            budget: Episodes, steps, seconds, or evaluations (16 episodes each).
            seed: Seeds the model, the envs and SB3's sampling.
            callback: Receives ``on_start``/``on_evaluation``/``on_end`` records.
        """
        import stable_baselines3 as sb3

        build = self._env_fn(env_or_id)
        model = self.build_model(env_or_id, seed)
        score_envs = [build() for _ in self.seeds]

        def measure(m: Any) -> float:
            return measure_vector(m, score_envs, self.seeds, self.eval_max_steps)

        trainer = SB3Trainer(
            self.name,
            env_or_id,
            budget,
            seed,
            callback,
            self.target_return,
            measure,
            self.eval_interval,
            self.checkpoint_dir,
        )
        model = trainer.resume(
            model, lambda p: sb3.PPO.load(p, env=model.get_env(), device="cpu")
        )
        final = trainer.run(model)
        return PPOPolicy(model, final)
