"""Seeder."""

from __future__ import annotations

from typing import Any

import numpy as np

from innatecoder.envs.karel.env import KarelEnv, TaskParams
from innatecoder.envs.karel.tasks._common import empty_room
from innatecoder.envs.karel.world import KarelWorld

__all__ = ["SeederEnv"]


class SeederEnv(KarelEnv):
    """Put exactly one marker on every cell of an empty field.

    ## Description
    An empty walled field; Karel must seed every inner cell with one marker.

    ## Initial state
    Outer walls, no markers. Draw order: column ``randint(2, W-2)``, then row
    ``randint(1, H-1)``; Karel faces East.

    ## Rewards
    | event | reward |
    |---|---|
    | a marker is put on an empty cell | +1/((H-2)(W-2)) |
    | a cell holds more than one marker | −1 |
    | the number of markers drops | −1 |

    ## Termination
    All ``(H-2)(W-2)`` cells seeded, a −1 case, or a crash.

    ## Registered ids
    `Karel-Seeder-v0`; 8×8.

    ## Differences from prog_policies
    None.

    ## Version history
    v0: first release.
    """

    task_name = "Seeder"
    #: A move or turn changes no marker, and no cell holds two while the episode
    #: lasts (that ends it), so their reward is (0.0, False).
    quiet_actions = (True, True, True, False, False)

    def initial_state(
        self, rng: np.random.RandomState, height: int, width: int
    ) -> tuple[KarelWorld, TaskParams]:
        """Column first, then row (the reference's order)."""
        col = rng.randint(2, width - 2)
        row = rng.randint(1, height - 1)
        world = empty_room(height, width, row, col)
        return world, {"cells": (height - 2) * (width - 2)}

    def start_episode(self, world: KarelWorld) -> None:
        """The field starts empty."""
        self._placed = 0

    def reward(self, world: KarelWorld, action: int) -> tuple[float, bool]:
        """+1/36 per seeded cell; −1 for a double marker or a pick."""
        placed = world.total_markers
        reward = (placed - self._placed) / self.params["cells"]
        done = False
        # Only Karel's cell can change in one step, and no cell held two before it.
        if world.markers_at(world.row, world.col) > 1:
            reward, done = -1.0, True
        elif placed < self._placed:
            reward, done = -1.0, True
        elif placed == self.params["cells"]:
            done = True
        self._placed = placed
        return reward, done

    def progress(self) -> dict[str, Any]:
        """Markers on the field."""
        return {"markers_placed": self._placed}
