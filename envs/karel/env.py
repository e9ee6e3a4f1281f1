"""``KarelEnv``: the Gymnasium env that every Karel task subclasses.

A task supplies two hooks: :meth:`KarelEnv.initial_state` builds the world for a task
seed by drawing from a ``numpy.random.RandomState`` in the reference generator's order,
and :meth:`KarelEnv.reward` scores the world after each action. Everything else (spaces,
seeding, crash handling, info, rendering) lives here once.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, ClassVar, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from innatecoder.envs.karel import rendering
from innatecoder.envs.karel.world import ACTION_METHODS, NUM_CHANNELS, KarelWorld

__all__ = ["KarelEnv", "TaskParams", "MAX_GRID_SIZE", "MAX_TASK_SEED", "RESET_OPTIONS"]

#: Task constants fixed by the layout (marker position, key cell, ...).
TaskParams = dict[str, Any]

# Initial layouts kept per env instance; evaluation reuses seeds 0..15 endlessly.
_LAYOUT_CACHE_SIZE = 256

#: Largest height or width accepted (outer walls included). The tasks are defined on
#: 8x8 to 14x22 grids; 100 keeps a reset of any task in the milliseconds, where a
#: 10,000-cell side took over a minute and hundreds of MB.
MAX_GRID_SIZE = 100

#: Keys ``reset(options=...)`` understands.
RESET_OPTIONS: tuple[str, ...] = ("task_seed",)
#: Largest task seed (a layout is drawn from ``np.random.RandomState(task_seed)``).
MAX_TASK_SEED = 2**32 - 1


class KarelEnv(gym.Env[np.ndarray, np.int64]):
    """Base class of the Karel tasks (not registered itself).

    Args:
        height: grid rows, outer walls included (task default if None).
        width: grid columns, outer walls included (task default if None).
        crashable: True (default, the InnateCoder setting): a move into a wall,
            picking from an empty cell or putting an 11th marker ends the episode with
            ``terminated=True`` and ``info["crashed"]=True``, no extra penalty.
            False: the LEAPS behaviour (blocked move turns around, the others are no-ops).
        render_mode: ``"rgb_array"``, ``"ansi"`` or None.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array", "ansi"],
        "render_fps": 8,
    }
    #: Task name as used in ids (``Karel-<task_name>-v0``).
    task_name: ClassVar[str] = "Karel"
    default_height: ClassVar[int] = 8
    default_width: ClassVar[int] = 8
    min_height: ClassVar[int] = 5
    min_width: ClassVar[int] = 5
    #: Tasks with one fixed map (CleanHouse) refuse other sizes.
    fixed_size: ClassVar[bool] = False
    #: Tasks that keep drawing from the task RNG during the episode (Snake).
    uses_rng_in_episode: ClassVar[bool] = False
    #: By action code: True where :meth:`reward` is sure to give ``(0.0, False)``
    #: (a task that scores marker changes only, for the moves and turns), so that
    #: :meth:`play_live` may skip the call. The episodes are the same either way.
    quiet_actions: ClassVar[tuple[bool, ...]] = (False,) * 5

    def __init__(
        self,
        height: int | None = None,
        width: int | None = None,
        crashable: bool = True,
        render_mode: str | None = None,
    ) -> None:
        self.height = self._check_size("height", height, self.default_height)
        self.width = self._check_size("width", width, self.default_width)
        self._check_shape()
        if not isinstance(crashable, bool | np.bool_):
            raise TypeError(f"crashable must be a bool, got {crashable!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, "
                f"got {render_mode!r}"
            )
        self.crashable = bool(crashable)
        self.render_mode = render_mode
        self.observation_space = spaces.Box(
            0, 1, (NUM_CHANNELS, self.height, self.width), dtype=np.uint8
        )
        self.action_space = spaces.Discrete(5)
        self.world: KarelWorld | None = None
        self.params: TaskParams = {}
        self.task_seed: int | None = None
        self._rng = np.random.RandomState(0) if self.uses_rng_in_episode else None
        # Re-seeded for each new layout: seeding in place draws the same stream as
        # np.random.RandomState(task_seed) at a fiftieth of the cost of building one.
        self._layout_rng = np.random.RandomState(0)
        self._pending_rng_state: Any = None
        self._done = True  # no episode until the first reset
        self._layouts: dict[int, tuple[KarelWorld, TaskParams, Any]] = {}
        self._seed_states: dict[Any, dict[str, Any]] = {}

    # --------------------------------------------------------------- task hooks
    def initial_state(
        self, rng: np.random.RandomState, height: int, width: int
    ) -> tuple[KarelWorld, TaskParams]:
        """Build the initial world and the task's constants for one task seed."""
        raise NotImplementedError

    def start_episode(self, world: KarelWorld) -> None:
        """Reset the per-episode counters the reward rule keeps (hook)."""

    def reward(self, world: KarelWorld, action: int) -> tuple[float, bool]:
        """Reward of the action just applied and whether the task has ended."""
        raise NotImplementedError

    def progress(self) -> dict[str, Any]:
        """Task progress for ``info`` (markers left, cells visited, ...)."""
        return {}

    # -------------------------------------------------------------- gymnasium
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode on the layout of task seed ``seed``.

        Without a seed, the next task seed is drawn from the env's ``np_random``.
        ``options={"task_seed": s}`` picks a layout without reseeding ``np_random``;
        any other key is a ``ValueError`` (a misspelt option must not go unnoticed),
        and so is a task seed outside ``0..MAX_TASK_SEED``.
        """
        self._begin(self._task_seed_for(seed, options))
        return self.world.state.copy(), self._info()

    def reset_live(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> np.ndarray:
        """:meth:`reset` for evaluation loops: the same episode, no copy, no info.

        Returns the world's own observation array, which every later step (and the
        next reset) changes in place; read it before stepping again, or copy it. With
        :meth:`step_live` this is how a program evaluator plays an episode without
        paying for an observation copy and an info dict per step.
        """
        if (
            seed is None
            and type(options) is dict
            and len(options) == 1
            and type(task_seed := options.get("task_seed")) is int
            and 0 <= task_seed <= MAX_TASK_SEED
        ):  # the evaluators' reset: nothing to check further
            self._begin(task_seed)
        else:
            self._begin(self._task_seed_for(seed, options))
        return self.world.state

    def _task_seed_for(self, seed: int | None, options: Any) -> int:
        """Check ``reset``'s arguments, reseed for ``seed``; the episode's task seed."""
        if options is not None and not isinstance(options, Mapping):
            raise TypeError(
                f"{self.task_name}: reset options must be a dict or None, "
                f"got {type(options).__name__} {options!r}"
            )
        if options and (len(options) > 1 or "task_seed" not in options):
            unknown = sorted(str(k) for k in options if k not in RESET_OPTIONS)
            if unknown:
                raise ValueError(
                    f"{self.task_name}: unknown reset option(s) {unknown}; "
                    f"valid keys are {list(RESET_OPTIONS)}"
                )
        if seed is not None:
            self._reseed(seed)
        if options and "task_seed" in options:
            task_seed = options["task_seed"]
        elif seed is not None:
            task_seed = seed
        else:
            task_seed = int(self.np_random.integers(0, 2**31 - 1))
        if (
            isinstance(task_seed, bool | np.bool_)
            or not isinstance(task_seed, int | np.integer)
            or task_seed < 0
        ):
            raise ValueError(f"task seed must be a non-negative int, got {task_seed!r}")
        if task_seed > MAX_TASK_SEED:  # numpy's RandomState takes 32-bit seeds
            raise ValueError(f"task seed must be at most 2**32 - 1, got {task_seed}")
        return int(task_seed)

    def _begin(self, task_seed: int) -> None:
        """Start an episode on the (cached) layout of ``task_seed``."""
        layout = self._layouts.get(task_seed)
        if layout is None:
            rng = self._layout_rng
            rng.seed(task_seed)
            world, params = self.initial_state(rng, self.height, self.width)
            layout = (
                world,
                params,
                rng.get_state() if self.uses_rng_in_episode else None,
            )
            if len(self._layouts) >= _LAYOUT_CACHE_SIZE:
                self._layouts.pop(next(iter(self._layouts)))
            self._layouts[task_seed] = layout
        template, self.params, rng_state = layout
        world = self.world = template.copy()
        world.crashable = self.crashable
        # Restored on first use (Snake's first meal): set_state is costly.
        self._pending_rng_state = rng_state
        self.task_seed = task_seed
        self._done = False
        self.start_episode(world)

    def step(
        self, action: int | np.integer
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Apply one action; the episode ends on the task's rule or a crash."""
        if self._done:
            raise gym.error.ResetNeeded(
                "call reset() before step()"
                if self.world is None
                else "the episode has ended; call reset() first"
            )
        reward, terminated = self.step_live(action)
        world = self.world
        info = self.progress()
        info["crashed"] = world.crashed
        info["task_seed"] = self.task_seed
        return world.state.copy(), reward, terminated, False, info

    def step_live(self, action: int) -> tuple[SupportsFloat, bool]:
        """:meth:`step` for evaluation loops: only the reward and ``terminated``.

        The observation is the array :meth:`reset_live` returned, changed in place;
        ``truncated`` is always False and ``info["crashed"]`` is ``world.crashed``.
        """
        if self._done or type(action) is not int or not 0 <= action < 5:
            if self._done:
                self.step(action)  # raises ResetNeeded
            action = self._coerce_action(action)
        world = self.world
        world.apply(action)
        reward, terminated = self.reward(world, action)
        if world.crashed:
            terminated = True
        self._done = terminated
        return reward, terminated

    def play_live(
        self, action: int, respond: Callable[[np.ndarray], int]
    ) -> tuple[float, int, bool]:
        """Play the rest of an episode begun by :meth:`reset_live`, from ``action``.

        Each step is :meth:`step_live`'s; after a step that does not end the episode,
        ``respond(observation)`` (the live array) gives the next action, or raises
        ``StopIteration`` when the policy has stopped (a generator's ``send`` does
        both). Returns the sum of the rewards, the steps taken and whether the policy
        stopped (rather than the env ending the episode). One loop here saves a call
        per step over calling :meth:`step_live` from outside.
        """
        if self._done:
            self.step(action)  # raises ResetNeeded
        world = self.world
        obs = world.state
        reward_of = self.reward
        methods = ACTION_METHODS
        total = 0.0
        steps = 0
        stopped = False
        quiet = self.quiet_actions
        try:
            while True:
                if type(action) is not int or not 0 <= action < 5:
                    action = self._coerce_action(action)
                methods[action](world)
                steps += 1
                if quiet[action]:  # reward() would say (0.0, False)
                    if world.crashed:
                        self._done = True
                        break
                else:
                    reward, terminated = reward_of(world, action)
                    total += reward
                    if terminated or world.crashed:
                        self._done = True
                        break
                action = respond(obs)
        except StopIteration:
            stopped = True
        return total, steps, stopped

    @classmethod
    def steps_live(cls) -> bool:
        """Whether :meth:`reset_live`, :meth:`step_live`, :meth:`play_live` play its episodes.

        False for a subclass that overrides ``reset`` or ``step`` (its episodes may
        differ from the live ones); evaluators then use the ordinary API.
        """
        return cls.reset is KarelEnv.reset and cls.step is KarelEnv.step

    def render(self) -> np.ndarray | str | None:  # type: ignore[override]
        """Draw the world in the mode chosen at construction."""
        if self.world is None or self.render_mode is None:
            return None
        if self.render_mode == "ansi":
            return rendering.render_ansi(self.world)
        return rendering.render_rgb(self.world)

    @property
    def rng(self) -> np.random.RandomState:
        """The task RNG, continuing after the layout draws of this episode's seed."""
        if self._rng is None:
            raise AttributeError(f"{self.task_name} draws nothing during an episode")
        if self._pending_rng_state is not None:
            self._rng.set_state(self._pending_rng_state)
            self._pending_rng_state = None
        return self._rng

    # ----------------------------------------------------------------- seeding
    def _reseed(self, seed: int) -> None:
        """``super().reset(seed=seed)``, reusing the Generator for a seen seed.

        Building a Generator costs more than the rest of a reset, and evaluation
        resets the same 16 seeds endlessly; restoring the seeded state is equivalent.
        """
        state = self._seed_states.get(seed) if self._np_random is not None else None
        if state is None:
            super().reset(seed=seed)
            if len(self._seed_states) >= _LAYOUT_CACHE_SIZE:
                self._seed_states.pop(next(iter(self._seed_states)))
            self._seed_states[seed] = self._np_random.bit_generator.state
        else:
            self._np_random.bit_generator.state = state
            self._np_random_seed = seed

    # ---------------------------------------------------------------- helpers
    def _info(self) -> dict[str, Any]:
        info = self.progress()
        info["crashed"] = self.world.crashed
        info["task_seed"] = self.task_seed
        return info

    def _coerce_action(self, action: Any) -> int:
        if isinstance(action, np.ndarray) and action.shape == ():
            action = action.item()
        if isinstance(action, bool | np.bool_) or not isinstance(
            action, int | np.integer
        ):
            raise TypeError(
                f"action must be an int in 0..4 (Discrete(5)), got {action!r} "
                f"of type {type(action).__name__}"
            )
        if not 0 <= action < 5:
            raise ValueError(f"action must be in 0..4 (Discrete(5)), got {action!r}")
        return int(action)

    @classmethod
    def _check_size(cls, name: str, value: int | None, default: int) -> int:
        if value is None:
            return default
        if isinstance(value, bool) or not isinstance(value, int | np.integer):
            raise TypeError(f"{cls.task_name}: {name} must be an int, got {value!r}")
        value = int(value)
        if cls.fixed_size and value != default:
            raise ValueError(
                f"{cls.task_name} has a fixed map of {cls.default_height}x"
                f"{cls.default_width}; {name}={value} is not supported"
            )
        minimum = cls.min_height if name == "height" else cls.min_width
        if value < minimum:
            raise ValueError(
                f"{cls.task_name}: {name} must be at least {minimum}, got {value}"
            )
        if value > MAX_GRID_SIZE:
            raise ValueError(
                f"{cls.task_name}: {name} must be at most {MAX_GRID_SIZE}, got {value}"
            )
        return value

    def _check_shape(self) -> None:
        """Extra size constraints of a task (hook; raise ValueError)."""
