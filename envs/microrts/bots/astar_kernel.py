"""The bots' A* search loop, in Python and, when numba is installed, compiled.

Java's ``AStarPathFinding`` keeps the open list sorted by f = g + h and pops the lowest
f, the newest node among equal f; it expands neighbours up, right, down, left and tests
the goal (squared Euclidean distance to the target at most range²) on the popped node.
With unit steps and the Manhattan heuristic a child's f is its parent's (a step toward
the target along that axis) or two more, so a stack per f level (a bucket queue) pops
exactly the same nodes in the same order.

Both versions take the *padded* blocked map: one byte per cell of the map with a
blocked border ring, ``(width + 2) * (height + 2)``, nonzero where a path may not go,
so no neighbour needs a bounds test. They return the direction (0 up, 1 right, 2 down,
3 left) of the first step of the path to the first goal popped, or -1, and the map of
cells seen: blocked cells stay nonzero and every cell reached holds 2 + the direction
of the first step of the path that reached it first (so the goal's first step needs no
walk back along parents). :func:`bucket_astar_goal` runs the same search and returns
the goal cell itself (where the engine's ``astar_goal`` ends), which the MicroLanguage
interpreter's move commands need.

The compiled loop (numba, the ``fast`` extra) gives the same answers, cell for cell;
it is used when numba imports, unless ``INNATECODER_NO_JIT=1`` is set.

The compiled code is cached on disk, but never inside the installed package: numba's
``cache=True`` writes to ``__pycache__`` beside this file first, and such a folder, which
pip does not know of, outlives an uninstall and then shadows a later editable install.
The cache goes to ``NUMBA_CACHE_DIR`` when the user has set it, else to the user cache
folder (``~/.cache/innatecoder/numba`` on Linux); the choice is made for this function
alone, not through numba's global settings. Compiling takes about 2 s of CPU and loading
the cache about 0.5 s (see ``docs/microrts-engine.md``), so the cache is worth keeping.
Where no cache folder can be written (or numba's cache classes have changed), the kernel
is compiled in each process without one.
"""

from __future__ import annotations

import hashlib
import os
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = [
    "bucket_astar",
    "bucket_astar_goal",
    "bucket_astar_python",
    "bucket_astar_uses_compiled",
    "bucket_astar_compiled",
    "compiled_kernel",
    "kernel_cache_dir",
]


def bucket_astar_python(
    pb: bytearray, ww: int, start: int, ptx: int, pty: int, sq_range: int
) -> tuple[int, bytearray]:
    """The search in Python (see the module docstring).

    Args:
        pb: Padded blocked map (not modified).
        ww: Padded width (map width + 2).
        start: Padded index of the start, which must not satisfy the goal.
        ptx: Padded x of the target (may lie off the map).
        pty: Padded y of the target.
        sq_range: Squared goal radius.
    """
    d, seen, _ = _search_python(pb, ww, start, ptx, pty, sq_range)
    return d, seen


def _search_python(
    pb: bytearray, ww: int, start: int, ptx: int, pty: int, sq_range: int
) -> tuple[int, bytearray, int]:
    """The Python loop: (first step, seen map, padded goal cell or -1)."""
    seen = bytearray(pb)
    seen[start] = 1
    # The start is expanded here (it is not a goal); its children seed the codes.
    here: list[int] = []
    far: list[int] = []
    y, x = divmod(start, ww)
    dx = x - ptx
    dy = y - pty
    n = start - ww
    if not seen[n]:
        seen[n] = 2
        (here if dy > 0 else far).append(n)
    n = start + 1
    if not seen[n]:
        seen[n] = 3
        (here if dx < 0 else far).append(n)
    n = start + ww
    if not seen[n]:
        seen[n] = 4
        (here if dy < 0 else far).append(n)
    n = start - 1
    if not seen[n]:
        seen[n] = 5
        (here if dx > 0 else far).append(n)
    buckets: list[list[int]] = [here, [], far]
    cur = 0
    nb = 3
    bucket = here
    while True:
        if not bucket:
            cur += 1
            while cur < nb and not buckets[cur]:
                cur += 1
            if cur == nb:
                return -1, seen, -1
            bucket = buckets[cur]
        pos = bucket.pop()
        y, x = divmod(pos, ww)
        dx = x - ptx
        dy = y - pty
        if dx * dx + dy * dy <= sq_range:
            return seen[pos] - 2, seen, pos
        if nb < cur + 3:
            buckets.append([])
            buckets.append([])
            nb += 2
        far = buckets[cur + 2]
        c = seen[pos]
        # up, right, down, left
        n = pos - ww
        if not seen[n]:
            seen[n] = c
            (bucket if dy > 0 else far).append(n)
        n = pos + 1
        if not seen[n]:
            seen[n] = c
            (bucket if dx < 0 else far).append(n)
        n = pos + ww
        if not seen[n]:
            seen[n] = c
            (bucket if dy < 0 else far).append(n)
        n = pos - 1
        if not seen[n]:
            seen[n] = c
            (bucket if dx > 0 else far).append(n)


