"""Serve a policy trained through the PettingZoo env (gridnet actions) over the bridge.

Agents of this suite act through the env API: ``policy.act(observation)`` returns a
gridnet action of shape ``(H*W, 7)``. :class:`EnvPolicyPlayer` rebuilds, from the state
Java sent, exactly what ``microrts.parallel_env`` would have given that player (the
observation dict, or the ``GameSnapshot`` of ``infos[agent]["state"]`` that program
policies read) and decodes the answer as the env does.

Example:
    >>> import numpy as np
    >>> class Waiter:
    ...     def act(self, obs):
    ...         return np.zeros((obs["planes"].shape[0] * obs["planes"].shape[1], 7))
    >>> player = EnvPolicyPlayer(Waiter())
    >>> from innatecoder.envs.microrts.engine import GameState
    >>> from innatecoder.envs.microrts.maps import load_map
    >>> state = GameState.from_map(load_map("basesWorkers8x8"))
    >>> [repr(a) for _, a in player.get_action(0, state)]
    ['wait(1)', 'wait(1)']
"""

from __future__ import annotations

from typing import Any, Literal, Protocol

import numpy as np

from ..bots.base import PlayerAction
from ..engine import GameState
from ..gridnet import decode_action, observation
from ..snapshot import GameSnapshot, snapshot

__all__ = ["EnvPolicy", "EnvPolicyPlayer", "env_observation"]


class EnvPolicy(Protocol):
    """An agent's policy over the MicroRTS env: ``act(observation) -> gridnet action``."""

    def act(self, observation: Any) -> Any:
        """The gridnet action ``(H*W, 7)`` (or flat) for this step."""
        ...  # pragma: no cover


def env_observation(state: GameState, player: int) -> dict[str, np.ndarray]:
    """The observation ``parallel_env`` gives ``player`` on ``state``."""
    return observation(state, player)


class EnvPolicyPlayer:
    """A bridge player (``get_action(player, state)``) around an env policy.

    Args:
        policy: Anything with ``act(observation)`` returning a gridnet action.
        observation: ``"obs"`` (default) passes the env's observation dict;
            ``"state"`` passes the ``GameSnapshot`` (what ``ProgramPolicy.act`` reads).
        none_duration: Wait given to idle units the action leaves idle (the env's
            ``none_duration``; 1, as in gym-microrts, by default).
    """

    def __init__(
        self,
        policy: EnvPolicy,
        observation: Literal["obs", "state"] = "obs",
        none_duration: int = 1,
    ) -> None:
        if not callable(getattr(policy, "act", None)):
            raise TypeError(
                f"policy must have act(observation), got {type(policy).__name__}"
            )
        if observation not in ("obs", "state"):
            raise ValueError(
                f"observation must be 'obs' or 'state', got {observation!r}"
            )
        self.policy = policy
        self.observation = observation
        self.none_duration = none_duration

    def reset(self) -> None:
        """Start a game: reset the policy when it can be."""
        reset = getattr(self.policy, "reset", None)
        if callable(reset):
            reset()

    def get_action(self, player: int, state: GameState) -> PlayerAction:
        """Ask the policy, then decode its gridnet action as the env does."""
        obs: dict[str, np.ndarray] | GameSnapshot
        if self.observation == "state":
            obs = snapshot(state)
        else:
            obs = env_observation(state, player)
        action = self.policy.act(obs)
        return decode_action(state, player, action, self.none_duration)

    def __repr__(self) -> str:
        return f"EnvPolicyPlayer({self.policy!r}, observation={self.observation!r})"
