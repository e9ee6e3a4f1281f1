"""The evaluation fast path of KarelEnv: reset_live, step_live, play_live."""

from __future__ import annotations

import copy
import pickle
import random

import gymnasium as gym
import numpy as np
import pytest

from innatecoder.dsl.karel import ProgramPolicy, rollout
from innatecoder.envs import KAREL_IDS
from innatecoder.envs.karel.tasks.harvester import HarvesterEnv


def _actions(seed: int, n: int = 60) -> list[int]:
    rng = random.Random(seed)
    return [rng.choice((0, 0, 1, 2, 3, 4)) for _ in range(n)]


@pytest.mark.parametrize("env_id", KAREL_IDS)
@pytest.mark.parametrize("crashable", [True, False])
def test_live_steps_match_reset_and_step(env_id, crashable):
    """reset_live/step_live give reset/step's observations, rewards and endings."""
    plain = gym.make(env_id, crashable=crashable).unwrapped
    live = gym.make(env_id, crashable=crashable).unwrapped
    for seed in range(4):
        obs, _ = plain.reset(seed=seed)
        state = live.reset_live(options={"task_seed": seed})
        assert state is live.world.state
        np.testing.assert_array_equal(obs, state)
        for action in _actions(seed):
            obs, reward, terminated, truncated, info = plain.step(action)
            got = live.step_live(action)
            assert got == (reward, terminated)
            np.testing.assert_array_equal(obs, state)
            assert live.world.crashed == info["crashed"]
            if terminated or truncated:
                break


@pytest.mark.parametrize("env_id", KAREL_IDS)
@pytest.mark.parametrize("crashable", [True, False])
def test_play_live_equals_stepping_a_script(env_id, crashable):
    """play_live (which skips a task's quiet_actions rewards) agrees with step()."""
    env = gym.make(env_id, crashable=crashable).unwrapped
    for seed in range(4):
        script = _actions(seed + 10, 80)
        env.reset(seed=seed)
        total, steps, ended = 0.0, 0, False
        for action in script:
            _, reward, terminated, _, _ = env.step(action)
            total += reward
            steps += 1
            if terminated:
                ended = True
                break
        env.reset_live(seed=seed)
        rest = iter(script[1:])

        def respond(_obs, rest=rest):
            return next(rest)  # StopIteration once the script is spent

        assert env.play_live(script[0], respond) == (total, steps, not ended)


def test_reset_live_with_seed_reseeds_as_reset():
    """reset_live(seed=s) reseeds np_random, so a later seedless reset draws alike."""
    a = gym.make("Karel-Harvester-v0").unwrapped
    b = gym.make("Karel-Harvester-v0").unwrapped
    a.reset(seed=5)
    b.reset_live(seed=5)
    np.testing.assert_array_equal(a.reset()[0], b.reset_live())
    assert a.task_seed == b.task_seed


def test_live_stepping_bad_input():
    """Bad actions, options and a missing reset are clear errors on the live path."""
    env = gym.make("Karel-Harvester-v0").unwrapped
    with pytest.raises(gym.error.ResetNeeded, match="reset"):
        env.step_live(0)
    with pytest.raises(gym.error.ResetNeeded, match="reset"):
        env.play_live(0, lambda obs: 0)
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset_live(options={"taskseed": 1})
    with pytest.raises(ValueError, match="task seed"):
        env.reset_live(options={"task_seed": -1})
    env.reset_live(options={"task_seed": 0})
    with pytest.raises(ValueError, match="0..4"):
        env.step_live(7)
    with pytest.raises(TypeError, match="Discrete"):
        env.step_live(True)
    with pytest.raises(ValueError, match="0..4"):
        env.play_live(1, lambda obs: 9)
    assert env.step_live(np.int64(1)) == (0.0, False)  # numpy ints are taken


def test_overridden_step_is_not_bypassed():
    """A subclass with its own step keeps it: the evaluators do not step it live."""

    class DoubleHarvester(HarvesterEnv):
        def step(self, action):
            obs, reward, terminated, truncated, info = super().step(action)
            return obs, 2 * reward, terminated, truncated, info

    assert HarvesterEnv.steps_live()
    assert not DoubleHarvester.steps_live()
    program = "run { REPEAT R=5 { pickMarker move } }"
    plain, doubled = HarvesterEnv(), DoubleHarvester()
    base = ProgramPolicy(program).run_episode(plain, 0)
    got = ProgramPolicy(program).run_episode(doubled, 0)
    assert base[0] > 0
    assert got == (2 * base[0], base[1])
    assert got == (rollout(ProgramPolicy(program), doubled, 0).total_return, base[1])


def test_copied_and_pickled_worlds_keep_stepping_alike():
    """An env copied or pickled mid-episode steps as the original (its tensor view too)."""
    env = gym.make("Karel-Seeder-v0").unwrapped
    env.reset(seed=2)
    for action in (4, 0, 4):
        env.step(action)
    clones = [copy.deepcopy(env), pickle.loads(pickle.dumps(env))]
    for action in (1, 0, 4, 0, 4):
        want = env.step(action)
        for clone in clones:
            got = clone.step(action)
            np.testing.assert_array_equal(got[0], want[0])
            assert got[1:4] == want[1:4]
