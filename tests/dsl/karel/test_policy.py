"""Compiled policy vs oracle interpreter, rollouts and evaluations through gymnasium.make."""

from __future__ import annotations

import random

import gymnasium
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import innatecoder.envs  # noqa: F401
from innatecoder.dsl.karel import (
    EvaluationResult,
    Evaluator,
    KarelState,
    ProgramPolicy,
    evaluate,
    mutate,
    parse,
    random_state,
    rollout,
    run_program,
    sample_program,
    source_of,
)
from innatecoder.envs import KAREL_IDS

SEEDS = st.integers(0, 2**32 - 1)


@settings(max_examples=250, deadline=None)
@given(
    SEEDS,
    SEEDS,
    st.integers(3, 9),
    st.integers(3, 9),
    st.booleans(),
    st.integers(0, 400),
    st.integers(1, 10),
)
def test_compiled_policy_matches_oracle(
    pseed, sseed, h, w, crashable, max_calls, markers
):
    """both back ends emit the oracle's action sequence on random programs and states."""
    rng = random.Random(pseed)
    program = sample_program(rng) if pseed % 2 else mutate(sample_program(rng), rng)
    obs = random_state(
        np.random.default_rng(sseed),
        h,
        w,
        wall_prob=0.2,
        marker_prob=0.3,
        max_markers=markers,
    )
    kw = {"crashable": crashable, "leaps_behaviour": not crashable}
    expected = run_program(program, obs, max_calls, **kw)
    for backend in ("vm", "closure", "source"):
        policy = ProgramPolicy(program, max_calls, backend=backend)
        world = KarelState(obs, **kw)
        got = []
        while (a := policy.act(world.observation())) is not None:
            got.append(a)
            if world.step(a):
                break
        assert got == expected, backend


@settings(max_examples=60, deadline=None)
@given(SEEDS, SEEDS, st.integers(2, 19), st.integers(100, 600))
def test_compiled_policy_matches_oracle_long_runs(pseed, sseed, times, max_calls):
    """long runs (a random body repeated, no crashes) agree too, to the budget's end."""
    rng = random.Random(pseed)
    body = sample_program(rng, max_depth=3, max_tokens=30).children[0]
    program = parse(f"run {{ REPEAT R={times} {{ {body.to_brace()} turnLeft move }} }}")
    obs = random_state(
        np.random.default_rng(sseed),
        7,
        7,
        wall_prob=0.15,
        marker_prob=0.4,
        max_markers=3,
    )
    kw = {"crashable": False, "leaps_behaviour": bool(sseed % 2)}
    expected = run_program(program, obs, max_calls, **kw)
    for backend in ("vm", "closure", "source"):
        policy = ProgramPolicy(program, max_calls, backend=backend)
        world = KarelState(obs, **kw)
        got = []
        while (a := policy.act(world.observation())) is not None:
            got.append(a)
            world.step(a)
        assert got == expected, backend


def test_auto_backend_switches_to_source_and_agrees():
    """the auto back end moves to generated source after a long episode, same actions."""
    program = parse(
        "run { REPEAT R=19 { REPEAT R=19 { turnLeft IF (frontIsClear) { move } "
        "turnRight } } }"
    )
    obs = random_state(3, 8, 8)
    expected = run_program(program, obs, crashable=False)
    policy = ProgramPolicy(program, backend="auto")
    for _ in range(3):
        policy.reset()
        world = KarelState(obs, crashable=False)
        got = []
        while (a := policy.act(world.observation())) is not None:
            got.append(a)
            world.step(a)
        assert got == expected
    assert policy._source is not None


def test_source_of_is_python():
    """the source back end's text compiles and names one generator function."""
    text = source_of(parse("run { WHILE (frontIsClear) { move } }"))
    assert text.startswith("def _program(") and "yield 0" in text
    compile(text, "<test>", "exec")


def test_deep_program_falls_back_to_flat_code():
    """nesting deeper than CPython's block limit still runs (flat-code back end)."""
    text = "run { " + "REPEAT R=1 { " * 25 + "move" + " }" * 25 + " }"
    program = parse(text)
    obs = random_state(0, 6, 6)
    policy = ProgramPolicy(program, backend="source")
    assert policy._source is None
    assert policy.act(obs) == run_program(program, obs)[0]


