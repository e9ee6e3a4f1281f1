"""``innatecoder microrts compare``: self-play sweeps on MicroRTS maps, then the experiments.

The runs go through the same harness as ``karel compare`` (``plan_runs``/``run_sweep``:
process pool or Ray, one CSV per run written as it goes, finished runs skipped on a
rerun, a progress bar counting games). A run is (map, agent, seed) with a budget of
``--games`` games; its curve's rows hold the output program after each number of games.
Then :mod:`~innatecoder.agents.harness.microrts_report` plays the efficiency experiment
and the rush-bot tournament (their games are kept too, so a rerun resumes) and writes
the tables and plots into ``--out``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from innatecoder.agents.harness.cli import add_sweep_options
from innatecoder.agents.harness.registry import MICRORTS_AGENTS

__all__ = [
    "PAPER_MAPS",
    "add_microrts_compare_parser",
    "microrts_map",
    "parse_checkpoints",
]

#: The four maps of the paper's MicroRTS experiment.
PAPER_MAPS: tuple[str, ...] = (
    "NoWhereToRun9x8",
    "basesWorkers24x24",
    "BWDistantResources32x32",
    "BloodBath64x64",
)


def microrts_map(name: str) -> str:
    """The shipped map's canonical name; a ``ValueError`` listing the maps otherwise."""
    from innatecoder.envs.microrts.maps import MAP_NAMES, load_map

    try:
        game_map = None if name.lower().endswith(".xml") else load_map(name)
    except ValueError:
        game_map = None
    if game_map is None or game_map.name not in MAP_NAMES:
        raise ValueError(
            f"unknown MicroRTS map {name!r}; shipped maps: {', '.join(MAP_NAMES)} "
            "(or 'paper' for the paper's four)"
        )
    return game_map.name


def parse_checkpoints(text: str, games: float) -> list[int]:
    """``"8"``: eight even checkpoints up to ``games``; ``"10,50,100"``: those."""
    from innatecoder.agents.harness.microrts_report import default_checkpoints

    try:
        if "," in text:
            points = sorted({int(t) for t in text.split(",") if t.strip()})
        else:
            count = int(text)
            if count < 1:
                raise ValueError
            points = default_checkpoints(games, count)
    except ValueError:
        raise ValueError(
            f"--checkpoints must be a positive count or a list of game counts, got {text!r}"
        ) from None
    if not points or points[0] < 1:
        raise ValueError(f"--checkpoints must be positive game counts, got {text!r}")
    return points


