"""Rendering: RGB frames, text pictures, GIF files, and the env's render modes."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from innatecoder.envs import microrts
from innatecoder.envs.microrts.engine import GameState, make_unit_type_table
from innatecoder.envs.microrts.maps import load_map
from innatecoder.envs.microrts.rendering import (
    PLAYER_COLORS,
    render_ansi,
    render_frame,
    render_rgb,
    save_gif,
)


def _state(name="basesWorkers8x8"):
    return GameState.from_map(load_map(name), make_unit_type_table(2))


def test_rgb_frame_shape_walls_and_player_colours():
    """Frames are uint8 (H*cell, W*cell, 3); walls are grey; each player has its colour."""
    s = _state("BWDistantResources32x32")
    img = render_rgb(s, cell=8)
    assert img.shape == (256, 256, 3) and img.dtype == np.uint8
    wall = next(p for p in range(32 * 32) if s.terrain[p])
    x, y = wall % 32, wall // 32
    assert tuple(img[y * 8 + 4, x * 8 + 4]) == (110, 110, 110)
    for u in s.units:
        if u.player in (0, 1):
            tile = img[u.y * 8 : u.y * 8 + 8, u.x * 8 : u.x * 8 + 8].reshape(-1, 3)
            assert (tile == PLAYER_COLORS[u.player]).all(axis=1).any()
    with pytest.raises(ValueError, match="cell"):
        render_rgb(s, cell=2)


def test_ansi_picture_marks_units_by_owner():
    """The text picture shows a header and upper/lower case letters for the two players."""
    text = render_ansi(_state())
    lines = text.splitlines()
    assert lines[0].startswith("t=0/3000 bank0=5 bank1=5")
    assert lines[1][0] == "R" and lines[2][1:3] == "WB"
    assert lines[7][5:7] == "bw"


def test_save_gif_round_trip(tmp_path):
    """save_gif writes an animated GIF with one frame per image."""
    frames = [render_rgb(_state()) for _ in range(3)]
    frames[1] = frames[1].copy()
    frames[1][:8, :8] = 255
    out = tmp_path / "game.gif"
    assert save_gif(frames, out, fps=10) == 3
    with Image.open(out) as im:
        assert im.n_frames == 3 and im.size == (128, 128)
    with pytest.raises(ValueError, match="no frames"):
        save_gif([], out)
    with pytest.raises(ValueError, match="one size"):
        save_gif([frames[0], frames[0][:64]], out)


def test_save_gif_counts_the_frames_in_the_file(tmp_path):
    """Identical neighbours are merged by Pillow; the returned count is the file's."""
    a = render_rgb(_state())
    b = a.copy()
    b[:8, :8] = 255
    out = tmp_path / "game"  # no suffix: still written as a GIF
    assert save_gif([a, a, a, b, b], out, fps=10) == 2
    with Image.open(out) as im:
        assert im.format == "GIF" and im.n_frames == 2


def test_frame_strip_has_counter_and_legend():
    """render_frame adds a strip with the cycle counter and both players' colours."""
    s = _state()
    first = render_frame(s, names=("WorkerRush", "LightRush"))
    assert first.dtype == np.uint8 and first.shape == (8 * 16 + 48, 144, 3)
    board = render_rgb(s)
    assert (first[:128, 8:136] == board).all()
    strip = first[128:].reshape(-1, 3)
    for colour in PLAYER_COLORS:
        assert (strip == colour).all(axis=1).sum() >= 25  # a legend square
    s.cycle()
    later = render_frame(s, names=("WorkerRush", "LightRush"))
    assert (later[:128] == first[:128]).all()  # nothing moved in one idle cycle
    assert (later[128 : 128 + 16] != first[128 : 128 + 16]).any()  # the counter did
    big = render_frame(_state("BWDistantResources32x32"), cell=8)
    assert big.shape == (256 + 48, 256, 3)
    with pytest.raises(ValueError, match="two names"):
        render_frame(s, names=("only one",))


def test_env_render_modes():
    """The env renders rgb_array frames and ansi text, and rejects unknown modes."""
    e = microrts.parallel_env(map_name="NoWhereToRun9x8", render_mode="rgb_array")
    e.reset(seed=0)
    assert e.render().shape == (8 * 16, 9 * 16, 3)
    a = microrts.parallel_env(map_name="NoWhereToRun9x8", render_mode="ansi")
    a.reset(seed=0)
    assert "R" in a.render()
    assert microrts.parallel_env().render_mode is None


def test_pettingzoo_render_test():
    """PettingZoo's render_test passes for every declared mode (it probes 'human' first)."""
    from pettingzoo.test import render_test

    def make(render_mode=None):
        mode = None if render_mode == "human" else render_mode
        return microrts.env(
            map_name="NoWhereToRun9x8", render_mode=mode, max_cycles=100
        )

    render_test(make)
