"""Every registered Karel id against the libraries' checkers and the env contract."""

import pickle
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from innatecoder.envs import KAREL_IDS
from innatecoder.envs.karel import TASK_NAMES, make, record_gif
from innatecoder.envs.registration import DEFAULT_MAX_EPISODE_STEPS


@pytest.mark.parametrize("env_id", KAREL_IDS)
def test_gymnasium_check_env(env_id):
    """gymnasium's checker passes, render modes included."""
    check_env(gym.make(env_id).unwrapped, skip_render_check=False)


@pytest.mark.parametrize("env_id", KAREL_IDS)
def test_sb3_check_env(env_id):
    """stable-baselines3's checker passes."""
    sb3_env_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    sb3_env_checker.check_env(gym.make(env_id).unwrapped, warn=True)


@pytest.mark.parametrize("env_id", KAREL_IDS)
def test_same_seed_same_episode(env_id):
    """Two envs reset with one seed and fed one action script stay identical."""
    rng = np.random.default_rng(0)
    actions = rng.choice(5, size=300, p=[0.5, 0.15, 0.15, 0.1, 0.1])
    a, b = gym.make(env_id), gym.make(env_id)
    for seed in (3, 11):
        oa, ia = a.reset(seed=seed)
        ob, ib = b.reset(seed=seed)
        np.testing.assert_array_equal(oa, ob)
        assert ia == ib
        for act in actions:
            ra, rb = a.step(act), b.step(act)
            np.testing.assert_array_equal(ra[0], rb[0])
            assert ra[1:] == rb[1:]
            if ra[2] or ra[3]:
                break


@pytest.mark.parametrize("env_id", KAREL_IDS)
def test_layout_does_not_depend_on_the_layouts_drawn_before(env_id):
    """An env that has drawn many layouts draws seed s's as a fresh env does.

    The layout generator is re-seeded in place for each new layout, not rebuilt.
    """
    used = gym.make(env_id)
    for seed in range(500, 540):
        used.reset(seed=seed)
    for seed in (7, 123456, 2**31 + 5):
        fresh = gym.make(env_id)
        np.testing.assert_array_equal(
            used.reset(seed=seed)[0], fresh.reset(seed=seed)[0]
        )
        assert used.unwrapped.params == fresh.unwrapped.params


@pytest.mark.parametrize("env_id", KAREL_IDS)
def test_render_modes(env_id):
    """rgb_array gives an RGB uint8 frame, ansi a grid of text."""
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    h, w = env.unwrapped.height, env.unwrapped.width
    assert frame.dtype == np.uint8 and frame.shape[2] == 3
    assert frame.shape[0] % h == 0 and frame.shape[0] // h == frame.shape[1] // w
    text = gym.make(env_id, render_mode="ansi")
    text.reset(seed=0)
    lines = text.render().splitlines()
    assert len(lines) == h + 1 and all(len(line) == w for line in lines[:h])


@pytest.mark.parametrize("env_id", KAREL_IDS)
def test_pickle_round_trip(env_id):
    """An env mid-episode pickles and continues identically."""
    env = gym.make(env_id)
    env.reset(seed=5)
    env.step(1)
    clone = pickle.loads(pickle.dumps(env))
    for a in (0, 2, 0, 4):
        r1, r2 = env.step(a), clone.step(a)
        np.testing.assert_array_equal(r1[0], r2[0])
        assert r1[1:] == r2[1:]
        if r1[2]:
            break


def test_observation_is_a_fresh_array():
    """Returned observations are copies: stepping does not change an old one."""
    env = gym.make("Karel-Harvester-v0")
    obs, _ = env.reset(seed=0)
    before = obs.copy()
    env.step(3)
    np.testing.assert_array_equal(obs, before)


def test_info_carries_crash_and_progress():
    """info has crashed, the task seed and the task's progress."""
    env = gym.make("Karel-Harvester-v0")
    _, info = env.reset(seed=2)
    assert info == {"crashed": False, "task_seed": 2, "markers_left": 36}
    _, _, _, _, info = env.step(3)
    assert info["markers_left"] == 35


def test_default_and_configurable_step_limit():
    """10,000 steps by default; max_episode_steps through make."""
    assert (
        gym.make("Karel-Seeder-v0").spec.max_episode_steps == DEFAULT_MAX_EPISODE_STEPS
    )
    env = gym.make("Karel-Seeder-v0", max_episode_steps=3)
    env.reset(seed=0)
    results = [env.step(1) for _ in range(3)]
    assert [r[3] for r in results] == [False, False, True]


def test_reset_without_seed_is_reproducible_from_np_random():
    """Unseeded resets draw task seeds from np_random, so one reset seed fixes them."""
    a, b = gym.make("Karel-Maze-v0"), gym.make("Karel-Maze-v0")
    a.reset(seed=1)
    b.reset(seed=1)
    for _ in range(3):
        oa, ia = a.reset()
        ob, ib = b.reset()
        np.testing.assert_array_equal(oa, ob)
        assert ia["task_seed"] == ib["task_seed"]


def test_task_seed_option_picks_a_layout():
    """options={'task_seed': s} gives the same layout as reset(seed=s)."""
    env = gym.make("Karel-DoorKey-v0")
    by_seed, _ = env.reset(seed=7)
    by_option, info = env.reset(options={"task_seed": 7})
    np.testing.assert_array_equal(by_seed, by_option)
    assert info["task_seed"] == 7


@pytest.mark.parametrize("env_id", KAREL_IDS)
def test_unknown_reset_option_is_rejected(env_id):
    """A misspelt reset option is a ValueError naming it and the valid keys."""
    env = gym.make(env_id)
    with pytest.raises(ValueError, match=r"\['taskseed'\].*\['task_seed'\]"):
        env.reset(seed=0, options={"taskseed": 3})
    env.reset(options={"task_seed": 3})  # the valid key still works


