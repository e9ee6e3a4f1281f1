"""The network's observation: six small integer planes per cell plus the env's mask.

The env's observation is gym-microrts' 29 one-hot planes, ``(H, W, 29)`` uint8. The
policy reads the same information as six integers per cell (hp, resources, relative
owner, type, current action, terrain; each the index of the one-hot channel within its
group), ``(6, H, W)`` uint8: 5x less to copy into the rollout buffer, and the network
rebuilds the one-hot planes in torch, batched. :func:`planes_from_state` encodes a live
state directly (the fast training path and the engine bot); :func:`planes_from_onehot`
converts the env's planes, and the two agree exactly (tested).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from innatecoder.envs.microrts.engine import GameState
from innatecoder.envs.microrts.gridnet import CELL_WIDTH, NUM_PLANES

__all__ = [
    "GROUPS",
    "PLANES_KEY",
    "MASK_KEY",
    "observation_space",
    "planes_from_state",
    "planes_from_onehot",
]

#: Channels of each one-hot group of the env's planes: hp, resources, owner, type,
#: action, terrain (gym-microrts' order).
GROUPS = (5, 5, 3, 8, 6, 2)
#: Observation keys of the policy.
PLANES_KEY, MASK_KEY = "planes", "mask"
#: ``onehot @ _TO_INDEX`` gives each group's index (the planes are one-hot per group).
_TO_INDEX = np.zeros((NUM_PLANES, len(GROUPS)), dtype=np.int64)
_start = 0
for _g, _k in enumerate(GROUPS):
    _TO_INDEX[_start : _start + _k, _g] = np.arange(_k)
    _start += _k
_CAP = 4  # hp and resources of 4 or more share the last channel


def observation_space(height: int, width: int) -> spaces.Dict:
    """The policy's observation space for a ``height`` x ``width`` map."""
    return spaces.Dict(
        {
            PLANES_KEY: spaces.Box(
                0, max(GROUPS) - 1, (len(GROUPS), height, width), np.uint8
            ),
            MASK_KEY: spaces.Box(0, 1, (height * width, CELL_WIDTH), np.int8),
        }
    )


def planes_from_state(state: GameState, player: int) -> np.ndarray:
    """The ``(6, H, W)`` planes of ``state`` seen by ``player`` (0 or 1)."""
    w, h = state.width, state.height
    out = np.zeros((len(GROUPS), w * h), dtype=np.uint8)
    out[5] = np.frombuffer(state.terrain, dtype=np.uint8)
    hp, res, own, typ, act = out[0], out[1], out[2], out[3], out[4]
    assignments = state.assignments
    for u in state.units:
        p = u.x + u.y * w
        hp[p] = min(u.hp, _CAP)
        res[p] = min(u.resources, _CAP)
        if u.player >= 0:
            own[p] = 1 if u.player == player else 2
        typ[p] = u.type.id + 1
        a = assignments.get(u)
        if a is not None:
            act[p] = a.action.type
    return out.reshape(len(GROUPS), h, w)


def planes_from_onehot(planes: np.ndarray) -> np.ndarray:
    """Convert the env's ``(H, W, 29)`` one-hot planes (or a batch of them).

    Raises:
        ValueError: The last axis is not the env's 29 planes.
    """
    a = np.asarray(planes)
    if a.ndim < 3 or a.shape[-1] != NUM_PLANES:
        raise ValueError(
            f"planes must have shape (..., H, W, {NUM_PLANES}) (the env's "
            f"observation['planes']), got {a.shape}"
        )
    idx = a.astype(np.int64) @ _TO_INDEX  # (..., H, W, 6)
    return np.moveaxis(idx, -1, -3).astype(np.uint8)
