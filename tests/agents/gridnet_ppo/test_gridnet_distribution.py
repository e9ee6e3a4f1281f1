"""The masked gridnet distribution: legal samples, exact log-probabilities, entropy."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")
hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from innatecoder.agents.gridnet_ppo.distribution import (  # noqa: E402
    READS,
    GridnetDistribution,
)
from innatecoder.envs.microrts.gridnet import ACTION_NVEC, CELL_WIDTH  # noqa: E402

_STARTS = np.concatenate([[0], np.cumsum(ACTION_NVEC)])


def _random_case(seed: int, batch: int, cells: int, density: float):
    rng = np.random.default_rng(seed)
    mask = (rng.random((batch, cells, CELL_WIDTH)) < density).astype(np.int8)
    mask[rng.random((batch, cells)) < 0.3] = 0  # cells without an idle unit
    logits = rng.normal(size=(batch, cells, CELL_WIDTH)).astype(np.float32) * 3
    return torch.as_tensor(logits), torch.as_tensor(mask), mask


def _check_legal(actions: np.ndarray, mask: np.ndarray) -> None:
    for b, cell in np.ndindex(mask.shape[:2]):
        for c in range(len(ACTION_NVEC)):
            part = mask[b, cell, _STARTS[c] : _STARTS[c + 1]]
            v = actions[b, cell, c]
            if part.any():
                assert part[v], (b, cell, c, v)
            else:
                assert v == 0


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    batch=st.integers(1, 4),
    cells=st.integers(1, 20),
    density=st.floats(0.02, 1.0),
)
def test_samples_and_modes_are_never_masked(seed, batch, cells, density):
    """Every sampled and every most-likely component is a value the mask allows."""
    logits, mask_t, mask = _random_case(seed, batch, cells, density)
    dist = GridnetDistribution(logits, mask_t)
    gen = torch.Generator().manual_seed(seed)
    for _ in range(3):
        _check_legal(dist.sample(gen).numpy(), mask)
    _check_legal(dist.mode().numpy(), mask)


def test_log_prob_and_entropy_match_a_direct_computation():
    """log_prob counts the type and the parameters it reads; entropy is the joint's."""
    logits, mask_t, mask = _random_case(3, 2, 6, 0.5)
    dist = GridnetDistribution(logits, mask_t)
    actions = dist.sample(torch.Generator().manual_seed(0))
    got_lp = dist.log_prob(actions.flatten(1)).numpy()
    got_h = dist.entropy().numpy()
    lg = logits.numpy().astype(np.float64)
    for b in range(2):
        lp_total = h_total = 0.0
        for cell in range(6):
            row = mask[b, cell]
            if not row.any():
                continue
            comps = []
            for c in range(len(ACTION_NVEC)):
                part = row[_STARTS[c] : _STARTS[c + 1]].astype(bool)
                if not part.any():
                    comps.append(None)
                    continue
                z = np.where(part, lg[b, cell, _STARTS[c] : _STARTS[c + 1]], -np.inf)
                p = np.exp(z - z.max())
                p /= p.sum()
                comps.append(p)
            a = actions[b, cell].numpy()
            for c, p in enumerate(comps):
                if p is not None and READS[a[0], c]:
                    lp_total += np.log(p[a[c]])

            def ent(p):
                q = p[p > 0]
                return float(-(q * np.log(q)).sum())

            if comps[0] is not None:
                h = ent(comps[0])
                for t, pt in enumerate(comps[0]):
                    for c in range(1, len(ACTION_NVEC)):
                        if READS[t, c] and comps[c] is not None:
                            h += pt * ent(comps[c])
                h_total += h
        assert got_lp[b] == pytest.approx(lp_total, abs=1e-4)
        assert got_h[b] == pytest.approx(h_total, abs=1e-4)


def test_sampling_frequencies_follow_the_masked_softmax():
    """Gumbel-max sampling draws each legal type with its softmax probability."""
    logits = torch.tensor([[[0.0, 1.0, 2.0, 0.0, 0.0, 0.5] + [0.0] * 72]])
    mask = torch.zeros((1, 1, CELL_WIDTH), dtype=torch.int8)
    mask[0, 0, [0, 2, 5]] = 1
    mask[0, 0, 6 + 1] = 1
    dist = GridnetDistribution(logits.repeat(4000, 1, 1), mask.repeat(4000, 1, 1))
    types = dist.sample(torch.Generator().manual_seed(1))[:, 0, 0].numpy()
    z = np.array([0.0, 2.0, 0.5])
    p = np.exp(z) / np.exp(z).sum()
    freq = np.array([(types == t).mean() for t in (0, 2, 5)])
    assert np.abs(freq - p).max() < 0.03
    assert set(np.unique(types)) <= {0, 2, 5}


def test_gradients_are_finite_with_fully_masked_cells():
    """Cells and components with nothing legal give finite gradients (no NaN)."""
    logits, mask_t, _ = _random_case(5, 3, 10, 0.05)
    logits.requires_grad_(True)
    dist = GridnetDistribution(logits, mask_t)
    a = dist.sample()
    (dist.log_prob(a).sum() + dist.entropy().sum()).backward()
    assert torch.isfinite(logits.grad).all()


def test_mismatched_shapes_are_refused():
    """Logits and mask of different shapes, or not 78 wide, are a clear ValueError."""
    with pytest.raises(ValueError, match="must both be"):
        GridnetDistribution(torch.zeros(1, 4, 78), torch.zeros(1, 5, 78))
    with pytest.raises(ValueError, match="78 mask entries"):
        GridnetDistribution(torch.zeros(1, 4, 77), torch.zeros(1, 4, 77))
