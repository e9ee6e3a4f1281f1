"""Train the program VAE on programs sampled from the Karel DSL's own distribution.

Data: programs drawn with ``innatecoder.dsl.karel.sample_program`` under the search
limits (depth 4, sequence 6, 45 tokens), deduplicated, split into train and held-out
sets by a seeded shuffle. Loss: the grammar-masked token cross-entropy of the program
(teacher forcing) plus ``beta`` times the KL divergence to N(0, I), ``beta`` warmed up
linearly over the first epochs. LEAPS' two behaviour losses (program and latent
behaviour reconstruction on sampled start states) are not used: each needs the
decoded program and a learned policy rolled out on start states every step, which does
not fit an hour on two shared cores; the syntax loss alone is what the search needs
(any latent decodes to a valid program, and nearby latents to similar programs).

A checkpoint is written after each epoch; running again with the same folder resumes.
"""

from __future__ import annotations

import json
import random
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import torch

from innatecoder.agents.latent.vae import ProgramVAE, VAEConfig, save_vae

__all__ = [
    "HELD_OUT_SHIPPED",
    "TrainConfig",
    "sample_dataset",
    "reconstruction_accuracy",
    "train_vae",
]


#: Held-out programs written beside the weights (``held_out.txt``) for the tests.
HELD_OUT_SHIPPED = 500


@dataclass(frozen=True)
class TrainConfig:
    """How the VAE is trained.

    Args:
        programs: Distinct programs to collect (train and held-out together).
        max_draws: Give up collecting after this many samples.
        held_out: Fraction of the distinct programs kept out of training.
        epochs: Most passes over the training set.
        minutes: Stop after this much training time (checked after each epoch).
        batch_size: Programs per gradient step.
        lr: Adam learning rate.
        beta: Weight of the KL term after warm-up.
        warmup_epochs: Epochs over which ``beta`` rises from 0.
        seed: Seeds the data, the split, the initial weights and the batches.
    """

    programs: int = 50_000
    max_draws: int = 400_000
    held_out: float = 0.1
    epochs: int = 100
    minutes: float = 50.0
    batch_size: int = 256
    lr: float = 1e-3
    beta: float = 0.1
    warmup_epochs: int = 3
    seed: int = 0


def sample_dataset(n: int, max_draws: int, seed: int, config: VAEConfig) -> list[Any]:
    """Distinct random programs within the VAE's limits, in the order first drawn."""
    from innatecoder.dsl.karel import sample_program

    rng = random.Random(seed)
    seen: dict[str, Any] = {}
    for _ in range(max_draws):
        p = sample_program(
            rng, config.max_depth, config.max_sequence, config.max_tokens
        )
        if p.n_nodes <= config.max_length:
            seen.setdefault(p.canonical(), p)
            if len(seen) >= n:
                break
    return list(seen.values())


def _tensors(model: ProgramVAE, programs: list[Any]) -> list[tuple[list[int], list]]:
    return [model.codec.trace(p) for p in programs]


