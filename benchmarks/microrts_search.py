"""MicroRTS search throughput: program-vs-program games/s beside bot-vs-bot games/s.

On NoWhereToRun9x8, basesWorkers24x24 and BWDistantResources32x32 (unit table 2,
per-map cycle limits, the engine's game loop with skipping, as the search's ``Arena``
plays), it plays for a fixed CPU time each, interleaved in one sitting:

- ``bots``: WorkerRush vs LightRush (the engine's scripted bots);
- ``corpus``: pairs of strategies from the bundled MicroRTS corpus of the map (what
  InnateCoder and FM start from);
- ``sampled``: pairs of programs drawn by the reference sampler (§6.1, budget 9), what
  the hill climber evaluates most of the time;
- ``rush-prog``: a worker-rush program against WorkerRush (a program against a bot);
- ``pairs``: the four ordered pairings of :data:`PAIR_PROGRAMS` (a worker rush and a
  barracks/Light program), the games the Java 2L code was timed on (docs/microrts.md).

and prints games/s and game cycles/s per row (cycles/s makes games of different
lengths comparable: a draw runs to the cycle limit). With ``--profile`` it then runs
``cProfile`` over the ``sampled`` and ``corpus`` games of one map and prints where the
time goes, summed by module (interpreter, A*, abstraction layer, engine) and the top
functions. With ``--search GAMES`` it also runs the 2L self-play search (SHC's, seed 0)
for GAMES games per map, with and without the outcome cache, and prints candidates
scored and games played per CPU second. Times are process CPU time, so other load
skews them little. Run:

    python benchmarks/microrts_search.py [--seconds 3] [--maps NoWhereToRun9x8,...]
        [--profile NoWhereToRun9x8] [--search 1000]
"""

from __future__ import annotations

import argparse
import cProfile
import math
import pstats
import random
import time
from collections import defaultdict
from collections.abc import Callable

from innatecoder.agents.foundation.microrts_corpus import load_microrts_corpus
from innatecoder.agents.microrts.agents import game_budget
from innatecoder.agents.microrts.evaluation import Arena
from innatecoder.agents.microrts.run import SelfPlayMonitor, run_selfplay
from innatecoder.agents.microrts.selfplay import make_selfplay
from innatecoder.agents.program_search import make_rngs
from innatecoder.agents.types import RunInfo
from innatecoder.dsl.microrts import ProgramBot, parse_answer, sample_program
from innatecoder.dsl.microrts.search import MicroLanguage
from innatecoder.envs.microrts.bots import make_bot, play_game
from innatecoder.envs.microrts.engine import GameState, make_unit_type_table
from innatecoder.envs.microrts.maps import load_map

MAPS = ("NoWhereToRun9x8", "basesWorkers24x24", "BWDistantResources32x32")
RUSH = "for(Unit u){u.harvest(1) u.train(Worker,EnemyDir,4) u.attack(Closest)}"
#: The two programs of the side-by-side timing against the Java 2L code.
PAIR_PROGRAMS = (
    "for(Unit u){u.train(Worker,EnemyDir,6) u.harvest(2) u.attack(Closest)}",
    "for(Unit u){u.build(Barracks,EnemyDir,1) u.train(Light,EnemyDir,6) "
    "u.train(Worker,EnemyDir,3) u.harvest(2) u.attack(Closest)}",
)

Matchup = Callable[[int], tuple[object, object]]


def corpus_programs(map_name: str) -> list:
    """The parsed programs of the map's corpus (the paper maps; else basesWorkers24x24)."""
    try:
        answers = load_microrts_corpus(map_name)
    except ValueError:
        answers = load_microrts_corpus("basesWorkers24x24")
    programs = []
    for answer in answers:
        found, _ = parse_answer(answer)
        programs.extend(found)
    return programs


