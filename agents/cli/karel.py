"""``innatecoder karel ...``: the demo, one agent on one task, and head-to-head sweeps."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from innatecoder.agents.cli.embedding import add_train_embedding_parser
from innatecoder.agents.harness.cli import add_compare_parser, add_run_parser
from innatecoder.envs.registration import KAREL_ENVS

__all__ = ["DEMO_PROGRAMS", "add_parser"]

#: One hand-written program (brace syntax) per task class, for ``karel demo``; a sparse
#: id shares its dense twin's class and program.
_DEMO_BY_CLASS: dict[str, str] = {
    "StairClimberEnv": (
        "run { WHILE (noMarkersPresent) { turnLeft move turnRight move } }"
    ),
    "FourCornersEnv": (
        "run { REPEAT R=4 { WHILE (frontIsClear) { move } putMarker turnLeft } }"
    ),
    "TopOffEnv": (
        "run { WHILE (frontIsClear) { IF (markersPresent) { putMarker } move } "
        "IF (markersPresent) { putMarker } }"
    ),
    "MazeEnv": (
        "run { WHILE (noMarkersPresent) { IF (rightIsClear) { turnRight move } "
        "ELSE { IF (frontIsClear) { move } ELSE { turnLeft } } } }"
    ),
    "CleanHouseEnv": (
        "run { REPEAT R=19 { REPEAT R=19 { IF (markersPresent) { pickMarker } "
        "IF (leftIsClear) { turnLeft move } ELSE { IF (frontIsClear) { move } "
        "ELSE { turnRight } } } } }"
    ),
    "HarvesterEnv": (
        "run { REPEAT R=19 { WHILE (markersPresent) { pickMarker IF "
        "(frontIsClear) { move } ELSE { turnLeft } } turnLeft move } }"
    ),
    "DoorKeyEnv": (
        "run { REPEAT R=19 { IF (markersPresent) { pickMarker } IF "
        "(frontIsClear) { move } ELSE { turnLeft } } putMarker }"
    ),
    "OneStrokeEnv": (
        "run { WHILE (frontIsClear) { move IF (not (frontIsClear)) { turnLeft } } }"
    ),
    "SeederEnv": (
        "run { WHILE (noMarkersPresent) { putMarker IF (frontIsClear) { move } "
        "ELSE { turnLeft } } }"
    ),
    "SnakeEnv": (
        "run { REPEAT R=19 { IF (frontIsClear) { move } ELSE { turnLeft } IF "
        "(markersPresent) { turnRight } } }"
    ),
}

#: The demo program of every Karel task name, in the registration table's order.
DEMO_PROGRAMS: dict[str, str] = {
    spec.task: _DEMO_BY_CLASS[spec.entry_point.partition(":")[2]] for spec in KAREL_ENVS
}


def add_parser(groups: Any) -> None:
    """Attach the ``karel`` group: ``demo``, ``run`` and ``compare``."""
    karel = groups.add_parser("karel", help="Karel tasks: demo, run, compare")
    sub = karel.add_subparsers(dest="command", required=True, metavar="COMMAND")
    demo = sub.add_parser(
        "demo",
        help="roll out a hand-written program on every task; print returns, save GIFs",
        description="Evaluate one hand-written program per task on the 16 evaluation "
        "seeds, print the mean return and the total env steps of the 16 episodes, and "
        "save an animated GIF of seed 0. The programs are examples, not solutions: "
        "negative returns come from a task's -1 rules (see docs/karel-envs.md).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    demo.add_argument("--out", default="karel-demo", help="folder for the GIFs")
    demo.add_argument(
        "--tasks", default="all", help="comma-separated task names, or 'all'"
    )
    demo.add_argument("--no-gif", action="store_true", help="skip writing GIFs")
    demo.set_defaults(handler=_demo)
    add_run_parser(sub)
    add_compare_parser(sub)
    add_train_embedding_parser(sub)


def _demo(args: argparse.Namespace) -> int:
    import gymnasium as gym

    from innatecoder.dsl.karel import ProgramPolicy, evaluate, parse
    from innatecoder.envs.karel import TASK_NAMES, record_gif

    tasks = list(TASK_NAMES) if args.tasks == "all" else args.tasks.split(",")
    unknown = [t for t in tasks if t not in DEMO_PROGRAMS]
    if unknown:
        print(
            f"error: unknown task(s) {unknown}; choose from {list(TASK_NAMES)}",
            file=sys.stderr,
        )
        return 2
    out = Path(args.out)
    print(
        f"{'task':20s} {'mean return':>11s} {'episodes':>8s} {'total steps':>11s}  "
        "program"
    )
    for task in tasks:
        program = parse(DEMO_PROGRAMS[task])
        env_id = f"Karel-{task}-v0"
        result = evaluate(program, env_id, seeds=range(16))
        print(
            f"{task:20s} {result.mean_return:11.3f} {result.episodes:8d} "
            f"{result.steps:11d}  {program.to_brace()}"
        )
        if not args.no_gif:
            env = gym.make(env_id, render_mode="rgb_array")
            record_gif(env, ProgramPolicy(program), out / f"{task}.gif", seed=0)
    print(_DEMO_NOTES)
    if not args.no_gif:
        print(f"GIFs of seed 0 in {out}/")
    return 0


_DEMO_NOTES = """\
mean return: over the 16 evaluation seeds (0..15), one episode each; total steps: env
steps summed over those 16 episodes. These programs are simple hand-written examples,
not solutions: a return below 0 means a task's -1 rule fired in some episodes, which
ends the episode (DoorKey: the goal marker picked up, or a marker too many; Snake: the
head ran into the body). Each task's Rewards table is in docs/karel-envs.md."""