def _collate(
    model: ProgramVAE, items: list[tuple[list[int], list]]
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    tokens, lengths = model.batch([t for t, _ in items])
    limits = torch.zeros((*tokens.shape, 3), dtype=torch.long)
    limits[..., 0] = model.codec.root_key  # padding rows: any valid key
    for i, (_, lim) in enumerate(items):
        limits[i, : len(lim)] = torch.tensor(lim, dtype=torch.long)
    return tokens, lengths, limits


def _loss(
    model: ProgramVAE,
    batch: tuple[torch.Tensor, torch.Tensor, torch.Tensor],
    beta: float,
) -> tuple[torch.Tensor, float, float]:
    tokens, lengths, limits = batch
    mu, logvar = model.encode_tokens(tokens, lengths)
    z = mu + torch.randn_like(mu) * torch.exp(0.5 * logvar)
    logits = model.teacher_logits(z, tokens, limits)
    valid = tokens != model.codec.pad
    logp = torch.log_softmax(logits, dim=-1)
    target = tokens.clamp(max=model.codec.vocab_size - 1)
    nll = -logp.gather(2, target.unsqueeze(2)).squeeze(2)
    rec = torch.where(valid, nll, torch.zeros_like(nll)).sum(dim=1).mean()
    kl = (-0.5 * (1 + logvar - mu.pow(2) - logvar.exp()).sum(dim=1)).mean()
    return rec + beta * kl, float(rec.detach()), float(kl.detach())


def reconstruction_accuracy(
    model: ProgramVAE, programs: list[Any], batch_size: int = 512
) -> float:
    """Share of ``programs`` that decode back exactly from their posterior mean."""
    if not programs:
        raise ValueError("no programs to reconstruct")
    model.eval()
    hits = 0
    for i in range(0, len(programs), batch_size):
        chunk = programs[i : i + batch_size]
        decoded = model.decode(model.encode(chunk))
        hits += sum(a == b for a, b in zip(chunk, decoded, strict=True))
    return hits / len(programs)


def _fixed(train: dict[str, Any]) -> dict[str, Any]:
    """The settings a resumed run must share (the time and epoch limits may change)."""
    return {k: v for k, v in train.items() if k not in ("epochs", "minutes")}


def train_vae(
    out: str | Path,
    train: TrainConfig | None = None,
    model_config: VAEConfig | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """Train (or resume training) a VAE into ``out``; return the training record.

    Writes ``out/checkpoint.pt`` after each epoch, then ``out/vae.pt`` (the weights),
    ``out/vae.json`` (configs, data sizes, held-out reconstruction accuracy) and
    ``out/held_out.txt`` (the first held-out programs, LEAPS syntax, one a line).
    """
    from tqdm import tqdm

    train = train or TrainConfig()
    model_config = model_config or VAEConfig()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ckpt_path = out / "checkpoint.pt"
    torch.manual_seed(train.seed)
    model = ProgramVAE(model_config)
    opt = torch.optim.Adam(model.parameters(), lr=train.lr)
    epoch, spent, history = 0, 0.0, []
    if ckpt_path.is_file():
        ckpt = torch.load(ckpt_path, map_location="cpu", weights_only=False)
        if _fixed(ckpt["train"]) != _fixed(asdict(train)) or ckpt["model"] != asdict(
            model_config
        ):
            raise ValueError(
                f"{ckpt_path} was written with other settings; use a new --out folder"
            )
        model.load_state_dict(ckpt["state_dict"])
        opt.load_state_dict(ckpt["optimizer"])
        epoch, spent, history = ckpt["epoch"], ckpt["seconds"], ckpt["history"]
        torch.set_rng_state(ckpt["torch_rng"])
    programs = sample_dataset(train.programs, train.max_draws, train.seed, model_config)
    order = list(range(len(programs)))
    random.Random(train.seed + 1).shuffle(order)
    n_held = max(1, int(len(programs) * train.held_out))
    held = [programs[i] for i in order[:n_held]]
    items = _tensors(model, [programs[i] for i in order[n_held:]])
    batches_per_epoch = -(-len(items) // train.batch_size)
    while epoch < train.epochs and spent < train.minutes * 60:
        t0 = time.perf_counter()
        model.train()
        rng = random.Random(train.seed * 1_000_003 + epoch)
        idx = list(range(len(items)))
        rng.shuffle(idx)
        # Batches of similar length (padding wastes most of a GRU step otherwise).
        chunk = train.batch_size * 32
        batches = []
        for s in range(0, len(idx), chunk):
            part = sorted(idx[s : s + chunk], key=lambda i: len(items[i][0]))
            batches += [
                part[j : j + train.batch_size]
                for j in range(0, len(part), train.batch_size)
            ]
        rng.shuffle(batches)
        beta = train.beta * min(1.0, (epoch + 1) / max(1, train.warmup_epochs))
        rec_sum = kl_sum = 0.0
        bar = tqdm(
            batches,
            desc=f"epoch {epoch + 1}/{train.epochs}",
            total=batches_per_epoch,
            disable=not progress,
            leave=False,
        )
        for b in bar:
            loss, rec, kl = _loss(model, _collate(model, [items[i] for i in b]), beta)
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 5.0)
            opt.step()
            rec_sum += rec
            kl_sum += kl
            bar.set_postfix(rec=f"{rec:.3f}", kl=f"{kl:.1f}")
        epoch += 1
        spent += time.perf_counter() - t0
        history.append(
            {
                "epoch": epoch,
                "rec": rec_sum / len(batches),
                "kl": kl_sum / len(batches),
                "beta": beta,
                "seconds": round(spent, 1),
            }
        )
        torch.save(
            {
                "train": asdict(train),
                "model": asdict(model_config),
                "state_dict": model.state_dict(),
                "optimizer": opt.state_dict(),
                "epoch": epoch,
                "seconds": spent,
                "history": history,
                "torch_rng": torch.get_rng_state(),
            },
            ckpt_path,
        )
        if progress:
            tqdm.write(
                f"epoch {epoch}: rec {history[-1]['rec']:.3f} "
                f"kl {history[-1]['kl']:.1f} ({spent / 60:.1f} min)"
            )
    accuracy = reconstruction_accuracy(model, held)
    record = {
        "model": asdict(model_config),
        "train": asdict(train),
        "programs": len(programs),
        "train_programs": len(items),
        "held_out_programs": len(held),
        "held_out_reconstruction_accuracy": accuracy,
        "epochs": epoch,
        "train_seconds": round(spent, 1),
        "losses": "masked token cross-entropy + beta * KL (no behaviour losses)",
        "history": history,
    }
    save_vae(model, out / "vae.pt")
    held_text = "".join(p.to_leaps() + "\n" for p in held[:HELD_OUT_SHIPPED])
    (out / "held_out.txt").write_text(held_text)
    (out / "vae.json").write_text(json.dumps(record, indent=2) + "\n")
    return record
