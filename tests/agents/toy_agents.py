"""Agents for harness tests that need no DSL: open-loop action sequences."""

from __future__ import annotations

import os
import time

import numpy as np

from innatecoder.agents.base import env_id_of
from innatecoder.agents.callbacks import RunMonitor
from innatecoder.agents.evaluation import evaluate_policy, make_env
from innatecoder.agents.types import Budget, RunInfo


class SequencePolicy:
    """Plays a fixed action list, then stops."""

    def __init__(self, actions: list[int]) -> None:
        self.actions = actions
        self.t = 0

    def reset(self) -> None:
        self.t = 0

    def act(self, obs):
        if self.t >= len(self.actions):
            return None
        self.t += 1
        return self.actions[self.t - 1]


class OpenLoopSearch:
    """Random search over short action lists (reports through the callback)."""

    def __init__(self, length: int = 6, seeds: int = 4) -> None:
        self.length = length
        self.seeds = range(seeds)

    def learn(self, env_or_id, budget, seed=0, callback=None):
        budget = Budget.coerce(budget)
        rng = np.random.default_rng(seed)
        monitor = RunMonitor(
            budget, callback, RunInfo("toy", env_id_of(env_or_id), seed, budget)
        )
        env = make_env(env_or_id)
        monitor.start()
        best = SequencePolicy([])
        while not monitor.exhausted():
            actions = [int(a) for a in rng.integers(0, 5, self.length)]
            result = evaluate_policy(SequencePolicy(actions), env, self.seeds)
            monitor.report(
                result.mean_return, result.episodes, result.steps, str(actions)
            )
            if monitor.best_program == str(actions):
                best = SequencePolicy(actions)
        monitor.end()
        return best


class SilentAgent:
    """Never calls its callback; the harness must evaluate its policy itself."""

    def learn(self, env_or_id, budget, seed=0, callback=None):
        return SequencePolicy([1, 0])


class Killed(BaseException):
    """Stands for the sweep process being killed."""


class InterruptedAgent(OpenLoopSearch):
    """Like OpenLoopSearch, but dies mid-run on ``fail_seed`` while ``flag`` exists."""

    def __init__(self, flag: str, fail_seed: int = 1, **kwargs) -> None:
        super().__init__(**kwargs)
        self.flag = flag
        self.fail_seed = fail_seed

    def learn(self, env_or_id, budget, seed=0, callback=None):
        if seed == self.fail_seed and os.path.exists(self.flag):

            def die(point):
                if point.evaluations >= 3:
                    raise Killed

            callback = [callback, die]
        return super().learn(env_or_id, budget, seed, callback)


class FailingAgent(OpenLoopSearch):
    """Raises on one seed, as a buggy agent would."""

    def learn(self, env_or_id, budget, seed=0, callback=None):
        if seed == 1:
            raise ValueError("broken on purpose")
        return super().learn(env_or_id, budget, seed, callback)


class SlowAgent(OpenLoopSearch):
    """Like OpenLoopSearch, but sleeps ``delay`` s per evaluation while ``flag`` exists."""

    def __init__(self, flag: str, delay: float = 0.1, **kwargs) -> None:
        super().__init__(**kwargs)
        self.flag = flag
        self.delay = delay

    def learn(self, env_or_id, budget, seed=0, callback=None):
        slow = os.path.exists(self.flag)

        def wait(point):
            if slow:
                time.sleep(self.delay)

        return super().learn(env_or_id, budget, seed, [callback, wait])
