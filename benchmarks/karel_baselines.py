"""Speed of the latent and deep-RL baselines, each beside its reference point.

1. PPO env steps/s on Harvester (8x8) and CleanHouse (14x22) with 1 and 8 envs: this
   suite's ``PPO`` (SmallGridCNN) against stock SB3 PPO with an ``MlpPolicy`` on the
   same env and the same rollout settings (1 env: SB3's defaults; 8 envs: n_steps 256,
   batch 256, 4 epochs; the project's anchor is about 1.2k and 7.5k steps/s).
2. CEM decodes+evaluations/s against SHC evaluations/s on the same task, with the
   share of CEM's time spent decoding.
3. The VAE's batched decoding throughput (programs/s) by batch size.
4. Learning: PPO's greedy score on Harvester's 16 evaluation seeds at its first and
   best curve point within ``--learn-steps`` env steps.

One torch thread (two are slow and erratic on the 2-core machine). Run:

    python benchmarks/karel_baselines.py [--steps 16384] [--evaluations 300]
        [--learn-steps 60000]
"""

from __future__ import annotations

import argparse
import time

import torch

import innatecoder.envs  # noqa: F401  (registers the Karel ids)
from innatecoder.agents import CEM, PPO, SHC
from innatecoder.agents.evaluation import make_env
from innatecoder.agents.latent import load_vae

SETTINGS = {
    1: {"n_steps": 2048, "batch_size": 64, "n_epochs": 10},
    8: {"n_steps": 256, "batch_size": 256, "n_epochs": 4},
}


def ppo_rate(env_id: str, n_envs: int, steps: int, mlp: bool) -> float:
    """Env steps/s of one PPO ``learn`` call (model built outside the clock)."""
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
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    return model.num_timesteps / (time.perf_counter() - t0)


def search_rates(env_id: str, evaluations: int) -> tuple[float, float, float]:
    """(CEM evaluations/s with decoding, CEM decode share, SHC evaluations/s)."""
    agent = CEM(target_return=None)
    vae = agent.vae
    spent = [0.0]
    decode = vae.decode

    def timed(*args, **kwargs):
        t = time.perf_counter()
        try:
            return decode(*args, **kwargs)
        finally:
            spent[0] += time.perf_counter() - t

    vae.decode = timed  # type: ignore[method-assign]
    t0 = time.perf_counter()
    cem = agent.learn(env_id, budget=evaluations, seed=0)
    cem_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    shc = SHC(target_return=None).learn(env_id, budget=evaluations, seed=0)
    shc_s = time.perf_counter() - t0
    return (
        cem.final.evaluations / cem_s,
        spent[0] / cem_s,
        shc.final.evaluations / shc_s,
    )


def decode_rate(batch: int, repeats: int) -> float:
    """Programs/s of greedy constrained decoding of random latents."""
    vae = load_vae()
    g = torch.Generator().manual_seed(0)
    z = [torch.randn(batch, vae.config.latent, generator=g) for _ in range(repeats)]
    t0 = time.perf_counter()
    for v in z:
        vae.decode(v)
    return batch * repeats / (time.perf_counter() - t0)


def ppo_learning(env_id: str, steps: int) -> tuple[float, float, int]:
    """(first curve point's score, best score, steps) of one PPO run."""
    points = []
    agent = PPO(eval_interval=max(2048, steps // 10), target_return=None)
    policy = agent.learn(env_id, f"{steps} steps", seed=0, callback=points.append)
    return points[0].last_return, policy.mean_return, policy.final.steps


def main() -> None:
    """Print the three tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=16_384, help="PPO env steps")
    parser.add_argument("--evaluations", type=int, default=300, help="CEM/SHC budget")
    parser.add_argument("--learn-steps", type=int, default=60_000, help="PPO run")
    args = parser.parse_args()
    torch.set_num_threads(1)

    print("PPO env steps/s (DummyVecEnv, 1 torch thread)")
    print(f"{'task':12s} {'envs':>4s} {'PPO SmallGridCNN':>17s} {'SB3 MlpPolicy':>14s}")
    for task in ("Harvester", "CleanHouse"):
        env_id = f"Karel-{task}-v0"
        for n in (1, 8):
            ours = ppo_rate(env_id, n, args.steps, mlp=False)
            stock = ppo_rate(env_id, n, args.steps, mlp=True)
            print(f"{task:12s} {n:4d} {ours:17,.0f} {stock:14,.0f}")

    print("\nSearch evaluations/s (16 episodes each), Harvester")
    cem, share, shc = search_rates("Karel-Harvester-v0", args.evaluations)
    print(
        f"CEM decode+evaluate {cem:8.1f}/s  (decoding {100 * share:.0f}% of the time)"
    )
    print(f"SHC evaluate        {shc:8.1f}/s")

    print("\nVAE greedy constrained decoding, programs/s")
    for batch, repeats in ((1, 64), (32, 8), (256, 2)):
        print(f"batch {batch:4d}: {decode_rate(batch, repeats):8.0f}")

    first, best, steps = ppo_learning("Karel-Harvester-v0", args.learn_steps)
    print(
        f"\nPPO learning, Harvester: score {first:.3f} at the first curve point, "
        f"best {best:.3f} within {steps:,} env steps"
    )


if __name__ == "__main__":
    main()
