"""``ProgramPolicy``: a Karel program acting through the env's observations."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from ..ast import Node
from .compiler import (
    Runtime,
    StopProgram,
    _no_agent,
    compile_closures,
    compile_source,
    geometry,
)
from .interpreter import MAX_CALLS
from .parser import parse
from .vm import compile_vm

__all__ = ["ProgramPolicy", "BACKENDS", "plays_live"]

#: Back ends ``ProgramPolicy`` accepts (``innatecoder.dsl.karel.compiler`` and ``.vm``).
BACKENDS = ("auto", "vm", "closure", "source")
_U8 = np.dtype(np.uint8)
_BOOL = np.dtype(np.bool_)
#: With ``backend="auto"``, switch to generated source once a program has made this
#: many calls in one episode, or ``_SOURCE_AFTER_CALLS`` across episodes. Building
#: the source costs about as much as 2,000-3,000 calls of flat code (0.5-1 ms), so a
#: program that makes fewer calls per episode rarely runs long enough to repay it.
_SOURCE_AFTER_EPISODE_CALLS = 200
_SOURCE_AFTER_CALLS = 2000


def plays_live(env: Any) -> bool:
    """Whether ``env`` is a Karel env whose live API plays its episodes (``steps_live``).

    The one test of whether an episode loop may use ``reset_live``/``play_live`` on
    ``env`` instead of ``reset``/``step`` (wrappers and subclasses that override
    ``reset`` or ``step`` answer no).
    """
    steps_live = getattr(type(env), "steps_live", None)
    return steps_live is not None and steps_live()


class ProgramPolicy:
    """A stateful policy that runs a Karel program once per episode.

    ``act(observation)`` takes the env's (16, H, W) observation (uint8 0/1 or bool;
    other dtypes are read as ``!= 0``) and returns the next action code, or None once
    the program has finished (ran to its end, spent its ``max_calls`` budget of actions plus
    perceptions, or tripped the WHILE guard). Call ``reset()`` at each episode start.

    Args:
        program: a program tree, a statement tree, or program text in either syntax.
        max_calls: the call budget (10,000 as the reference).
        backend: ``"auto"`` (flat code first, generated source once the program
            has made 200 calls in one episode or 2,000 across episodes), ``"vm"``,
            ``"closure"`` or ``"source"`` (which falls back to ``"vm"`` when nesting
            is too deep for CPython).

    Raises:
        TypeError: ``program`` is not a Karel tree or string.
        ValueError: bad ``max_calls`` or ``backend``.
    """

    __slots__ = (
        "program",
        "max_calls",
        "backend",
        "_gen",
        "_rt",
        "_done",
        "_convert",
        "_calls_seen",
        "_source",
        "_source_live",
        "_sourced",
        "_vm",
        "_count",
        "_runner",
        "_shape",
        "_geo",
        "_tables",
    )

    def __init__(
        self, program: Node | str, max_calls: int = MAX_CALLS, backend: str = "auto"
    ):
        if isinstance(program, str):
            program = parse(program)
        if not isinstance(program, Node):
            raise TypeError(
                f"program must be a Karel tree or text, got {type(program).__name__}"
            )
        if not isinstance(max_calls, int) or max_calls < 0:
            raise ValueError(f"max_calls must be a non-negative int, got {max_calls!r}")
        if backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
        self.program = program
        self.max_calls = max_calls
        self.backend = backend
        self._source: Any = None
        self._source_live: Any = None
        self._sourced = backend == "source"
        self._vm: Any = None
        self._runner: Any = None
        self._count = [0]
        if backend == "source":
            self._source = compile_source(program)
        if backend == "closure":
            self._runner = compile_closures(program)
        elif self._source is None:
            self._vm = compile_vm(program)  # also fails early on a bad tree
        self._shape: tuple[int, ...] = ()
        self._geo: Any = None
        self._tables: tuple[Any, ...] = ()
        self._calls_seen = 0
        self._gen: Any = None
        self._rt: Runtime | None = None
        self._done = False
        self._convert = False

    def reset(self) -> None:
        """Forget the running episode; the next ``act`` starts the program again."""
        self._rt = None
        if self.backend == "auto" and not self._sourced:
            calls = self._count[0]
            self._calls_seen += calls
            self._count[0] = 0
            if (
                calls >= _SOURCE_AFTER_EPISODE_CALLS
                or self._calls_seen >= _SOURCE_AFTER_CALLS
            ):
                # Compiled on the next start, in the form that start needs.
                self._sourced = True
        if self._gen is not None:
            self._gen.close()
        self._gen = None
        self._done = False

    @property
    def done(self) -> bool:
        """True once the program has stopped in this episode."""
        return self._done

    def act(self, observation: np.ndarray) -> int | None:
        """The next action for ``observation``, or None when the program has stopped."""
        if self._done:
            return None
        gen = self._gen
        try:
            if gen is None:
                return self._start(observation)
            if self._convert:
                observation = np.asarray(observation) != 0
            if self._rt is not None:
                self._rt.obs = observation
                self._rt.b = None
                return next(gen)
            return gen.send(observation)
        except (StopIteration, StopProgram):
            self._finish()
            return None

    def run_episode(
        self,
        env: Any,
        seed: int | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[float, int]:
        """Play one whole episode from ``env.reset(seed=seed, options=options)``.

        Returns the episode's return and its number of env steps. The episode is the
        one ``reset()`` then ``act`` per step would give (tested against
        :func:`~innatecoder.dsl.karel.evaluation.rollout`): it ends when the program
        stops or the env terminates or truncates. It is faster because the loop feeds
        observations to the compiled program directly, without ``act``'s per-step
        checks; search spends most of its time in such short episodes.
        """
        if plays_live(env):
            return self._run_live(env, seed, options)
        obs, _ = env.reset(seed=seed, options=options)
        self.reset()
        action = self.act(obs)
        if action is None:
            return 0.0, 0
        step = env.step
        total = 0.0
        steps = 0
        gen = self._gen
        rt = self._rt
        if self._convert:  # odd dtypes: act() converts each observation
            while action is not None:
                obs, reward, terminated, truncated, _ = step(action)
                total += reward
                steps += 1
                if terminated or truncated:
                    break
                action = self.act(obs)
        elif rt is None:  # flat code or generated source: observations are sent
            send = gen.send
            try:
                while True:
                    obs, reward, terminated, truncated, _ = step(action)
                    total += reward
                    steps += 1
                    if terminated or truncated:
                        break
                    action = send(obs)
            except StopIteration:
                self._finish()
        else:  # closures read the observation from their runtime
            resume = gen.__next__
            try:
                while True:
                    obs, reward, terminated, truncated, _ = step(action)
                    total += reward
                    steps += 1
                    if terminated or truncated:
                        break
                    rt.obs = obs
                    rt.b = None
                    action = resume()
            except (StopIteration, StopProgram):
                self._finish()
        return float(total), steps

    def run_episodes(
        self, env: Any, task_seeds: Iterable[int]
    ) -> tuple[list[float], int]:
        """One :meth:`run_episode` per task seed (``options={"task_seed": s}``).

        Returns the returns, in seed order, and the env steps over all episodes.
        On a bare Karel env the episodes run back to back on its live observation,
        without the per-episode checks of :meth:`run_episode`.
        """
        run = self._run_live if plays_live(env) else self.run_episode
        returns = []
        steps = 0
        for s in task_seeds:
            total, n = run(env, None, {"task_seed": s})
            returns.append(total)
            steps += n
        return returns, steps

    def _run_live(
        self, env: Any, seed: int | None, options: dict[str, Any] | None
    ) -> tuple[float, int]:
        """:meth:`run_episode` on a Karel env's live observation (``play_live``).

        The env changes one observation array in place and plays the steps in its
        own loop, with no copy and no info dict per step; the program reads the
        array before the next step, as it would a copy.
        """
        obs = env.reset_live(seed=seed, options=options)
        self.reset()
        try:
            # act()'s first step, without its checks; the program reads the world
            action = self._start(obs, env.world)
        except (StopIteration, StopProgram):
            self._finish()
            return 0.0, 0
        rt = self._rt
        if rt is None:  # flat code or generated source: they read the world itself
            respond = self._gen.send
        else:  # closures: the runtime holds the array already
            resume = self._gen.__next__

            def respond(_obs: Any) -> int:
                rt.b = None
                try:
                    return resume()
                except StopProgram:
                    raise StopIteration from None

        total, steps, stopped = env.play_live(action, respond)
        if stopped:
            self._finish()
        return float(total), steps

    def _finish(self) -> None:
        self._done = True
        self._gen = None

    def _start(self, observation: Any, world: Any = None) -> int | None:
        """Start the program on its first observation; its first action.

        With ``world`` (the live path: ``observation`` is that world's own tensor),
        flat code and generated source read the world in place of each observation.
        """
        obs = (
            observation if type(observation) is np.ndarray else np.asarray(observation)
        )
        if obs.shape != self._shape:
            if obs.ndim != 3 or obs.shape[0] != 16:
                raise ValueError(
                    f"expected a (16, H, W) Karel observation, got shape {obs.shape}"
                )
            geo = self._geo = geometry(int(obs.shape[1]), int(obs.shape[2]))
            self._shape = obs.shape
            # The compiled programs' arguments after observation and budget, but
            # for the per-episode WHILE-guard dict and the no-agent callback.
            self._tables = (
                geo.front,
                geo.left,
                geo.right,
                geo.marker0,
                geo.a4,
                geo.hw,
                geo.m16,
            )
        dtype = obs.dtype
        self._convert = not (
            dtype is _U8 or dtype is _BOOL or dtype == _U8 or dtype == _BOOL
        )
        if self._convert:
            obs = obs != 0
        fn = None
        if self._sourced:
            if world is None:
                fn = self._source
                if fn is None:
                    fn = self._source = compile_source(self.program)
            else:
                fn = self._source_live
                if fn is None:
                    fn = self._source_live = compile_source(self.program, live=True)
        if fn is None and self._vm is not None:
            if world is None:
                gen = self._vm(
                    self._count, obs, self.max_calls, *self._tables, {}, _no_agent
                )
            else:
                gen = self._vm(
                    self._count,
                    obs,
                    self.max_calls,
                    *self._tables,
                    {},
                    _no_agent,
                    world,
                    self._geo.width,
                )
            self._rt = None
        elif fn is not None:
            if world is None:
                gen = fn(obs, self.max_calls, *self._tables, {}, _no_agent)
            else:
                gen = fn(
                    world,
                    self.max_calls,
                    *self._tables,
                    {},
                    _no_agent,
                    self._geo.width,
                )
            self._rt = None
        else:
            rt = self._rt = Runtime(obs, self.max_calls, self._geo)
            gen = self._runner(rt)
        self._gen = gen
        return next(gen)

    def __getstate__(self) -> dict[str, Any]:
        """Pickle the program and settings only (a running episode does not travel)."""
        return {
            "program": self.program,
            "max_calls": self.max_calls,
            "backend": self.backend,
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["program"], state["max_calls"], state["backend"])  # type: ignore[misc]

    def __repr__(self) -> str:
        return f"ProgramPolicy({self.program.canonical()!r})"
