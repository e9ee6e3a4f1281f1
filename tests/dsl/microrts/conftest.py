"""Constructed MicroRTS states for the interpreter tests (as fixtures: importlib mode)."""

from __future__ import annotations

import pytest

from innatecoder.envs.microrts.engine import GameState, Unit, make_unit_type_table

#: Map letters: upper case player 0, lower case player 1; R a resource, # a wall.
_TYPES = {"b": "Base", "k": "Barracks", "w": "Worker", "l": "Light", "h": "Heavy"}
_TYPES["a"] = "Ranged"


def build_state(rows: list[str], banks: tuple[int, int] = (20, 20)) -> GameState:
    """A state from an ASCII map; units get ids in reading order (engine order)."""
    utt = make_unit_type_table(2)
    h, w = len(rows), len(rows[0])
    terrain = [1 if ch == "#" else 0 for row in rows for ch in row]
    units = []
    for y, row in enumerate(rows):
        for x, ch in enumerate(row):
            if ch in ".#":
                continue
            if ch == "R":
                units.append(Unit(utt["Resource"], len(units), -1, x, y, 20))
            else:
                player = 0 if ch.isupper() else 1
                units.append(Unit(utt[_TYPES[ch.lower()]], len(units), player, x, y))
    return GameState(utt, w, h, terrain, banks, units)


@pytest.fixture
def make_state():
    """The :func:`build_state` helper."""
    return build_state
