"""The policy's encoding and vectorised env agree with the MicroRTS env exactly."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")

from innatecoder.agents.gridnet_ppo.encoding import (  # noqa: E402
    planes_from_onehot,
    planes_from_state,
)
from innatecoder.agents.gridnet_ppo.vec_env import GridnetVecEnv  # noqa: E402
from innatecoder.envs import microrts  # noqa: E402
from innatecoder.envs.microrts.gridnet import (  # noqa: E402
    encode_planes,
    sample_masked_action,
)


@pytest.mark.parametrize("map_name", ["basesWorkers8x8", "NoWhereToRun9x8"])
def test_state_encoding_equals_the_envs_planes(map_name):
    """planes_from_state gives the env's one-hot planes, for both observers."""
    env = microrts.parallel_env(map_name=map_name)
    obs, _ = env.reset(seed=1)
    rng = np.random.default_rng(0)
    for _ in range(150):
        s = env.state_now
        for p in (0, 1):
            want = planes_from_onehot(encode_planes(s, p))
            assert np.array_equal(planes_from_state(s, p), want)
        acts = {
            a: sample_masked_action(obs[a]["invalid_action_mask"], rng)
            for a in env.agents
        }
        obs, *_ = env.step(acts)
        if not env.agents:
            obs, _ = env.reset(seed=2)


def test_onehot_conversion_refuses_other_shapes():
    """Planes that are not the env's 29 channels are a clear ValueError."""
    with pytest.raises(ValueError, match="29"):
        planes_from_onehot(np.zeros((8, 8, 27), np.uint8))


@pytest.mark.parametrize("learner", [0, 1])
def test_bot_game_matches_the_single_agent_env(learner):
    """A bot seat sees the single-agent env's mask and planes, step for step."""
    venv = GridnetVecEnv("basesWorkers8x8", 1, "WorkerRush", alternate_sides=False)
    venv.games[0].me = learner
    env = microrts.single_agent_env(
        "WorkerRush", map_name="basesWorkers8x8", learner_player=learner
    )
    obs_v = venv.games[0].reset(11)
    obs_e, _ = env.reset(seed=11)
    rng = np.random.default_rng(3)
    for _ in range(300):
        planes, mask = obs_v[0]
        assert np.array_equal(mask, obs_e["invalid_action_mask"])
        assert np.array_equal(planes, planes_from_onehot(obs_e["planes"]))
        a = sample_masked_action(mask, rng)
        obs_v, rew_v, over_v, trunc_v, _ = venv.games[0].step([a])
        obs_e, rew_e, over_e, trunc_e, _ = env.step(a)
        assert (rew_v[0], over_v, trunc_v) == (rew_e, over_e, trunc_e)
        if over_e or trunc_e:
            break


def test_self_play_seats_and_restarts():
    """A self-play game fills two seats; a finished game restarts with its results."""
    venv = GridnetVecEnv(
        "basesWorkers8x8", 3, ["self", "PassiveAI"], seed=0, max_cycles=20
    )
    assert [type(g).__name__ for g in venv.games] == ["_SelfPlayGame", "_BotGame"]
    obs = venv.reset()
    assert obs["planes"].shape == (3, 6, 8, 8)
    assert obs["mask"].shape == (3, 64, 78)
    finished = 0
    for _ in range(40):
        acts = np.stack(
            [
                sample_masked_action(m, np.random.default_rng(i))
                for i, m in enumerate(obs["mask"])
            ]
        )
        venv.step_async(acts)
        obs, rew, dones, infos = venv.step_wait()
        for i in np.flatnonzero(dones):
            finished += 1
            assert infos[i]["TimeLimit.truncated"] in (True, False)
            assert infos[i]["outcome"] in (-1.0, 0.0, 1.0)
            assert set(infos[i]["terminal_observation"]) == {"planes", "mask"}
    assert finished >= 3


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"n_envs": 0}, ValueError, "n_envs"),
        ({"n_envs": 3, "opponent": "self"}, ValueError, "needs two"),
        ({"n_envs": 2, "opponent": []}, ValueError, "empty"),
        ({"n_envs": 2, "opponent": [3]}, TypeError, "opponent"),
        ({"n_envs": 2, "rewrd": "shaped"}, TypeError, "unknown env option"),
        ({"n_envs": 2, "opponent": "NoSuchBot"}, ValueError, "NoSuchBot"),
    ],
)
def test_bad_vec_env_settings_are_clear_errors(kwargs, error, match):
    """Bad seat counts, opponents and env options name what was wrong."""
    with pytest.raises(error, match=match):
        GridnetVecEnv("basesWorkers8x8", **kwargs)
