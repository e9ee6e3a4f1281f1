"""Layout helpers and reward rules shared by several tasks."""

from __future__ import annotations

from typing import Any

import numpy as np

from innatecoder.envs.karel.world import Direction, KarelWorld

__all__ = [
    "CollectAllMarkers",
    "DistanceToMarker",
    "bordered_walls",
    "collection_reward",
    "empty_room",
    "manhattan",
]


def bordered_walls(height: int, width: int) -> np.ndarray:
    """A wall grid with only the outer ring set, as every reference task starts."""
    walls = np.zeros((height, width), dtype=bool)
    walls[0, :] = walls[-1, :] = True
    walls[:, 0] = walls[:, -1] = True
    return walls


def empty_room(height: int, width: int, row: int, col: int) -> KarelWorld:
    """Outer walls, no markers, Karel at ``(row, col)`` facing East."""
    markers = np.zeros((height, width), dtype=int)
    return KarelWorld(bordered_walls(height, width), markers, row, col, Direction.EAST)


def manhattan(a: tuple[int, int], b: tuple[int, int]) -> int:
    """City-block distance between two cells."""
    return abs(a[0] - b[0]) + abs(a[1] - b[1])


def collection_reward(previous: int, current: int, initial: int) -> tuple[float, bool]:
    """Reward rule of the pick-everything tasks (Harvester, CleanHouse).

    Each marker removed is worth ``1/initial``; any increase is −1 and ends the
    episode, as does an empty floor.
    """
    if current > previous:
        return -1.0, True
    return (previous - current) / initial, current == 0


class CollectAllMarkers:
    """Episode rules of Harvester and CleanHouse (mixed into their env classes).

    Needs ``params["initial_markers"]``; see :func:`collection_reward`.
    """

    params: dict[str, Any]
    #: Moves and turns change no marker: their reward is (0.0, False).
    quiet_actions = (True, True, True, False, False)

    def start_episode(self, world: KarelWorld) -> None:
        """Remember the marker count to score each pick."""
        self._left = world.total_markers
        self._initial = self.params["initial_markers"]

    def reward(self, world: KarelWorld, action: int) -> tuple[float, bool]:
        """+1/initial per marker picked, −1 if markers are added.

        :func:`collection_reward`, inlined: this runs after every action.
        """
        left = world.total_markers
        previous = self._left
        self._left = left
        if left > previous:
            return -1.0, True
        return (previous - left) / self._initial, left == 0

    def progress(self) -> dict[str, Any]:
        """Markers still on the floor."""
        return {"markers_left": self._left}


class DistanceToMarker:
    """Distance bookkeeping of StairClimber and Maze (mixed into their env classes).

    Needs ``params["marker"]``; keeps ``_distance``, Karel's Manhattan distance to it
    after the last action.
    """

    params: dict[str, Any]

    def start_episode(self, world: KarelWorld) -> None:
        """Distance bookkeeping starts from where the robot stands."""
        self._distance = manhattan((world.row, world.col), self.params["marker"])

    def progress(self) -> dict[str, Any]:
        """Manhattan distance still to go."""
        return {"distance": self._distance}
