"""The reference's mean best return at given evaluation counts, from its published runs.

The InnateCoder reference (rubensolv/InnateCoder) publishes one CSV per run,
``Karel-SHC/output/exp_iclr_crash/search/<Method>/<Task>_<W>x<H>_Crashable/seed_<s>.csv``,
with a row (``num_evaluations,best_reward,best_program``) each time the best improved.
This reads a checkout of that folder and prints, per task and method, the mean over
seeds of the best return reached within each budget: the figures the README sets
beside ours (the paper's appendix table is the 1e5 column; its plots label
evaluations "episodes"). Nothing of the reference ships with this project: clone it
yourself and point ``--runs`` at the folder.

    python examples/reference_at_budget.py --runs PATH/Karel-SHC/output/exp_iclr_crash/search \
        --evaluations 6250,100000
"""

from __future__ import annotations

import argparse
import csv
import os
import statistics
import sys
from pathlib import Path

from innatecoder.envs.karel import PAPER_TASKS

#: Our agent names for the reference's method folders.
METHODS = {
    "shc": "StochasticHillClimbing2",
    "liss-o": "StochasticHillClimbingNoDictEmpty",
    "cem": "LatentCEM_LEAPS_Original",
    "ic": "StochasticHillClimbingLLMDictMore",
    "liss-r": "StochasticHillClimbingLLMDictRandom",
}


def read_run(path: Path) -> list[tuple[float, float]]:
    """A run's ``(num_evaluations, best_reward)`` rows."""
    with path.open(newline="") as f:
        try:
            return [
                (float(row["num_evaluations"]), float(row["best_reward"]))
                for row in csv.DictReader(f)
            ]
        except (KeyError, TypeError, ValueError):
            raise ValueError(f"{path}: not a reference run file") from None


def best_within(rows: list[tuple[float, float]], budget: float) -> float:
    """Best return a run had reached after ``budget`` evaluations, counted from 0."""
    return max([0.0, *(r for n, r in rows if n <= budget)])


def main() -> None:
    """Print one row per task: each method's mean at each budget, and its seed count."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=Path, required=True, help="the search/ folder")
    parser.add_argument(
        "--evaluations", default="6250,100000", help="budgets, comma-separated"
    )
    parser.add_argument("--methods", default="shc,cem,ic", help=", ".join(METHODS))
    args = parser.parse_args()
    if not args.runs.is_dir():
        parser.error(f"--runs {args.runs} is not a folder")
    try:
        budgets = [float(b) for b in args.evaluations.split(",")]
    except ValueError:
        parser.error(f"--evaluations must be numbers, got {args.evaluations!r}")
    methods = args.methods.split(",")
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        parser.error(f"unknown --methods {unknown}; known: {', '.join(METHODS)}")
    header = [f"{m}@{b:g}" for m in methods for b in budgets]
    print("| task | " + " | ".join(header) + " |")
    print("|---" * (len(header) + 1) + "|")
    for task in PAPER_TASKS:
        cells = []
        for m in methods:
            folders = sorted((args.runs / METHODS[m]).glob(f"{task}_*_Crashable"))
            files = sorted(folders[0].glob("seed_*.csv")) if folders else []
            runs = [read_run(f) for f in files]
            for b in budgets:
                if not runs:
                    cells.append("—")
                    continue
                values = [best_within(rows, b) for rows in runs]
                cells.append(f"{statistics.mean(values):.3f} (n={len(values)})")
        print(f"| {task} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    try:
        main()
    except ValueError as exc:
        sys.exit(f"error: {exc}")
    except BrokenPipeError:  # output piped into a reader that stopped (| head)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(141)
