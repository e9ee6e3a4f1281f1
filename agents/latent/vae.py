"""A LEAPS-style program VAE: GRU encoder and grammar-masked GRU decoder over programs.

Paper: Trivedi et al., "Learning to Synthesize Programs as Interpretable and
Generalizable Policies" (LEAPS), NeurIPS 2021. As there: a recurrent encoder reads the
program's tokens into a Gaussian posterior over a latent vector (256 by default), and a
recurrent decoder, fed the latent at every step, writes the program back (GRUs of 128
here, LEAPS' are 256). Here every decoder step is masked by
:class:`~innatecoder.agents.latent.codec.ProgramCodec`, so any latent vector decodes to
a valid program within the search limits.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from innatecoder.agents.latent.codec import ProgramCodec
from innatecoder.dsl.ast import Node
from innatecoder.dsl.karel.sampling import MAX_DEPTH, MAX_SEQUENCE, MAX_TOKENS

__all__ = ["VAEConfig", "ProgramVAE", "WeightsError", "load_vae", "save_vae"]

#: Distinct decoded token sequences whose trees ``ProgramVAE.program_of`` keeps.
PROGRAM_CACHE_SIZE = 100_000


class WeightsError(RuntimeError):
    """A weights file is missing, unreadable or does not fit the model."""


@dataclass(frozen=True)
class VAEConfig:
    """Shape of the model and the limits of the programs it writes.

    Args:
        latent: Size of the latent vector (LEAPS 256).
        hidden: GRU hidden size (LEAPS 256; 128 here, the shipped model's: it decodes
            about twice as fast and reconstructs more held-out programs after the same
            hour of training).
        embed: Token embedding size.
        max_depth: Depth cap of decoded programs (reference 4).
        max_sequence: Sequence cap of decoded programs (reference 6).
        max_tokens: LEAPS token cap of decoded programs (reference 45).
        max_length: Most syntax-tree nodes in a decoded program.
    """

    latent: int = 256
    hidden: int = 128
    embed: int = 32
    max_depth: int = MAX_DEPTH
    max_sequence: int = MAX_SEQUENCE
    max_tokens: int = MAX_TOKENS
    max_length: int = 64


class ProgramVAE(nn.Module):
    """Encoder q(z | program) and grammar-masked decoder p(program | z).

    Args:
        config: Sizes and limits.
    """

    def __init__(self, config: VAEConfig | None = None) -> None:
        super().__init__()
        from innatecoder.dsl.karel import KAREL_GRAMMAR

        config = config or VAEConfig()
        self.config = config
        self.codec = ProgramCodec(
            KAREL_GRAMMAR,
            config.max_depth,
            config.max_sequence,
            config.max_tokens,
            config.max_length,
        )
        v = self.codec.vocab_size
        self.embedding = nn.Embedding(v + 2, config.embed, padding_idx=self.codec.pad)
        self.encoder = nn.GRU(config.embed, config.hidden, batch_first=True)
        self.to_mu = nn.Linear(config.hidden, config.latent)
        self.to_logvar = nn.Linear(config.hidden, config.latent)
        self.from_z = nn.Linear(config.latent, config.hidden)
        self.decoder = nn.GRU(
            config.embed + config.latent, config.hidden, batch_first=True
        )
        self.out = nn.Linear(config.hidden, v)
        self.register_buffer(
            "slot_masks", torch.from_numpy(self.codec.slot_masks), persistent=False
        )
        self.register_buffer(
            "token_cost", torch.from_numpy(self.codec.token_cost), persistent=False
        )
        self.register_buffer(
            "n_slots", torch.from_numpy(self.codec.n_slots), persistent=False
        )
        # The step masks as 0/-inf rows added to the logits (BatchDecodeState).
        self._mask_bias = np.where(self.codec.step_masks, 0.0, -np.inf).astype(
            np.float32
        )
        self._programs: dict[tuple[int, ...], Node] = {}
        self._tables: tuple[Any, ...] | None = None

    # -- encoder ---------------------------------------------------------------------
    def encode_tokens(
        self, tokens: torch.Tensor, lengths: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Posterior mean and log-variance for padded token batches ``(B, L)``."""
        packed = nn.utils.rnn.pack_padded_sequence(
            self.embedding(tokens),
            lengths.cpu(),
            batch_first=True,
            enforce_sorted=False,
        )
        _, h = self.encoder(packed)
        h = h[-1]
        return self.to_mu(h), self.to_logvar(h)

    def encode(self, programs: Sequence[Node]) -> torch.Tensor:
        """Posterior means of ``programs`` (the latent CEM starts from)."""
        tokens, lengths = self.batch([self.codec.encode(p) for p in programs])
        with torch.no_grad():
            mu, _ = self.encode_tokens(tokens, lengths)
        return mu

    def batch(self, seqs: Sequence[Sequence[int]]) -> tuple[torch.Tensor, torch.Tensor]:
        """Pad token sequences into ``(B, L)`` with their lengths."""
        lengths = torch.tensor([len(s) for s in seqs], dtype=torch.long)
        out = torch.full(
            (len(seqs), int(lengths.max())), self.codec.pad, dtype=torch.long
        )
        for i, s in enumerate(seqs):
            out[i, : len(s)] = torch.as_tensor(s, dtype=torch.long)
        return out, lengths

    # -- decoder ---------------------------------------------------------------------
    def masks(self, limits: torch.Tensor) -> torch.Tensor:
        """Allowed productions ``(..., V)`` from mask inputs ``(..., 3)``.

        ``limits[..., 0]`` is the slot key, ``[..., 1]`` the tokens left and
        ``[..., 2]`` the length left (see ``DecodeState.limits``).
        """
        mask = self.slot_masks[limits[..., 0]]
        mask = mask & (self.token_cost <= limits[..., 1:2])
        return mask & (self.n_slots <= limits[..., 2:3])

    def teacher_logits(
        self, z: torch.Tensor, tokens: torch.Tensor, limits: torch.Tensor
    ) -> torch.Tensor:
        """Masked decoder logits ``(B, L, V)`` for the given targets (teacher forcing)."""
        b, length = tokens.shape
        prev = torch.full((b, 1), self.codec.bos, dtype=torch.long, device=z.device)
        prev = torch.cat([prev, tokens[:, :-1]], dim=1)
        inputs = torch.cat(
            [self.embedding(prev), z.unsqueeze(1).expand(b, length, z.shape[1])], dim=2
        )
        h0 = torch.tanh(self.from_z(z)).unsqueeze(0)
        out, _ = self.decoder(inputs, h0)
        logits = self.out(out)
        return logits.masked_fill(~self.masks(limits), float("-inf"))

    def _check_latents(self, z: torch.Tensor | np.ndarray) -> torch.Tensor:
        z = torch.as_tensor(z, dtype=torch.float32)
        if z.dim() == 1:
            z = z.unsqueeze(0)
        if z.dim() != 2 or z.shape[1] != self.config.latent:
            raise ValueError(
                f"latent vectors must have shape (B, {self.config.latent}), "
                f"got {tuple(z.shape)}"
            )
        return z

    def program_of(self, tokens: Sequence[int]) -> Node:
        """The tree of a decoded token sequence, built once per distinct sequence.

        Many latent vectors decode to the same program (CEM's late generations are
        mostly repeats), so the trees are cached; a tree is immutable and caches its
        canonical text, so the evaluator's key is computed once too.
        """
        key = tuple(tokens)
        program = self._programs.get(key)
        if program is None:
            if len(self._programs) >= PROGRAM_CACHE_SIZE:
                del self._programs[next(iter(self._programs))]
            program = self._programs[key] = self.codec.decode(key, check=False)
        return program

    def _decoder_tables(self) -> tuple[Any, ...]:
        """The decoder's weights in the form ``decode`` steps with, kept until they change.

        ``(token_in, w_z, b_z, w_h, b_h)``: the input projection of each token (a
        table), the latent's input projection beside ``from_z`` (one product per
        program), and the recurrent weights beside the output layer (one product per
        step: the hidden state that gives a step's logits also feeds the next step).
        The key is each parameter's identity and in-place version counter, so an
        optimiser step (training evaluates with ``decode``) rebuilds the tables.
        """
        gru = self.decoder
        params = (
            self.embedding.weight,
            *gru.parameters(),
            *self.from_z.parameters(),
            *self.out.parameters(),
        )
        key = tuple((id(p), p._version) for p in params)
        if self._tables is None or self._tables[0] != key:
            e = self.config.embed
            w_ih = gru.weight_ih_l0.detach()
            self._tables = (
                key,
                (self.embedding.weight.detach() @ w_ih[:, :e].T).numpy(),
                torch.cat([w_ih[:, e:].T, self.from_z.weight.detach().T], 1),
                torch.cat([gru.bias_ih_l0.detach(), self.from_z.bias.detach()]),
                torch.cat([gru.weight_hh_l0.detach().T, self.out.weight.detach().T], 1),
                torch.cat([gru.bias_hh_l0.detach(), self.out.bias.detach()]),
            )
        return self._tables[1:]

    @torch.no_grad()
    def decode(
        self,
        z: torch.Tensor | np.ndarray,
        greedy: bool = True,
        generator: torch.Generator | None = None,
    ) -> list[Node]:
        """Programs for a batch of latent vectors ``(B, latent)``, always valid.

        The GRU step is written out for the whole batch: the latent's share of the
        input projection is computed once per program and the token's share is a
        table row, so a step is one ``(B, H) x (H, 3H + V)`` product (the next
        step's recurrent gates and this step's logits together) plus a few in-place
        array operations (the gates in ``nn.GRU``'s own form; torch's sigmoid and
        numpy's tanh, the faster of each here); the grammar stacks
        advance by table lookups (``BatchDecodeState``), each mask is added as a row
        of 0/-inf, and finished programs leave the batch. Greedy programs are those
        of ``decode_stepwise``, the plain per-token loop over ``nn.GRU``.

        Args:
            z: Latent vectors.
            greedy: Take the most likely allowed production at each step (what CEM
                uses: a vector always decodes to the same program); else sample.
            generator: Torch generator for sampling.
        """
        z = self._check_latents(z)
        token_in, w_z, b_z, w_h, b_h = self._decoder_tables()
        b, hidden = z.shape[0], self.config.hidden
        three = 3 * hidden
        zz = torch.addmm(b_z, z, w_z).numpy()
        z_in = zz[:, :three]  # the latent's input projection, fixed per program
        h = torch.from_numpy(zz[:, three:]).tanh_().numpy()
        gh = torch.addmm(b_h, torch.from_numpy(h), w_h).numpy()[:, :three]
        state = self.codec.new_batch(b)
        out = np.full((b, self.config.max_length), self.codec.pad, dtype=np.int64)
        lengths = np.zeros(b, dtype=np.int64)
        rows = np.arange(b)  # the program of each live row
        prev = np.full(b, self.codec.bos, dtype=np.int64)
        for step in range(self.config.max_length):
            gi = token_in[prev]
            gi += z_in
            gates = gi[:, : 2 * hidden]  # reset, update = sigmoid(gi + gh)
            gates += gh[:, : 2 * hidden]
            torch.from_numpy(gates).sigmoid_()
            new = gh[:, 2 * hidden :]  # tanh(gi_n + reset * gh_n)
            new *= gates[:, :hidden]
            new += gi[:, 2 * hidden :]
            np.tanh(new, out=new)
            h = h - new  # h' = new + update * (h - new)
            h *= gates[:, hidden:]
            h += new
            both = torch.addmm(b_h, torch.from_numpy(h), w_h).numpy()
            gh, logits = both[:, :three], both[:, three:]
            logits += self._mask_bias[state.mask_ids()]
            if greedy:
                tokens = logits.argmax(axis=1)
            else:
                probs = torch.softmax(torch.from_numpy(logits), dim=1)
                tokens = torch.multinomial(probs, 1, generator=generator)[:, 0].numpy()
            out[rows, step] = tokens
            state.push(tokens)
            done = state.done
            if done.any():
                lengths[rows[done]] = step + 1
                if done.all():
                    break
                live = ~done
                state.keep(live)
                rows, tokens = rows[live], tokens[live]
                h, gh, z_in = h[live], gh[live], z_in[live]
            prev = tokens
        else:  # unreachable: the length cap closes every program in time
            raise AssertionError("decoding ran past max_length")
        return [self.program_of(out[i, : lengths[i]].tolist()) for i in range(b)]

    @torch.no_grad()
    def decode_stepwise(
        self,
        z: torch.Tensor | np.ndarray,
        greedy: bool = True,
        generator: torch.Generator | None = None,
    ) -> list[Node]:
        """``decode`` as the plain loop: ``nn.GRU`` per step, one ``DecodeState`` each.

        Slow (Python per token and program); kept as the reference ``decode`` is
        tested against and the benchmark's before figure.
        """
        z = self._check_latents(z)
        b = z.shape[0]
        states = [self.codec.new_state() for _ in range(b)]
        h = torch.tanh(self.from_z(z)).unsqueeze(0)
        prev = torch.full((b,), self.codec.bos, dtype=torch.long)
        live = list(range(b))
        for _ in range(self.config.max_length):
            idx = torch.tensor(live, dtype=torch.long)
            x = torch.cat([self.embedding(prev[idx]), z[idx]], dim=1).unsqueeze(1)
            out, h_live = self.decoder(x, h[:, idx])
            h[:, idx] = h_live
            limits = torch.tensor([states[i].limits() for i in live], dtype=torch.long)
            logits = self.out(out[:, 0]).masked_fill(~self.masks(limits), float("-inf"))
            if greedy:
                choice = logits.argmax(dim=1)
            else:
                probs = torch.softmax(logits, dim=1)
                choice = torch.multinomial(probs, 1, generator=generator)[:, 0]
            prev[idx] = choice
            still = []
            for i, t in zip(live, choice.tolist(), strict=True):
                states[i].push(t)
                if not states[i].done:
                    still.append(i)
            live = still
            if not live:
                break
        if live:  # unreachable: the length cap closes every program in time
            raise AssertionError("decoding ran past max_length")
        return [self.codec.decode(s.out, check=False) for s in states]