def _kernel(pb, ww, start, ptx, pty, sq_range):  # pragma: no cover - compiled
    """The same loop over arrays: one LIFO list per f level, linked through ``below``.

    The start is pushed first and expanded like any node, except that its children get
    the codes 2 + direction (it is never a goal: the caller checks that). Returns the
    first step, the seen map and the goal cell (-1 and -1 when there is no path).
    """
    n = pb.shape[0]
    seen = pb.copy()
    seen[start] = 1
    cell = np.empty(n + 1, np.int64)
    below = np.empty(n + 1, np.int64)
    heads = np.full(n + 2, -1, np.int64)
    cell[0] = start
    below[0] = -1
    heads[0] = 0
    count = 1
    cur = 0
    top = 0
    while True:
        i = heads[cur]
        while i < 0:
            cur += 1
            if cur > top:
                return -1, seen, -1
            i = heads[cur]
        heads[cur] = below[i]
        pos = cell[i]
        y = pos // ww
        x = pos - y * ww
        dx = x - ptx
        dy = y - pty
        if pos != start and dx * dx + dy * dy <= sq_range:
            return np.int64(seen[pos]) - 2, seen, pos
        if top < cur + 1:
            top = cur + 1
        for d in range(4):
            if d == 0:
                nbr, toward = pos - ww, dy > 0
            elif d == 1:
                nbr, toward = pos + 1, dx < 0
            elif d == 2:
                nbr, toward = pos + ww, dy < 0
            else:
                nbr, toward = pos - 1, dx > 0
            if seen[nbr] == 0:
                seen[nbr] = 2 + d if pos == start else seen[pos]
                level = cur if toward else cur + 1
                cell[count] = nbr
                below[count] = heads[level]
                heads[level] = count
                count += 1


_compiled: Callable | None = None
_resolved = False


def compiled_kernel() -> Callable | None:
    """The numba-compiled kernel (built on first use), or None.

    None without numba, or with ``INNATECODER_NO_JIT=1``. Importing numba takes a
    moment, so it happens on the first search, not at import.
    """
    global _compiled, _resolved
    if not _resolved:
        _resolved = True
        if os.environ.get("INNATECODER_NO_JIT", "") in ("", "0"):
            try:
                import numba
            except ImportError:
                return None
            try:
                _compiled = _compile_with_fallback(numba)
            except Exception as exc:  # broken numba/LLVM: stay in Python
                warnings.warn(
                    f"compiling the A* search failed ({exc}); using Python",
                    RuntimeWarning,
                    stacklevel=2,
                )
    return _compiled


def _compile_with_fallback(numba: Any) -> Callable:
    """Compile with the on-disk cache, else in memory only; raises the last error.

    A cache folder that cannot be written, or numba cache classes that are not as
    expected, leave the in-memory compile.
    """
    error: Exception | None = None
    for cache in (True, False):
        try:
            return _compile(numba, cache)
        except Exception as exc:
            error = exc
    assert error is not None
    raise error


def kernel_cache_dir(numba: Any) -> str:
    """The folder that holds the compiled kernel's on-disk cache.

    ``NUMBA_CACHE_DIR`` when the user set one, else the user cache folder; a subfolder
    per copy of this source file, so two installs do not overwrite each other's cache.
    """
    source = os.path.dirname(os.path.abspath(__file__))
    tag = "astar_kernel_" + hashlib.sha1(source.encode()).hexdigest()[:16]
    user_dir = getattr(numba.config, "CACHE_DIR", "")
    if user_dir:
        return os.path.join(user_dir, "innatecoder", tag)
    try:
        from numba.misc.appdirs import AppDirs

        root = AppDirs("innatecoder", appauthor=False).user_cache_dir
    except (ImportError, AttributeError):
        root = os.path.join(os.path.expanduser("~"), ".cache", "innatecoder")
    return os.path.join(root, "numba", tag)


