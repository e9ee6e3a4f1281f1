"""A closed output pipe (``innatecoder ... | head``) ends a command quietly."""

from __future__ import annotations

import os
import socket
import subprocess
import sys

import pytest

from innatecoder.agents import cli
from innatecoder.agents.cli import EXIT_READER_GONE, main

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX pipes")


def _run_into_closed_pipe(*argv: str) -> subprocess.CompletedProcess[str]:
    """Run the CLI with stdout a pipe whose reader has already gone."""
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        return subprocess.run(
            [sys.executable, "-m", "innatecoder.agents", *argv],
            stdout=write_end,
            stderr=subprocess.PIPE,
            text=True,
            timeout=300,
            env={**os.environ, "OMP_NUM_THREADS": "1"},
        )
    finally:
        os.close(write_end)


@pytest.mark.parametrize(
    "argv",
    [
        (
            "microrts",
            "play",
            "--p0",
            "WorkerRush",
            "--p1",
            "PassiveAI",
            "--max-cycles",
            "20",
        ),
        ("microrts", "play", "--max-cycles", "20", "--json"),
        ("karel", "demo", "--tasks", "StairClimber", "--no-gif"),
    ],
)
def test_a_closed_pipe_exits_quietly(argv):
    """Output into a closed pipe ends with the SIGPIPE status and no traceback."""
    done = _run_into_closed_pipe(*argv)
    assert done.returncode == EXIT_READER_GONE, done.stderr
    assert "Traceback" not in done.stderr and "BrokenPipeError" not in done.stderr


def test_help_into_a_closed_pipe_is_quiet():
    """``--help | head`` prints no 'Exception ignored' message at exit."""
    done = _run_into_closed_pipe("--help")
    assert done.returncode == 0
    assert done.stderr == ""


def test_a_reader_that_stops_after_one_line(tmp_path):
    """A reader that takes one line and closes (like ``head -n 1``) gets no traceback."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "innatecoder.agents", "karel", "demo", "--no-gif"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
        cwd=tmp_path,
    )
    assert proc.stdout is not None and proc.stderr is not None
    first = proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read()
    rc = proc.wait(timeout=300)
    assert first.startswith("task")
    # the demo may have written everything before the reader closed (0), else 141
    assert rc in (0, EXIT_READER_GONE) and "Traceback" not in err


def test_a_broken_socket_is_still_an_error(monkeypatch, capfd):
    """A BrokenPipeError that is not about our output is re-raised, not hidden."""
    left, right = socket.socketpair()
    right.close()

    def handler(args: object) -> int:
        while True:  # the peer is gone: sending soon raises BrokenPipeError
            left.send(b"x" * 65536)

    monkeypatch.setattr(cli, "build_parser", lambda: _parser_running(handler))
    try:
        with pytest.raises(BrokenPipeError):
            main([])
    finally:
        left.close()


def _parser_running(handler):
    """A parser whose only job is to call ``handler``."""
    import argparse

    parser = argparse.ArgumentParser()
    parser.set_defaults(handler=handler)
    return parser
