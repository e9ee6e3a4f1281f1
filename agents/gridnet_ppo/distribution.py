"""A batched, masked categorical distribution over the gridnet action.

Per cell the action is 7 numbers (type, move/harvest/return/produce direction, produce
type, attack cell: ``ACTION_NVEC``) and the env's mask has 78 entries (their legal
values). Only cells whose mask row allows something (an idle unit of the player) can
act, so the distribution gathers those rows of the whole batch once and works on them
with two masked ``log_softmax`` calls: a handful of small tensor operations per
batch, never 7 * H*W ``Categorical`` objects (SB3's MultiDiscrete way, 9-50 steps/s).
The six small components sit side by side padded to 7 values, the 49 attack cells
apart (padding all seven to 49 made 4.4x more entries than the mask has). The network
may score only the acting cells (:meth:`GridnetDistribution.from_rows`, via
:func:`acting_rows`): a cell that cannot act needs no scores.

What counts, per acting cell: the action type, and only the parameter(s) that type
reads (move reads the move direction; produce the produce direction and unit type;
...), as the env decodes it. A component the mask allows no value for, and every
component of a cell that cannot act, is 0 and adds nothing to the log-probability. The
entropy is that of the joint choice, ``H(type) + sum_t p(t) * H(parameters of t)``,
summed over cells (0 for a cell whose type has no legal value: nothing is chosen).
"""

from __future__ import annotations

import numpy as np
import torch

from innatecoder.envs.microrts.gridnet import ACTION_NVEC, CELL_WIDTH

__all__ = ["GridnetDistribution", "COMPONENTS", "READS", "acting_rows"]

#: Action components per cell.
COMPONENTS = len(ACTION_NVEC)
#: ``READS[t, c]``: whether action type ``t`` reads component ``c`` (type 0 = NONE).
READS = np.zeros((ACTION_NVEC[0], COMPONENTS), dtype=np.float32)
READS[:, 0] = 1
for _t, _cs in {1: (1,), 2: (2,), 3: (3,), 4: (4, 5), 5: (6,)}.items():
    READS[_t, list(_cs)] = 1
_READS = torch.as_tensor(READS)
_NEG = -1e8  # logit of an illegal value: exp() is exactly 0, no NaN anywhere
#: The six small components (all but the attack cell) fill the first ``_SMALL_END``
#: entries of a mask row; each is padded to ``_SMALL_WIDTH`` values.
_SMALL_END = int(sum(ACTION_NVEC[:-1]))
_SMALL_WIDTH = int(max(ACTION_NVEC[:-1]))


def _small_index() -> torch.Tensor:
    """``(6, 7)`` indices into a row's first 29 entries plus one padding entry (29)."""
    idx = np.full((COMPONENTS - 1, _SMALL_WIDTH), _SMALL_END, dtype=np.int64)
    start = 0
    for c, k in enumerate(ACTION_NVEC[:-1]):
        idx[c, :k] = np.arange(start, start + k)
        start += k
    return torch.as_tensor(idx)


_INDEX = _small_index()


