"""``innatecoder microrts ...``: play scripted bots against each other, replay Java traces."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

__all__ = ["add_parser"]


def add_parser(groups: Any) -> None:
    """Attach the ``microrts`` group: ``play``, ``compare`` and ``replay-trace``."""
    from innatecoder.agents.harness.microrts_compare import add_microrts_compare_parser

    group = groups.add_parser(
        "microrts",
        help="MicroRTS: play bots and strategies, compare agents, replay traces",
    )
    sub = group.add_subparsers(dest="command", required=True, metavar="COMMAND")

    play = sub.add_parser(
        "play",
        help="play a bot, saved strategy or PPO policy against another",
        description="Play a game between two players, each a scripted bot, a saved "
        "MicroLanguage strategy (program:FILE) or a saved GridnetPPO policy "
        "(policy:FILE), with the Java rules and tie breaks, "
        "and print the winner (0, 1, or -1 for a draw), the length and the final units. "
        "A strategy that raises during the game loses it.",
    )
    play.add_argument(
        "--map", default="basesWorkers8x8", help="shipped map name or XML path"
    )
    play.add_argument(
        "--p0",
        default="WorkerRush",
        help="player 0 (moves first): a bot name, program:FILE for a saved "
        "strategy (printed or stored ; form) or policy:FILE for a saved GridnetPPO "
        "policy",
    )
    play.add_argument(
        "--p1",
        default="LightRush",
        help="player 1: a bot name, program:FILE or policy:FILE",
    )
    play.add_argument("--utt-version", type=int, default=2, choices=(1, 2, 3))
    play.add_argument(
        "--max-cycles",
        type=int,
        default=None,
        help="draw limit (default: by map height)",
    )
    play.add_argument("--seed", type=int, default=0, help="seed of random bots")
    play.add_argument(
        "--gif",
        default=None,
        metavar="FILE",
        help="save the game as an animated GIF (with a cycle counter and colour legend)",
    )
    play.add_argument(
        "--gif-every", type=int, default=2, help="one GIF frame per N cycles"
    )
    play.add_argument("--json", action="store_true", help="print one JSON object")
    play.add_argument(
        "--no-skip",
        action="store_true",
        help="ask the bots every cycle (same result; skipping busy cycles is faster)",
    )
    play.set_defaults(handler=_play)

    add_microrts_compare_parser(sub)
    from innatecoder.agents.cli.microrts_serve import add_serve_parser

    add_serve_parser(sub)

    replay = sub.add_parser(
        "replay-trace",
        help="replay an official rts.Trace zip; exit 1 at the first divergence",
        description="Replay a MicroRTS trace (a zip holding one rts.Trace XML document) "
        "under its recorded unit table, comparing every recorded state.",
    )
    replay.add_argument("file", help="trace zip (e.g. data/traces/.../trace_0.zip)")
    replay.add_argument("--json", action="store_true", help="print one JSON object")
    replay.set_defaults(handler=_replay)


def _fail(msg: str) -> int:
    print(f"innatecoder microrts: error: {msg}", file=sys.stderr)
    return 2


def _gif_path_problem(path: str) -> str | None:
    """Why ``path`` cannot take the GIF, checked before the game is played; or None."""
    p = Path(path)
    if p.is_dir():
        return f"--gif {path!r} is a directory; give a file name such as {str(p / 'game.gif')!r}"
    parent = p.parent
    if not parent.is_dir():
        return f"--gif {path!r}: the folder {str(parent)!r} does not exist"
    return None


def _ending(winner: int, state: Any) -> str:
    """How the game ended: ``elimination``, ``cycle limit`` or ``mutual elimination``."""
    if winner >= 0:
        return "elimination"
    if state.unit_count(0) == 0 and state.unit_count(1) == 0:
        return "mutual elimination"
    return "cycle limit"


def _play(args: argparse.Namespace) -> int:
    from innatecoder.agents.harness.microrts_games import (
        make_player,
        run_game,
        single_thread_torch,
    )
    from innatecoder.envs.microrts.engine import (
        GameState,
        MicroRTSError,
        make_unit_type_table,
    )
    from innatecoder.envs.microrts.maps import load_map

    if args.max_cycles is not None and args.max_cycles < 1:
        return _fail(f"--max-cycles must be positive, got {args.max_cycles}")
    if args.gif_every < 1:
        return _fail(f"--gif-every must be positive, got {args.gif_every}")
    if args.gif is not None and (problem := _gif_path_problem(args.gif)):
        return _fail(problem)
    try:
        game_map = load_map(args.map)
        bot0 = make_player(args.p0, seed=args.seed)
        bot1 = make_player(args.p1, seed=args.seed + 1)
        state = GameState.from_map(
            game_map, make_unit_type_table(args.utt_version), max_cycles=args.max_cycles
        )
    except (MicroRTSError, ValueError, OSError) as exc:
        return _fail(str(exc))
    frames = []
    hook = None
    if args.gif:
        from innatecoder.envs.microrts.rendering import render_frame

        names = (bot0.name, bot1.name)
        frames.append(render_frame(state, names=names))
        last = [0]

        def hook(s: GameState) -> None:
            if s.time - last[0] >= args.gif_every or s.done:
                last[0] = s.time
                frames.append(render_frame(s, names=names))

    skip = not args.no_skip and not args.gif  # a GIF wants evenly spaced frames
    with single_thread_torch():  # policy players: one small network call a decision
        result = run_game(state, bot0, bot1, skip=skip, on_cycle=hook)
    units = [
        {
            "id": u.id,
            "type": u.type.name,
            "owner": u.player,
            "x": u.x,
            "y": u.y,
            "hp": u.hp,
            "resources": u.resources,
        }
        for u in state.units
    ]
    gif_frames = 0
    if args.gif:
        from innatecoder.envs.microrts.rendering import save_gif

        try:
            gif_frames = save_gif(frames, args.gif)
        except (OSError, ValueError) as exc:
            return _fail(f"cannot write {args.gif}: {exc}")
    out = {
        "map": game_map.name or str(args.map),
        "p0": bot0.name,
        "p1": bot1.name,
        "utt_version": args.utt_version,
        "max_cycles": state.max_cycles,
        "winner": result.winner,
        "end": "program error" if result.error else _ending(result.winner, state),
        "cycles": result.cycles,
        "banks": list(state.banks),
        "units": units,
    }
    if result.error:
        out["error"] = {"player": result.error[0], "message": result.error[1]}
    if args.gif:
        out["gif"] = args.gif
        out["gif_frames"] = gif_frames
    if args.json:
        print(json.dumps(out))
    else:
        if result.error:
            loser, message = result.error
            who = f"player {result.winner} ({out[f'p{result.winner}']}) wins"
            why = f" (player {loser}'s strategy raised {message})"
        elif result.winner >= 0:
            who = f"player {result.winner} ({out[f'p{result.winner}']}) wins"
            why = ""
        elif out["end"] == "cycle limit":
            who = "draw"
            why = " (cycle limit reached; both players still have units)"
        else:
            who = "draw"
            why = " (neither player has units left)"
        print(
            f"{out['p0']} vs {out['p1']} on {out['map']}: {who} after "
            f"{result.cycles} cycles{why}"
        )
        print(f"banks {state.banks[0]} / {state.banks[1]}; {len(units)} units left:")
        for u in units:
            print(
                f"  {u['type']:<8} id={u['id']:<4} owner={u['owner']:>2} at ({u['x']},{u['y']}) "
                f"hp={u['hp']} resources={u['resources']}"
            )
        if args.gif:
            print(
                f"GIF: {args.gif} ({gif_frames} frames, one per {args.gif_every} cycles)"
            )
    return 0


def _replay(args: argparse.Namespace) -> int:
    from innatecoder.envs.microrts.engine import MicroRTSError, replay_trace

    try:
        res = replay_trace(args.file)
    except (MicroRTSError, ValueError, OSError) as exc:
        return _fail(str(exc))
    if args.json:
        print(
            json.dumps(
                {
                    "ok": res.ok,
                    "first_divergence": res.first_divergence,
                    "cycles": res.cycles,
                    "entries_checked": res.entries_checked,
                    "message": res.message,
                    "winner": res.winner,
                }
            )
        )
    elif res.ok:
        print(
            f"OK: {res.entries_checked} recorded states reproduced up to cycle {res.cycles}"
        )
    else:
        print(f"DIVERGED at cycle {res.first_divergence}: {res.message}")
    return 0 if res.ok else 1
