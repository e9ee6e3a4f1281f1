"""The network: the actor that scores only acting cells equals the full one."""

from __future__ import annotations

import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

from innatecoder.agents.gridnet_ppo.distribution import (  # noqa: E402
    GridnetDistribution,
    acting_rows,
)
from innatecoder.agents.gridnet_ppo.encoding import GROUPS  # noqa: E402
from innatecoder.agents.gridnet_ppo.network import (  # noqa: E402
    GridnetNet,
    onehot_planes,
)


def _case(seed: int, h: int, w: int, batch: int = 3):
    g = torch.Generator().manual_seed(seed)
    planes = torch.stack(
        [torch.randint(0, k, (batch, h, w), generator=g) for k in GROUPS], dim=1
    ).to(torch.uint8)
    mask = (torch.rand((batch, h * w, 78), generator=g) < 0.2).to(torch.int8)
    mask[torch.rand((batch, h * w), generator=g) < 0.7] = 0
    return planes, mask


@pytest.mark.parametrize(("h", "w"), [(8, 8), (9, 8), (16, 16)])
def test_acting_cell_scores_equal_the_full_logits(h, w):
    """net.distribution scores only acting cells, with the full logits' results."""
    torch.manual_seed(0)
    net = GridnetNet((8, 16, 32))
    planes, mask = _case(1, h, w)
    maps = net.encode(planes)
    full = GridnetDistribution(net.logits(maps), mask)
    rows = net.distribution(maps, mask)
    actions = full.sample(torch.Generator().manual_seed(2))
    assert torch.allclose(full.log_prob(actions), rows.log_prob(actions), atol=1e-5)
    assert torch.allclose(full.entropy(), rows.entropy(), atol=1e-5)
    assert torch.equal(full.mode(), rows.mode())


def test_onehot_planes_mark_one_channel_per_group():
    """Each cell has exactly one hot channel in each group, at the plane's value."""
    planes, _ = _case(3, 5, 7)
    hot = onehot_planes(planes)
    assert hot.shape == (3, sum(GROUPS), 5, 7)
    start = 0
    for g, k in enumerate(GROUPS):
        part = hot[:, start : start + k]
        assert torch.equal(part.sum(1), torch.ones(3, 5, 7))
        assert torch.equal(part.argmax(1), planes[:, g].long())
        start += k


def test_acting_rows_reads_any_nonzero_entry():
    """A row counts as acting for any nonzero entry, of any mask dtype."""
    mask = torch.zeros((2, 3, 78), dtype=torch.int8)
    mask[0, 1, 77] = 1
    mask[1, 2, 5] = -1
    for m in (mask, mask != 0, mask.float()):
        rows, legal = acting_rows(m)
        assert rows.tolist() == [1, 5]
        assert legal.dtype == torch.bool and legal.sum().item() == 2


def test_mask_of_another_map_is_a_clear_error():
    """A mask whose cell count does not match the planes is refused by name."""
    net = GridnetNet((8,))
    planes, _ = _case(0, 4, 4)
    with pytest.raises(ValueError, match="mask must be"):
        net.distribution(net.encode(planes), torch.zeros((3, 15, 78)))
