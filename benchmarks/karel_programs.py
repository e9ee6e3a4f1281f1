"""Karel program throughput through ``gymnasium.make`` envs: evaluations, actions, mutations.

Workloads (evaluation = 16 episodes, seeds 0..15, 10,000-call budget, as in search):

* ``mix`` — a few hundred random programs from the grammar (the SHC restart
  distribution); most end within a few actions, so per-episode overhead dominates.
* ``long`` / ``long (WHILE)`` — hand-written programs that run hundreds of actions per
  episode (about 300–2,000), without and with WHILE loops (``crashable=False``).
* ``env-only`` — the same episodes replayed as fixed action lists (reset + steps, no
  program; through the live path the ``Evaluator`` uses), to show how much of the
  time is the env's.
* mutations/s of the reference syntax mutation, on capped and uncapped programs;
* a bare SHC loop (250 neighbours, first improvement, restart): evaluations/s;
* ``one-off`` — 200 random programs and 30 corpus programs (the bundled hand-written
  answers, a stand-in for model output) scored side by side with
  ``evaluate(program, env_id)`` per program and with one ``Evaluator``: episodes/s.
  Each pass parses the programs afresh (untimed), so compiling them is paid each
  pass, as by a new program. With the reference at hand (``--reference-python``, or
  ``prog_policies`` importable here) the same programs, in LEAPS text, run through
  its ``task.evaluate_program`` on the same 16 seeds and task sizes in the same
  sitting, pass for pass in turn with ours, and the ratio is printed with the count
  of programs whose 16 returns agree exactly. Without it the ratio is against
  figures stored below, and is labelled so.

Stored reference figures (prog_policies, fallbacks when it is not run): its random mix
(karel-reference §10) 4,327 / 3,182 / 7,111 episodes/s on Seeder / Harvester /
CleanHouse; on this benchmark's own one-off mix, measured side by side on this 2-core
machine while it was shared (``REFERENCE_ONE_OFF``); long programs 100k–160k
actions/s (less with WHILE loops); SHC 40–80 evaluations/s. Rates use CPU time
(``time.process_time``), so other load on the machine skews them less. Run:

    python benchmarks/karel_programs.py [--programs 300] [--repeat 3] [--only one-off]
        [--reference-python /path/to/venv/bin/python]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import random
import subprocess
import sys
import time

import gymnasium as gym

import innatecoder.envs  # noqa: F401  (registers the Karel ids)
from innatecoder.dsl.karel import (
    Evaluator,
    ProgramPolicy,
    evaluate,
    load_programs,
    mutate,
    parse,
    sample_program,
)
from innatecoder.dsl.karel.evaluation import skip_inert_wrappers
from innatecoder.dsl.karel.policy import plays_live
from innatecoder.dsl.karel.printer import to_leaps

TASKS = ("Harvester", "Seeder", "CleanHouse")
REFERENCE_MIX_EPISODES = {"Harvester": 3182, "Seeder": 4327, "CleanHouse": 7111}
#: prog_policies on this benchmark's own 300-program mix, same machine (docs/karel-dsl.md).
REFERENCE_SAME_MIX = {"Harvester": 10_300, "Seeder": 9_900, "CleanHouse": 12_300}
#: prog_policies on the one-off mix (200 random + 30 corpus), episodes/s: the best of
#: six side-by-side runs on the shared 2-core machine (2026-12-16, load 8-13; its rate
#: varied from 1,020 to 1,694 on Harvester); used only when it cannot be run.
REFERENCE_ONE_OFF = {"Harvester": 1_694, "Seeder": 1_171, "CleanHouse": 1_213}
SEEDS = tuple(range(16))

#: Run in the reference's interpreter: JSON on stdin {"task", "env_args", "seeds",
#: "programs" (LEAPS text)}; prints {"seconds" (CPU), "episodes", "returns"}.
REFERENCE_DRIVER = """
import json, sys, time
from prog_policies.karel import KarelDSL
from prog_policies.karel_tasks import get_task_cls
job = json.load(sys.stdin)
dsl = KarelDSL()
task_cls = get_task_cls(job["task"])
envs = [task_cls(job["env_args"], seed) for seed in job["seeds"]]
programs = [dsl.parse_str_to_node(text) for text in job["programs"]]
t = time.process_time()
returns = [[env.evaluate_program(p) for env in envs] for p in programs]
seconds = time.process_time() - t
json.dump({"seconds": seconds, "episodes": len(programs) * len(envs),
           "returns": returns}, sys.stdout)
