"""A trained gridnet network as a suite ``Policy`` and as an engine ``Bot``.

:class:`GridnetPolicy` maps the env's observation (the dict of
:func:`~innatecoder.envs.microrts.parallel_env`, or the policy's own integer planes)
to a gridnet action. :class:`GridnetBot` is a scripted-bot-compatible player: it
encodes the live :class:`~innatecoder.envs.microrts.engine.GameState` as the env does
(:func:`~.encoding.planes_from_state`, the env's mask), runs the network and decodes
the action into unit orders with the env's own decoder, so ``play_game``, tournaments
and the socket bridge can play it against any bot. The network is fully convolutional
with a pooled critic, so a policy trained on one map size plays any other.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch

from innatecoder.envs.microrts.bots.base import Bot, PlayerAction
from innatecoder.envs.microrts.engine import GameState
from innatecoder.envs.microrts.gridnet import action_mask, decode_action

from .encoding import MASK_KEY, PLANES_KEY, planes_from_onehot, planes_from_state
from .network import GridnetNet

__all__ = ["GridnetPolicy", "GridnetBot", "NotAPolicyFile"]

_FORMAT = "innatecoder-gridnet-policy/1"


class NotAPolicyFile(ValueError):
    """A file that :meth:`GridnetPolicy.load` cannot read as a saved policy.

    Attributes:
        path: The file.
        reason: Why, without the file's name (for callers that name it themselves).
    """

    def __init__(self, path: Path, reason: str) -> None:
        super().__init__(f"{path} is not a saved gridnet policy ({reason})")
        self.path = path
        self.reason = reason


class GridnetPolicy:
    """The network of a :class:`~.agent.GridnetPPO` run, acting on observations.

    Args:
        net: The trained network.
        deterministic: Take each component's most likely legal value instead of
            sampling (gridnet policies usually play better sampled).
        seed: Seeds the sampling.
        device: Where the network runs.
        final: The run's last learning-curve point, when it came from ``learn``.
    """

    def __init__(
        self,
        net: GridnetNet,
        deterministic: bool = False,
        seed: int = 0,
        device: str | torch.device = "cpu",
        final: Any = None,
    ) -> None:
        self.device = torch.device(device)
        self.net = net.to(self.device).eval()
        self.deterministic = bool(deterministic)
        self.seed = int(seed)
        self.final = final
        self._gen = torch.Generator(device=self.device)
        self.reset()

    def reset(self) -> None:
        """Restart the sampling sequence (the network itself keeps no state)."""
        self._gen.manual_seed(self.seed)

    def act_batch(self, planes: np.ndarray, masks: np.ndarray) -> np.ndarray:
        """Actions ``(B, H*W*7)`` for integer planes ``(B, 6, H, W)``, masks ``(B, H*W, 78)``."""
        with torch.no_grad():
            p = torch.as_tensor(np.asarray(planes), device=self.device)
            m = torch.as_tensor(np.asarray(masks), device=self.device)
            dist = self.net.distribution(self.net.encode(p), m)
            a = dist.mode() if self.deterministic else dist.sample(self._gen)
        return a.flatten(1).cpu().numpy()

    def act(self, observation: Any) -> np.ndarray:
        """The flat gridnet action ``(H*W*7,)`` for one observation.

        Args:
            observation: The env's observation dict (``planes`` ``(H, W, 29)`` one-hot
                and ``invalid_action_mask``) or the policy's own (``planes``
                ``(6, H, W)`` and ``mask``).

        Raises:
            TypeError: Not such a dict.
        """
        if not isinstance(observation, dict) or PLANES_KEY not in observation:
            raise TypeError(
                "observation must be the MicroRTS env's dict (planes, "
                f"invalid_action_mask), got {type(observation).__name__}"
            )
        planes = np.asarray(observation[PLANES_KEY])
        if "invalid_action_mask" in observation:  # the env's form: one-hot planes
            planes, mask = (
                planes_from_onehot(planes),
                observation["invalid_action_mask"],
            )
        elif MASK_KEY in observation:  # the policy's own form
            mask = observation[MASK_KEY]
        else:
            raise TypeError("observation has no invalid_action_mask")
        return self.act_batch(planes[None], np.asarray(mask)[None])[0]

    def act_state(self, state: GameState, player: int) -> np.ndarray:
        """The flat gridnet action for ``player`` on a live engine state."""
        return self.act_batch(
            planes_from_state(state, player)[None], action_mask(state, player)[None]
        )[0]

    def save(self, path: str | Path) -> Path:
        """Write the weights and the network's shape to ``path`` (a torch file)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        torch.save(
            {
                "format": _FORMAT,
                "channels": list(self.net.channels),
                "critic_hidden": self.net.critic_hidden,
                "state_dict": {k: v.cpu() for k, v in self.net.state_dict().items()},
            },
            path,
        )
        return path

    @classmethod
    def load(cls, path: str | Path, **kwargs: Any) -> GridnetPolicy:
        """Read a policy written by :meth:`save` (``kwargs`` as for the constructor).

        Raises:
            NotAPolicyFile: The file is not a saved gridnet policy (a ``ValueError``).
        """
        path = Path(path)
        try:
            data = torch.load(path, map_location="cpu", weights_only=True)
        except FileNotFoundError:
            raise
        except Exception as exc:  # noqa: BLE001
            # torch's own text for a file that is not its format talks of weights_only
            # and unsafe globals, which misleads here; the exception's type says enough.
            raise NotAPolicyFile(
                path, f"torch cannot read it: {type(exc).__name__}"
            ) from None
        if not isinstance(data, dict) or data.get("format") != _FORMAT:
            raise NotAPolicyFile(path, f"no {_FORMAT!r} format tag")
        net = GridnetNet(data["channels"], data["critic_hidden"])
        net.load_state_dict(data["state_dict"])
        return cls(net, **kwargs)


class GridnetBot(Bot):
    """A :class:`GridnetPolicy` playing as an engine bot (``play_game``, tournaments).

    Args:
        policy: The policy, or the path of one saved with :meth:`GridnetPolicy.save`.
        none_duration: How long an idle unit given NONE waits (1, as the env and
            gym-microrts).
        seed: Seeds the sampling (``reset`` restarts it).
    """

    name = "GridnetPPO"

    def __init__(
        self,
        policy: GridnetPolicy | str | Path,
        none_duration: int = 1,
        seed: int | None = None,
    ) -> None:
        super().__init__(seed)
        if isinstance(policy, str | Path):
            policy = GridnetPolicy.load(policy)
        if not isinstance(policy, GridnetPolicy):
            raise TypeError(
                f"policy must be a GridnetPolicy or a saved policy's path, got {policy!r}"
            )
        if isinstance(none_duration, bool) or not isinstance(none_duration, int):
            raise ValueError(
                f"none_duration must be a positive int, got {none_duration!r}"
            )
        if none_duration < 1:
            raise ValueError(
                f"none_duration must be a positive int, got {none_duration!r}"
            )
        self.policy = policy
        self.none_duration = none_duration
        if seed is not None:
            policy.seed = int(seed)

    def reset(self) -> None:
        """Restart the policy's sampling sequence."""
        self.policy.reset()

    def get_action(self, player: int, state: GameState) -> PlayerAction:
        """Encode ``state`` as the env does, run the network, decode to unit orders."""
        if not state.has_idle_unit():
            return []
        action = self.policy.act_state(state, player)
        return decode_action(state, player, action, self.none_duration)

    def needs_next_cycle(self) -> bool:
        """The bot keeps no bookkeeping between calls."""
        return False