def _split(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def _check_agent_names(names: Sequence[str]) -> None:
    unknown = [n for n in names if ":" not in n and n.lower() not in MICRORTS_AGENTS]
    if unknown:
        raise ValueError(
            f"unknown MicroRTS agent(s) {', '.join(map(repr, unknown))}; use "
            f"{', '.join(MICRORTS_AGENTS)}, module:Class or file.py:Class"
        )


def _check_corpora(specs: Sequence[Any], maps: Sequence[str]) -> None:
    """Fail before any run when a corpus agent's corpus has no answers for a map."""
    from innatecoder.agents.foundation.microrts_corpus import microrts_corpus_path
    from innatecoder.agents.harness.cli import CORPUS_AGENTS

    corpus_targets = {MICRORTS_AGENTS[n] for n in CORPUS_AGENTS if n in MICRORTS_AGENTS}
    for spec in specs:
        if spec.target not in corpus_targets or "programs" in spec.kwargs:
            continue
        corpus = spec.kwargs.get("corpus", "hand")
        for m in maps:
            try:
                microrts_corpus_path(m, corpus)
            except ValueError as exc:
                raise ValueError(f"{spec.label}: {exc}") from None


def add_microrts_compare_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Attach ``compare`` to the ``microrts`` group's sub-parsers."""
    from innatecoder.agents.harness.cli import add_param_arguments

    p = subparsers.add_parser(
        "compare",
        help="self-play runs of agents on maps; efficiency curves, tournament table",
        description="Run every (map, agent, seed) with a budget of --games games in a "
        "process pool (one CSV per run as it goes; a rerun skips finished runs), then "
        "the efficiency experiment (each system's policy after g games plays the final "
        "policies of all systems of the same seed, both sides) and a tournament of the "
        "final policies against WorkerRush, LightRush, HeavyRush and RangedRush (both "
        "sides). Writes DIR/efficiency.md, DIR/tournament.md (and .csv), one plot per "
        "map, and keeps every game in DIR/games/ so a rerun resumes.",
    )
    p.add_argument(
        "--map",
        default="NoWhereToRun9x8",
        help="comma-separated shipped maps, or 'paper' (NoWhereToRun9x8, "
        "basesWorkers24x24, BWDistantResources32x32, BloodBath64x64)",
    )
    p.add_argument(
        "--agents",
        default="ic,shc,liss-o,liss-r,fm",
        help="comma-separated: ic, shc, liss-o, liss-r, fm, ppo (self-play PPO "
        "gridnet; needs torch), module:Class or file.py:Class",
    )
    p.add_argument(
        "--seeds", default="3", help="seed count N (0..N-1), range a-b or list"
    )
    p.add_argument(
        "--games", type=float, default=200, help="games each run may play (default 200)"
    )
    add_param_arguments(p, "ic.epsilon=0.2 or shc.selfplay=ibr")
    p.add_argument(
        "--checkpoints",
        default="8",
        help="games played at which the efficiency experiment takes each policy: a "
        "count of even steps (default 8) or a list such as 25,50,100",
    )
    add_sweep_options(p)
    p.add_argument(
        "--no-experiments",
        action="store_true",
        help="only the runs: skip the efficiency experiment and the tournament",
    )
    p.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    p.set_defaults(handler=_compare)
    return p


def _compare(args: argparse.Namespace) -> int:
    from innatecoder.agents.harness.cli import (
        _seeds,
        agent_specs,
        sweep_failure,
        sweep_with_args,
    )
    from innatecoder.agents.harness.microrts_report import (
        run_experiments,
        write_microrts_report,
    )
    from innatecoder.agents.harness.registry import build_agent
    from innatecoder.agents.harness.sweep import (
        SweepError,
        SweepInterrupted,
        plan_runs,
    )
    from innatecoder.agents.types import Budget

    try:
        names = list(PAPER_MAPS) if args.map.strip() == "paper" else _split(args.map)
        maps = [microrts_map(m) for m in names]
        agents = _split(args.agents)
        _check_agent_names(agents)
        specs = agent_specs(
            agents, args.param, registry=MICRORTS_AGENTS, corpus=args.corpus
        )
        if not float(args.games).is_integer() or args.games < 1:
            raise ValueError(
                f"--games must be a positive whole number, got {args.games}"
            )
        budget = Budget.coerce(int(args.games), "games")
        checkpoints = parse_checkpoints(args.checkpoints, budget.amount)
        for spec in specs:  # bad agent settings fail here, not in every worker
            build_agent(spec)
        _check_corpora(specs, maps)
        seeds = _seeds(args.seeds)
        runs = plan_runs(
            maps,
            specs,
            seeds,
            budget,
            args.out,
            env_id_of_task=microrts_map,
            check_env=None,
            domain="microrts",
        )
        result = sweep_with_args(runs, args)
        print(f"{len(result.ran)} runs done, {len(result.skipped)} already finished")
        if args.no_experiments:
            return 0
        labels = [s.label for s in specs]
        results = [
            run_experiments(
                args.out,
                m,
                labels,
                seeds,
                checkpoints,
                workers=args.workers,
                progress=not args.no_progress,
            )
            for m in maps
        ]
        text, files = write_microrts_report(args.out, results)
    except (SweepInterrupted, SweepError, ValueError, TypeError) as exc:
        return sweep_failure(exc)
    except KeyboardInterrupt:
        print(
            "interrupted: the games played so far are kept; rerun to resume",
            file=sys.stderr,
        )
        return 130
    print(text, end="")
    for path in files:
        print(f"wrote {path}")
    print(f"games: {Path(args.out) / 'games'}/")
    return 0
