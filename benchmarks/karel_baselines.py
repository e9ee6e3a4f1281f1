"""Speed of the latent and deep-RL baselines, each beside its reference point.

1. PPO env steps/s on Harvester (8x8) and CleanHouse (14x22) with 1 and 8 envs: this
   suite's ``PPO`` (SmallGridCNN) against stock SB3 PPO with an ``MlpPolicy`` on the
   same env and the same rollout settings (1 env: SB3's defaults; 8 envs: n_steps 256,
   batch 256, 4 epochs; the project's anchor is about 1.2k and 7.5k steps/s).
2. CEM decodes+evaluations/s against SHC evaluations/s on the same task, with the
   share of CEM's time spent decoding, once with the plain per-token decoder
   (``decode_stepwise``, the decoder before batching) and once with ``decode``; with
   ``--weights``, once per weights file, all with ``decode`` (e.g. the shipped model
   beside an earlier or larger one).
3. The VAE's decoding throughput (programs/s) by batch size, both decoders (with
   ``--weights``: ``decode`` for each file).
4. Learning: PPO's greedy score on Harvester's 16 evaluation seeds at its first and
   best curve point within ``--learn-steps`` env steps.
5. HPRL-PPO's rollout side: meta-steps/s of its 16 composition envs on latents drawn
   as its initial policy draws them, each env decoding its own latent against one
   batched decode per step (``batched_decoding``, what ``HPRLPPO`` uses).

Each rate is given per wall second and per CPU second of this process (the machine is
shared, so wall rates swing with the load; CPU rates much less). One torch thread (two
are slow and erratic on the 2-core machine). Run:

    python benchmarks/karel_baselines.py [--steps 16384] [--evaluations 300]
        [--learn-steps 60000] [--meta-steps 3200] [--parts ppo,search,decode,learn,hprl]
        [--weights shipped,OTHER.pt]
"""

from __future__ import annotations

import argparse
import time
from typing import Any, NamedTuple

import numpy as np
import torch

import innatecoder.envs  # noqa: F401  (registers the Karel ids)
from innatecoder.agents import CEM, PPO, SHC
from innatecoder.agents.evaluation import make_env
from innatecoder.agents.latent import load_vae

SETTINGS = {
    1: {"n_steps": 2048, "batch_size": 64, "n_epochs": 10},
    8: {"n_steps": 256, "batch_size": 256, "n_epochs": 4},
}


def ppo_rate(env_id: str, n_envs: int, steps: int, mlp: bool) -> tuple[float, float]:
    """Env steps per wall and per CPU second of one PPO ``learn`` (model built before)."""
    import stable_baselines3 as sb3
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv

    cfg = SETTINGS[n_envs]
    if mlp:
        venv = make_vec_env(
            lambda: make_env(env_id), n_envs=n_envs, seed=0, vec_env_cls=DummyVecEnv
        )
        model = sb3.PPO("MlpPolicy", venv, seed=0, device="cpu", **cfg)
    else:
        model = PPO(n_envs=n_envs, **cfg).build_model(env_id, seed=0)
    t0, c0 = time.perf_counter(), time.process_time()
    model.learn(total_timesteps=steps)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return model.num_timesteps / wall, model.num_timesteps / cpu


def _weights(name: str) -> str | None:
    """``"shipped"`` -> ``None`` (the package's weights), else the file's path."""
    return None if name == "shipped" else name


class SearchRates(NamedTuple):
    """One CEM run's speed figures (CPU figures are of this process)."""

    wall_rate: float  # evaluations per wall second
    cpu_rate: float  # evaluations per CPU second
    wall_share: float  # share of wall time spent decoding
    cpu_share: float  # share of CPU time spent decoding
    decodes_per_eval: float  # decoded vectors per (new-program) evaluation
    us_per_decode: float  # CPU microseconds per decoded vector
    us_per_eval: float  # CPU microseconds per evaluation, decoding left out

    @property
    def share_one_to_one(self) -> float:
        """Decoding's CPU share if each decoded vector cost one evaluation.

        The reference evaluates every decoded vector; this suite's CEM evaluates a
        program text once and a repeat costs a decode only, so a collapsed population
        decodes many vectors per evaluation. This share sets one decode beside one
        evaluation: what decoding costs against the work it feeds.
        """
        return self.us_per_decode / (self.us_per_decode + self.us_per_eval)