def test_largest_allowed_size_resets():
    """The size cap itself is accepted (100x100)."""
    obs, _ = gym.make("Karel-Seeder-v0", height=100, width=100).reset(seed=0)
    assert obs.shape == (16, 100, 100)


def test_crash_ends_episode_without_penalty():
    """A move into the outer wall ends the episode with reward 0 and crashed=True."""
    env = gym.make("Karel-Seeder-v0")
    env.reset(seed=0)  # robot at (6, 2) facing East
    env.unwrapped.world.place_robot(6, 6, 1)
    _, reward, terminated, truncated, info = env.step(0)
    assert (reward, terminated, truncated, info["crashed"]) == (0.0, True, False, True)


def test_not_crashable_never_crashes():
    """crashable=False: blocked moves and empty picks go on (LEAPS behaviour)."""
    env = gym.make("Karel-Seeder-v0", crashable=False)
    env.reset(seed=0)
    for a in [0] * 20 + [3]:
        _, _, terminated, _, info = env.step(a)
        assert not info["crashed"] and not terminated


@pytest.mark.parametrize("bad", [5, -1, 2.5, "move", None, True, np.array([1, 2])])
def test_action_outside_the_space(bad):
    """Actions outside Discrete(5) are refused with a clear error."""
    env = gym.make("Karel-Seeder-v0").unwrapped
    env.reset(seed=0)
    with pytest.raises((ValueError, TypeError), match="action"):
        env.step(bad)


def test_numpy_integer_actions_are_accepted():
    """np.int64 and 0-d arrays are valid actions (what SB3 passes)."""
    env = gym.make("Karel-Seeder-v0").unwrapped
    env.reset(seed=0)
    env.step(np.int64(1))
    env.step(np.array(2))


def test_step_before_reset_and_after_the_end():
    """step() needs a reset first, and again once the episode has ended."""
    env = gym.make("Karel-Seeder-v0", disable_env_checker=True).unwrapped
    with pytest.raises(gym.error.ResetNeeded):
        env.step(0)
    env.reset(seed=0)
    env.step(3)  # pick from an empty cell: crash
    with pytest.raises(gym.error.ResetNeeded, match="ended"):
        env.step(0)


@pytest.mark.parametrize(
    "env_id, kwargs, error, message",
    [
        ("Karel-Seeder-v0", {"height": 3}, ValueError, "at least"),
        ("Karel-Seeder-v0", {"height": 10_000, "width": 10_000}, ValueError, "at most"),
        ("Karel-Maze-v0", {"width": 101}, ValueError, "width must be at most 100"),
        ("Karel-Seeder-v0", {"width": "8"}, TypeError, "int"),
        ("Karel-CleanHouse-v0", {"height": 10}, ValueError, "fixed map"),
        (
            "Karel-StairClimber-v0",
            {"height": 8, "width": 10},
            ValueError,
            "height >= width",
        ),
        ("Karel-DoorKey-v0", {"width": 5}, ValueError, "at least 6"),
        ("Karel-Seeder-v0", {"crashable": "yes"}, TypeError, "crashable"),
        ("Karel-Seeder-v0", {"render_mode": "rgb"}, ValueError, "render_mode"),
    ],
)
def test_bad_construction_arguments(env_id, kwargs, error, message):
    """Bad sizes, flags and render modes fail with errors naming the value."""
    with pytest.raises(error, match=message):
        gym.make(env_id, **kwargs)


def test_other_sizes_work():
    """Tasks that allow it build at other sizes."""
    env = gym.make("Karel-Harvester-v0", height=10, width=6)
    obs, info = env.reset(seed=0)
    assert obs.shape == (16, 10, 6) and info["markers_left"] == 32


def test_unknown_task_errors():
    """An unknown task is a clear error both through make() and gymnasium."""
    with pytest.raises(ValueError, match="unknown Karel task 'Seedr'"):
        make("Seedr")
    with pytest.raises(gym.error.NameNotFound):
        gym.make("Karel-Seedr-v0")


def test_make_helper_builds_every_task():
    """innatecoder.envs.karel.make accepts every task name."""
    for name in TASK_NAMES:
        assert make(name).spec.id == f"Karel-{name}-v0"


def test_module_prefix_id_works_in_a_fresh_interpreter():
    """'innatecoder.envs:Karel-Seeder-v0' imports the package by itself."""
    code = (
        "import gymnasium as gym\n"
        "env = gym.make('innatecoder.envs:Karel-Seeder-v0')\n"
        "print(env.reset(seed=0)[0].shape)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "(16, 8, 8)"


def test_importing_envs_does_not_import_torch():
    """The env package stays light: no torch, matplotlib or openai."""
    code = (
        "import sys, gymnasium as gym, innatecoder.envs\n"
        "gym.make('Karel-Seeder-v0').reset(seed=0)\n"
        "print(sorted(m for m in ('torch', 'matplotlib', 'openai') if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_record_gif_writes_an_animation(tmp_path):
    """record_gif saves one frame per step plus the first."""
    from PIL import Image

    env = gym.make("Karel-Harvester-v0", render_mode="rgb_array")
    path = record_gif(env, [3, 0, 3, 0, 3], tmp_path / "ep.gif", seed=1)
    with Image.open(path) as im:
        assert im.n_frames == 6


def test_record_gif_needs_rgb_mode(tmp_path):
    """record_gif refuses an env without rgb_array rendering."""
    with pytest.raises(ValueError, match="rgb_array"):
        record_gif(gym.make("Karel-Harvester-v0"), [0], tmp_path / "x.gif")