"""

LONG = [  # no WHILE: nested REPEATs and branches, 300-600 actions per episode
    "run { REPEAT R=19 { REPEAT R=19 { IFELSE (frontIsClear) { move } ELSE { turnLeft } "
    "IF (rightIsClear) { turnRight } } } }",
    "run { REPEAT R=19 { REPEAT R=15 { IFELSE (frontIsClear) { move } ELSE { turnRight } } "
    "turnLeft } }",
    "run { REPEAT R=12 { REPEAT R=19 { IF (leftIsClear) { turnLeft } IFELSE (frontIsClear) "
    "{ move } ELSE { turnRight turnRight } } } }",
]
LONG_WHILE = [  # WHILE loops doing the work (the guard runs every iteration)
    "run { REPEAT R=19 { REPEAT R=19 { WHILE (frontIsClear) { move } turnLeft } turnRight } }",
    "run { REPEAT R=19 { WHILE (frontIsClear) { IF (rightIsClear) { turnRight } move } "
    "turnLeft } }",
    "run { REPEAT R=19 { REPEAT R=6 { WHILE (frontIsClear) { IF (markersPresent) "
    "{ pickMarker } move } turnLeft } move turnRight } }",
]


def run_programs(task: str, programs: list, repeat: int, **make_kwargs) -> dict:
    """Evaluate every program ``repeat`` times on one env; rates over the best pass."""
    ev = Evaluator(f"Karel-{task}-v0", **make_kwargs)
    best = None
    for _ in range(repeat):
        e0, s0 = ev.episodes, ev.steps
        t = time.process_time()
        for p in programs:
            ev(p)
        dt = time.process_time() - t
        if best is None or dt < best[0]:
            best = (dt, ev.episodes - e0, ev.steps - s0)
    dt, episodes, steps = best
    ev.close()
    return {
        "evals/s": len(programs) / dt,
        "episodes/s": episodes / dt,
        "actions/s": steps / dt,
        "actions/episode": steps / episodes,
    }


def env_only(task: str, programs: list, **make_kwargs) -> dict:
    """The env's share: replay the programs' action lists with no program running."""
    env = gym.make(f"Karel-{task}-v0", **make_kwargs)
    scripts = []
    for p in programs:
        policy = ProgramPolicy(p)
        for seed in range(16):
            obs, _ = env.reset(seed=seed)
            policy.reset()
            actions = []
            while (a := policy.act(obs)) is not None:
                actions.append(a)
                obs, _, terminated, truncated, _ = env.step(a)
                if terminated or truncated:
                    break
            scripts.append((seed, actions))
    env = skip_inert_wrappers(env, 10_000)  # as the Evaluator steps it
    live = plays_live(env)
    t = time.process_time()
    steps = 0
    for seed, actions in scripts:
        if live:  # the Evaluator's own path: live observation, one loop
            env.reset_live(options={"task_seed": seed})
            if actions:
                rest = iter(actions[1:])
                env.play_live(actions[0], lambda _obs, rest=rest: next(rest))
        else:
            env.reset(seed=seed)
            for a in actions:
                env.step(a)
        steps += len(actions)
    dt = time.process_time() - t
    env.close()
    return {"episodes/s": len(scripts) / dt, "actions/s": steps / dt}


def mutations_per_second(n: int, capped: bool) -> float:
    """Reference syntax mutations per second on random programs."""
    rng = random.Random(0)
    programs = [
        sample_program(rng, max_tokens=45 if capped else None) for _ in range(200)
    ]
    t = time.process_time()
    for i in range(n):
        mutate(programs[i % len(programs)], rng)
    return n / (time.process_time() - t)


def search_loop(task: str, evaluations: int, k: int = 250) -> dict:
    """A bare SHC loop (reference SHC2): k neighbours, first improvement, restarts."""
    ev = Evaluator(f"Karel-{task}-v0")
    rng = random.Random(0)
    t = time.process_time()
    current = sample_program(rng)
    score = ev(current).mean_return
    while ev.evaluations < evaluations:
        neighbours = [mutate(current, rng) for _ in range(k)]
        for q in neighbours:
            r = ev(q).mean_return
            if r > score or ev.evaluations >= evaluations:
                break
        if r > score:
            current, score = q, r
        else:
            current = sample_program(rng)
            score = ev(current).mean_return
    dt = time.process_time() - t
    ev.close()
    return {"evals/s": ev.evaluations / dt, "episodes/s": ev.episodes / dt}


def one_off_mix(task: str, n_random: int = 200, n_corpus: int = 30) -> list:
    """The ``one-off`` workload: random grammar programs plus the task's corpus programs."""
    from innatecoder.agents.foundation.corpus import load_corpus

    rng = random.Random(7)
    programs = [sample_program(rng) for _ in range(n_random)]
    corpus = load_programs(load_corpus(task), dedupe=True).programs
    return programs + corpus[:n_corpus]


def one_off_pass(env_id: str, texts: list[str]) -> dict:
    """One pass of ``evaluate`` and of an ``Evaluator``: CPU seconds, episodes, returns.

    The programs are parsed afresh (untimed), so the pass pays for compiling them.
    """
    out = {}
    ev = Evaluator(env_id, SEEDS)
    for label, score in (
        ("evaluate", lambda p: evaluate(p, env_id, SEEDS)),
        ("Evaluator", ev),
    ):
        programs = [parse(t) for t in texts]
        t = time.process_time()
        results = [score(p) for p in programs]
        seconds = time.process_time() - t
        out[label] = (seconds, sum(r.episodes for r in results), results)
    ev.close()
    return out


