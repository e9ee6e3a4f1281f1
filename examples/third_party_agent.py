"""A third-party agent: random search over Karel programs, run by the harness unchanged.

The agent below uses only the public interface: ``learn(env_or_id, budget=, seed=,
callback=) -> policy`` and ``RunMonitor`` to spend the budget and report progress. The
script runs it head to head with SHC through the same harness ``karel compare`` uses;
``innatecoder karel compare --agents shc,examples/third_party_agent.py:RandomProgramSearch``
does the same from the command line.

    python examples/third_party_agent.py --budget 200 --seeds 2

Results go to ``runs/third_party/`` (``runs/`` is ignored by git) unless ``--out``
names another folder.
"""

from __future__ import annotations

import argparse
import random

from innatecoder.agents.base import env_id_of
from innatecoder.agents.callbacks import RunMonitor
from innatecoder.agents.evaluation import evaluate_policy, make_env
from innatecoder.agents.types import Budget, RunInfo
from innatecoder.dsl.karel import ProgramPolicy, sample_program


class RandomProgramSearch:
    """Sample programs from the Karel grammar; keep the best one."""

    def __init__(self, max_tokens: int = 45) -> None:
        self.max_tokens = max_tokens

    def learn(self, env_or_id, budget, seed=0, callback=None):
        """Evaluate random programs until the budget is spent; return the best."""
        budget = Budget.coerce(budget)
        rng = random.Random(seed)
        info = RunInfo("RandomProgramSearch", env_id_of(env_or_id), seed, budget)
        monitor = RunMonitor(budget, callback, info)
        env = make_env(env_or_id)
        monitor.start()
        while not monitor.exhausted():
            program = sample_program(rng, max_tokens=self.max_tokens)
            result = evaluate_policy(ProgramPolicy(program), env)
            monitor.report(
                result.mean_return,
                result.episodes,
                result.steps,
                program.canonical(),
                program,
            )
        monitor.end()
        return ProgramPolicy(monitor.best_object)


def main() -> None:
    from innatecoder.agents.harness import AgentSpec, plan_runs, run_sweep, write_report

    p = argparse.ArgumentParser(
        description=__doc__.split("\n")[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument(
        "--budget", type=int, default=200, help="program evaluations per run"
    )
    p.add_argument("--seeds", type=int, default=2, help="runs per agent (seeds 0..N-1)")
    p.add_argument("--tasks", default="Harvester", help="comma-separated Karel tasks")
    p.add_argument(
        "--out", default="runs/third_party", help="folder for runs, table and plots"
    )
    args = p.parse_args()
    agents = [
        AgentSpec(f"{__file__}:RandomProgramSearch", label="random"),
        AgentSpec("shc"),
    ]
    runs = plan_runs(
        args.tasks.split(","), agents, range(args.seeds), args.budget, args.out
    )
    run_sweep(runs, progress=False)
    table, plots = write_report(args.out)
    print(table, end="")
    print("plot:", plots[0])


if __name__ == "__main__":
    main()
