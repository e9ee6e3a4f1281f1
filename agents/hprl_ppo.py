"""HPRL-PPO: a PPO meta-policy that writes programs as latent vectors, one after another.

Paper: Liu et al., "Hierarchical Programmatic Reinforcement Learning via Learning to
Compose Programs" (HPRL), ICML 2023; the "HPRL-PPO" column of Moraes et al., 2024.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from innatecoder.agents.base import EnvOrId, env_id_of, karel_task_of
from innatecoder.agents.callbacks import CallbackLike
from innatecoder.agents.evaluation import (
    DEFAULT_MAX_EPISODE_STEPS,
    DEFAULT_SEEDS,
    make_env,
    normalise_seeds,
)
from innatecoder.agents.ppo import (
    SB3Trainer,
    check_positive_ints,
    checkpointed_evaluations,
    measure_vector,
    small_grid_cnn,
)
from innatecoder.agents.types import BudgetLike, LearningCurvePoint
from innatecoder.dsl.ast import Node

__all__ = ["HPRLPPO", "HPRLPolicy", "ProgramCompositionEnv", "batched_decoding"]

#: Largest latent coordinate the meta-policy may write (the VAE's prior is N(0, I)).
LATENT_BOUND = 3.0


class ProgramCompositionEnv(gym.Env):
    """The meta-MDP: an action is a latent vector, decoded and run as a program.

    Each step decodes the action into a program and runs it in the inner Karel env from
    the state the previous program left; the step's reward is the return the program
    collected. The episode ends when the inner episode ends or after ``max_programs``
    programs. ``info["env_steps"]`` counts the inner env steps of the step.

    Args:
        inner: The Karel env (made by ``gymnasium.make``).
        vae: The program VAE.
        max_programs: Programs per episode (HPRL: 5).
        max_steps: Step cap of the inner episode.
    """

    metadata = {"render_modes": []}

    def __init__(
        self, inner: gym.Env, vae: Any, max_programs: int = 5, max_steps: int = 10_000
    ) -> None:
        self.inner = inner
        self.vae = vae
        self.max_programs = max_programs
        self.max_steps = max_steps
        self.observation_space = inner.observation_space
        d = vae.config.latent
        self.action_space = gym.spaces.Box(
            -LATENT_BOUND, LATENT_BOUND, (d,), np.float32
        )
        self._obs: Any = None
        self._programs = 0
        self._steps = 0
        self.last_programs: list[str] = []

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Reset the inner env (same seed, same initial state)."""
        super().reset(seed=seed)
        self._obs, info = self.inner.reset(seed=seed, options=options)
        self._programs = 0
        self._steps = 0
        self.last_programs = []
        return self._obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """Decode ``action``, run the program to its end; return the state it left.

        ``action`` may also be the program itself, decoded beforehand (the vector
        envs of ``HPRLPPO`` decode all their latents in one batch).
        """
        from innatecoder.dsl.karel import ProgramPolicy

        if isinstance(action, Node):
            program = action
        else:
            program = self.vae.decode(np.asarray(action, dtype=np.float32)[None])[0]
        self.last_programs.append(program.canonical())
        policy = ProgramPolicy(program)
        policy.reset()
        total = 0.0
        n = 0
        terminated = truncated = False
        info: dict[str, Any] = {}
        while self._steps < self.max_steps:
            a = policy.act(self._obs)
            if a is None:
                break
            self._obs, r, terminated, truncated, info = self.inner.step(a)
            total += float(r)
            n += 1
            self._steps += 1
            if terminated or truncated:
                break
        self._programs += 1
        if self._steps >= self.max_steps:
            truncated = True
        if self._programs >= self.max_programs and not terminated:
            truncated = True
        return (
            self._obs,
            total,
            bool(terminated),
            bool(truncated),
            {**info, "env_steps": n},
        )


def batched_decoding(venv: Any, vae: Any) -> Any:
    """``venv`` with each step's latents decoded in one batch, not one by one.

    A batch of 16 latents decodes several times faster than 16 single ones; the
    programs are the same (greedy decoding), so training is unchanged.
    """
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class BatchedDecoding(VecEnvWrapper):
        def step_async(self, actions: np.ndarray) -> None:
            self.venv.step_async(vae.decode(np.asarray(actions, dtype=np.float32)))

        def step_wait(self) -> Any:
            return self.venv.step_wait()

        def reset(self) -> Any:
            return self.venv.reset()

    return BatchedDecoding(venv)


