"""``innatecoder karel compare`` and ``innatecoder karel run``.

The ``karel`` group itself lives in ``innatecoder.agents.cli.karel``, which attaches these
two sub-commands with ``add_compare_parser`` and ``add_run_parser``.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from innatecoder.agents.harness.registry import AGENTS, KAREL_TASKS, AgentSpec
from innatecoder.agents.types import BUDGET_UNITS, Budget

__all__ = [
    "CORPUS_AGENTS",
    "KAREL_BUDGET_UNITS",
    "KAREL_TASKS",
    "add_param_arguments",
    "add_compare_parser",
    "add_run_parser",
    "add_sweep_options",
    "agent_specs",
    "read_program_file",
    "sweep_failure",
    "sweep_with_args",
]

#: Agents that take the model's programs (``programs=``) from ``--options-file``.
_USES_PROGRAMS = {"ic", "fm"}

#: Bundled agents that take a corpus (``corpus=``), which ``--corpus NAME`` sets.
CORPUS_AGENTS: tuple[str, ...] = ("ic", "liss-r", "fm")

#: ``--budget-unit`` choices of the Karel commands: every budget unit but MicroRTS's
#: ``games`` (a Karel run plays episodes; ``microrts compare`` counts games itself,
#: with ``--games``).
KAREL_BUDGET_UNITS: tuple[str, ...] = tuple(u for u in BUDGET_UNITS if u != "games")


def _first(reasons: Sequence[str], count: int = 3, width: int = 100) -> str:
    shown = [r if len(r) <= width else r[: width - 3] + "..." for r in reasons[:count]]
    more = len(reasons) - len(shown)
    return "; ".join(shown) + (f"; ... and {more} more" if more > 0 else "")


def read_program_file(path: str | Path) -> list[str]:
    """Read one program per line; ``id,"program"`` lines give their second field.

    Blank lines and ``#`` comments are skipped. Every program is parsed here so that a
    file of garbage fails before any run: the count of rejected lines, with the first
    few line numbers and reasons, goes to stderr. The texts of all entries are returned
    (the agents parse them again and count the rejects in their option reports).

    Raises:
        ValueError: The path is missing or a folder, the file is binary or not UTF-8,
            or it holds no program that parses (the message names the file).
    """
    from innatecoder.dsl.karel.loading import (
        load_option_entries,
        read_option_entries,
        read_option_text,
    )

    name = str(path)
    file = Path(path)
    if file.is_dir():
        raise ValueError(f"options file {name!r} is a folder, not a file")
    if not file.exists():
        raise ValueError(f"options file {name!r} does not exist")
    try:
        lines = read_option_text(file)
    except OSError as exc:
        raise ValueError(f"options file {name!r} can't be read: {exc}") from None
    entries = read_option_entries(lines)
    if not entries:
        raise ValueError(f"options file {name!r} holds no programs")
    result = load_option_entries(entries, dedupe=False)
    if not result.programs:
        raise ValueError(
            f"options file {name!r}: none of its {len(entries)} programs parses "
            f"({_first(result.reasons)})"
        )
    summary = (
        f"options file {name}: {len(result.programs)} programs, "
        f"{result.rejected} lines rejected"
    )
    if result.rejected:
        summary += f" ({_first(result.reasons)})"
    print(summary, file=sys.stderr)
    return [entry.text for entry in entries]


def _parse_value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def agent_specs(
    names: Sequence[str],
    params: Sequence[str] = (),
    programs: Sequence[str] | None = None,
    common: dict[str, Any] | None = None,
    *,
    registry: Mapping[str, str] = AGENTS,
    corpus: str | None = None,
) -> list[AgentSpec]:
    """Agent specs from CLI names and ``AGENT.KEY=VALUE`` parameters.

    Args:
        names: Short names (``registry``) or ``module:Class``/``file.py:Class``.
        params: ``AGENT.KEY=VALUE`` settings (VALUE read as JSON when it parses).
        programs: Model programs for IC and FM (and their count for LISS-r).
        common: Keyword arguments for every bundled agent.
        registry: Short names -> import paths: the Karel ``AGENTS`` (whose specs keep
            the short name as their target) or another domain's (full paths).
        corpus: ``--corpus NAME``: the same as ``--param A.corpus=NAME`` for each
            bundled agent of ``CORPUS_AGENTS`` (an explicit ``--param`` wins).
    """
    per_agent: dict[str, dict[str, Any]] = {}
    labels = {n: n.rsplit(":", 1)[-1] for n in names}
    for p in params:
        key, sep, value = p.partition("=")
        agent, dot, name = key.partition(".")
        if not sep or not dot or not name:
            raise ValueError(f"--param must look like AGENT.KEY=VALUE, got {p!r}")
        if agent not in names and agent not in labels.values():
            raise ValueError(
                f"--param {p!r} names agent {agent!r}, which is not in {list(names)}"
            )
        per_agent.setdefault(agent, {})[name] = _parse_value(value)
    specs = []
    for n in names:
        kwargs: dict[str, Any] = {}
        bundled = n.lower() in registry
        if bundled:
            kwargs.update(common or {})
            if corpus is not None and n.lower() in CORPUS_AGENTS:
                kwargs["corpus"] = corpus
            if programs is not None and n.lower() in _USES_PROGRAMS:
                kwargs["programs"] = list(programs)
            if programs is not None and n.lower() == "liss-r":
                kwargs["n_programs"] = len(programs)
        kwargs.update(per_agent.get(n, {}))
        kwargs.update(per_agent.get(labels[n], {}) if labels[n] != n else {})
        target = n
        if bundled:
            target = n.lower() if registry is AGENTS else registry[n.lower()]
        specs.append(
            AgentSpec(
                target,
                kwargs,
                labels[n].lower() if bundled else labels[n],
            )
        )
    return specs


def _split(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def _seeds(text: str) -> list[int]:
    """``"5"`` -> 0..4; ``"3-7"`` -> 3..7; ``"0,2,9"`` -> those."""
    try:
        if "," in text:
            return [int(t) for t in _split(text)]
        if "-" in text:
            lo, hi = text.split("-", 1)
            return list(range(int(lo), int(hi) + 1))
        n = int(text)
    except ValueError:
        raise ValueError(
            f"--seeds must be a count, a range a-b or a list, got {text!r}"
        ) from None
    if n < 1:
        raise ValueError(f"--seeds count must be positive, got {text!r}")
    return list(range(n))


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--budget",
        type=float,
        default=1000,
        help="learning budget per run (default 1000), in --budget-unit",
    )
    p.add_argument(
        "--budget-unit",
        choices=KAREL_BUDGET_UNITS,
        default="evaluations",
        help="what the budget counts (default: program evaluations, the paper's axis)",
    )
    p.add_argument(
        "--options-file",
        help="programs for IC and FM instead of the bundled corpus: one per line "
        '(either syntax) or id,"program" lines',
    )
    add_param_arguments(p, "ic.epsilon=0.2 or shc.k=1000")


def add_param_arguments(p: argparse.ArgumentParser, example: str) -> None:
    """``--param AGENT.KEY=VALUE`` (repeatable) and ``--corpus NAME``."""
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="AGENT.KEY=VALUE",
        help=f"an agent setting, e.g. {example} (repeatable)",
    )
    p.add_argument(
        "--corpus",
        default=None,
        metavar="NAME",
        help="the model-answer corpus of ic, liss-r and fm (same as --param "
        "ic.corpus=NAME --param liss-r.corpus=NAME --param fm.corpus=NAME); "
        "default: each agent's own (the bundled hand-written one)",
    )


def add_compare_parser(karel_subparsers: Any) -> argparse.ArgumentParser:
    """Attach ``compare`` to the ``karel`` group's sub-parsers."""
    p = karel_subparsers.add_parser(
        "compare",
        help="run agents head to head on Karel tasks; write curves, plots and a table",
        description="Run every (task, agent, seed) in a process pool, one CSV per run as "
        "it goes (a rerun skips finished runs), then plot learning curves and write "
        "DIR/table.md and DIR/table.csv.",
    )
    p.add_argument(
        "--tasks",
        default="Seeder",
        help=f"comma-separated tasks or 'all' ({', '.join(KAREL_TASKS)})",
    )
    p.add_argument(
        "--agents",
        default="ic,shc,liss-o,liss-r,fm",
        help=(
            "comma-separated agents: ic, shc, liss-o, liss-r, fm, cem, cebs, ppo, "
            "hprl-ppo, module:Class or file.py:Class"
        ),
    )
    p.add_argument(
        "--seeds", default="3", help="seed count N (0..N-1), range a-b or list"
    )
    _add_common(p)
    p.add_argument(
        "--x-axis",
        default="evaluations",
        help="plot x axes, comma-separated: evaluations, episodes (default evaluations)",
    )
    add_sweep_options(p)
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    p.set_defaults(handler=_compare)
    return p


