"""The encoder-decoder network and the SB3 policy class around it.

Encoder: a 3x3 convolution at full resolution, then one stride-2 3x3 convolution per
further level (``channels``); decoder: transposed convolutions back to each level's
exact size (odd sizes such as 9x8 included) with the encoder's maps added as skips,
then a 1x1 convolution to 78 scores per cell (the mask's layout). The critic pools the
deepest level (mean and max) into a small MLP, so one network suits 8x8 to 32x32 and
beyond (gym-microrts' ``ppo_gridnet.py`` has the same encoder-decoder idea with a
fixed depth for 16x16).

:class:`GridnetActorCritic` is an SB3 ``BasePolicy`` that PPO's rollout buffer and
optimisation loop drive: ``forward`` (sample, value, log-prob), ``evaluate_actions``,
``predict_values`` and ``_predict``; the mask travels in the observation dict.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import torch
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from torch import nn

from innatecoder.envs.microrts.gridnet import CELL_WIDTH, NUM_PLANES

from .distribution import GridnetDistribution, acting_rows
from .encoding import GROUPS, MASK_KEY, PLANES_KEY

__all__ = ["GridnetNet", "GridnetActorCritic", "DEFAULT_CHANNELS"]

#: Channels per level of the encoder (level 0 at full resolution).
DEFAULT_CHANNELS = (16, 32, 64)
_OFFSETS = torch.tensor([sum(GROUPS[:g]) for g in range(len(GROUPS))])


def onehot_planes(planes: torch.Tensor) -> torch.Tensor:
    """``(B, 6, H, W)`` integer planes to the ``(B, 29, H, W)`` float one-hot planes.

    The result is channels-last in memory (built as ``(B, H, W, 29)``), the layout
    the convolutions run fastest in here, without a second copy to convert it.
    """
    idx = planes.permute(0, 2, 3, 1).long() + _OFFSETS.to(planes.device)
    out = torch.zeros((*idx.shape[:3], NUM_PLANES), device=planes.device)
    return out.scatter_(3, idx, 1.0).permute(0, 3, 1, 2)


class GridnetNet(nn.Module):
    """Per-cell action scores and a state value from the integer planes.

    Args:
        channels: Channels per encoder level; each level after the first halves the
            resolution.
        critic_hidden: Width of the critic's hidden layer.
    """

    def __init__(
        self, channels: Sequence[int] = DEFAULT_CHANNELS, critic_hidden: int = 128
    ) -> None:
        super().__init__()
        ch = [int(c) for c in channels]
        self.channels = tuple(ch)
        self.critic_hidden = int(critic_hidden)
        self.down = nn.ModuleList()
        prev = NUM_PLANES
        for i, c in enumerate(ch):
            stride = 1 if i == 0 else 2
            self.down.append(nn.Conv2d(prev, c, 3, stride=stride, padding=1))
            prev = c
        self.up = nn.ModuleList(
            nn.ConvTranspose2d(ch[i], ch[i - 1], 3, stride=2, padding=1)
            for i in range(len(ch) - 1, 0, -1)
        )
        self.actor = nn.Conv2d(ch[0], CELL_WIDTH, 1)
        self.critic = nn.Sequential(
            nn.Linear(2 * ch[-1], critic_hidden), nn.ReLU(), nn.Linear(critic_hidden, 1)
        )
        nn.init.orthogonal_(self.actor.weight, gain=0.01)
        nn.init.zeros_(self.actor.bias)
        nn.init.orthogonal_(self.critic[-1].weight, gain=1.0)
        # NHWC convolutions ran 1.8x faster (forward + backward) than NCHW on this CPU.
        self.to(memory_format=torch.channels_last)

    def encode(self, planes: torch.Tensor) -> list[torch.Tensor]:
        """The encoder's feature maps, full resolution first."""
        x = onehot_planes(planes)
        maps = []
        for conv in self.down:
            x = torch.relu(conv(x))
            maps.append(x)
        return maps

    def value(self, maps: list[torch.Tensor]) -> torch.Tensor:
        """State values ``(B, 1)`` from the deepest map."""
        deep = maps[-1].flatten(2)
        return self.critic(torch.cat([deep.mean(-1), deep.amax(-1)], dim=-1))

    def cell_features(self, maps: list[torch.Tensor]) -> torch.Tensor:
        """The decoder's full-resolution features, ``(B*H*W, channels[0])``."""
        x = maps[-1]
        for k, deconv in enumerate(self.up):
            skip = maps[-2 - k]
            x = torch.relu(deconv(x, output_size=skip.shape[-2:])) + skip
        return x.permute(0, 2, 3, 1).reshape(-1, x.shape[1])

    def _actor(self, features: torch.Tensor) -> torch.Tensor:
        # The 1x1 actor convolution as a matrix product on rows of cell features.
        w = self.actor.weight
        return nn.functional.linear(
            features, w.reshape(w.shape[0], -1), self.actor.bias
        )

    def logits(self, maps: list[torch.Tensor]) -> torch.Tensor:
        """Scores ``(B, H*W, 78)`` of every cell, cells in row-major order."""
        b = maps[0].shape[0]
        return self._actor(self.cell_features(maps)).reshape(b, -1, CELL_WIDTH)

    def distribution(
        self, maps: list[torch.Tensor], mask: torch.Tensor
    ) -> GridnetDistribution:
        """The action distribution, scoring only the cells the mask lets act.

        Equal to ``GridnetDistribution(self.logits(maps), mask)``; most cells hold no
        idle unit of the player, and their 78 scores each were most of the actor's
        cost (forward and backward).
        """
        b, _, h, w = maps[0].shape
        if mask.shape != (b, h * w, CELL_WIDTH):
            raise ValueError(
                f"mask must be ({b}, {h * w}, {CELL_WIDTH}) for these planes, got "
                f"{tuple(mask.shape)}"
            )
        rows, legal = acting_rows(mask)
        scores = self._actor(self.cell_features(maps)[rows])
        return GridnetDistribution.from_rows(scores, legal, rows, b, h * w)