class HPRLPolicy:
    """The learned meta-policy as a suite ``Policy``: programs run one after another.

    ``act`` runs the current program; when it ends, the meta-policy writes the next one
    from the current observation, up to ``max_programs`` per episode; after that
    ``act`` returns ``None`` (the episode ends, as for a single program).

    Attributes:
        model: The SB3 meta-policy (best measured weights).
        final: The run's final learning-curve point.
        mean_return: Best mean return measured on the evaluation seeds.
    """

    def __init__(
        self, model: Any, vae: Any, max_programs: int, final: LearningCurvePoint
    ) -> None:
        self.model = model
        self.vae = vae
        self.max_programs = max_programs
        self.final = final
        self.mean_return = final.best_return
        self.programs: list[str] = []
        self._policy: Any = None

    def reset(self) -> None:
        """Start a new episode with no program written yet."""
        self.programs = []
        self._policy = None

    def act(self, observation: Any) -> int | None:
        """Next action of the current program, writing a new program when it ends."""
        from innatecoder.dsl.karel import ProgramPolicy

        while True:
            if self._policy is not None:
                a = self._policy.act(observation)
                if a is not None:
                    return a
            if len(self.programs) >= self.max_programs:
                return None
            z, _ = self.model.predict(np.asarray(observation), deterministic=True)
            program = self.vae.decode(np.asarray(z, dtype=np.float32)[None])[0]
            self.programs.append(program.canonical())
            self._policy = ProgramPolicy(program)
            self._policy.reset()


