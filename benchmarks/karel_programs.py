"""Karel program throughput through ``gymnasium.make`` envs: evaluations, actions, mutations.

Workloads (evaluation = 16 episodes, seeds 0..15, 10,000-call budget, as in search):

* ``mix`` — a few hundred random programs from the grammar (the SHC restart
  distribution); most end within a few actions, so per-episode overhead dominates.
* ``long`` / ``long (WHILE)`` — hand-written programs that run hundreds of actions per
  episode (about 300–2,000), without and with WHILE loops (``crashable=False``).
* ``env-only`` — the same episodes replayed as fixed action lists (reset + steps, no
  program), to show how much of the time is the env's.
* mutations/s of the reference syntax mutation, on capped and uncapped programs;
* a bare SHC loop (250 neighbours, first improvement, restart): evaluations/s;
* ``one-off`` — 200 random programs and 30 corpus programs (the bundled hand-written
  answers, a stand-in for model output) scored side by side with a fresh
  ``evaluate(program, env_id)`` call each and with one ``Evaluator``: episodes/s.

Reference figures (prog_policies, karel-reference §10, one core of the same kind of
machine): mix 4,327 / 3,182 / 7,111 episodes/s on Seeder / Harvester / CleanHouse;
long programs 100k–160k actions/s (less with WHILE loops); SHC 40–80 evaluations/s.
Rates use CPU time (``time.process_time``), so other load on the machine does not
skew them. Run:

    python benchmarks/karel_programs.py [--programs 300] [--repeat 3] [--only one-off]
"""

from __future__ import annotations

import argparse
import random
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

TASKS = ("Harvester", "Seeder", "CleanHouse")
REFERENCE_MIX_EPISODES = {"Harvester": 3182, "Seeder": 4327, "CleanHouse": 7111}
#: prog_policies on this benchmark's own 300-program mix, same machine (docs/karel-dsl.md).
REFERENCE_SAME_MIX = {"Harvester": 10_300, "Seeder": 9_900, "CleanHouse": 12_300}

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
    t = time.process_time()
    steps = 0
    for seed, actions in scripts:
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


def one_off(task: str, programs: list, repeat: int) -> dict:
    """Episodes/s of ``evaluate(p, env_id)`` per program vs one ``Evaluator``."""
    env_id = f"Karel-{task}-v0"
    rates = {}
    for label, score in (
        ("evaluate", lambda p: evaluate(p, env_id)),
        ("Evaluator", Evaluator(env_id)),
    ):
        best = None
        for _ in range(repeat):
            t = time.process_time()
            episodes = sum(score(p).episodes for p in programs)
            dt = time.process_time() - t
            best = dt if best is None else min(best, dt)
        rates[label] = episodes / best
    return rates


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
    args = parser.parse_args()
    print("one-off mix (200 random + 30 corpus programs), episodes/s:")
    for task in TASKS:
        rates = one_off(task, one_off_mix(task), args.repeat)
        ref, same = REFERENCE_MIX_EPISODES[task], REFERENCE_SAME_MIX[task]
        print(
            f"  {task:<11}"
            + "".join(
                f"  {k} {v:>8,.0f} (x{v / ref:.1f} / x{v / same:.1f})"
                for k, v in rates.items()
            )
        )
    print("  (x: against the reference's random mix / its run on our 300-program mix)")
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
