"""The table of every registered Karel id, and the loop that registers it.

``gymnasium.make("Karel-Seeder-v0")`` works once :mod:`innatecoder.envs` is imported
(``import innatecoder.envs``, or ``gym.register_envs(innatecoder.envs)``, Gymnasium's
idiom for an import made only for its registrations: Gymnasium 1.x loads no plugins);
``gymnasium.make("innatecoder.envs:Karel-Seeder-v0")`` imports it by itself (the form
to use in subprocess vector-env workers). This table is the one list of Karel tasks:
``TASK_NAMES``, the tasks package's exports and the demo programs derive from it.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import gymnasium as gym

__all__ = [
    "KAREL_ENVS",
    "KarelSpec",
    "register_karel_envs",
    "DEFAULT_MAX_EPISODE_STEPS",
]

#: Step limit of every Karel id; the program budget of the reference is 10,000 calls.
DEFAULT_MAX_EPISODE_STEPS = 10_000

_TASKS = "innatecoder.envs.karel.tasks"


class KarelSpec(NamedTuple):
    """One registered id: task name, entry point, constructor kwargs."""

    task: str
    entry_point: str
    kwargs: dict[str, Any]

    @property
    def env_id(self) -> str:
        """The gymnasium id, ``Karel-<task>-v0``."""
        return f"Karel-{self.task}-v0"


KAREL_ENVS: tuple[KarelSpec, ...] = (
    KarelSpec("StairClimber", f"{_TASKS}.stair_climber:StairClimberEnv", {}),
    KarelSpec(
        "StairClimberSparse",
        f"{_TASKS}.stair_climber:StairClimberEnv",
        {"sparse": True},
    ),
    KarelSpec("FourCorners", f"{_TASKS}.four_corners:FourCornersEnv", {}),
    KarelSpec("TopOff", f"{_TASKS}.top_off:TopOffEnv", {}),
    KarelSpec("Maze", f"{_TASKS}.maze:MazeEnv", {}),
    KarelSpec("MazeSparse", f"{_TASKS}.maze:MazeEnv", {"sparse": True}),
    KarelSpec("CleanHouse", f"{_TASKS}.clean_house:CleanHouseEnv", {}),
    KarelSpec("Harvester", f"{_TASKS}.harvester:HarvesterEnv", {}),
    KarelSpec("DoorKey", f"{_TASKS}.door_key:DoorKeyEnv", {}),
    KarelSpec("OneStroke", f"{_TASKS}.one_stroke:OneStrokeEnv", {}),
    KarelSpec("Seeder", f"{_TASKS}.seeder:SeederEnv", {}),
    KarelSpec("Snake", f"{_TASKS}.snake:SnakeEnv", {}),
)


def register_karel_envs() -> None:
    """Register every id of :data:`KAREL_ENVS` (idempotent)."""
    for spec in KAREL_ENVS:
        if spec.env_id in gym.registry:
            continue
        gym.register(
            id=spec.env_id,
            entry_point=spec.entry_point,
            kwargs=dict(spec.kwargs),
            max_episode_steps=DEFAULT_MAX_EPISODE_STEPS,
        )
