"""``innatecoder microrts serve``: play a strategy in the Java MicroRTS through its socket AI.

The ``microrts`` command group registers this with :func:`add_serve_parser`.
"""

from __future__ import annotations

import argparse
import logging
import sys
from typing import Any

__all__ = ["add_serve_parser"]


def add_serve_parser(subparsers: Any) -> None:
    """Attach ``serve`` to the ``microrts`` group's sub-commands."""
    serve = subparsers.add_parser(
        "serve",
        help="serve a program, PPO policy or bot to the Java engine's SocketAI (JSON)",
        description="Listen for the Java MicroRTS engine's SocketAI (launch mode CLIENT, "
        "serialization 2 = JSON) and play a MicroLanguage program, a saved GridnetPPO "
        "policy, or one of this engine's scripted bots, in its games. One game per "
        "connection; Ctrl-C stops. See docs/microrts-bridge.md.",
    )
    which = serve.add_mutually_exclusive_group(required=True)
    which.add_argument(
        "--program",
        metavar="FILE",
        help="a MicroLanguage program (printed form, or the stored ';' form)",
    )
    which.add_argument(
        "--policy",
        metavar="FILE",
        help="a saved GridnetPPO policy (policy.pt of a checkpoint folder, or "
        "GridnetPolicy.save's file; needs torch)",
    )
    which.add_argument(
        "--bot",
        metavar="NAME",
        help="a scripted bot instead (WorkerRush, LightRush, ...)",
    )
    serve.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to listen on (default 127.0.0.1: this machine only)",
    )
    serve.add_argument(
        "--port",
        type=int,
        default=9898,
        help="TCP port (default 9898, SocketAI's default; 0 picks a free one)",
    )
    serve.add_argument(
        "--seed", type=int, default=0, help="seed of the program's Random / random bots"
    )
    serve.add_argument(
        "--idle-timeout",
        type=float,
        default=300.0,
        metavar="SECONDS",
        help="drop a client silent this long (default 300)",
    )
    serve.add_argument(
        "--max-message-mb",
        type=float,
        default=4.0,
        metavar="MB",
        help="longest protocol line accepted, in MiB (default 4)",
    )
    serve.add_argument(
        "--max-clients", type=int, default=16, help="games at once (default 16)"
    )
    serve.add_argument(
        "--quiet", action="store_true", help="log only problems, not every game"
    )
    serve.add_argument(
        "--no-warm-up",
        action="store_true",
        help="skip the short warm-up game (it compiles path-finding before a client "
        "waits on it)",
    )
    serve.set_defaults(handler=_serve)


def _fail(msg: str) -> int:
    print(f"error: {msg}", file=sys.stderr)
    return 2


def _serve(args: argparse.Namespace) -> int:
    from innatecoder.envs.microrts.bots import make_bot
    from innatecoder.envs.microrts.bridge import BridgeServer, warm_up
    from innatecoder.envs.microrts.bridge.session import LOGGER_NAME

    if not 0 <= args.port <= 65535:
        return _fail(f"--port must be 0..65535, got {args.port}")
    if not args.idle_timeout > 0:
        return _fail(f"--idle-timeout must be positive, got {args.idle_timeout}")
    if not args.max_message_mb > 0:
        return _fail(f"--max-message-mb must be positive, got {args.max_message_mb}")
    if args.max_clients < 1:
        return _fail(f"--max-clients must be at least 1, got {args.max_clients}")
    seed = args.seed
    if args.program is not None:
        from innatecoder.agents.harness.microrts_games import read_strategy_file
        from innatecoder.dsl.microrts.interpreter import ProgramBot

        try:
            program = read_strategy_file(args.program)
        except ValueError as exc:
            return _fail(str(exc))

        def factory() -> object:
            return ProgramBot(program, seed=seed)

        what = f"program {args.program}"
    elif args.policy is not None:
        from innatecoder.agents.harness.microrts_games import (
            policy_bot,
            read_policy_file,
        )

        try:
            policy = read_policy_file(args.policy)
        except ValueError as exc:
            return _fail(str(exc))
        import torch

        # One small network call per decision: more threads only wait on each other.
        torch.set_num_threads(1)

        def factory() -> object:
            return policy_bot(policy, seed=seed)  # a copy per game

        what = f"policy {args.policy}"
    else:
        try:
            make_bot(args.bot, seed=seed)
        except (TypeError, ValueError) as exc:
            return _fail(str(exc))
        name = args.bot

        def factory() -> object:
            return make_bot(name, seed=seed)

        what = f"bot {args.bot}"
    logging.basicConfig(
        level=logging.WARNING if args.quiet else logging.INFO,
        format="%(asctime)s %(message)s",
        datefmt="%H:%M:%S",
    )
    try:
        server = BridgeServer(
            factory,
            args.host,
            args.port,
            max_message_bytes=max(64, int(args.max_message_mb * 1024 * 1024)),
            idle_timeout=args.idle_timeout,
            max_clients=args.max_clients,
        )
    except OSError as exc:
        return _fail(f"cannot listen on {args.host}:{args.port}: {exc.strerror or exc}")
    if not args.no_warm_up:
        seconds = warm_up(factory)
        logging.getLogger(LOGGER_NAME).info("warm-up game: %.1f s", seconds)
    print(
        f"serving {what} on {server.host}:{server.port} for SocketAI (JSON language); "
        "Ctrl-C stops",
        flush=True,
    )
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
        return 130
    finally:
        server.close()
    return 0
