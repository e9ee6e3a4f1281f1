"""Latency of the competition bridge per ``getAction``, next to the env's own step time.

On one 16x16 state (basesWorkers16x16A after ``--cycles`` cycles of WorkerRush vs
WorkerRush: about 20 units, most of them busy), in one run and side by side:

* ``convert``: the state's Java JSON text -> engine ``GameState`` (what every
  ``getAction`` pays), and the answer -> JSON;
* ``policy``: the served policy's own ``get_action`` on that state;
* ``session``: the whole server-side handling of one ``getAction`` without a socket;
* ``loopback``: the full round trip a Java client sees: ``getAction`` + state sent over
  127.0.0.1, answer line read back (the bridge in a thread of this process);
* ``env step``: one ``step`` of the two-player PettingZoo env on the same map, both
  players sending random masked gridnet actions (sampling not timed).

Each figure is the median over ``--repeat`` rounds of the mean over ``--calls`` calls,
in milliseconds, wall clock (the loopback needs it). The served policies are the
WorkerRush bot and a MicroLanguage worker-rush program (``ProgramBot``). Run:

    python benchmarks/microrts_bridge.py [--calls 200] [--repeat 5] [--cycles 305]
"""

from __future__ import annotations

import argparse
import socket
import statistics
import time
from collections.abc import Callable

import numpy as np

from innatecoder.dsl.microrts import parse
from innatecoder.dsl.microrts.interpreter import ProgramBot
from innatecoder.envs import microrts
from innatecoder.envs.microrts.bots import make_bot
from innatecoder.envs.microrts.bridge import (
    BridgeServer,
    BridgeSession,
    actions_to_json,
    state_from_json,
    state_to_json,
    utt_to_json,
    warm_up,
)
from innatecoder.envs.microrts.engine import GameState, make_unit_type_table
from innatecoder.envs.microrts.gridnet import sample_masked_action
from innatecoder.envs.microrts.maps import load_map

MAP = "basesWorkers16x16A"
PROGRAM = "for(Unit u){ u.train(Worker,EnemyDir,20) u.harvest(2) u.attack(Closest) }"


def build_state(cycles: int) -> GameState:
    """basesWorkers16x16A after ``cycles`` cycles of WorkerRush vs WorkerRush."""
    state = GameState.from_map(load_map(MAP), make_unit_type_table(2))
    b0, b1 = make_bot("WorkerRush"), make_bot("WorkerRush")
    for _ in range(cycles):
        state.step(b0.get_action(0, state), b1.get_action(1, state))
    return state


def timed(fn: Callable[[], object], calls: int, repeat: int) -> float:
    """Median over ``repeat`` rounds of the mean ms per call of ``fn``."""
    rounds = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        rounds.append((time.perf_counter() - t0) * 1000.0 / calls)
    return statistics.median(rounds)


def bench_policy(name: str, factory, state: GameState, calls: int, repeat: int) -> dict:
    """Time convert / policy / session / loopback for one served policy."""
    utt = state.utt
    text = state_to_json(state)
    line = f"getAction 0\n{text}\n".encode()
    cache: dict = {}
    _, constants = state_from_json(text, utt, reuse=cache)
    bot = factory()
    orders = bot.get_action(0, state)
    out = {
        "policy": name,
        "units": len(state.units),
        "pending": len(state.assignments),
        "json_bytes": len(text),
    }
    out["convert in"] = timed(
        lambda: state_from_json(text, utt, constants=constants, reuse=cache),
        calls,
        repeat,
    )
    out["convert out"] = timed(lambda: actions_to_json(orders), calls, repeat)
    out["policy"] = timed(lambda: bot.get_action(0, state), calls, repeat)
    session = BridgeSession(factory(), slow_ms=0)
    for msg in ("budget 100 0", "utt", utt_to_json(utt)):
        session.receive(msg)

    def handle() -> None:
        session.receive("getAction 0")
        session.receive(text)

    out["session"] = timed(handle, calls, repeat)
    with BridgeServer(factory, port=0).start() as server:
        sock = socket.create_connection((server.host, server.port))
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        f = sock.makefile("rwb")
        f.readline()
        for msg in ("budget 100 0", "utt\n" + utt_to_json(utt)):
            f.write((msg + "\n").encode())
            f.flush()
            f.readline()

        def round_trip() -> None:
            f.write(line)
            f.flush()
            f.readline()

        out["loopback"] = timed(round_trip, calls, repeat)
        f.write(b"gameOver -1\n")
        f.flush()
        f.readline()
        f.close()
        sock.close()
    out["policy_name"] = name
    return out


def bench_env(calls: int, repeat: int) -> float:
    """Mean ms per ``parallel_env.step`` on the map, random masked actions (not timed)."""
    env = microrts.parallel_env(map_name=MAP)
    rng = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    rounds = []
    for _ in range(repeat):
        spent = 0.0
        for _ in range(calls):
            acts = {
                a: sample_masked_action(obs[a]["invalid_action_mask"], rng)
                for a in env.agents
            }
            t0 = time.perf_counter()
            obs, _, term, trunc, _ = env.step(acts)
            spent += time.perf_counter() - t0
            if any(term.values()) or any(trunc.values()):
                obs, _ = env.reset(seed=int(rng.integers(1 << 30)))
        rounds.append(spent * 1000.0 / calls)
    return statistics.median(rounds)


def main() -> None:
    """Parse the flags, measure, print one table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--calls", type=int, default=200, help="calls per round")
    parser.add_argument("--repeat", type=int, default=5, help="rounds (median kept)")
    parser.add_argument(
        "--cycles", type=int, default=305, help="cycles played before measuring"
    )
    args = parser.parse_args()
    if args.calls < 1 or args.repeat < 1 or args.cycles < 0:
        parser.error("--calls and --repeat must be positive, --cycles non-negative")
    state = build_state(args.cycles)
    program = parse(PROGRAM)
    policies = [
        ("WorkerRush", lambda: make_bot("WorkerRush")),
        ("program", lambda: ProgramBot(program)),
    ]
    for _, factory in policies:
        warm_up(factory)  # compile path-finding before anything is timed
    rows = [bench_policy(n, f, state, args.calls, args.repeat) for n, f in policies]
    env_ms = bench_env(args.calls, args.repeat)
    print(
        f"{MAP} at cycle {state.time}: {rows[0]['units']} units, "
        f"{rows[0]['pending']} pending actions, state JSON {rows[0]['json_bytes']} bytes"
    )
    cols = ("convert in", "convert out", "policy", "session", "loopback")
    print(f"{'ms per getAction':18}" + "".join(f"{c:>13}" for c in cols))
    for row in rows:
        print(f"{row['policy_name']:18}" + "".join(f"{row[c]:13.3f}" for c in cols))
    print(f"{'env step (both players, random masked actions)':48} {env_ms:8.3f} ms")


if __name__ == "__main__":
    main()
