"""Karel the Robot: world, tasks and the Gymnasium env (ids ``Karel-<Task>-v0``)."""

from __future__ import annotations

from typing import Any

from innatecoder.envs.karel.env import KarelEnv
from innatecoder.envs.karel.rendering import render_ansi, render_rgb, save_gif
from innatecoder.envs.karel.world import (
    ACTION_NAMES,
    MAX_MARKERS,
    Action,
    Direction,
    KarelWorld,
)
from innatecoder.envs.registration import KAREL_ENVS

__all__ = [
    "ACTION_NAMES",
    "MAX_MARKERS",
    "PAPER_TASKS",
    "Action",
    "Direction",
    "KarelEnv",
    "KarelWorld",
    "TASK_NAMES",
    "make",
    "record_gif",
    "render_ansi",
    "render_rgb",
    "save_gif",
]

#: Task names accepted by :func:`make` (``Karel-<name>-v0``), in the order of
#: :data:`~innatecoder.envs.registration.KAREL_ENVS`, the one table of Karel ids.
TASK_NAMES: tuple[str, ...] = tuple(spec.task for spec in KAREL_ENVS)


#: The ten tasks of the InnateCoder paper's Karel experiment, in the paper's order
#: (a selection, not a list of ids: every name is in :data:`TASK_NAMES`).
PAPER_TASKS: tuple[str, ...] = (
    "StairClimberSparse",
    "MazeSparse",
    "TopOff",
    "FourCorners",
    "Harvester",
    "CleanHouse",
    "DoorKey",
    "OneStroke",
    "Seeder",
    "Snake",
)


def make(task: str, **kwargs: Any) -> Any:
    """``gymnasium.make`` for a task name, with a clear error for an unknown one.

    Example:
        >>> from innatecoder.envs.karel import make
        >>> make("Seeder").reset(seed=0)[0].shape
        (16, 8, 8)
    """
    import gymnasium as gym

    import innatecoder.envs  # noqa: F401  (registers the ids)

    if task not in TASK_NAMES:
        raise ValueError(
            f"unknown Karel task {task!r}; choose one of {list(TASK_NAMES)}"
        )
    return gym.make(f"Karel-{task}-v0", **kwargs)


def record_gif(
    env: Any, actions: Any, path: str, *, seed: int = 0, fps: int = 8
) -> Any:
    """Play ``actions`` (ints, or a policy with ``act(obs)``) and save the episode as a GIF.

    ``env`` must have been made with ``render_mode="rgb_array"``. A policy is asked for
    actions until it returns None or the episode ends.
    """
    if getattr(env, "render_mode", None) != "rgb_array":
        raise ValueError('record_gif needs an env made with render_mode="rgb_array"')
    obs, _ = env.reset(seed=seed)
    frames = [env.render()]
    policy = actions if hasattr(actions, "act") else None
    if policy is not None and hasattr(policy, "reset"):
        policy.reset()
    script = iter(()) if policy is not None else iter(actions)
    while True:
        action = policy.act(obs) if policy is not None else next(script, None)
        if action is None:
            break
        obs, _, terminated, truncated, _ = env.step(action)
        frames.append(env.render())
        if terminated or truncated:
            break
    return save_gif(frames, path, fps=fps)
