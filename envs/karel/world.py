"""The Karel world: grid, walls, markers, the robot, its five actions and its perceptions.

The world owns the observation tensor and keeps it in sync with every change, so the
env never rebuilds it. It has no gymnasium dependency: tasks and the env drive it.

Layout (as prog_policies' ``KarelEnvironment``): a ``uint8`` tensor of shape
``(16, height, width)``; channels 0-3 are the robot facing North/East/South/West (set at
the robot's cell only), channel 4 is a wall, channels 5..15 are one-hot marker counts
0..10. Row 0 is the top row; North is ``row - 1``, East ``col + 1``.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np

__all__ = [
    "ACTION_METHODS",
    "Action",
    "ACTION_NAMES",
    "Direction",
    "KarelWorld",
    "MAX_MARKERS",
    "NUM_CHANNELS",
    "WALL_CHANNEL",
    "MARKER_CHANNEL",
]

#: Most markers a cell can hold; putting one more crashes a crashable world.
MAX_MARKERS = 10
#: Channels of the observation tensor: 4 directions, walls, 11 marker counts.
NUM_CHANNELS = 16
#: Channel that marks walls.
WALL_CHANNEL = 4
#: Channel of "0 markers"; channel ``MARKER_CHANNEL + n`` means n markers.
MARKER_CHANNEL = 5


class Direction(IntEnum):
    """Headings, in the order of the first four observation channels."""

    NORTH = 0
    EAST = 1
    SOUTH = 2
    WEST = 3


class Action(IntEnum):
    """The five Karel actions, in the order of the env's ``Discrete(5)`` space."""

    MOVE = 0
    TURN_LEFT = 1
    TURN_RIGHT = 2
    PICK_MARKER = 3
    PUT_MARKER = 4


#: DSL names of the actions, indexed by :class:`Action`.
ACTION_NAMES: tuple[str, ...] = (
    "move",
    "turnLeft",
    "turnRight",
    "pickMarker",
    "putMarker",
)

# Row/column offsets of one step in each direction (N, E, S, W).
_DROW = (-1, 0, 1, 0)
_DCOL = (0, 1, 0, -1)
# Heading after a left / right turn, indexed by heading.
_LEFT = (3, 0, 1, 2)
_RIGHT = (1, 2, 3, 0)


