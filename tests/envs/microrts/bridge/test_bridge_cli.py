"""``innatecoder microrts serve``: argument errors, and a real server process."""

from __future__ import annotations

import argparse
import os
import signal
import socket
import subprocess
import sys
import textwrap

import pytest

from innatecoder.agents.cli.microrts_serve import add_serve_parser
from innatecoder.agents.harness.microrts_games import read_strategy_file
from innatecoder.envs.microrts.bots import make_bot
from innatecoder.envs.microrts.bridge import SocketAIClient, play_through
from innatecoder.envs.microrts.engine import GameState, make_unit_type_table
from innatecoder.envs.microrts.maps import load_map

WORKER_RUSH = "for(Unit u){ u.train(Worker,EnemyDir,6) u.harvest(2) u.attack(Closest) }"


def run_cli(argv: list[str]) -> int:
    """Parse ``argv`` with a parser holding only ``serve`` and run its handler."""
    parser = argparse.ArgumentParser(prog="microrts")
    add_serve_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.handler(args)


def test_program_or_bot_is_required(capsys):
    """Without --program or --bot argparse stops with a usage error."""
    with pytest.raises(SystemExit) as exc:
        run_cli(["serve"])
    assert exc.value.code == 2
    assert "--program" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (None, "does not exist"),
        ("", "is empty"),
        ("for(Unit u){ u.harvest(30) }", "(printed form): line 1"),
        ("S;For_S;S;C;Harvest", "(stored (;) form)"),
        (b"\xff\xfe\x00", "not UTF-8"),
        ("folder", "is a folder"),
    ],
)
def test_bad_program_files_are_one_line_errors(tmp_path, capsys, content, message):
    """A missing, empty, broken, binary or folder --program exits 2 naming the file."""
    path = tmp_path / "strategy.txt"
    if content == "folder":
        path.mkdir()
    elif isinstance(content, bytes):
        path.write_bytes(content)
    elif content is not None:
        path.write_text(content)
    assert run_cli(["serve", "--program", str(path), "--port", "0"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err and str(path) in err
    assert "Traceback" not in err and err.count("\n") == 1


def test_the_stored_form_is_read_too(tmp_path):
    """A program saved in the stored ';' form loads as well as the printed one."""
    from innatecoder.dsl.microrts import parse
    from innatecoder.dsl.microrts.stored import to_stored

    program = parse(WORKER_RUSH)
    path = tmp_path / "p.txt"
    path.write_text(to_stored(program))
    assert read_strategy_file(str(path)) == program


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--bot", "Nobody"], "unknown bot 'Nobody'"),
        (["--bot", "WorkerRush", "--port", "70000"], "--port must be"),
        (["--bot", "WorkerRush", "--idle-timeout", "0"], "--idle-timeout"),
        (["--bot", "WorkerRush", "--max-clients", "0"], "--max-clients"),
    ],
)
def test_bad_arguments_exit_2(capsys, argv, message):
    """Bad values exit 2 with the offending value named."""
    assert run_cli(["serve", *argv]) == 2
    assert message in capsys.readouterr().err


def test_a_taken_port_is_a_clear_error(capsys):
    """A port already in use exits 2 saying it cannot listen there."""
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        code = run_cli(
            ["serve", "--bot", "WorkerRush", "--port", str(port), "--no-warm-up"]
        )
    assert code == 2
    assert f"cannot listen on 127.0.0.1:{port}" in capsys.readouterr().err


def test_serving_a_program_file_end_to_end(tmp_path):
    """The command serves a program file to a SocketAI client and stops on Ctrl-C."""
    path = tmp_path / "strategy.txt"
    path.write_text(WORKER_RUSH)
    code = textwrap.dedent(
        """
        import argparse, sys
        from innatecoder.agents.cli.microrts_serve import add_serve_parser
        parser = argparse.ArgumentParser()
        add_serve_parser(parser.add_subparsers(dest="command", required=True))
        args = parser.parse_args(sys.argv[1:])
        sys.exit(args.handler(args))
        """
    )
    argv = [sys.executable, "-c", code, "serve", "--program", str(path), "--port", "0"]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.Popen(
        [*argv, "--no-warm-up"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        line = proc.stdout.readline()
        assert line.startswith(f"serving program {path} on 127.0.0.1:"), line
        port = int(line.split("127.0.0.1:")[1].split()[0])
        utt = make_unit_type_table(2)
        state = GameState.from_map(load_map("basesWorkers8x8"), utt, max_cycles=80)
        with SocketAIClient("127.0.0.1", port) as client:
            client.handshake(utt)
            play_through(client.get_action, state, make_bot("PassiveAI"))
            client.game_over(state.winner())
        assert len(state.player_units(0)) > 2  # the program trained workers
    finally:
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130
    assert "game over, winner -1" in err and "Traceback" not in err