def reference_pass(python: str, task: str, texts: list[str]) -> dict:
    """One pass of prog_policies' ``evaluate_program`` on the same programs and seeds."""
    env = gym.make(f"Karel-{task}-v0").unwrapped
    job = {
        "task": task,
        "seeds": list(SEEDS),
        "programs": texts,
        "env_args": {
            "env_height": env.height,
            "env_width": env.width,
            "crashable": True,
            "leaps_behaviour": False,
            "max_calls": 10_000,
        },
    }
    done = subprocess.run(
        [python, "-c", REFERENCE_DRIVER],
        input=json.dumps(job),
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode:
        raise SystemExit(f"the reference run failed ({python}):\n{done.stderr}")
    return json.loads(done.stdout)


def reference_python(path: str | None) -> str | None:
    """The interpreter to run prog_policies with, or None when it is not at hand."""
    if path:
        return path
    if importlib.util.find_spec("prog_policies") is not None:
        return sys.executable
    return None


def one_off_table(repeat: int, ref_python: str | None) -> None:
    """Print the one-off rates, ours and the reference's, best pass of each."""
    label = "reference run now" if ref_python else "STORED reference figures"
    print(f"one-off mix (200 random + 30 corpus programs), episodes/s ({label}):")
    for task in TASKS:
        texts = [to_leaps(p) for p in one_off_mix(task)]
        env_id = f"Karel-{task}-v0"
        best: dict[str, float] = {}
        agree = None
        for _ in range(repeat):  # ours and the reference in turn, pass for pass
            ours = one_off_pass(env_id, texts)
            for name, (seconds, episodes, _) in ours.items():
                best[name] = max(best.get(name, 0.0), episodes / seconds)
            if ref_python:
                ref = reference_pass(ref_python, task, texts)
                rate = ref["episodes"] / ref["seconds"]
                best["reference"] = max(best.get("reference", 0.0), rate)
                results = ours["Evaluator"][2]
                agree = sum(
                    list(r.returns) == want
                    for r, want in zip(results, ref["returns"], strict=True)
                )
        ref_rate = best.get("reference", REFERENCE_ONE_OFF[task])
        cells = "".join(
            f"  {name} {best[name]:>8,.0f} (x{best[name] / ref_rate:.1f})"
            for name in ("evaluate", "Evaluator")
        )
        note = (
            f"  reference {ref_rate:>6,.0f}; returns agree on {agree}/{len(texts)}"
            if ref_python
            else f"  stored reference {ref_rate:,}"
        )
        print(f"  {task:<11}{cells}{note}")
    if not ref_python:
        print(
            "  (x: against prog_policies' stored rate on this mix; pass "
            "--reference-python to run it side by side)"
        )


def row(label: str, stats: dict) -> str:
    """One formatted table row."""
    return f"  {label:<22}" + "  ".join(f"{k} {v:>11,.0f}" for k, v in stats.items())


def main() -> None:
    """Print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--programs", type=int, default=300, help="random programs (mix)"
    )
    parser.add_argument(
        "--repeat", type=int, default=3, help="passes; the best is kept"
    )
    parser.add_argument("--mutations", type=int, default=50_000)
    parser.add_argument("--search", type=int, default=3000, help="evaluations of SHC")
    parser.add_argument(
        "--only", choices=("one-off",), help="run just this part (default: all)"
    )
    parser.add_argument(
        "--reference-python",
        help="a Python where prog_policies is importable, run side by side "
        "(default: this one, if it can import prog_policies)",
    )
    args = parser.parse_args()
    one_off_table(args.repeat, reference_python(args.reference_python))
    if args.only:
        return
    rng = random.Random(2024)
    mix = [sample_program(rng) for _ in range(args.programs)]
    long_programs = [parse(t) for t in LONG]
    while_programs = [parse(t) for t in LONG_WHILE]
    for task in TASKS:
        print(f"{task}:")
        stats = run_programs(task, mix, args.repeat)
        ref = REFERENCE_MIX_EPISODES[task]
        print(
            row("mix", stats) + f"   (reference {ref:,} episodes/s: "
            f"x{stats['episodes/s'] / ref:.1f})"
        )
        print(row("mix env-only", env_only(task, mix)))
        for label, progs in (
            ("long (no WHILE)", long_programs),
            ("long (WHILE)", while_programs),
        ):
            print(row(label, run_programs(task, progs, args.repeat, crashable=False)))
            print(row(label + " env-only", env_only(task, progs, crashable=False)))
        print(
            row("SHC loop", search_loop(task, args.search))
            + "   (reference 40-80 evals/s)"
        )
    for capped in (True, False):
        label = "capped (<=45 tokens)" if capped else "uncapped"
        print(
            f"mutations/s on {label} programs: "
            f"{mutations_per_second(args.mutations, capped):,.0f}"
        )


if __name__ == "__main__":
    main()
