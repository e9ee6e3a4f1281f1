"""Env-trained policies (gridnet actions) served over the bridge."""

from __future__ import annotations

import numpy as np
import pytest

from innatecoder.dsl.microrts import ProgramPolicy, parse
from innatecoder.envs import microrts
from innatecoder.envs.microrts.bots import make_bot
from innatecoder.envs.microrts.bridge import (
    BridgeSession,
    EnvPolicyPlayer,
    actions_from_json,
    env_observation,
    play_through,
    state_to_json,
    utt_to_json,
)
from innatecoder.envs.microrts.engine import GameState, make_unit_type_table
from innatecoder.envs.microrts.gridnet import decode_action, sample_masked_action
from innatecoder.envs.microrts.maps import load_map

UTT = make_unit_type_table(2)


def test_the_observation_is_the_envs():
    """The observation rebuilt from a state equals what parallel_env gives each player."""
    env = microrts.parallel_env(map_name="basesWorkers16x16A")
    obs, infos = env.reset(seed=0)
    rng = np.random.default_rng(1)
    for _ in range(40):
        acts = {
            a: sample_masked_action(obs[a]["invalid_action_mask"], rng)
            for a in env.agents
        }
        obs, *_, infos = env.step(acts)
    snap = infos["player_0"]["state"]
    from innatecoder.dsl.microrts.policy import state_from_snapshot

    state = state_from_snapshot(snap, UTT)
    for p, agent in enumerate(("player_0", "player_1")):
        mine = env_observation(state, p)
        assert mine.keys() == obs[agent].keys()
        for key in mine:
            np.testing.assert_array_equal(mine[key], obs[agent][key])


class MaskedRandom:
    """A stand-in for a learned gridnet policy: random actions within the mask."""

    def __init__(self) -> None:
        self.rng = np.random.default_rng(0)
        self.resets = 0

    def reset(self) -> None:
        self.resets += 1

    def act(self, obs):
        return sample_masked_action(obs["invalid_action_mask"], self.rng)


def test_a_gridnet_policy_plays_a_game_through_the_bridge():
    """A mask-respecting gridnet policy plays a whole game over the protocol, no errors."""
    policy = MaskedRandom()
    session = BridgeSession(EnvPolicyPlayer(policy))
    for line in ("budget 100 0", "utt", utt_to_json(UTT)):
        session.receive(line)
    assert policy.resets == 2  # budget and utt each start a game

    def ask(player, state):
        session.receive(f"getAction {player}")
        return actions_from_json(session.receive(state_to_json(state))[0], state)

    state = GameState.from_map(load_map("basesWorkers8x8"), UTT, max_cycles=300)
    play_through(ask, state, make_bot("WorkerRush"))
    assert session.errors == 0 and session.actions_served == state.time > 50


def test_program_policies_read_the_snapshot():
    """With observation='state' a ProgramPolicy gets its GameSnapshot and its orders."""
    program = parse("for(Unit u){ u.train(Worker,EnemyDir,6) u.harvest(2) }")
    state = GameState.from_map(load_map("basesWorkers8x8"), UTT)
    player = EnvPolicyPlayer(ProgramPolicy(program, 0), observation="state")
    orders = player.get_action(0, state)
    expected = decode_action(
        state, 0, ProgramPolicy(program, 0).act(microrts.snapshot.snapshot(state))
    )
    assert orders == expected
    assert {a.type for _, a in orders} == {1, 4}  # to the resources; train


def test_bad_policies_are_refused():
    """Something without act(), or an unknown observation kind, is a clear error."""
    with pytest.raises(TypeError, match="act"):
        EnvPolicyPlayer(object())
    with pytest.raises(ValueError, match="'obs' or 'state'"):
        EnvPolicyPlayer(MaskedRandom(), observation="pixels")
