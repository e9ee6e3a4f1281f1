"""MicroRTS engine throughput: bot-vs-bot games and env steps.

For WorkerRush (player 0) vs LightRush (player 1) on basesWorkers8x8, NoWhereToRun9x8,
BWDistantResources32x32 and BloodBath64x64 (unit table 2, per-map cycle limits), it
plays whole games for a fixed CPU time each, asking the bots every cycle (as the Java
loop does) and with skipping (decision points and repeating periods), and prints games/s
and game cycles/s side by side. It then steps the two-player PettingZoo env with random
masked actions for both players (``sample_masked_action`` on the observation's mask;
sampling time included) and prints env steps/s and game cycles/s, one cycle per step
(idle units wait 1 cycle, as in gym-microrts) and with decision points (idle units wait
10 cycles, as the bots park). Compare with the Java engine by playing the same matchups
with ``rts.Game``'s loop in the same sitting and passing its rates with
``--java-rates FILE`` (a JSON object mapping map names to Java games/s); they are
printed beside the Python ones. Times are the process's CPU time
(``time.process_time``), so other load on the machine skews them little. Run:

    python benchmarks/microrts_engine.py [--seconds 5] [--repeat 3] [--maps basesWorkers8x8,...]
        [--java-rates java_games_per_s.json]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from innatecoder.envs import microrts
from innatecoder.envs.microrts.bots import make_bot, play_game
from innatecoder.envs.microrts.bots.astar_kernel import compiled_kernel
from innatecoder.envs.microrts.engine import GameState, make_unit_type_table
from innatecoder.envs.microrts.gridnet import sample_masked_action
from innatecoder.envs.microrts.maps import load_map

MAPS = (
    "basesWorkers8x8",
    "NoWhereToRun9x8",
    "BWDistantResources32x32",
    "BloodBath64x64",
)


def bench_games(map_name: str, skip: bool, seconds: float, p0: str, p1: str) -> dict:
    """Play p0 vs p1 on ``map_name`` for ``seconds``; games/s, cycles/s, one game's length."""
    game_map = load_map(map_name)
    utt = make_unit_type_table(2)
    games = cycles = decisions = 0
    length = winner = None
    clock = time.process_time
    t0 = clock()
    while True:
        state = GameState.from_map(game_map, utt)
        r = play_game(state, make_bot(p0), make_bot(p1), skip=skip)
        games += 1
        cycles += r.cycles
        decisions += r.decisions
        length, winner = r.cycles, r.winner
        elapsed = clock() - t0
        if elapsed >= seconds:
            break
    return {
        "games_per_s": games / elapsed,
        "cycles_per_s": cycles / elapsed,
        "cycles": length,
        "winner": winner,
        "asked": decisions / games,
        "games": games,
    }


def bench_env(map_name: str, seconds: float, decision_points: bool) -> dict:
    """Env steps/s of the two-player env with random masked actions for both players."""
    env = microrts.parallel_env(
        map_name=map_name,
        decision_points=decision_points,
        none_duration=10 if decision_points else 1,
        info_action_mask=False,
    )
    obs, infos = env.reset(seed=0)
    rng = np.random.default_rng(0)
    steps = episodes = cycles = 0
    t_start = 0
    clock = time.process_time
    t0 = clock()
    while True:
        acts = {
            a: sample_masked_action(obs[a]["invalid_action_mask"], rng)
            for a in env.agents
        }
        obs, _, term, trunc, infos = env.step(acts)
        steps += 1
        if not env.agents:
            episodes += 1
            cycles += infos["player_0"]["time"]
            obs, infos = env.reset(seed=episodes)
        if steps % 50 == 0 and clock() - t0 >= seconds:
            break
    elapsed = clock() - t0
    cycles += infos["player_0"]["time"] - t_start if env.agents else 0
    return {"steps_per_s": steps / elapsed, "cycles_per_s": cycles / elapsed}