@pytest.mark.parametrize(
    "env_id",
    [
        "Karel-Harvester-v0",
        "Karel-Seeder-v0",
        "Karel-CleanHouse-v0",
        "Karel-Maze-v0",
        "Karel-TopOff-v0",
        "Karel-StairClimber-v0",
    ],
)
def test_env_rollout_matches_oracle(env_id):
    """in gymnasium.make envs the policy's actions are the oracle's (up to task end)."""
    env = gymnasium.make(env_id)
    rng = random.Random(7)
    programs = [sample_program(rng) for _ in range(25)]
    programs.append(
        parse(
            "run { WHILE (frontIsClear) { IF (markersPresent) { pickMarker } "
            "move } turnRight WHILE (frontIsClear) { move putMarker } }"
        )
    )
    for i, program in enumerate(programs):
        seed = i % 16
        obs, _ = env.reset(seed=seed)
        expected = run_program(program, obs)
        policy = ProgramPolicy(program)
        policy.reset()
        got = []
        terminated = truncated = False
        while (a := policy.act(obs)) is not None:
            got.append(a)
            obs, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                break
        assert got == expected[: len(got)], program
        if not (terminated or truncated):
            assert got == expected, program
    env.close()


def test_evaluate_harvester():
    """evaluate returns per-seed returns, episode and step counts."""
    harvest = (
        "DEF run m( REPEAT R=6 r( WHILE c( frontIsClear c) w( pickMarker move w) "
        "pickMarker turnLeft move turnLeft WHILE c( frontIsClear c) w( pickMarker "
        "move w) pickMarker turnRight move turnRight r) m)"
    )
    result = evaluate(harvest, "Karel-Harvester-v0")
    assert isinstance(result, EvaluationResult)
    assert len(result.returns) == 16 and result.episodes == 16
    assert result.mean_return == pytest.approx(sum(result.returns) / 16)
    assert result.mean_return > 0.85 and result.steps > 16 * 50
    few = evaluate(parse(harvest), "Karel-Harvester-v0", seeds=[0, 1], crashable=False)
    assert few.seeds == (0, 1) and few.episodes == 2


def test_evaluator_counts_and_rollout():
    """Evaluator keeps running totals; rollout reports steps, crash and termination."""
    ev = Evaluator("Karel-Seeder-v0", seeds=range(4))
    r1 = ev("run { pickMarker }")
    assert r1.mean_return == 0.0 and r1.steps == 4
    ev("run { putMarker move putMarker }")
    assert (ev.evaluations, ev.episodes) == (2, 8)
    out = rollout(ProgramPolicy("run { pickMarker }"), ev.env, seed=0)
    assert out.crashed and out.terminated and out.steps == 1
    out = rollout(ProgramPolicy("run { IF (markersPresent) { move } }"), ev.env, seed=0)
    assert out.steps == 0 and not out.terminated
    ev.close()


def test_evaluate_bad_input():
    """bad env ids, programs, seeds and kwargs raise clear errors."""
    from innatecoder.dsl import ParseError

    with pytest.raises(ParseError):
        evaluate("run { fly }", "Karel-Seeder-v0")
    with pytest.raises(TypeError):
        evaluate(3.5, "Karel-Seeder-v0")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="seeds"):
        Evaluator("Karel-Seeder-v0", seeds=[])
    env = gymnasium.make("Karel-Seeder-v0")
    with pytest.raises(ValueError, match="make_kwargs"):
        Evaluator(env, crashable=False)
    with pytest.raises(gymnasium.error.Error):
        Evaluator("Karel-NoSuchTask-v0")


@pytest.mark.parametrize("backend", ["auto", "vm", "closure", "source"])
def test_evaluator_fast_path_equals_generic_rollout(backend):
    """Evaluator's direct generator loop gives the same returns and steps as rollout()."""
    env = gymnasium.make("Karel-Harvester-v0")
    ev = Evaluator(env, seeds=range(5), backend=backend)
    rng = random.Random(11)
    programs = [sample_program(rng) for _ in range(30)]
    programs.append(
        parse(
            "run { REPEAT R=19 { WHILE (frontIsClear) { IF (markersPresent) "
            "{ pickMarker } move } turnLeft } }"
        )
    )
    for program in programs:
        result = ev(program)
        outs = [
            rollout(ProgramPolicy(program, backend=backend), env, s) for s in range(5)
        ]
        assert result.returns == tuple(o.total_return for o in outs)
        assert result.steps == sum(o.steps for o in outs)
    float_env = gymnasium.wrappers.TransformObservation(
        gymnasium.make("Karel-Harvester-v0"), lambda o: o.astype(np.float32), None
    )
    fev = Evaluator(float_env, seeds=range(5), backend=backend)
    assert fev(programs[-1]).returns == ev(programs[-1]).returns