def add_sweep_options(p: argparse.ArgumentParser) -> None:
    """``--workers``, ``--out``, ``--executor``, ``--address``: where and how a sweep runs.

    Shared by ``karel compare`` and ``microrts compare`` so both read them alike.
    """
    p.add_argument(
        "--workers", type=int, default=1, help="worker processes (default 1)"
    )
    p.add_argument("--out", required=True, help="output folder DIR")
    p.add_argument("--executor", choices=("process", "ray"), default="process")
    p.add_argument(
        "--address", default=None, help="Ray cluster address (with --executor ray)"
    )


def sweep_with_args(runs: Sequence[Any], args: argparse.Namespace) -> Any:
    """Run a sweep's ``runs`` with the options of :func:`add_sweep_options`."""
    from innatecoder.agents.harness.sweep import run_sweep

    return run_sweep(
        runs,
        workers=args.workers,
        executor=args.executor,
        address=args.address,
        progress=not args.no_progress,
    )


def sweep_failure(exc: BaseException) -> int:
    """Print why a sweep command failed, in one line; return its exit status.

    ``SweepInterrupted``: 130 (128 + SIGINT, the shell's code for a Ctrl-C);
    ``SweepError``: 1; anything else (bad input: ``ValueError``, ``TypeError``): 2.
    """
    from innatecoder.agents.harness.sweep import SweepError, SweepInterrupted

    if isinstance(exc, SweepInterrupted):
        print(exc, file=sys.stderr)
        return 130
    print(f"error: {exc}", file=sys.stderr)
    return 1 if isinstance(exc, SweepError) else 2


