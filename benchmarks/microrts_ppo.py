"""PPO training speed on MicroRTS: GridnetPPO beside stock SB3 MultiDiscrete PPO.

For basesWorkers8x8 and basesWorkers16x16A with 1 and 8 envs, both against PassiveAI
(the cheapest bot, so the numbers are the learner's path), one torch thread:

* ``GridnetPPO`` (masked per-cell distribution, encoder-decoder CNN, own vec env),
  ``--steps`` env steps; its time split into env stepping, rollout network calls
  and the PPO update;
* stock SB3 ``PPO("MultiInputPolicy")`` on ``single_agent_env`` in a ``DummyVecEnv``
  (one ``Categorical`` per action dimension, no mask), ``--sb3-steps`` env steps: the
  9-50 steps/s reference of ``ecosystem-notes.md``.

Rollout settings: 1 env n_steps 256, 8 envs n_steps 128 (SB3's stock model: 64 and
32, its runs are short); batch 256 (64), 4 epochs. Each rate is given per wall-clock
second and per CPU second of the process (``time.process_time``), the second being the
fairer figure on a shared machine; the speed-up compares CPU-second rates. Run:

    python benchmarks/microrts_ppo.py [--steps 4096] [--sb3-steps 256]
        [--maps basesWorkers8x8,basesWorkers16x16A] [--envs 1,8]
"""

from __future__ import annotations

import argparse
import os
import time

import torch

from innatecoder.agents.gridnet_ppo import GridnetPPO

N_STEPS = {1: 256, 8: 128}


def gridnet_rate(map_name: str, n_envs: int, steps: int) -> dict[str, float]:
    """Steps per wall and per CPU second of one ``learn`` call; where the time went."""
    from stable_baselines3.common.callbacks import BaseCallback

    agent = GridnetPPO(
        n_envs=n_envs, n_steps=N_STEPS[n_envs], batch_size=256, device="cpu"
    )
    model = agent.build_model(map_name, seed=0)
    venv = model.get_env()
    env_time = [0.0]
    inner = venv.step_wait

    def timed_step_wait():
        t = time.perf_counter()
        out = inner()
        env_time[0] += time.perf_counter() - t
        return out

    venv.step_wait = timed_step_wait  # type: ignore[method-assign]
    rollout = [0.0]

    class Clock(BaseCallback):
        def _on_rollout_start(self) -> None:
            self.t = time.perf_counter()

        def _on_rollout_end(self) -> None:
            rollout[0] += time.perf_counter() - self.t

        def _on_step(self) -> bool:
            return True

    t0, c0 = time.perf_counter(), time.process_time()
    model.learn(total_timesteps=steps, callback=Clock())
    total = time.perf_counter() - t0
    return {
        "rate": model.num_timesteps / total,
        "cpu_rate": model.num_timesteps / (time.process_time() - c0),
        "env": env_time[0] / total,
        "net": (rollout[0] - env_time[0]) / total,
        "update": (total - rollout[0]) / total,
    }


def sb3_rate(map_name: str, n_envs: int, steps: int) -> tuple[float, float]:
    """Steps per wall and per CPU second of stock SB3 PPO (MultiDiscrete, no mask)."""
    import stable_baselines3 as sb3
    from stable_baselines3.common.vec_env import DummyVecEnv

    from innatecoder.envs import microrts

    def build():
        return microrts.single_agent_env(
            "PassiveAI", map_name=map_name, info_state=False
        )

    venv = DummyVecEnv([build] * n_envs)
    model = sb3.PPO(
        "MultiInputPolicy",
        venv,
        n_steps=64 if n_envs == 1 else 32,
        batch_size=64,
        n_epochs=4,
        seed=0,
        device="cpu",
        verbose=0,
    )
    t0, c0 = time.perf_counter(), time.process_time()
    model.learn(total_timesteps=steps)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return model.num_timesteps / wall, model.num_timesteps / cpu


def main() -> None:
    """Run the table (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=4096, help="GridnetPPO env steps")
    p.add_argument("--sb3-steps", type=int, default=256, help="stock SB3 env steps")
    p.add_argument("--maps", default="basesWorkers8x8,basesWorkers16x16A")
    p.add_argument("--envs", default="1,8")
    args = p.parse_args()
    torch.set_num_threads(1)
    print(f"load average at start: {os.getloadavg()[0]:.1f} (2 cores)")
    print(
        "| map | envs | GridnetPPO steps/s (per CPU s) | env / rollout net / update "
        "| stock SB3 MultiDiscrete steps/s (per CPU s) | speed-up |"
    )
    print("|---|---|---|---|---|---|")
    for map_name in args.maps.split(","):
        for n in (int(x) for x in args.envs.split(",")):
            g = gridnet_rate(map_name, n, args.steps)
            nan = float("nan")
            s, sc = (
                sb3_rate(map_name, n, args.sb3_steps) if args.sb3_steps else (nan, nan)
            )
            print(
                f"| {map_name} | {n} | {g['rate']:,.0f} ({g['cpu_rate']:,.0f}) | "
                f"{g['env']:.0%} / {g['net']:.0%} / {g['update']:.0%} | "
                f"{s:,.1f} ({sc:,.1f}) | {g['cpu_rate'] / sc:.1f}x |",
                flush=True,
            )
    print(f"load average at end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