def _function_cache(numba: Any, py_func: Callable) -> Any:
    """A numba function cache for ``py_func`` kept in :func:`kernel_cache_dir`.

    Built on numba's own cache classes with a locator of ours in place of numba's
    list (whose first choice is the source folder). Raises when numba's classes are not
    as expected or the folder cannot be written; the caller then compiles without one.
    """
    from numba.core import caching

    path = kernel_cache_dir(numba)
    source_file = os.path.abspath(__file__)

    class Locator(caching._CacheLocator):
        def __init__(self, func: Callable, py_file: str) -> None:
            self._lineno = func.__code__.co_firstlineno

        def get_cache_path(self) -> str:
            return path

        def get_source_stamp(self) -> Any:
            with open(source_file, "rb") as f:
                return hashlib.sha256(f.read()).hexdigest()

        def get_disambiguator(self) -> str:
            return str(self._lineno)

        @classmethod
        def from_function(cls, func: Callable, py_file: str) -> Any:
            locator = cls(func, py_file)
            locator.ensure_cache_path()  # OSError when it cannot be written
            return locator

    class Impl(caching.CompileResultCacheImpl):
        _locator_classes = [Locator]

    class Cache(caching.FunctionCache):
        _impl_class = Impl

    return Cache(py_func)


def _compile(numba: Any, cache: bool) -> Callable:
    """Compile the kernel now and check one answer (3x3 padded map, target right).

    With ``cache``, the compiled code is read from / written to :func:`kernel_cache_dir`.
    """
    kernel = numba.njit(nogil=True)(_kernel)
    if cache:
        # numba's per-dispatcher cache slot (what cache=True fills with its own locators)
        kernel._cache = _function_cache(numba, kernel.py_func)
    probe = np.ones(9, dtype=np.uint8)
    probe[4] = probe[5] = 0
    if kernel(probe, 3, 4, 2, 1, 0)[0] != 1:
        raise RuntimeError("the compiled A* gave a wrong first step")
    return kernel


def bucket_astar_compiled(
    pb: bytearray, ww: int, start: int, ptx: int, pty: int, sq_range: int
) -> tuple[int, Any]:
    """The compiled search (same arguments and answers as :func:`bucket_astar_python`).

    The seen map comes back as a numpy array.

    Raises:
        RuntimeError: numba is not installed or INNATECODER_NO_JIT is set.
    """
    kernel = compiled_kernel()
    if kernel is None:
        raise RuntimeError(
            "the compiled A* needs numba (pip install 'innatecoder[fast]') and "
            "INNATECODER_NO_JIT unset"
        )
    d, seen, _ = kernel(
        np.frombuffer(pb, dtype=np.uint8), ww, start, ptx, pty, sq_range
    )
    return int(d), seen


_chosen: Callable[..., tuple[int, Any]] | None = None


def bucket_astar_uses_compiled() -> bool:
    """Whether :func:`bucket_astar` runs the compiled search."""
    impl = _chosen
    if impl is None:
        return compiled_kernel() is not None
    return impl is bucket_astar_compiled


def bucket_astar(
    pb: bytearray, ww: int, start: int, ptx: int, pty: int, sq_range: int
) -> tuple[int, Any]:
    """The search the bots use: compiled when numba is available, else Python."""
    global _chosen
    impl = _chosen
    if impl is None:
        impl = _chosen = (
            bucket_astar_compiled
            if compiled_kernel() is not None
            else bucket_astar_python
        )
    return impl(pb, ww, start, ptx, pty, sq_range)


_goal_kernel: Callable[..., int] | None = None


def _goal_compiled(
    pb: bytearray, ww: int, start: int, ptx: int, pty: int, sq_range: int
) -> int:
    kernel = compiled_kernel()
    assert kernel is not None
    return int(
        kernel(np.frombuffer(pb, dtype=np.uint8), ww, start, ptx, pty, sq_range)[2]
    )


def _goal_python(
    pb: bytearray, ww: int, start: int, ptx: int, pty: int, sq_range: int
) -> int:
    return _search_python(pb, ww, start, ptx, pty, sq_range)[2]


def bucket_astar_goal(
    pb: bytearray, ww: int, start: int, ptx: int, pty: int, sq_range: int
) -> int:
    """Padded index of the goal cell the search pops first, or -1 when there is none.

    The same search as :func:`bucket_astar` (compiled when numba is available), so the
    goal is the engine's ``astar_goal`` for the blocked map ``pb`` encodes.
    """
    global _goal_kernel
    impl = _goal_kernel
    if impl is None:
        impl = _goal_kernel = (
            _goal_compiled if compiled_kernel() is not None else _goal_python
        )
    return impl(pb, ww, start, ptx, pty, sq_range)