def _compare(args: argparse.Namespace) -> int:
    from innatecoder.agents.harness.registry import build_agent
    from innatecoder.agents.harness.report import write_report
    from innatecoder.agents.harness.sweep import (
        SweepError,
        SweepInterrupted,
        plan_runs,
    )

    try:
        tasks = list(KAREL_TASKS) if args.tasks.strip() == "all" else _split(args.tasks)
        programs = read_program_file(args.options_file) if args.options_file else None
        specs = agent_specs(
            _split(args.agents), args.param, programs, corpus=args.corpus
        )
        budget = Budget.coerce(args.budget, args.budget_unit)
        axes = _split(args.x_axis)
        for a in axes:
            if a not in ("evaluations", "episodes"):
                raise ValueError(
                    f"--x-axis must list evaluations and/or episodes, got {a!r}"
                )
        for spec in specs:  # bad agent settings fail here, not in every worker
            build_agent(spec)
        runs = plan_runs(tasks, specs, _seeds(args.seeds), budget, args.out)
        result = sweep_with_args(runs, args)
        table, plots = write_report(args.out, axes, tasks, [s.label for s in specs])
    except (SweepInterrupted, SweepError, ValueError, TypeError) as exc:
        return sweep_failure(exc)
    redone = f" ({len(result.redone)} redone: damaged files)" if result.redone else ""
    print(
        f"{len(result.ran)} runs done{redone}, {len(result.skipped)} already finished"
    )
    print(table, end="")
    for path in plots:
        print(f"plot: {path}")
    print(f"table: {Path(args.out) / 'table.md'}, {Path(args.out) / 'table.csv'}")
    return 0


def add_run_parser(karel_subparsers: Any) -> argparse.ArgumentParser:
    """Attach ``run`` (one agent, one task, one seed) to the ``karel`` group's sub-parsers."""
    p = karel_subparsers.add_parser(
        "run",
        help="run one agent on one Karel task and print the best program",
        description="Learn with one agent on one task; show progress, print the best "
        "program and its return; with --out, write its learning curve as CSV.",
    )
    p.add_argument("--task", default="Seeder", help=f"one of {', '.join(KAREL_TASKS)}")
    p.add_argument(
        "--agent",
        default="ic",
        help="ic, shc, liss-o, liss-r, fm, cem, cebs, ppo, hprl-ppo or module:Class",
    )
    p.add_argument("--seed", type=int, default=0)
    _add_common(p)
    p.add_argument("--out", default=None, help="folder for the run's CSV and JSON")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    p.set_defaults(handler=_run)
    return p


def _run(args: argparse.Namespace) -> int:
    from tqdm.auto import tqdm

    from innatecoder.agents.callbacks import BaseCallback
    from innatecoder.agents.harness.registry import build_agent
    from innatecoder.agents.harness.runs import execute_run
    from innatecoder.agents.harness.sweep import plan_runs
    from innatecoder.agents.types import LearningCurvePoint

    try:
        programs = read_program_file(args.options_file) if args.options_file else None
        (spec,) = agent_specs([args.agent], args.param, programs, corpus=args.corpus)
        budget = Budget.coerce(args.budget, args.budget_unit)
        if args.out:
            (run,) = plan_runs([args.task], [spec], [args.seed], budget, args.out)
            summary = execute_run(run)
            print(
                f"best return {summary.final_return:.4f} after {summary.evaluations} "
                f"evaluations ({summary.episodes} episodes, {summary.seconds:.1f} s)"
            )
            print(summary.best_program or "")
            print(f"curve: {run.csv_path}")
            return 0
        from innatecoder.agents.harness.sweep import check_env_id, karel_env_id

        check_env_id(karel_env_id(args.task), args.task)
        agent = build_agent(spec)
        bar = tqdm(
            total=float(budget.amount), unit=budget.unit[:4], disable=args.no_progress
        )

        class _Bar(BaseCallback):
            def _on_evaluation(self, point: LearningCurvePoint) -> bool:
                used = budget.used(
                    point.evaluations, point.episodes, point.steps, point.seconds
                )
                bar.set_postfix_str(f"best {point.best_return:.3f}", refresh=False)
                bar.update(
                    min(float(used), float(budget.amount)) - bar.n
                )  # rate-limited
                return True

            def _on_end(self, point: LearningCurvePoint) -> None:
                self.final = point

        cb = _Bar()
        agent.learn(karel_env_id(args.task), budget=budget, seed=args.seed, callback=cb)
        bar.close()
    except (ValueError, TypeError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    final = cb.final
    print(
        f"best return {final.best_return:.4f} after {final.evaluations} evaluations "
        f"({final.episodes} episodes, {final.seconds:.1f} s)"
    )
    print(final.best_program or "")
    return 0