class HPRLPPO:
    """HPRL's meta-policy trained with SB3 PPO over the program VAE's latent space.

    Paper: Liu et al., ICML 2023 (HPRL). Settings from HPRL's published Karel runs
    (``run_meta_policy_new_vae_ppo_64dim.sh``): 5 programs per episode, PPO learning
    rate 1e-5, 800 steps per env per rollout over 16 envs, 10 minibatches, entropy
    coefficient 0.05 (0.1 on OneStroke), greedy decoding. Differences, by choice: our
    VAE's latent is 256-dimensional (HPRL's is 64) and bounded to [-3, 3]; the
    meta-policy is feed-forward over ``SmallGridCNN`` (HPRL's is recurrent, with a
    64-unit GRU), since the observation already shows the state the last program left.

    Budget: every inner env episode and step counts (evaluations are 16 episodes each);
    curve points are greedy scores on the 16 evaluation seeds every ``eval_interval``
    meta-steps.

    Args:
        max_programs: Programs per episode.
        n_envs: Parallel envs.
        n_steps: Meta-steps per env per rollout.
        n_minibatches: Minibatches per rollout (HPRL's ``num_mini_batch``).
        n_epochs: Passes over each rollout.
        learning_rate: Adam learning rate.
        gamma: Discount per program.
        ent_coef: Entropy bonus (``None``: HPRL's per-task value).
        eval_interval: Meta-steps between curve points.
        weights: VAE weights file (default: the shipped ones).
        seeds: Initial states of the curve's scores.
        make_kwargs: Passed to ``gymnasium.make``.
        target_return: Stop once a score reaches this.
        checkpoint_dir: Checkpoint folder (see ``PPO``).
    """

    name = "HPRL-PPO"

    def __init__(
        self,
        *,
        max_programs: int = 5,
        n_envs: int = 16,
        n_steps: int = 800,
        n_minibatches: int = 10,
        n_epochs: int = 4,
        learning_rate: float = 1e-5,
        gamma: float = 0.99,
        ent_coef: float | None = None,
        eval_interval: int = 12_800,
        weights: str | Path | None = None,
        seeds: Iterable[int] = DEFAULT_SEEDS,
        make_kwargs: Mapping[str, Any] | None = None,
        target_return: float | None = 1.0,
        checkpoint_dir: str | Path | None = None,
    ) -> None:
        check_positive_ints(
            max_programs=max_programs,
            n_envs=n_envs,
            n_steps=n_steps,
            n_minibatches=n_minibatches,
            n_epochs=n_epochs,
            eval_interval=eval_interval,
        )
        if (n_envs * n_steps) % n_minibatches:
            raise ValueError(
                f"n_envs * n_steps ({n_envs * n_steps}) must be a multiple of "
                f"n_minibatches ({n_minibatches})"
            )
        self.max_programs = max_programs
        self.n_envs = n_envs
        self.n_steps = n_steps
        self.n_minibatches = n_minibatches
        self.n_epochs = n_epochs
        self.learning_rate = learning_rate
        self.gamma = gamma
        self.ent_coef = ent_coef
        self.eval_interval = eval_interval
        self.weights = weights
        self.seeds = normalise_seeds(seeds)
        self.make_kwargs = dict(make_kwargs or {})
        self.target_return = target_return
        self.checkpoint_dir = checkpoint_dir
        self._vae: Any = None

    @property
    def vae(self) -> Any:
        """The program VAE (loaded on first use)."""
        if self._vae is None:
            from innatecoder.agents.latent.vae import load_vae

            self._vae = load_vae(self.weights)
        return self._vae

    def checkpointed_evaluations(self, env_or_id: EnvOrId, seed: int) -> int | None:
        """Curve points behind this run's checkpoint (``None``: none); see the harness."""
        return checkpointed_evaluations(self.checkpoint_dir, env_or_id, seed)

    def entropy_for(self, env_or_id: EnvOrId) -> float:
        """The entropy coefficient of a run (HPRL: 0.1 on OneStroke, else 0.05)."""
        if self.ent_coef is not None:
            return float(self.ent_coef)
        try:
            task = karel_task_of(env_or_id)
        except ValueError:
            task = ""
        return 0.1 if task == "OneStroke" else 0.05

    def _meta_env(self, env_id: str) -> ProgramCompositionEnv:
        inner = make_env(env_id, self.make_kwargs)
        return ProgramCompositionEnv(
            inner, self.vae, self.max_programs, DEFAULT_MAX_EPISODE_STEPS
        )

    def learn(
        self,
        env_or_id: EnvOrId,
        budget: BudgetLike,
        seed: int = 0,
        callback: CallbackLike = None,
    ) -> HPRLPolicy:
        """Train the meta-policy within ``budget``; return it as a suite policy.

        Args:
            env_or_id: A Karel env id.
            budget: Episodes, steps, seconds, or evaluations (16 episodes each).
            seed: Seeds the model, the envs and SB3's sampling.
            callback: Receives ``on_start``/``on_evaluation``/``on_end`` records.
        """
        import stable_baselines3 as sb3
        import torch
        from stable_baselines3.common.env_util import make_vec_env
        from stable_baselines3.common.vec_env import DummyVecEnv

        if isinstance(env_or_id, gym.Env):
            raise TypeError(
                "HPRL-PPO trains in several copies of the env: pass an env id"
            )
        env_id = env_id_of(env_or_id)
        vae = self.vae
        venv = batched_decoding(
            make_vec_env(
                lambda: self._meta_env(env_id),
                n_envs=self.n_envs,
                seed=int(seed),
                vec_env_cls=DummyVecEnv,
            ),
            vae,
        )
        model = sb3.PPO(
            "CnnPolicy",
            venv,
            n_steps=self.n_steps,
            batch_size=self.n_envs * self.n_steps // self.n_minibatches,
            n_epochs=self.n_epochs,
            learning_rate=self.learning_rate,
            gamma=self.gamma,
            ent_coef=self.entropy_for(env_id),
            policy_kwargs={
                "features_extractor_class": small_grid_cnn(),
                "features_extractor_kwargs": {"features_dim": 64},
                "normalize_images": False,
                "net_arch": [64],
            },
            seed=int(seed),
            device="cpu",
            verbose=0,
        )
        score_envs = [self._meta_env(env_id) for _ in self.seeds]

        def decode(z: np.ndarray) -> list[Node]:
            return vae.decode(np.asarray(z, dtype=np.float32))

        def measure(m: Any) -> float:
            with torch.no_grad():
                return measure_vector(
                    m, score_envs, self.seeds, self.max_programs, prepare=decode
                )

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
            steps_of=lambda info: int(info.get("env_steps", 1)),
        )
        model = trainer.resume(model, lambda p: sb3.PPO.load(p, env=venv, device="cpu"))
        final = trainer.run(model)
        return HPRLPolicy(model, vae, self.max_programs, final)
