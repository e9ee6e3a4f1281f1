"""A learning curve of GridnetPPO: win rates against scripted bots by env steps.

``python -m innatecoder.agents.gridnet_ppo.curve --out runs/ppo-curve --steps 200000``
trains (resumable: the checkpoints live in ``--out``) and, every ``--every`` steps,
plays ``--games`` games of the current policy (sampled, both sides in turn) against
each ``--eval`` bot, batched through :class:`~.vec_env.GridnetVecEnv`. ``curve.csv``
and ``curve.png`` in ``--out`` are rewritten after each point, so a run cut short still
leaves its curve (``seconds`` is training time, evaluation games not counted).
"""

from __future__ import annotations

import argparse
import csv
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .agent import GridnetPPO
from .policy import GridnetPolicy
from .vec_env import GridnetVecEnv

__all__ = ["win_rate", "main"]


def win_rate(
    policy: GridnetPolicy,
    map_name: str,
    opponent: str,
    games: int,
    seed: int = 0,
    max_steps: int = 100_000,
    **env_kwargs: object,
) -> tuple[float, float]:
    """Win rate and mean result (+1/-1/0) of ``games`` games against ``opponent``.

    The games run side by side (one batched network call per step); the learner
    takes player 0 and player 1 in turn.
    """
    venv = GridnetVecEnv(map_name, games, opponent, seed=seed, **env_kwargs)
    obs = venv.reset()
    results: list[float | None] = [None] * games
    for _ in range(max_steps):
        actions = policy.act_batch(obs["planes"], obs["mask"])
        venv.step_async(actions)
        obs, _, dones, infos = venv.step_wait()
        for i in np.flatnonzero(dones):
            if results[i] is None:
                results[i] = float(infos[i]["outcome"])
        if all(r is not None for r in results):
            break
    done = [r for r in results if r is not None]
    if not done:
        return float("nan"), float("nan")
    return sum(r > 0 for r in done) / len(done), float(np.mean(done))


def _plot(rows: list[dict[str, str]], bots: Sequence[str], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    steps = [int(r["steps"]) for r in rows]
    for b in bots:
        ax.plot(steps, [float(r[f"win_{b}"]) for r in rows], marker="o", label=b)
    ax.set_xlabel("env steps")
    ax.set_ylabel("win rate")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title("GridnetPPO win rate by training steps")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the curve (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, type=Path, help="run folder (resumable)")
    p.add_argument(
        "--map", default="basesWorkers8x8", help="map name (default %(default)s)"
    )
    p.add_argument("--steps", type=int, default=200_000, help="total env steps")
    p.add_argument("--every", type=int, default=20_000, help="steps between points")
    p.add_argument("--games", type=int, default=8, help="games per bot per point")
    p.add_argument(
        "--train", default="PassiveAI,RandomBiasedAI", help="training opponents"
    )
    p.add_argument("--eval", default="PassiveAI,WorkerRush", help="evaluation bots")
    p.add_argument("--reward", default="shaped", choices=("winloss", "shaped"))
    p.add_argument("--n-envs", type=int, default=8)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    if args.steps < 1 or args.every < 1 or args.games < 1:
        p.error("--steps, --every and --games must be positive")
    bots = [b for b in args.eval.split(",") if b]
    args.out.mkdir(parents=True, exist_ok=True)
    table = args.out / "curve.csv"
    rows: list[dict[str, str]] = []
    if table.is_file():
        with table.open() as f:
            rows = list(csv.DictReader(f))
    done = int(rows[-1]["steps"]) if rows else 0
    agent = GridnetPPO(
        opponent=[b for b in args.train.split(",") if b],
        n_envs=args.n_envs,
        reward=args.reward,
        eval_interval=args.every,
        checkpoint_dir=args.out / "checkpoint",
    )
    target = done
    while target < args.steps:
        target = min(args.steps, target + args.every)
        policy = agent.learn(args.map, target, seed=args.seed)
        steps = policy.final.steps
        spent = float(rows[-1]["seconds"]) if rows else 0.0
        row = {"steps": str(steps), "seconds": f"{spent + policy.final.seconds:.1f}"}
        for b in bots:
            rate, _ = win_rate(
                policy, args.map, b, args.games, seed=steps, decision_points=True
            )
            row[f"win_{b}"] = f"{rate:.3f}"
        rows.append(row)
        with table.open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(row))
            w.writeheader()
            w.writerows(rows)
        _plot(rows, bots, args.out / "curve.png")
        print(", ".join(f"{k}={v}" for k, v in row.items()), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