def search_rates(
    env_id: str, evaluations: int, stepwise: bool = False, weights: str = "shipped"
) -> SearchRates:
    """Speed of one CEM run (seed 0) with the given decoder.

    ``stepwise`` decodes with ``decode_stepwise`` (the plain per-token loop, the
    decoder before batching) instead of ``decode``; both write the same programs.
    ``weights`` is a VAE weights file or ``"shipped"``.
    """
    agent = CEM(target_return=None, weights=_weights(weights))
    vae = agent.vae
    spent = [0.0, 0.0, 0]
    decode = vae.decode_stepwise if stepwise else vae.decode

    def timed(z, *args, **kwargs):
        t, c = time.perf_counter(), time.process_time()
        try:
            return decode(z, *args, **kwargs)
        finally:
            spent[0] += time.perf_counter() - t
            spent[1] += time.process_time() - c
            spent[2] += len(z)

    vae.decode = timed  # type: ignore[method-assign]
    t0, c0 = time.perf_counter(), time.process_time()
    cem = agent.learn(env_id, budget=evaluations, seed=0)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    n = cem.final.evaluations
    return SearchRates(
        wall_rate=n / wall,
        cpu_rate=n / cpu,
        wall_share=spent[0] / wall,
        cpu_share=spent[1] / cpu,
        decodes_per_eval=spent[2] / n,
        us_per_decode=1e6 * spent[1] / max(1, spent[2]),
        us_per_eval=1e6 * (cpu - spent[1]) / n,
    )


def shc_rate(env_id: str, evaluations: int) -> tuple[float, float]:
    """SHC evaluations per wall and CPU second on the same task and budget."""
    t0, c0 = time.perf_counter(), time.process_time()
    shc = SHC(target_return=None).learn(env_id, budget=evaluations, seed=0)
    n = shc.final.evaluations
    return n / (time.perf_counter() - t0), n / (time.process_time() - c0)


def decode_rate(
    batch: int, repeats: int, stepwise: bool = False, weights: str = "shipped"
) -> tuple[float, float]:
    """Programs per wall and CPU second of greedy decoding of random latents.

    The tree cache is emptied before the timed decodes, so every tree is built.
    """
    vae = load_vae(_weights(weights))
    decode = vae.decode_stepwise if stepwise else vae.decode
    g = torch.Generator().manual_seed(0)
    z = [torch.randn(batch, vae.config.latent, generator=g) for _ in range(repeats)]
    decode(z[0])  # warm-up (weight tables)
    vae._programs.clear()
    t0, c0 = time.perf_counter(), time.process_time()
    for v in z:
        decode(v)
    n = batch * repeats
    return n / (time.perf_counter() - t0), n / (time.process_time() - c0)


