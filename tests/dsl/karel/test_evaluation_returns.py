"""Evaluation returns pinned to values recorded before the evaluation speed-up.

``data/evaluation_returns.json`` holds 30 random programs (as text, so a change to the
sampler does not move them) and up to 6 bundled corpus answers per task, with the mean
return, the env steps and a SHA-256 of the per-seed returns of each evaluation over
seeds 0..15, recorded with the code of the commit named in the file, before the
per-step and per-episode costs of evaluation were cut. Every way of scoring a program
must still give exactly those numbers: a faster path that changes one return is a bug.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import gymnasium
import pytest

import innatecoder.envs  # noqa: F401  (registers the Karel ids)
from innatecoder.dsl.karel import Evaluator, ProgramPolicy, evaluate, parse, rollout

DATA = json.loads(
    (Path(__file__).parent / "data" / "evaluation_returns.json").read_text()
)
CASES = DATA["cases"]


def _programs(task: str) -> list[str]:
    return DATA["random"] + DATA["corpus"][task]


def _case_id(case: dict) -> str:
    return f"{case['task']}-{'crash' if case['crashable'] else 'leaps'}"


_CRASHABLE = [case for case in CASES if case["crashable"]]
#: Every case on the default back end; each other back end on a third of the
#: crashable cases (the back ends are checked against each other step by step in
#: ``test_policy.py``; here it is their episode loops that must not drift).
BACKEND_CASES = [(case, "auto") for case in CASES] + [
    (case, backend)
    for i, backend in enumerate(("vm", "source", "closure"))
    for case in _CRASHABLE[i::3]
]


@pytest.mark.parametrize(
    ("case", "backend"),
    BACKEND_CASES,
    ids=[f"{_case_id(c)}-{b}" for c, b in BACKEND_CASES],
)
def test_evaluator_returns_are_the_recorded_ones(case, backend):
    """Evaluator gives the recorded means, steps and per-seed returns on every back end."""
    ev = Evaluator(
        f"Karel-{case['task']}-v0", crashable=case["crashable"], backend=backend
    )
    digest = hashlib.sha256()
    for text, (mean, steps) in zip(
        _programs(case["task"]), case["results"], strict=True
    ):
        result = ev(text)
        assert (repr(result.mean_return), result.steps) == (mean, steps), text
        digest.update(repr(result.returns).encode())
    assert digest.hexdigest() == case["returns_sha256"]


@pytest.mark.parametrize("case", CASES[::5], ids=_case_id)
def test_evaluate_and_rollout_give_the_recorded_returns(case):
    """evaluate() and a plain act()-per-step rollout agree with the recorded numbers."""
    env_id = f"Karel-{case['task']}-v0"
    env = gymnasium.make(env_id, crashable=case["crashable"])
    for text, (mean, steps) in zip(
        _programs(case["task"]), case["results"], strict=True
    ):
        result = evaluate(text, env_id, crashable=case["crashable"])
        assert (repr(result.mean_return), result.steps) == (mean, steps), text
        policy = ProgramPolicy(parse(text))
        episodes = [rollout(policy, env, seed) for seed in range(16)]
        assert tuple(e.total_return for e in episodes) == result.returns, text
        assert sum(e.steps for e in episodes) == steps
