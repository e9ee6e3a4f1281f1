"""Pictures of a MicroRTS game: RGB arrays drawn with numpy, text, and GIF files.

The RGB picture draws one ``cell x cell`` square per map cell: walls grey, resources
green (with their remaining amount as a bar), buildings as filled squares and mobile
units as discs, blue for player 0 and red for player 1; a bar along the top of each unit
shows its hit points, a yellow dot a worker's load, and a white outline a busy unit.
:func:`render_frame` adds a strip under the map with the cycle counter and a legend of
the players' colours (what a GIF of a game needs to be read on its own); the text is
drawn with Pillow's built-in font.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from .engine import GameState

__all__ = ["render_rgb", "render_frame", "render_ansi", "save_gif", "PLAYER_COLORS"]

PLAYER_COLORS = ((66, 135, 245), (235, 64, 52))
_BG = (24, 24, 24)
_GRID = (40, 40, 40)
_WALL = (110, 110, 110)
_RESOURCE = (46, 160, 67)
_HP = (255, 255, 255)
_HP_BACK = (80, 0, 0)
_LOAD = (250, 215, 40)
_BUSY = (230, 230, 230)
_TEXT = (225, 225, 225)
_FONT_SIZE = 11
_LINE = 14  # pixels per text line of the strip
_MIN_WIDTH = 144  # narrow maps get a wider strip, so the legend stays readable
_RADIUS = {"Worker": 0.26, "Light": 0.32, "Heavy": 0.42, "Ranged": 0.32}
_LETTERS = {
    "Resource": "R",
    "Base": "B",
    "Barracks": "K",
    "Worker": "W",
    "Light": "L",
    "Heavy": "H",
    "Ranged": "A",
}


def _disc(cell: int, frac: float) -> np.ndarray:
    yy, xx = np.mgrid[0:cell, 0:cell]
    c = (cell - 1) / 2.0
    return (xx - c) ** 2 + (yy - c) ** 2 <= (frac * cell) ** 2


def render_rgb(state: GameState, cell: int = 16) -> np.ndarray:
    """Draw ``state`` as an ``(height * cell, width * cell, 3)`` uint8 image.

    Args:
        state: The game.
        cell: Pixels per map cell (at least 6).
    """
    if not isinstance(cell, int) or cell < 6:
        raise ValueError(f"cell must be an int of at least 6 pixels, got {cell!r}")
    w, h = state.width, state.height
    img = np.empty((h * cell, w * cell, 3), dtype=np.uint8)
    img[:] = _BG
    img[::cell, :] = _GRID
    img[:, ::cell] = _GRID
    for p in range(w * h):
        if state.terrain[p]:
            x, y = p % w, p // w
            img[y * cell : (y + 1) * cell, x * cell : (x + 1) * cell] = _WALL
    discs = {name: _disc(cell, r) for name, r in _RADIUS.items()}
    pad = max(1, cell // 8)
    bar = max(1, cell // 8)
    assignments = state.assignments
    for u in state.units:
        x0, y0 = u.x * cell, u.y * cell
        tile = img[y0 : y0 + cell, x0 : x0 + cell]
        name = u.type.name
        if u.type.is_resource:
            tile[pad:-pad, pad:-pad] = _RESOURCE
            left = min(1.0, u.resources / 25.0)
            n = max(1, int(round(left * (cell - 2 * pad))))
            tile[cell - pad - bar : cell - pad, pad : pad + n] = _LOAD
            continue
        color = PLAYER_COLORS[u.player] if u.player in (0, 1) else (200, 200, 200)
        if name in discs:
            tile[discs[name]] = color
        else:
            inner = pad if name == "Base" else 2 * pad
            tile[inner:-inner, inner:-inner] = color
        if u in assignments:
            tile[0, :] = _BUSY
            tile[-1, :] = _BUSY
            tile[:, 0] = _BUSY
            tile[:, -1] = _BUSY
        frac = max(0.0, min(1.0, u.hp / max(1, u.type.hp)))
        tile[1 : 1 + bar, 1 : cell - 1] = _HP_BACK
        tile[1 : 1 + bar, 1 : 1 + max(1, int(round(frac * (cell - 2))))] = _HP
        if u.resources > 0:
            c = cell // 2
            r = max(1, cell // 10)
            tile[c - r : c + r, c - r : c + r] = _LOAD
    return img


def _font() -> Any:
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=_FONT_SIZE)
    except (TypeError, ImportError, OSError):  # Pillow without FreeType: bitmap font
        return ImageFont.load_default()


def _fit(draw: Any, text: str, font: Any, width: int) -> str:
    """``text``, cut short with ``...`` until it fits ``width`` pixels."""
    if draw.textlength(text, font=font) <= width:
        return text
    while text and draw.textlength(text + "...", font=font) > width:
        text = text[:-1]
    return text + "..."


def render_frame(
    state: GameState, cell: int = 16, names: Sequence[str] | None = None
) -> np.ndarray:
    """The map picture (:func:`render_rgb`) above a strip that says when and who is who.

    The strip holds ``cycle T / MAX`` and one line per player: a square of the
    player's colour, then ``P0`` or ``P1`` and the player's name when ``names`` is given.
    Maps narrower than 144 pixels are centred on a strip that wide.

    Args:
        state: The game.
        cell: Pixels per map cell (at least 6).
        names: Optional names of player 0 and player 1 (bot names, say).
    """
    from PIL import Image, ImageDraw

    if names is not None and len(names) != 2:
        raise ValueError(
            f"names must hold two names (player 0, player 1), got {names!r}"
        )
    board = render_rgb(state, cell)
    h, w = board.shape[:2]
    width = max(w, _MIN_WIDTH)
    img = np.empty((h + 3 * _LINE + 6, width, 3), dtype=np.uint8)
    img[:] = _BG
    left = (width - w) // 2
    img[:h, left : left + w] = board
    picture = Image.fromarray(img, "RGB")
    draw = ImageDraw.Draw(picture)
    font = _font()
    y = h + 3
    draw.text((4, y), f"cycle {state.time} / {state.max_cycles}", fill=_TEXT, font=font)
    box = _LINE - 5
    for p in (0, 1):
        y += _LINE
        draw.rectangle((4, y + 2, 4 + box, y + 2 + box), fill=PLAYER_COLORS[p])
        label = f"P{p}" if names is None else f"P{p} {names[p]}"
        draw.text(
            (8 + box, y),
            _fit(draw, label, font, width - 12 - box),
            fill=_TEXT,
            font=font,
        )
    return np.asarray(picture, dtype=np.uint8).copy()


def render_ansi(state: GameState) -> str:
    """A text picture: a header line, then one row of characters per map row.

    ``#`` wall, ``R`` resource, ``B`` base, ``K`` barracks, ``W`` worker, ``L`` light,
    ``H`` heavy, ``A`` ranged; upper case for player 0, lower case for player 1.
    """
    w, h = state.width, state.height
    rows = [
        ["#" if state.terrain[x + y * w] else "." for x in range(w)] for y in range(h)
    ]
    for u in state.units:
        ch = _LETTERS.get(u.type.name, "?")
        rows[u.y][u.x] = ch.lower() if u.player == 1 else ch
    header = (
        f"t={state.time}/{state.max_cycles} bank0={state.banks[0]} bank1={state.banks[1]} "
        f"units0={state.unit_count(0)} units1={state.unit_count(1)}"
    )
    return "\n".join([header, *("".join(r) for r in rows)]) + "\n"


def save_gif(
    frames: Iterable[np.ndarray] | Sequence[np.ndarray],
    path: str | os.PathLike[str],
    fps: float = 15.0,
) -> int:
    """Write RGB frames to an animated GIF with pillow.

    Args:
        frames: ``(H, W, 3)`` uint8 images, all the same size.
        path: Output file.
        fps: Frames per second.

    Pillow stores a frame identical to the one before it as a longer showing of that
    frame (the animation's timing is kept), so the file may hold fewer frames than
    given; :func:`render_frame` pictures all differ (their cycle counters do).

    Returns:
        How many frames the written file holds (read back from it).

    Raises:
        ValueError: No frames, frames of different sizes, or a bad ``fps``.
    """
    from PIL import Image

    if not fps > 0:
        raise ValueError(f"fps must be positive, got {fps!r}")
    images = []
    shape = None
    for f in frames:
        a = np.asarray(f)
        if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] != 3:
            raise ValueError(
                f"frames must be (H, W, 3) uint8 arrays, got {a.dtype} {a.shape}"
            )
        if shape is None:
            shape = a.shape
        elif a.shape != shape:
            raise ValueError(f"all frames must have one size: {shape} vs {a.shape}")
        images.append(Image.fromarray(a, "RGB"))
    if not images:
        raise ValueError("no frames to save")
    duration = max(20, int(round(1000.0 / fps)))
    images[0].save(
        os.fspath(path),
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=duration,
        loop=0,
        optimize=False,
    )
    with Image.open(os.fspath(path)) as written:
        return int(getattr(written, "n_frames", 1))
