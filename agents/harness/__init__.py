"""The experiment harness: sweeps of (task, agent, seed) runs, their curves and tables.

Example:
    >>> from innatecoder.agents.harness import AgentSpec, plan_runs
    >>> runs = plan_runs(["Seeder"], [AgentSpec("shc")], seeds=range(2), budget=100,
    ...                  out_dir="/tmp/sweep")
    >>> [(r.env_id, r.agent.label, r.seed) for r in runs]
    [('Karel-Seeder-v0', 'shc', 0), ('Karel-Seeder-v0', 'shc', 1)]
"""

from innatecoder.agents.harness.registry import (
    AGENTS,
    MICRORTS_AGENTS,
    AgentSpec,
    build_agent,
)
from innatecoder.agents.harness.report import (
    final_table,
    load_curves,
    plot_curves,
    write_report,
    write_table,
)
from innatecoder.agents.harness.runs import RunSpec, RunSummary, execute_run
from innatecoder.agents.harness.sweep import (
    SweepError,
    SweepInterrupted,
    SweepResult,
    plan_runs,
    run_sweep,
)

__all__ = [
    "AGENTS",
    "AgentSpec",
    "MICRORTS_AGENTS",
    "RunSpec",
    "RunSummary",
    "SweepError",
    "SweepInterrupted",
    "SweepResult",
    "build_agent",
    "execute_run",
    "final_table",
    "load_curves",
    "plan_runs",
    "plot_curves",
    "run_sweep",
    "write_report",
    "write_table",
]
