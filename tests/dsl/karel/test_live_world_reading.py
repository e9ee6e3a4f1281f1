"""Compiled programs on the live path read the world in place, with the same episodes."""

from __future__ import annotations

import random

import gymnasium
import pytest

import innatecoder.envs  # noqa: F401
from innatecoder.dsl.karel import ProgramPolicy, parse, rollout, sample_program
from innatecoder.envs import KAREL_IDS

#: Loops whose guard sees the grid change (pick/put) and stay, and long runs.
_LOOPY = (
    "DEF run m( WHILE c( markersPresent c) w( pickMarker move w) m)",
    "DEF run m( WHILE c( frontIsClear c) w( putMarker move turnLeft turnLeft "
    "move turnLeft turnLeft pickMarker w) m)",
    "DEF run m( REPEAT R=9 r( WHILE c( not c( rightIsClear c) c) w( IFELSE c( "
    "markersPresent c) i( pickMarker i) ELSE e( putMarker e) move w) turnRight r) m)",
    "DEF run m( WHILE c( noMarkersPresent c) w( IF c( leftIsClear c) i( turnLeft i) "
    "move w) m)",
)


@pytest.mark.parametrize("env_id", KAREL_IDS)
@pytest.mark.parametrize("backend", ["vm", "source", "auto"])
def test_live_world_reading_equals_copied_observations(env_id, backend):
    """run_episodes on a bare env (world read in place) equals act() on copies."""
    env = gymnasium.make(env_id)
    bare = env.unwrapped
    rng = random.Random(11)
    programs = [sample_program(rng) for _ in range(10)]
    programs += [parse(text) for text in _LOOPY]
    seeds = (0, 4, 7)
    for program in programs:
        want = [rollout(ProgramPolicy(program, backend=backend), env, s) for s in seeds]
        policy = ProgramPolicy(program, backend=backend)
        # Twice: auto switches to generated source after long episodes.
        for _ in range(2):
            returns, steps = policy.run_episodes(bare, seeds)
            assert returns == [w.total_return for w in want], program
            assert steps == sum(w.steps for w in want), program
