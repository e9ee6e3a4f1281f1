"""The ``innatecoder`` command line: one sub-command group per module of this package."""

from __future__ import annotations

import argparse
import importlib
import os
import select
import signal
import sys
from collections.abc import Sequence

__all__ = ["main", "build_parser", "EXIT_READER_GONE"]

#: Sub-command groups, each a module here with ``add_parser(subparsers)``.
COMMAND_GROUPS: tuple[str, ...] = ("karel", "fm", "microrts")

#: Exit status when the reader of the output went away (``... | head``): the status a
#: shell reports for a process stopped by SIGPIPE, so ``set -o pipefail`` still sees
#: that the command did not finish.
EXIT_READER_GONE: int = 128 + int(getattr(signal, "SIGPIPE", 13))


def build_parser() -> argparse.ArgumentParser:
    """Build the full argument parser with every command group attached."""
    parser = argparse.ArgumentParser(
        prog="innatecoder",
        description="Programmatic-policy research suite (Karel, MicroRTS, InnateCoder).",
    )
    groups = parser.add_subparsers(dest="group", required=True, metavar="GROUP")
    for name in COMMAND_GROUPS:
        importlib.import_module(f"innatecoder.agents.cli.{name}").add_parser(groups)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the process exit status.

    A closed output pipe (``innatecoder microrts compare ... | head``) ends the
    command quietly with :data:`EXIT_READER_GONE` instead of a BrokenPipe traceback.
    """
    try:
        args = build_parser().parse_args(argv)
        status = int(args.handler(args) or 0)
        # flush here, not at interpreter exit, so that a closed pipe is caught below
        sys.stdout.flush()
    except SystemExit:
        # --help and usage errors print then exit: their flush may meet a closed pipe
        _flush_or_silence()
        raise
    except BrokenPipeError:
        if not _output_reader_gone():
            raise  # a socket or child pipe, not our output: a real error
        _silence_output()
        return EXIT_READER_GONE
    return status


def _output_reader_gone() -> bool:
    """Whether stdout or stderr is a pipe whose reader has closed it."""
    if not hasattr(select, "poll"):
        return True  # no poll (Windows): take the broken pipe to be the output's
    poller = select.poll()
    for stream in (sys.stdout, sys.stderr):
        try:
            poller.register(stream.fileno(), select.POLLOUT)
        except (AttributeError, OSError, ValueError):
            continue
    return any(event & select.POLLERR for _, event in poller.poll(0))


def _flush_or_silence() -> None:
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        _silence_output()


def _silence_output() -> None:
    """Point stdout and stderr at the null device so the exit flush cannot fail again."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for stream in (sys.stdout, sys.stderr):
            try:
                os.dup2(devnull, stream.fileno())
            except (AttributeError, OSError, ValueError):
                # a stream replaced by one with no file descriptor (tests, IDEs)
                pass
    finally:
        os.close(devnull)