def read_java_rates(path: Path | None) -> dict[str, float]:
    """Java games/s per map from ``--java-rates`` (empty when not given)."""
    if path is None:
        return {}
    try:
        rates = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise SystemExit(f"--java-rates {path}: {exc}") from None
    if not isinstance(rates, dict) or not all(
        isinstance(v, int | float) for v in rates.values()
    ):
        raise SystemExit(f"--java-rates {path}: expected a JSON object of numbers")
    return {str(k): float(v) for k, v in rates.items()}


def java_columns(java_rate: float | None, python_rate: float) -> str:
    """The Java rate and the skipping/Java ratio, or blanks when Java was not measured."""
    if java_rate is None:
        return ""
    return f" | {java_rate:>10.1f}{python_rate / java_rate:>10.2f}x"


def best(repeat: int, run, *args) -> dict:
    """The run with the highest rate among ``repeat`` runs (the least disturbed one)."""
    runs = [run(*args) for _ in range(max(1, repeat))]
    return max(runs, key=lambda r: r.get("games_per_s", r.get("steps_per_s", 0.0)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--seconds", type=float, default=5.0, help="CPU time per measurement"
    )
    parser.add_argument(
        "--repeat", type=int, default=3, help="measure this many times, report the best"
    )
    parser.add_argument(
        "--maps", default=",".join(MAPS), help="comma-separated map names"
    )
    parser.add_argument("--p0", default="WorkerRush")
    parser.add_argument("--p1", default="LightRush")
    parser.add_argument(
        "--java-rates",
        type=Path,
        help="JSON object: map name -> Java games/s measured in the same sitting",
    )
    args = parser.parse_args()
    maps = [m for m in args.maps.split(",") if m]
    java = read_java_rates(args.java_rates)
    search = "compiled (numba)" if compiled_kernel() is not None else "Python"
    print(
        f"{args.p0} vs {args.p1}, unit table 2, best of {args.repeat} x {args.seconds:g} s "
        f"of CPU time per measurement; bots' A* search: {search} "
        "(INNATECODER_NO_JIT=1 for Python)\n"
    )
    head = (
        f"{'map':<26}{'cycles':>7}{'win':>5} | {'every cycle':^24} | "
        f"{'skipping':^32}" + (f" | {'Java':^22}" if java else "")
    )
    print(head)
    print(
        f"{'':<38} | {'games/s':>10}{'cycles/s':>13} | {'games/s':>10}{'cycles/s':>13}{'asked':>8}"
        + (f" | {'games/s':>10}{'skip/Java':>11}" if java else "")
    )
    print("-" * len(head))
    for m in maps:
        full = best(args.repeat, bench_games, m, False, args.seconds, args.p0, args.p1)
        fast = best(args.repeat, bench_games, m, True, args.seconds, args.p0, args.p1)
        print(
            f"{m:<26}{full['cycles']:>7}{full['winner']:>5} | "
            f"{full['games_per_s']:>10.1f}{full['cycles_per_s']:>13,.0f} | "
            f"{fast['games_per_s']:>10.1f}{fast['cycles_per_s']:>13,.0f}{fast['asked']:>8.0f}"
            + java_columns(java.get(m), fast["games_per_s"])
        )
    print("\nEnv, random masked actions for both players")
    print(f"{'':<26} | {'one cycle per step':^24} | {'decision points, NONE(10)':^26}")
    print(
        f"{'map':<26} | {'steps/s':>10}{'cycles/s':>13} | {'steps/s':>10}{'cycles/s':>13}"
    )
    for m in maps:
        plain = best(args.repeat, bench_env, m, args.seconds, False)
        skip = best(args.repeat, bench_env, m, args.seconds, True)
        print(
            f"{m:<26} | {plain['steps_per_s']:>10,.0f}{plain['cycles_per_s']:>13,.0f} | "
            f"{skip['steps_per_s']:>10,.0f}{skip['cycles_per_s']:>13,.0f}"
        )


if __name__ == "__main__":
    main()