def matchups(map_name: str) -> dict[str, Matchup]:
    """Row name -> a function from a game index to the two players of that game."""
    from innatecoder.dsl.microrts import parse

    corpus = corpus_programs(map_name)
    sampled = [sample_program(random.Random(i), 9) for i in range(200)]
    rush = parse(RUSH)
    pair = [parse(text) for text in PAIR_PROGRAMS]
    return {
        "bots": lambda i: (make_bot("WorkerRush"), make_bot("LightRush")),
        "corpus": lambda i: (
            ProgramBot(corpus[i % len(corpus)]),
            ProgramBot(corpus[(i * 7 + 1) % len(corpus)]),
        ),
        "sampled": lambda i: (
            ProgramBot(sampled[i % len(sampled)]),
            ProgramBot(sampled[(i * 7 + 1) % len(sampled)]),
        ),
        "rush-prog": lambda i: (ProgramBot(rush), make_bot("WorkerRush")),
        "pairs": lambda i: (ProgramBot(pair[i // 2 % 2]), ProgramBot(pair[i % 2])),
    }


def bench(map_name: str, matchup: Matchup, seconds: float) -> dict:
    """Play ``matchup``'s games on ``map_name`` for ``seconds`` of CPU time."""
    game_map = load_map(map_name)
    utt = make_unit_type_table(2)
    games = cycles = errors = 0
    clock = time.process_time
    t0 = clock()
    while True:
        bot0, bot1 = matchup(games)
        state = GameState.from_map(game_map, utt)
        try:
            cycles += play_game(state, bot0, bot1, skip=True).cycles
        except Exception:  # a program error ends that game (a loss in the search)
            cycles += state.time
            errors += 1
        games += 1
        elapsed = clock() - t0
        if elapsed >= seconds:
            break
    return {
        "games/s": games / elapsed,
        "cycles/s": cycles / elapsed,
        "mean length": cycles / games,
        "games": games,
        "errors": errors,
    }


def search(map_name: str, games: int, cache: bool, seed: int = 0) -> dict:
    """Run SHC's 2L self-play search for ``games`` games (what ``SelfPlaySHC`` runs).

    ``cache=False`` replays every game, as the Java 2L code does (it has no outcome
    cache). Candidates are the programs scored (one curve point each).
    """
    arena = Arena(map_name, seed=seed, cache=cache)
    language = MicroLanguage(map_name, max_cycles=arena.max_cycles)
    budget = game_budget(games)
    _, rng = make_rngs(seed)
    scored = [0]

    def count(point) -> None:
        if not math.isnan(point.last_return):
            scored[0] += 1

    info = RunInfo("SHC", map_name, seed, budget)
    monitor = SelfPlayMonitor(budget, count, info, arena.counters)
    driver = make_selfplay("2l", arena)
    t0 = time.process_time()
    monitor.start()
    run_selfplay(driver, language.mutate, rng, monitor, game_budget(1000), 1000)
    cpu = time.process_time() - t0
    c = arena.counters
    return {
        "games": c.games,
        "candidates": scored[0],
        "cpu": cpu,
        "games/s": c.games / cpu,
        "candidates/s": scored[0] / cpu,
        "final": driver.output().canonical(),
    }


_GROUPS = (
    ("dsl/microrts/interpreter", "interpreter (claims, booleans, targets)"),
    ("pathfinding", "A* (engine pathfinding)"),
    ("astar", "A* (engine pathfinding)"),
    ("bots/abstraction", "abstraction layer (orders -> unit actions)"),
    ("engine", "engine (cycle, issue, usage)"),
    ("bots", "bots / game loop"),
)


def profile(map_name: str, seconds: float) -> None:
    """Print where program games spend their time (by module group, then top functions)."""
    rows = matchups(map_name)
    prof = cProfile.Profile()
    prof.enable()
    for name in ("sampled", "corpus"):
        bench(map_name, rows[name], seconds)
    prof.disable()
    stats = pstats.Stats(prof)
    total = sum(v[2] for v in stats.stats.values())  # type: ignore[attr-defined]
    by_group: dict[str, float] = defaultdict(float)
    for (file, _, _), (_, _, tottime, _, _) in stats.stats.items():  # type: ignore[attr-defined]
        path = file.replace("\\", "/")
        group = next((g for key, g in _GROUPS if key in path), "other (Python, numpy)")
        by_group[group] += tottime
    print(f"\nwhere the time goes on {map_name} (sampled + corpus games, own time):")
    for group, t in sorted(by_group.items(), key=lambda kv: -kv[1]):
        print(f"  {100 * t / total:5.1f}%  {group}")
    print("\ntop functions by own time:")
    stats.sort_stats("tottime").print_stats(12)


def main() -> None:
    """Parse the flags, run the rows side by side, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="CPU s per row")
    parser.add_argument("--maps", default=",".join(MAPS))
    parser.add_argument("--profile", default=None, metavar="MAP")
    parser.add_argument("--search", type=int, default=0, metavar="GAMES")
    args = parser.parse_args()
    maps = [m for m in args.maps.split(",") if m]
    print(
        f"{'map':26s} {'players':10s} {'games/s':>8s} {'cycles/s':>9s} "
        f"{'mean len':>8s} {'games':>6s} {'errors':>6s}"
    )
    for map_name in maps:
        rows = matchups(map_name)
        bench(map_name, rows["bots"], 0.2)  # warm the A* kernel and caches
        results = {name: bench(map_name, m, args.seconds) for name, m in rows.items()}
        base = results["bots"]["cycles/s"]
        for name, r in results.items():
            print(
                f"{map_name:26s} {name:10s} {r['games/s']:8.2f} {r['cycles/s']:9.0f} "
                f"{r['mean length']:8.0f} {r['games']:6d} {r['errors']:6d}"
                + ("" if name == "bots" else f"   cycles/s x{r['cycles/s'] / base:.2f}")
            )
    if args.search:
        print(
            f"\n2L search, {args.search} games per map (seed 0):\n"
            f"{'map':26s} {'cache':5s} {'games':>6s} {'scored':>6s} {'CPU s':>6s} "
            f"{'games/s':>8s} {'scored/s':>8s}"
        )
        for map_name in maps:
            for cache in (True, False):
                r = search(map_name, args.search, cache)
                print(
                    f"{map_name:26s} {'on' if cache else 'off':5s} {r['games']:6d} "
                    f"{r['candidates']:6d} {r['cpu']:6.1f} {r['games/s']:8.1f} "
                    f"{r['candidates/s']:8.1f}"
                )
    if args.profile:
        profile(args.profile, args.seconds)


if __name__ == "__main__":
    main()