def acting_rows(mask: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The cells whose mask row allows anything, and their rows as booleans.

    Args:
        mask: ``(..., 78)``, nonzero where a value is legal.

    Returns:
        Flat indices ``(rows,)`` into ``mask.reshape(-1, 78)`` and those rows
        ``(rows, 78)`` as a bool tensor.
    """
    flat = mask.reshape(-1, CELL_WIDTH)
    if flat.dtype in (torch.int8, torch.uint8, torch.bool):
        # Summing the bytes (read as unsigned, so no entries cancel) is 8-10x
        # cheaper here than ``(flat != 0).any(-1)`` and 2.5x cheaper than a max.
        anything = flat.view(torch.uint8).sum(dim=-1, dtype=torch.int32) != 0
    else:
        anything = (flat != 0).any(dim=-1)
    rows = torch.nonzero(anything).squeeze(-1)
    return rows, flat[rows] != 0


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
        rows, legal = acting_rows(mask)
        scores = logits.reshape(-1, CELL_WIDTH)[rows]
        self._build(scores, legal, rows, logits.shape[0], logits.shape[1])

    @classmethod
    def from_rows(
        cls,
        scores: torch.Tensor,
        legal: torch.Tensor,
        rows: torch.Tensor,
        batch: int,
        cells: int,
    ) -> GridnetDistribution:
        """The distribution from the acting cells' scores alone.

        Args:
            scores: ``(rows, 78)`` scores of the cells ``rows``.
            legal: ``(rows, 78)`` bool, their mask rows (:func:`acting_rows`).
            rows: Flat indices ``batch_index * cells + cell`` of those cells.
            batch: Observations in the batch.
            cells: Cells per observation.
        """
        if scores.shape != legal.shape or scores.shape[-1:] != (CELL_WIDTH,):
            raise ValueError(
                f"scores and legal must both be (rows, {CELL_WIDTH}), got "
                f"{tuple(scores.shape)} and {tuple(legal.shape)}"
            )
        dist = cls.__new__(cls)
        dist._build(scores, legal, rows, int(batch), int(cells))
        return dist

    def _build(
        self,
        scores: torch.Tensor,
        legal: torch.Tensor,
        rows: torch.Tensor,
        batch: int,
        cells: int,
    ) -> None:
        self.batch, self.cells = batch, cells
        #: Flat indices (batch * cells + cell) of the cells that can act.
        self.rows = rows
        masked = scores.masked_fill(~legal, _NEG)
        index = _INDEX.to(scores.device)
        pad = masked.new_full((masked.shape[0], 1), _NEG)
        small = torch.cat([masked[:, :_SMALL_END], pad], dim=1)[:, index]  # (rows,6,7)
        no = legal.new_zeros((legal.shape[0], 1))
        ok_small = torch.cat([legal[:, :_SMALL_END], no], dim=1)[:, index]
        #: Masked scores of the six small components and of the attack cell.
        self.masked = (small, masked[:, _SMALL_END:])
        self.log_p = tuple(torch.log_softmax(m, dim=-1) for m in self.masked)
        #: ``(rows, 7)``: the component has a legal value at all.
        self.has = torch.cat(
            [ok_small.any(dim=-1), legal[:, _SMALL_END:].any(dim=-1, keepdim=True)],
            dim=1,
        )

    def _spread(self, picks: torch.Tensor) -> torch.Tensor:
        """``(rows, 7)`` choices of the acting cells into ``(batch, cells, 7)``."""
        picks = torch.where(self.has, picks, torch.zeros_like(picks))
        out = picks.new_zeros((self.batch * self.cells, COMPONENTS))
        out[self.rows] = picks
        return out.reshape(self.batch, self.cells, COMPONENTS)

    def _argmax(self, parts: tuple[torch.Tensor, torch.Tensor]) -> torch.Tensor:
        small, attack = parts
        return torch.cat(
            [small.argmax(dim=-1), attack.argmax(dim=-1, keepdim=True)], dim=1
        )

    def sample(self, generator: torch.Generator | None = None) -> torch.Tensor:
        """Draw actions, ``(batch, cells, 7)`` int64 (Gumbel-max over legal values)."""

        def noisy(m: torch.Tensor) -> torch.Tensor:
            u = torch.rand(m.shape, generator=generator, device=m.device, dtype=m.dtype)
            return m - torch.log(-torch.log(u.clamp(1e-20, 1.0 - 1e-7)))

        return self._spread(
            self._argmax((noisy(self.masked[0]), noisy(self.masked[1])))
        )

    def mode(self) -> torch.Tensor:
        """The most likely legal value of each component, ``(batch, cells, 7)``."""
        return self._spread(self._argmax(self.masked))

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
        log_small, log_attack = self.log_p
        lp = torch.cat(
            [
                log_small.gather(-1, a[:, :-1].unsqueeze(-1)).squeeze(-1),
                log_attack.gather(-1, a[:, -1:]),
            ],
            dim=1,
        )  # (rows, 7)
        weights = _READS.to(lp.device)[a[:, 0]] * self.has
        return self._per_sample((lp * weights).sum(dim=-1))

    def entropy(self) -> torch.Tensor:
        """Entropy of each sample's joint action choice, ``(batch,)``."""
        log_small, log_attack = self.log_p
        p_small = log_small.exp()
        h = (
            torch.cat(
                [
                    -(p_small * log_small).sum(dim=-1),
                    -(log_attack.exp() * log_attack).sum(dim=-1, keepdim=True),
                ],
                dim=1,
            )
            * self.has
        )  # (rows, 7)
        p_type = p_small[:, 0, : ACTION_NVEC[0]]  # (rows, 6)
        reads = _READS.to(h.device)[:, 1:]
        per_row = (h[:, 0] + ((p_type @ reads) * h[:, 1:]).sum(dim=-1)) * self.has[:, 0]
        return self._per_sample(per_row)
