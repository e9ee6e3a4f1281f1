"""A batched, masked categorical distribution over the gridnet action.

Per cell the action is 7 numbers (type, move/harvest/return/produce direction, produce
type, attack cell: ``ACTION_NVEC``) and the env's mask has 78 entries (their legal
values). Only cells whose mask row allows something (an idle unit of the player) can
act, so the distribution gathers those rows of the whole batch once and works on them
with one masked ``log_softmax``: a handful of small tensor operations per
batch, never 7 * H*W ``Categorical`` objects (SB3's MultiDiscrete way, 9-50 steps/s).

What counts, per acting cell: the action type, and only the parameter(s) that type
reads (move reads the move direction; produce the produce direction and unit type;
...), as the env decodes it. A component the mask allows no value for, and every
component of a cell that cannot act, is 0 and adds nothing to the log-probability. The
entropy is that of the joint choice, ``H(type) + sum_t p(t) * H(parameters of t)``,
summed over cells.
"""

from __future__ import annotations

import numpy as np
import torch

from innatecoder.envs.microrts.gridnet import ACTION_NVEC, CELL_WIDTH

__all__ = ["GridnetDistribution", "COMPONENTS", "READS"]

#: Action components per cell.
COMPONENTS = len(ACTION_NVEC)
#: ``READS[t, c]``: whether action type ``t`` reads component ``c`` (type 0 = NONE).
READS = np.zeros((ACTION_NVEC[0], COMPONENTS), dtype=np.float32)
READS[:, 0] = 1
for _t, _cs in {1: (1,), 2: (2,), 3: (3,), 4: (4, 5), 5: (6,)}.items():
    READS[_t, list(_cs)] = 1
_WIDEST = max(ACTION_NVEC)
_READS = torch.as_tensor(READS)
_NEG = -1e8  # logit of an illegal value: exp() is exactly 0, no NaN anywhere


def _padding_index() -> torch.Tensor:
    """``(7, 49)`` indices into a 79-wide row (a mask row plus one padding entry)."""
    idx = np.full((COMPONENTS, _WIDEST), CELL_WIDTH, dtype=np.int64)
    start = 0
    for c, k in enumerate(ACTION_NVEC):
        idx[c, :k] = np.arange(start, start + k)
        start += k
    return torch.as_tensor(idx)


_INDEX = _padding_index()


class GridnetDistribution:
    """The policy's distribution for a batch of observations.

    Args:
        logits: ``(batch, cells, 78)`` scores, the mask's layout.
        mask: ``(batch, cells, 78)``, nonzero where a value is legal (the env's
            ``invalid_action_mask``).
    """

    def __init__(self, logits: torch.Tensor, mask: torch.Tensor) -> None:
        if logits.shape != mask.shape or logits.dim() != 3:
            raise ValueError(
                f"logits and mask must both be (batch, cells, {CELL_WIDTH}), got "
                f"{tuple(logits.shape)} and {tuple(mask.shape)}"
            )
        if logits.shape[-1] != CELL_WIDTH:
            raise ValueError(
                f"the last axis must hold the {CELL_WIDTH} mask entries of a cell, "
                f"got {logits.shape[-1]}"
            )
        self.batch, self.cells = logits.shape[0], logits.shape[1]
        legal = (mask != 0).reshape(-1, CELL_WIDTH)
        #: Flat indices (batch * cells + cell) of the cells that can act.
        self.rows = torch.nonzero(legal.any(dim=-1)).squeeze(-1)
        legal = legal[self.rows]
        scores = logits.reshape(-1, CELL_WIDTH)[self.rows]
        # Components side by side, each padded to 49 with impossible entries: one
        # masked log_softmax for all of them (cheap: only acting cells are here).
        index = _INDEX.to(logits.device)
        pad = scores.new_zeros((scores.shape[0], 1))
        wide = torch.cat([scores, pad], dim=1)[:, index]  # (rows, 7, 49)
        ok = torch.cat([legal, pad.bool()], dim=1)[:, index]
        self.masked = torch.where(ok, wide, torch.full_like(wide, _NEG))
        self.log_p = torch.log_softmax(self.masked, dim=-1)
        #: ``(rows, 7)``: the component has a legal value at all.
        self.has = ok.any(dim=-1)

    def _spread(self, picks: torch.Tensor) -> torch.Tensor:
        """``(rows, 7)`` choices of the acting cells into ``(batch, cells, 7)``."""
        picks = torch.where(self.has, picks, torch.zeros_like(picks))
        out = picks.new_zeros((self.batch * self.cells, COMPONENTS))
        out[self.rows] = picks
        return out.reshape(self.batch, self.cells, COMPONENTS)

    def sample(self, generator: torch.Generator | None = None) -> torch.Tensor:
        """Draw actions, ``(batch, cells, 7)`` int64 (Gumbel-max over legal values)."""
        m = self.masked
        u = torch.rand(m.shape, generator=generator, device=m.device, dtype=m.dtype)
        noisy = m - torch.log(-torch.log(u.clamp(1e-20, 1.0 - 1e-7)))
        return self._spread(noisy.argmax(dim=-1))

    def mode(self) -> torch.Tensor:
        """The most likely legal value of each component, ``(batch, cells, 7)``."""
        return self._spread(self.masked.argmax(dim=-1))

    def _per_sample(self, per_row: torch.Tensor) -> torch.Tensor:
        out = per_row.new_zeros(self.batch)
        return out.index_add(
            0, torch.div(self.rows, self.cells, rounding_mode="floor"), per_row
        )

    def log_prob(self, actions: torch.Tensor) -> torch.Tensor:
        """Log-probability of each sample's whole action, ``(batch,)``.

        Args:
            actions: ``(batch, cells, 7)`` or flat ``(batch, cells * 7)`` integers.
        """
        a = actions.long().reshape(-1, COMPONENTS)[self.rows]
        lp = self.log_p.gather(-1, a.unsqueeze(-1)).squeeze(-1)  # (rows, 7)
        weights = _READS.to(lp.device)[a[:, 0]] * self.has
        return self._per_sample((lp * weights).sum(dim=-1))

    def entropy(self) -> torch.Tensor:
        """Entropy of each sample's joint action choice, ``(batch,)``."""
        p = self.log_p.exp()
        h = -(p * self.log_p).sum(dim=-1) * self.has  # (rows, 7)
        p_type = p[:, 0, : ACTION_NVEC[0]]  # (rows, 6)
        reads = _READS.to(p.device)[:, 1:]
        per_row = h[:, 0] + ((p_type @ reads) * h[:, 1:]).sum(dim=-1)
        return self._per_sample(per_row)
