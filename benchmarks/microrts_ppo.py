"""PPO training speed on MicroRTS: GridnetPPO beside stock SB3 MultiDiscrete PPO.

For basesWorkers8x8 and basesWorkers16x16A with 1 and 8 envs, both against PassiveAI
(the cheapest bot, so the numbers are the learner's path), ``--threads`` torch threads
(1 by default):

* ``GridnetPPO`` (masked per-cell distribution, encoder-decoder CNN, own vec env),
  ``--steps`` env steps after one warm-up rollout and update; its time split into env
  stepping, rollout network calls and the PPO update;
* with ``--baseline DIR``, the same measurement of the GridnetPPO of another checkout
  of this repository (``git worktree add DIR <commit>``), run in a child process
  before each of ours, so a before/after pair shares the machine's load;
* stock SB3 ``PPO("MultiInputPolicy")`` on ``single_agent_env`` in a ``DummyVecEnv``
  (one ``Categorical`` per action dimension, no mask), ``--sb3-steps`` env steps: the
  9-50 steps/s reference of ``ecosystem-notes.md`` (0 skips it).

Rollout settings: 1 env n_steps 256, 8 envs n_steps 128 (SB3's stock model: 64 and
32, its runs are short); batch 256 (64), 4 epochs; GridnetPPO's other settings are its
defaults (``--channels 16,32,64`` pins the encoder's width instead of the map-sized
default). Each rate is given per wall-clock second and per CPU second of the process
(``time.process_time``), the second being the fairer figure on a shared machine; the
speed-ups compare CPU-second rates. Run:

    python benchmarks/microrts_ppo.py [--steps 4096] [--sb3-steps 256]
        [--maps basesWorkers8x8,basesWorkers16x16A] [--envs 1,8] [--threads 1]
        [--channels 16,32,64] [--baseline /tmp/base]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

N_STEPS = {1: 256, 8: 128}


def gridnet_rate(
    map_name: str, n_envs: int, steps: int, channels: tuple[int, ...] | None = None
) -> dict[str, float]:
    """Steps per wall and per CPU second of one ``learn`` call; where the time went."""
    from stable_baselines3.common.callbacks import BaseCallback

    from innatecoder.agents.gridnet_ppo import GridnetPPO

    n_steps = N_STEPS.get(n_envs, 128)
    kwargs = {} if channels is None else {"channels": channels}
    agent = GridnetPPO(
        n_envs=n_envs, n_steps=n_steps, batch_size=256, device="cpu", **kwargs
    )
    model = agent.build_model(map_name, seed=0)
    model.learn(total_timesteps=n_envs * n_steps)  # warm-up: one rollout and update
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
    model.learn(total_timesteps=steps, callback=Clock(), reset_num_timesteps=True)
    total = time.perf_counter() - t0
    return {
        "rate": model.num_timesteps / total,
        "cpu_rate": model.num_timesteps / (time.process_time() - c0),
        "env": env_time[0] / total,
        "net": (rollout[0] - env_time[0]) / total,
        "update": (total - rollout[0]) / total,
    }


def baseline_rate(
    checkout: Path, map_name: str, n_envs: int, steps: int, threads: int
) -> dict[str, float]:
    """:func:`gridnet_rate` of the GridnetPPO in another checkout, in a child process.

    Raises:
        ValueError: ``checkout`` is not a checkout of this repository.
        RuntimeError: The child failed (its error output is in the message).
    """
    if not (checkout / "agents" / "gridnet_ppo").is_dir():
        raise ValueError(f"--baseline {checkout} has no agents/gridnet_ppo folder")
    with tempfile.TemporaryDirectory() as tmp:
        pkg = Path(tmp) / "innatecoder"
        pkg.mkdir()
        for part in ("agents", "envs", "dsl"):
            (pkg / part).symlink_to(checkout.resolve() / part)
        env = dict(os.environ, PYTHONPATH=tmp)
        cmd = [sys.executable, __file__, "--child", map_name, str(n_envs), str(steps)]
        cmd += ["--threads", str(threads)]
        done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"baseline run failed:\n{done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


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


def _cell(r: dict[str, float]) -> str:
    return f"{r['rate']:,.0f} ({r['cpu_rate']:,.0f})"


def main() -> None:
    """Run the table (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=4096, help="GridnetPPO env steps")
    p.add_argument("--sb3-steps", type=int, default=256, help="stock SB3 env steps")
    p.add_argument("--maps", default="basesWorkers8x8,basesWorkers16x16A")
    p.add_argument("--envs", default="1,8")
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--channels", help="pin GridnetPPO's encoder, e.g. 16,32,64")
    p.add_argument("--baseline", type=Path, help="another checkout to time first")
    p.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.threads < 1:
        p.error(f"--threads must be at least 1, got {args.threads}")
    import torch

    torch.set_num_threads(args.threads)
    channels = None
    if args.channels:
        try:
            channels = tuple(int(c) for c in args.channels.split(","))
        except ValueError:
            p.error(f"--channels must be ints separated by commas, got {args.channels}")
    if args.child:  # one baseline measurement, printed as JSON
        map_name, n, steps = args.child
        print(json.dumps(gridnet_rate(map_name, int(n), int(steps))))
        return
    print(
        f"load average at start: {os.getloadavg()[0]:.1f} (2 cores), "
        f"{args.threads} torch thread(s)"
    )
    base = "baseline steps/s (per CPU s) | " if args.baseline else ""
    base_rule = "---|---|" if args.baseline else ""
    print(
        f"| map | envs | {base}GridnetPPO steps/s (per CPU s) | "
        f"{'speed-up vs baseline | ' if args.baseline else ''}"
        "env / rollout net / update "
        "| stock SB3 MultiDiscrete steps/s (per CPU s) | speed-up vs SB3 |"
    )
    print(f"|---|---|{base_rule}---|---|---|---|")
    nan = float("nan")
    for map_name in args.maps.split(","):
        for n in (int(x) for x in args.envs.split(",")):
            cells = []
            if args.baseline:
                b = baseline_rate(args.baseline, map_name, n, args.steps, args.threads)
                cells.append(_cell(b))
            g = gridnet_rate(map_name, n, args.steps, channels)
            cells.append(_cell(g))
            if args.baseline:
                cells.append(f"{g['cpu_rate'] / b['cpu_rate']:.2f}x")
            cells.append(f"{g['env']:.0%} / {g['net']:.0%} / {g['update']:.0%}")
            s, sc = (
                sb3_rate(map_name, n, args.sb3_steps) if args.sb3_steps else (nan, nan)
            )
            cells += [f"{s:,.1f} ({sc:,.1f})", f"{g['cpu_rate'] / sc:.1f}x"]
            print(f"| {map_name} | {n} | " + " | ".join(cells) + " |", flush=True)
    print(f"load average at end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