@pytest.mark.parametrize("env_id", KAREL_IDS)
@pytest.mark.parametrize("crashable", [True, False])
def test_run_episode_equals_rollout_on_every_task(env_id, crashable):
    """run_episode, by seed or by task_seed option, plays rollout()'s episode."""
    from innatecoder.agents.cli.karel import DEMO_PROGRAMS

    env = gymnasium.make(env_id, crashable=crashable)
    bare = env.unwrapped
    rng = random.Random(5)
    programs = [sample_program(rng) for _ in range(12)]
    programs.append(parse(DEMO_PROGRAMS[env.unwrapped.task_name]))
    for program in programs:
        for seed in (0, 3, 9):
            want = rollout(ProgramPolicy(program), env, seed)
            policy = ProgramPolicy(program)
            got = (want.total_return, want.steps)
            assert policy.run_episode(env, seed) == got, program
            assert policy.run_episode(bare, options={"task_seed": seed}) == got
            assert policy.done or want.terminated or want.truncated


def test_evaluate_reuses_its_env_and_matches_a_fresh_one(monkeypatch):
    """Repeated evaluate() calls make one env per (id, seeds, kwargs) and agree."""
    made = []
    real_make = gymnasium.make

    def counting_make(*args, **kwargs):
        made.append(args[0])
        return real_make(*args, **kwargs)

    monkeypatch.setattr(gymnasium, "make", counting_make)
    rng = random.Random(3)
    programs = [sample_program(rng) for _ in range(20)]
    results = [evaluate(p, "Karel-Snake-v0", seeds=range(4)) for p in programs]
    results += [evaluate(p, "Karel-Snake-v0", seeds=range(4)) for p in programs]
    assert made.count("Karel-Snake-v0") <= 1
    assert results[:20] == results[20:]
    fresh = Evaluator(real_make("Karel-Snake-v0"), seeds=range(4))
    assert results[:20] == [fresh(p) for p in programs]
    evaluate(programs[0], "Karel-Snake-v0", seeds=range(4), crashable=False)
    assert made.count("Karel-Snake-v0") <= 2  # other kwargs, other env


def test_inert_wrappers_are_skipped_only_when_inert():
    """make's checker/order wrappers are skipped; a short TimeLimit still truncates."""
    from innatecoder.dsl.karel.evaluation import skip_inert_wrappers

    env = gymnasium.make("Karel-Harvester-v0")
    assert skip_inert_wrappers(env, 10_000) is env.unwrapped
    short = gymnasium.make("Karel-Harvester-v0", max_episode_steps=5)
    assert skip_inert_wrappers(short, 10_000) is short
    walker = "run { REPEAT R=19 { turnLeft } }"
    assert Evaluator(short, seeds=[0])(walker).steps == 5
    assert Evaluator(env, seeds=[0])(walker).steps == 19
    custom = gymnasium.wrappers.TransformReward(
        gymnasium.make("Karel-Harvester-v0"), lambda r: 2 * r
    )
    assert skip_inert_wrappers(custom, 10_000) is custom
    harvest = "run { WHILE (frontIsClear) { pickMarker move } }"
    assert Evaluator(custom, seeds=[0])(harvest).mean_return == pytest.approx(
        2 * Evaluator(env, seeds=[0])(harvest).mean_return
    )


def test_plays_live_only_on_a_bare_karel_env():
    """plays_live: a bare Karel env yes; a wrapper, an overriding subclass, no env: no."""
    from innatecoder.dsl.karel.policy import plays_live
    from innatecoder.envs.karel.tasks.harvester import HarvesterEnv

    class DoubleHarvester(HarvesterEnv):
        def step(self, action):
            obs, reward, terminated, truncated, info = super().step(action)
            return obs, 2 * reward, terminated, truncated, info

    env = gymnasium.make("Karel-Harvester-v0")
    assert plays_live(env.unwrapped) and plays_live(HarvesterEnv())
    assert not plays_live(env)
    assert not plays_live(DoubleHarvester())
    assert not plays_live(object())
