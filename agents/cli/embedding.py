"""``innatecoder karel train-embedding``: train the program VAE the latent agents use."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

__all__ = ["add_train_embedding_parser"]


def add_train_embedding_parser(sub: Any) -> None:
    """Attach ``train-embedding`` to the ``karel`` sub-command group."""
    p = sub.add_parser(
        "train-embedding",
        help="train the LEAPS-style program VAE (CEM, CEBS and HPRL-PPO search its latent space)",
        description="Train the program VAE on programs sampled from the Karel DSL. "
        "A checkpoint is written after each epoch; rerun with the same --out to resume. "
        "Writes OUT/vae.pt and OUT/vae.json (configs and held-out reconstruction accuracy).",
    )
    p.add_argument("--out", required=True, help="folder for checkpoints and weights")
    p.add_argument("--seed", type=int, default=0, help="seeds data, split and weights")
    p.add_argument("--minutes", type=float, default=50.0, help="training time limit")
    p.add_argument("--epochs", type=int, default=100, help="most passes over the data")
    p.add_argument("--programs", type=int, default=50_000, help="distinct programs")
    p.add_argument("--latent", type=int, default=256, help="latent size")
    p.add_argument(
        "--hidden", type=int, default=128, help="GRU hidden size (LEAPS 256)"
    )
    p.add_argument("--batch-size", type=int, default=256, help="programs per step")
    p.add_argument("--beta", type=float, default=0.1, help="KL weight")
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    p.set_defaults(handler=_train)


def _train(args: argparse.Namespace) -> int:
    import torch

    from innatecoder.agents.latent.training import TrainConfig, train_vae
    from innatecoder.agents.latent.vae import VAEConfig

    for name in ("minutes", "epochs", "programs", "latent", "hidden", "batch_size"):
        if getattr(args, name) <= 0:
            raise SystemExit(f"error: --{name.replace('_', '-')} must be positive")
    torch.set_num_threads(max(1, args.threads))
    train = TrainConfig(
        programs=args.programs,
        epochs=args.epochs,
        minutes=args.minutes,
        batch_size=args.batch_size,
        beta=args.beta,
        seed=args.seed,
    )
    model = VAEConfig(latent=args.latent, hidden=args.hidden)
    try:
        record = train_vae(args.out, train, model, progress=not args.no_progress)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    summary = {k: v for k, v in record.items() if k != "history"}
    print(json.dumps(summary, indent=2))
    return 0
