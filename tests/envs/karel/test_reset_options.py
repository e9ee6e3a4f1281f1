"""Karel reset(options=...): misshapen options and task seeds are named errors."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import innatecoder.envs

gym.register_envs(innatecoder.envs)


@pytest.mark.parametrize(
    "options, error, message",
    [
        (["task_seed"], TypeError, "options must be a dict"),
        ("task_seed", TypeError, "options must be a dict"),
        ({"task_seed": True}, ValueError, "task seed must be a non-negative int"),
        ({"task_seed": 2**32}, ValueError, r"task seed must be at most 2\*\*32 - 1"),
    ],
)
def test_karel_reset_options_must_be_a_dict_with_a_valid_task_seed(
    options, error, message
):
    """A list or string of options, a bool or oversized task seed are named errors."""
    env = gym.make("Karel-Seeder-v0")
    with pytest.raises(error, match=message):
        env.reset(options=options)
    assert env.reset(options={"task_seed": np.int64(2**32 - 1)})[1]["task_seed"] == (
        2**32 - 1
    )