def save_vae(
    model: ProgramVAE, path: str | Path, extra: dict[str, Any] | None = None
) -> None:
    """Write the weights and config to ``path`` (torch file)."""
    torch.save(
        {
            "config": asdict(model.config),
            "state_dict": model.state_dict(),
            **(extra or {}),
        },
        path,
    )


def load_vae(path: str | Path | None = None) -> ProgramVAE:
    """Load a trained VAE (the shipped weights by default), in eval mode.

    Raises:
        WeightsError: the file is missing or does not hold a VAE of this shape.
    """
    from innatecoder.agents.latent import default_weights_path

    file = Path(path) if path is not None else default_weights_path()
    if not file.is_file():
        raise WeightsError(
            f"VAE weights file {file} does not exist; train one with "
            "`innatecoder karel train-embedding --out DIR` and pass DIR/vae.pt"
        )
    try:
        blob = torch.load(file, map_location="cpu", weights_only=True)
        config = VAEConfig(**blob["config"])
        model = ProgramVAE(config)
        model.load_state_dict(blob["state_dict"])
    except Exception as exc:  # any unpickling/shape error means the file is bad
        raise WeightsError(
            f"VAE weights file {file} is corrupt or not a program VAE: {exc}"
        ) from exc
    model.eval()
    return model