class KarelWorld:
    """Mutable Karel grid with the reference's crash rules.

    Args:
        walls: boolean ``(height, width)`` array, True where a wall stands.
        markers: integer ``(height, width)`` array of marker counts (0..10).
        row: robot row.
        col: robot column.
        direction: robot heading (0 North, 1 East, 2 South, 3 West).
        crashable: True (the InnateCoder setting) makes a blocked move, a pick from an
            empty cell and an 11th marker crash the world; False gives the LEAPS
            behaviour (a blocked move turns the robot around, the others do nothing).
    """

    __slots__ = (
        "height",
        "width",
        "row",
        "col",
        "direction",
        "crashable",
        "crashed",
        "total_markers",
        "state",
        "_walls",
        "_markers",
        "_cells",
        "_hw",
    )

    def __init__(
        self,
        walls: np.ndarray,
        markers: np.ndarray,
        row: int,
        col: int,
        direction: int,
        *,
        crashable: bool = True,
    ) -> None:
        walls = np.asarray(walls, dtype=bool)
        markers = np.asarray(markers)
        if walls.ndim != 2 or markers.shape != walls.shape:
            raise ValueError(
                f"walls and markers must be 2-D arrays of one shape, got "
                f"{walls.shape} and {markers.shape}"
            )
        if markers.min(initial=0) < 0 or markers.max(initial=0) > MAX_MARKERS:
            raise ValueError(f"marker counts must lie in 0..{MAX_MARKERS}")
        self.height, self.width = walls.shape
        if not (0 <= row < self.height and 0 <= col < self.width):
            raise ValueError(f"robot position {(row, col)} is outside the grid")
        if walls[row, col]:
            raise ValueError(f"robot position {(row, col)} is a wall")
        if direction not in (0, 1, 2, 3):
            raise ValueError(f"direction must be 0..3, got {direction!r}")
        self.row, self.col, self.direction = int(row), int(col), int(direction)
        self.crashable = crashable
        self.crashed = False
        # Flat Python lists (index row * width + col) for the hot path: indexing them
        # is several times cheaper than indexing numpy scalars, and a reset copies
        # each in one call.
        self._walls = walls.ravel().tolist()
        self._markers = markers.astype(int).ravel().tolist()
        self.total_markers = int(markers.sum())
        self.state = np.zeros((NUM_CHANNELS, self.height, self.width), dtype=np.uint8)
        self.state[WALL_CHANNEL] = walls
        rows, cols = np.indices(walls.shape)
        self.state[MARKER_CHANNEL + markers.astype(int), rows, cols] = 1
        self.state[self.direction, self.row, self.col] = 1
        self._hw = self.height * self.width
        self._cells = _flat_view(self.state)

    # ------------------------------------------------------------------ queries
    def is_clear(self, row: int, col: int) -> bool:
        """True if ``(row, col)`` is inside the grid and not a wall."""
        return (
            0 <= row < self.height
            and 0 <= col < self.width
            and not self._walls[row * self.width + col]
        )

    def front_is_clear(self) -> bool:
        """The cell ahead of the robot is free."""
        d = self.direction
        return self.is_clear(self.row + _DROW[d], self.col + _DCOL[d])

    def left_is_clear(self) -> bool:
        """The cell to the robot's left is free."""
        d = (self.direction - 1) % 4
        return self.is_clear(self.row + _DROW[d], self.col + _DCOL[d])

    def right_is_clear(self) -> bool:
        """The cell to the robot's right is free."""
        d = (self.direction + 1) % 4
        return self.is_clear(self.row + _DROW[d], self.col + _DCOL[d])

    def markers_present(self) -> bool:
        """The robot's cell holds at least one marker."""
        return self._markers[self.row * self.width + self.col] > 0

    def markers_at(self, row: int, col: int) -> int:
        """Number of markers on ``(row, col)``."""
        return self._markers[row * self.width + col]

    def is_wall(self, row: int, col: int) -> bool:
        """True if ``(row, col)`` holds a wall (the cell must be inside the grid)."""
        return self._walls[row * self.width + col]

    @property
    def walls(self) -> np.ndarray:
        """Boolean ``(height, width)`` copy of the wall grid."""
        return np.array(self._walls, dtype=bool).reshape(self.height, self.width)

    @property
    def markers(self) -> np.ndarray:
        """Integer ``(height, width)`` copy of the marker counts."""
        return np.array(self._markers, dtype=np.int64).reshape(self.height, self.width)

    # ------------------------------------------------------------------ actions
    def apply(self, action: int) -> None:
        """Run one action (see :class:`Action`); crash rules as the reference."""
        ACTION_METHODS[action](self)

    def move(self) -> None:
        """Step forward; blocked: crash, or turn around when not crashable."""
        d = self.direction
        r, c = self.row + _DROW[d], self.col + _DCOL[d]
        w = self.width
        if 0 <= r < self.height and 0 <= c < w and not self._walls[r * w + c]:
            if self.crashed:
                return
            cells = self._cells
            base = d * self._hw
            cells[base + self.row * w + self.col] = 0
            cells[base + r * w + c] = 1
            self.row, self.col = r, c
        elif self.crashable:
            self.crashed = True
        else:
            self._turn((d + 2) % 4)

    def turn_left(self) -> None:
        """Turn 90 degrees anticlockwise."""
        # _turn(_LEFT[d]) inlined: turns are a third of the actions evaluation plays
        d = self.direction
        cell = self.row * self.width + self.col
        hw = self._hw
        cells = self._cells
        cells[d * hw + cell] = 0
        d = self.direction = _LEFT[d]
        cells[d * hw + cell] = 1

    def turn_right(self) -> None:
        """Turn 90 degrees clockwise."""
        d = self.direction  # _turn(_RIGHT[d]) inlined, as in turn_left
        cell = self.row * self.width + self.col
        hw = self._hw
        cells = self._cells
        cells[d * hw + cell] = 0
        d = self.direction = _RIGHT[d]
        cells[d * hw + cell] = 1

    def _turn(self, new_direction: int) -> None:
        cell = self.row * self.width + self.col
        cells = self._cells
        hw = self._hw
        cells[self.direction * hw + cell] = 0
        cells[new_direction * hw + cell] = 1
        self.direction = new_direction

    def pick_marker(self) -> None:
        """Take a marker; an empty cell crashes a crashable world."""
        i = self.row * self.width + self.col
        markers = self._markers
        n = markers[i]
        if n == 0:
            if self.crashable:
                self.crashed = True
            return
        markers[i] = n - 1  # set_markers(row, col, n - 1), inlined
        self.total_markers -= 1
        cells = self._cells
        hw = self._hw
        cells[(MARKER_CHANNEL + n) * hw + i] = 0
        cells[(MARKER_CHANNEL + n - 1) * hw + i] = 1

    def put_marker(self) -> None:
        """Drop a marker; an 11th marker crashes a crashable world."""
        i = self.row * self.width + self.col
        markers = self._markers
        n = markers[i]
        if n == MAX_MARKERS:
            if self.crashable:
                self.crashed = True
            return
        markers[i] = n + 1  # set_markers(row, col, n + 1), inlined
        self.total_markers += 1
        cells = self._cells
        hw = self._hw
        cells[(MARKER_CHANNEL + n) * hw + i] = 0
        cells[(MARKER_CHANNEL + n + 1) * hw + i] = 1

    # ---------------------------------------------------------- task-side edits
    def set_markers(self, row: int, col: int, count: int) -> None:
        """Set a cell's marker count, keeping the tensor and the total in sync."""
        i = row * self.width + col
        old = self._markers[i]
        if old == count:
            return
        self._markers[i] = count
        self.total_markers += count - old
        cells = self._cells
        cells[(MARKER_CHANNEL + old) * self._hw + i] = 0
        cells[(MARKER_CHANNEL + count) * self._hw + i] = 1

    def set_wall(self, row: int, col: int, wall: bool) -> None:
        """Add or remove a wall (tasks do this: DoorKey's door, OneStroke's trail)."""
        self._walls[row * self.width + col] = wall
        self.state[WALL_CHANNEL, row, col] = wall

    def place_robot(self, row: int, col: int, direction: int) -> None:
        """Teleport the robot (for hand-built situations; tasks never do this)."""
        if not self.is_clear(row, col):
            raise ValueError(f"cannot place the robot on {(row, col)}: wall or outside")
        if direction not in (0, 1, 2, 3):
            raise ValueError(f"direction must be 0..3, got {direction!r}")
        self.state[self.direction, self.row, self.col] = 0
        self.row, self.col, self.direction = row, col, direction
        self.state[direction, row, col] = 1

    def __getstate__(self) -> dict[str, object]:
        """Pickle the world without its flat view (rebuilt on load)."""
        return {k: getattr(self, k) for k in self.__slots__ if k != "_cells"}

    def __setstate__(self, state: dict[str, object]) -> None:
        for k, v in state.items():
            object.__setattr__(self, k, v)
        self._cells = _flat_view(self.state)

    def copy(self) -> KarelWorld:
        """An independent copy (cheaper than rebuilding from arrays)."""
        other = object.__new__(KarelWorld)
        other.height, other.width = self.height, self.width
        other.row, other.col, other.direction = self.row, self.col, self.direction
        other.crashable, other.crashed = self.crashable, self.crashed
        other.total_markers = self.total_markers
        state = other.state = self.state.copy()
        other._walls = self._walls.copy()
        other._markers = self._markers.copy()
        other._hw = self._hw
        other._cells = _flat_view(state)
        return other


def _flat_view(state: np.ndarray) -> memoryview:
    """A writable flat byte view of ``state``: an item write costs a third of numpy's."""
    return memoryview(state).cast("B")


#: The world's action methods indexed by action code (``apply``'s dispatch; an
#: evaluation loop calls ``ACTION_METHODS[action](world)`` to save a call).
ACTION_METHODS = (
    KarelWorld.move,
    KarelWorld.turn_left,
    KarelWorld.turn_right,
    KarelWorld.pick_marker,
    KarelWorld.put_marker,
)