def ppo_learning(env_id: str, steps: int) -> tuple[float, float, int]:
    """(first curve point's score, best score, steps) of one PPO run."""
    points = []
    agent = PPO(eval_interval=max(2048, steps // 10), target_return=None)
    policy = agent.learn(env_id, f"{steps} steps", seed=0, callback=points.append)
    return points[0].last_return, policy.mean_return, policy.final.steps


def main() -> None:
    """Print the tables of the parts asked for."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=16_384, help="PPO env steps")
    parser.add_argument("--evaluations", type=int, default=300, help="CEM/SHC budget")
    parser.add_argument("--learn-steps", type=int, default=60_000, help="PPO run")
    parser.add_argument(
        "--meta-steps", type=int, default=3200, help="HPRL meta-steps per figure"
    )
    parser.add_argument(
        "--parts",
        default="ppo,search,decode,learn,hprl",
        help="comma-separated subset of ppo,search,decode,learn,hprl",
    )
    parser.add_argument(
        "--weights",
        default=None,
        help="comma-separated VAE weights files ('shipped' for the package's) for the "
        "search and decode parts: one CEM / decode column each, instead of the "
        "stepwise-vs-batched columns",
    )
    args = parser.parse_args()
    parts = set(args.parts.split(","))
    unknown = parts - {"ppo", "search", "decode", "learn", "hprl"}
    if unknown:
        parser.error(f"unknown --parts {sorted(unknown)}")
    torch.set_num_threads(1)
    if "ppo" in parts:
        ppo_table(args.steps)
    columns = weights_columns(args.weights.split(",")) if args.weights else DECODERS
    if "search" in parts:
        search_table(args.evaluations, columns)
    if "decode" in parts:
        decode_table(columns)
    if "learn" in parts:
        first, best, steps = ppo_learning("Karel-Harvester-v0", args.learn_steps)
        print(
            f"\nPPO learning, Harvester: score {first:.3f} at the first curve point, "
            f"best {best:.3f} within {steps:,} env steps"
        )
    if "hprl" in parts:
        hprl_table(args.meta_steps)


def ppo_table(steps: int) -> None:
    """PPO env steps/s, ours beside stock SB3."""
    print("PPO env steps per wall second / per CPU second (DummyVecEnv, 1 thread)")
    print(f"{'task':12s} {'envs':>4s} {'PPO SmallGridCNN':>17s} {'SB3 MlpPolicy':>17s}")
    for task in ("Harvester", "CleanHouse"):
        env_id = f"Karel-{task}-v0"
        for n in (1, 8):
            ours = ppo_rate(env_id, n, steps, mlp=False)
            stock = ppo_rate(env_id, n, steps, mlp=True)
            print(
                f"{task:12s} {n:4d} {ours[0]:8,.0f} /{ours[1]:7,.0f} "
                f"{stock[0]:8,.0f} /{stock[1]:7,.0f}"
            )


#: A column of the search and decode tables: its label and the decoder it times
#: (``search_rates``/``decode_rate`` keyword arguments).
Column = tuple[str, dict[str, Any]]

#: Without ``--weights``: the decoder before batching beside ``decode``.
DECODERS: list[Column] = [("stepwise", {"stepwise": True}), ("batched", {})]


def weights_columns(weights: list[str]) -> list[Column]:
    """One ``decode`` column per weights file, labelled ``[i]``."""
    return [(f"[{i}]", {"weights": w}) for i, w in enumerate(weights)]


def _legend(columns: list[Column]) -> None:
    named = [f"{label} {kw['weights']}" for label, kw in columns if "weights" in kw]
    if named:
        print("Weights: " + "; ".join(named))


def search_table(evaluations: int, columns: list[Column]) -> None:
    """CEM with each column's decoder beside SHC, in one process."""
    print("\nSearch evaluations (16 episodes each) per wall second / per CPU second,")
    print("1 seed; (decode): CEM's share of wall / CPU time spent decoding;")
    print("d/e: decodes per evaluation; us/v: CPU microseconds per decoded vector;")
    print("us/e: CPU microseconds per evaluation, decoding left out; 1:1: decoding's")
    print("share if each decoded vector cost one evaluation (as in the reference).")
    _legend(columns)
    head = "".join(
        f" {'CEM ' + label:>13s} {'(decode)':>9s} {'d/e':>5s} {'us/v':>5s}"
        f" {'us/e':>5s} {'1:1':>4s}"
        for label, _ in columns
    )
    print(f"{'task':19s} {'SHC':>13s}{head}")
    for task in ("Harvester", "StairClimberSparse", "CleanHouse"):
        env_id = f"Karel-{task}-v0"
        shc = shc_rate(env_id, evaluations)
        row = f"{task:19s} {shc[0]:6.0f}/{shc[1]:6.0f}"
        for _, kwargs in columns:
            r = search_rates(env_id, evaluations, **kwargs)
            row += (
                f" {r.wall_rate:6.0f}/{r.cpu_rate:6.0f}"
                f" {100 * r.wall_share:3.0f}/{100 * r.cpu_share:3.0f}%"
                f" {r.decodes_per_eval:5.1f} {r.us_per_decode:5.0f}"
                f" {r.us_per_eval:5.0f} {100 * r.share_one_to_one:3.0f}%"
            )
        print(row)


def decode_table(columns: list[Column]) -> None:
    """Decoding throughput of each column's decoder by batch size."""
    print("\nVAE greedy constrained decoding, programs per wall / CPU second")
    _legend(columns)
    head = "".join(f" {label:>15s}" for label, _ in columns)
    print(f"{'batch':>5s}{head}")
    for batch, repeats in ((1, 64), (32, 8), (256, 2)):
        row = f"{batch:5d}"
        for _, kwargs in columns:
            r = decode_rate(batch, repeats, **kwargs)
            row += f" {r[0]:7.0f}/{r[1]:7.0f}"
        print(row)


def hprl_rate(task: str, meta_steps: int, batched: bool) -> tuple[float, float]:
    """Meta-steps per wall / CPU second of HPRL-PPO's 16 composition envs."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    from innatecoder.agents.hprl_ppo import ProgramCompositionEnv, batched_decoding

    vae = load_vae()
    env_id = f"Karel-{task}-v0"
    venv = DummyVecEnv(
        [lambda: ProgramCompositionEnv(make_env(env_id), vae) for _ in range(16)]
    )
    if batched:
        venv = batched_decoding(venv, vae)
    venv.seed(0)
    venv.reset()
    rng = np.random.default_rng(0)  # the initial policy: mean 0, std 1
    latents = rng.standard_normal((meta_steps // 16, 16, vae.config.latent))
    wall, cpu = time.perf_counter(), time.process_time()
    for z in latents.astype(np.float32):
        venv.step(np.clip(z, -3.0, 3.0))
    n = len(latents) * 16
    return n / (time.perf_counter() - wall), n / (time.process_time() - cpu)


def hprl_table(meta_steps: int) -> None:
    """HPRL-PPO rollouts, one decode per env beside one batched decode per step."""
    print("\nHPRL-PPO meta-steps (one program each) per wall / CPU second, 16 envs")
    print(f"{'task':19s} {'one by one':>15s} {'batched':>15s}")
    for task in ("Harvester", "StairClimberSparse", "CleanHouse"):
        old = hprl_rate(task, meta_steps, batched=False)
        new = hprl_rate(task, meta_steps, batched=True)
        print(f"{task:19s} {old[0]:7.0f}/{old[1]:7.0f} {new[0]:7.0f}/{new[1]:7.0f}")


if __name__ == "__main__":
    main()
