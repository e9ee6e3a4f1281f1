"""The shipped MicroRTS maps (XML data files) and the map loader.

Each ``<name>.xml`` beside this module was written from the published layout of the map
of the same name (see ``docs/microrts-engine.md``); unit order and ids follow the
official files, since scripted bots break ties by unit order. Any official MicroRTS map
file can be loaded by path as well.

Example:
    >>> from innatecoder.envs.microrts.maps import load_map
    >>> m = load_map("basesWorkers8x8")
    >>> (m.width, m.height, m.banks)
    (8, 8, (5, 5))
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

from ..engine.mapfile import GameMap, parse_map_xml, read_map_file

__all__ = ["load_map", "map_names", "MAP_NAMES"]

MAP_NAMES: tuple[str, ...] = (
    "NoWhereToRun9x8",
    "basesWorkers8x8",
    "basesWorkers16x16A",
    "basesWorkers24x24",
    "DoubleGame24x24",
    "BWDistantResources32x32",
    "basesWorkers32x32A",
    "LetMeOut16x8",
    "BloodBath64x64",
)

# Other spellings used by MicroRTS code and papers.
_ALIASES = {
    "basesWorkers8x8A": "basesWorkers8x8",
    "basesWorkers16x16": "basesWorkers16x16A",
    "basesWorkers24x24A": "basesWorkers24x24",
    "letMeOut": "LetMeOut16x8",
    "letMeOut16x8": "LetMeOut16x8",
    # the Lelis-group code and the paper use variant B of the BroodWar conversion
    "BloodBath": "BloodBath64x64",
    "BloodBath.scmB": "BloodBath64x64",
    "(4)BloodBath.scmB": "BloodBath64x64",
}


def map_names() -> tuple[str, ...]:
    """Names of the shipped maps."""
    return MAP_NAMES


def load_map(name_or_path: str | os.PathLike[str]) -> GameMap:
    """Load a shipped map by name, or any official MicroRTS XML map file by path.

    Args:
        name_or_path: A name from :data:`MAP_NAMES` (a few official aliases such as
            ``basesWorkers8x8A`` are accepted too) or a path to an ``.xml`` map.

    Raises:
        ValueError: Neither a shipped map name nor an existing file.
        MapFormatError: The file is not a valid MicroRTS map.
    """
    if isinstance(name_or_path, str) and not name_or_path.lower().endswith(".xml"):
        name = _ALIASES.get(name_or_path, name_or_path)
        if name in MAP_NAMES:
            data = resources.files(__name__).joinpath(f"{name}.xml").read_bytes()
            return parse_map_xml(data, name=name)
    p = Path(name_or_path)
    if p.is_file():
        return read_map_file(p)
    raise ValueError(
        f"unknown map {str(name_or_path)!r}: not a shipped map ({', '.join(MAP_NAMES)}) "
        f"and no such file"
    )
