"""The bots' A* loop: the compiled kernel (numba) answers exactly as the Python one."""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
from pathlib import Path

import pytest

from innatecoder.envs.microrts.bots import astar_kernel, make_bot, play_game
from innatecoder.envs.microrts.engine import GameState, make_unit_type_table
from innatecoder.envs.microrts.maps import load_map

needs_numba = pytest.mark.skipif(
    astar_kernel.compiled_kernel() is None, reason="numba not installed"
)


def _padded_map(rng: random.Random, w: int, h: int, density: float) -> bytearray:
    ww = w + 2
    pb = bytearray(b"\x01") * (ww * (h + 2))
    for y in range(h):
        for x in range(w):
            pb[(y + 1) * ww + x + 1] = 1 if rng.random() < density else 0
    return pb


@needs_numba
def test_compiled_search_equals_python_search():
    """Same first step and the same seen map (codes included) on random maps."""
    rng = random.Random(7)
    found = failed = 0
    for _ in range(1500):
        w, h = rng.randrange(1, 24), rng.randrange(1, 24)
        pb = _padded_map(rng, w, h, rng.choice((0.0, 0.1, 0.3, 0.5)))
        ww = w + 2
        sx, sy = rng.randrange(w), rng.randrange(h)
        start = (sy + 1) * ww + sx + 1
        pb[start] = 0
        tx, ty = rng.randrange(-2, w + 2), rng.randrange(-2, h + 2)
        r = rng.choice((0, 1, 2, 3))
        if (sx - tx) ** 2 + (sy - ty) ** 2 <= r * r:
            continue
        args = (pb, ww, start, tx + 1, ty + 1, r * r)
        d_py, seen_py = astar_kernel.bucket_astar_python(*args)
        d_c, seen_c = astar_kernel.bucket_astar_compiled(*args)
        assert d_c == d_py
        assert bytes(seen_c) == bytes(seen_py)
        found += d_py >= 0
        failed += d_py < 0
    assert found > 300 and failed > 300


GOLDEN = json.loads(
    (Path(__file__).parent / "data" / "bots_java_golden.json").read_text()
)["games"]
SOME = [
    g
    for g in GOLDEN
    if g["utt_version"] == 2
    and g["p1"] == "LightRush"
    and g["map"] in ("BWDistantResources32x32", "BloodBath64x64")
]


@pytest.mark.parametrize("game", SOME, ids=lambda g: f"{g['map']}-{g['p0']}")
def test_python_search_plays_the_java_games_too(game, monkeypatch):
    """With the Python loop forced, golden games still end as in Java."""
    monkeypatch.setattr(astar_kernel, "_chosen", astar_kernel.bucket_astar_python)
    state = GameState.from_map(
        load_map(game["map"]), make_unit_type_table(2), max_cycles=game["max_cycles"]
    )
    r = play_game(state, make_bot(game["p0"]), make_bot(game["p1"]), skip=True)
    assert (r.winner, r.cycles, list(r.state.banks)) == (
        game["winner"],
        game["cycles"],
        game["banks"],
    )


def test_no_jit_switch_keeps_python():
    """INNATECODER_NO_JIT=1 leaves the bots on the Python loop, and says so on request."""
    code = (
        "from innatecoder.envs.microrts.bots import astar_kernel as k\n"
        "print(k.compiled_kernel() is None)\n"
        "try:\n"
        "    k.bucket_astar_compiled(bytearray(9), 3, 4, 2, 1, 0)\n"
        "except RuntimeError as e:\n"
        "    print('numba' in str(e))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env={"INNATECODER_NO_JIT": "1", "PATH": ""},
    )
    assert out.stdout.split() == ["True", "True"]


@needs_numba
def test_a_failing_compile_falls_back_to_python_with_a_warning(monkeypatch):
    """A numba that cannot compile leaves the Python loop in place, with a warning."""

    def broken(numba, cache):
        raise RuntimeError("no LLVM today")

    monkeypatch.setattr(astar_kernel, "_compile", broken)
    monkeypatch.setattr(astar_kernel, "_resolved", False)
    monkeypatch.setattr(astar_kernel, "_compiled", None)
    monkeypatch.setattr(astar_kernel, "_chosen", None)
    with pytest.warns(RuntimeWarning, match="no LLVM today"):
        assert astar_kernel.compiled_kernel() is None
    pb = bytearray(b"\x01" * 9)
    pb[4] = pb[5] = 0
    assert astar_kernel.bucket_astar(pb, 3, 4, 2, 1, 0)[0] == 1
    assert astar_kernel._chosen is astar_kernel.bucket_astar_python


_CACHE_PROBE = (
    "import json\n"
    "from innatecoder.envs.microrts.bots import astar_kernel as k\n"
    "kernel = k.compiled_kernel()\n"
    "stats = kernel.stats\n"
    "print(json.dumps([stats.cache_path, sum(stats.cache_hits.values())]))\n"
)


def _probe(env: dict[str, str]) -> tuple[str, int]:
    out = subprocess.run(
        [sys.executable, "-c", _CACHE_PROBE],
        capture_output=True,
        text=True,
        check=True,
        env=env,
    )
    path, hits = json.loads(out.stdout.splitlines()[-1])
    return path, hits


@needs_numba
def test_compiled_kernel_is_cached_outside_the_package(tmp_path):
    """The numba cache lands in the user cache folder, is reused, and never in the package."""
    package = Path(astar_kernel.__file__).resolve().parent
    env = {
        "PATH": "",
        "HOME": str(tmp_path / "home"),
        "XDG_CACHE_HOME": str(tmp_path / "cache"),
        "PYTHONDONTWRITEBYTECODE": "1",
        **{k: v for k, v in os.environ.items() if k == "PYTHONPATH"},
    }
    path, hits = _probe(env)
    assert Path(path).is_relative_to(tmp_path / "cache" / "innatecoder")
    assert not Path(path).resolve().is_relative_to(package)
    assert any(Path(path).glob("*.nbi")) and hits == 0
    assert _probe(env) == (path, 1)  # the second process loads what the first wrote


@needs_numba
def test_kernel_cache_dir_follows_numba_cache_dir(monkeypatch, tmp_path):
    """A NUMBA_CACHE_DIR set by the user is where the kernel's cache goes."""
    import numba

    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    path = Path(astar_kernel.kernel_cache_dir(numba))
    assert path.is_relative_to(tmp_path / "innatecoder")
    monkeypatch.setattr(numba.config, "CACHE_DIR", "")
    assert not Path(astar_kernel.kernel_cache_dir(numba)).is_relative_to(tmp_path)


@needs_numba
def test_unwritable_cache_folder_compiles_without_cache(monkeypatch, tmp_path):
    """A cache folder that cannot be made leaves a working kernel compiled in memory."""
    import numba

    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(blocker))
    kernel = astar_kernel._compile_with_fallback(numba)
    assert kernel.stats.cache_path is None
    probe = __import__("numpy").ones(9, dtype="uint8")
    probe[4] = probe[5] = 0
    assert kernel(probe, 3, 4, 2, 1, 0)[0] == 1