class GridnetActorCritic(BasePolicy):
    """SB3 policy for the gridnet action: masked per-cell categoricals, one value.

    Args:
        observation_space: :func:`~.encoding.observation_space` of the map.
        action_space: The env's ``MultiDiscrete`` gridnet action space.
        lr_schedule: SB3's learning-rate schedule.
        use_sde: Must be False (SB3 passes it).
        channels: Encoder channels per level.
        critic_hidden: Width of the critic's hidden layer.
        optimizer_kwargs: Passed to Adam (``eps=1e-5`` by default, as gym-microrts).
    """

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.MultiDiscrete,
        lr_schedule: Callable[[float], float],
        use_sde: bool = False,
        channels: Sequence[int] = DEFAULT_CHANNELS,
        critic_hidden: int = 128,
        optimizer_kwargs: dict[str, Any] | None = None,
    ) -> None:
        if use_sde:
            raise ValueError("the gridnet policy is discrete: use_sde must be False")
        kwargs = {"eps": 1e-5} if optimizer_kwargs is None else dict(optimizer_kwargs)
        super().__init__(observation_space, action_space, optimizer_kwargs=kwargs)
        self.channels = tuple(int(c) for c in channels)
        self.critic_hidden = int(critic_hidden)
        self.net = GridnetNet(self.channels, self.critic_hidden)
        self.optimizer = self.optimizer_class(
            self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(channels=self.channels, critic_hidden=self.critic_hidden)
        return data

    def _run(self, obs: dict[str, torch.Tensor]):
        maps = self.net.encode(obs[PLANES_KEY])
        return self.net.distribution(maps, obs[MASK_KEY]), self.net.value(maps)

    def get_distribution(self, obs: dict[str, torch.Tensor]) -> GridnetDistribution:
        """The action distribution for a batch of observations."""
        return self._run(obs)[0]

    def forward(self, obs: dict[str, torch.Tensor], deterministic: bool = False):
        """Actions ``(B, cells*7)``, values ``(B, 1)`` and log-probabilities ``(B,)``."""
        dist, values = self._run(obs)
        actions = dist.mode() if deterministic else dist.sample()
        return actions.flatten(1), values, dist.log_prob(actions)

    def evaluate_actions(self, obs: dict[str, torch.Tensor], actions: torch.Tensor):
        """Values, log-probabilities and entropies of stored actions (PPO's update)."""
        dist, values = self._run(obs)
        return values, dist.log_prob(actions), dist.entropy()

    def predict_values(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        """State values ``(B, 1)``."""
        return self.net.value(self.net.encode(obs[PLANES_KEY]))

    def _predict(
        self, observation: dict[str, torch.Tensor], deterministic: bool = False
    ) -> torch.Tensor:
        dist = self._run(observation)[0]
        return (dist.mode() if deterministic else dist.sample()).flatten(1)
