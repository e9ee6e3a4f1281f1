"""The TCP server on loopback: a scripted SocketAI client, and clients that misbehave."""

from __future__ import annotations

import json
import logging
import socket
import struct
import time

import pytest

from innatecoder.envs.microrts.bots import make_bot, play_game
from innatecoder.envs.microrts.bridge import (
    BridgeServer,
    SocketAIClient,
    play_through,
    state_to_json,
    utt_to_json,
)
from innatecoder.envs.microrts.engine import GameState, make_unit_type_table
from innatecoder.envs.microrts.maps import load_map

UTT = make_unit_type_table(2)


@pytest.fixture
def server():
    """A WorkerRush bridge on a free loopback port, stopped after the test."""
    with BridgeServer(
        lambda: make_bot("WorkerRush"), port=0, max_message_bytes=4096, idle_timeout=60
    ).start() as srv:
        yield srv


def start_state() -> GameState:
    """basesWorkers8x8 at cycle 0."""
    return GameState.from_map(load_map("basesWorkers8x8"), UTT)


def wait_for(caplog, text: str, seconds: float = 20.0) -> None:
    """Wait until a log line holding ``text`` has been written."""
    deadline = time.monotonic() + seconds
    while text not in caplog.text:
        assert time.monotonic() < deadline, f"no log line with {text!r}:\n{caplog.text}"
        time.sleep(0.02)


def raw_client(srv: BridgeServer) -> tuple[socket.socket, object]:
    """A bare socket past the welcome line."""
    sock = socket.create_connection((srv.host, srv.port), timeout=60)
    f = sock.makefile("rwb")
    assert f.readline().startswith(b"innatecoder bridge")
    return sock, f


def test_binds_to_loopback_by_default(server):
    """Without a host, the server listens on 127.0.0.1 only."""
    assert server.host == "127.0.0.1" and server.port > 0


def test_a_scripted_client_plays_a_whole_game(server):
    """A SocketAI-style client on loopback plays the game the bot plays directly."""
    direct = start_state()
    result = play_game(direct, make_bot("WorkerRush"), make_bot("LightRush"))
    with SocketAIClient(server.host, server.port) as client:
        assert client.welcome == "innatecoder bridge: you are client #1"
        client.handshake(UTT)
        state = start_state()
        client.pre_game(state)
        play_through(client.get_action, state, make_bot("LightRush"))
        client.game_over(state.winner())
    assert (state.winner(), state.time) == (result.winner, result.cycles)


def test_the_exchange_as_raw_lines(server):
    """The literal protocol: welcome, ack, ack, an action list, ack."""
    sock, f = raw_client(server)
    with sock:
        f.write(b"budget 100 0\n")
        f.flush()
        assert f.readline() == b"ack\n"
        f.write(b"utt\n" + utt_to_json(UTT).encode() + b"\n")
        f.flush()
        assert f.readline() == b"ack\n"
        f.write(b"getAction 1\n" + state_to_json(start_state()).encode() + b"\n")
        f.flush()
        orders = json.loads(f.readline())
        assert orders and all(set(o) == {"unitID", "unitAction"} for o in orders)
        f.write(b"gameOver 1\n")
        f.flush()
        assert f.readline() == b"ack\n"


def _next_client_is_served(srv: BridgeServer) -> None:
    with SocketAIClient(srv.host, srv.port) as client:
        client.handshake(UTT)
        assert client.get_action(0, start_state())


def test_malformed_and_unknown_messages_keep_the_connection(server, caplog):
    """Broken JSON is answered [] and an unknown command ignored; both are logged."""
    caplog.set_level(logging.INFO, logger="innatecoder.bridge")
    sock, f = raw_client(server)
    with sock:
        f.write(b"budget 100 0\nfly away\ngetAction 0\n{nope\n")
        f.flush()
        assert f.readline() == b"ack\n"
        assert f.readline() == b"[]\n"
        f.write(b"getAction 0\n" + state_to_json(start_state()).encode() + b"\n")
        f.flush()
        assert json.loads(f.readline())
    wait_for(caplog, "unknown command 'fly away'")
    assert "not valid JSON" in caplog.text
    _next_client_is_served(server)


def test_an_oversize_message_closes_only_that_connection(server, caplog):
    """A line over the size limit is logged and drops that client; others go on."""
    caplog.set_level(logging.INFO, logger="innatecoder.bridge")
    sock, f = raw_client(server)
    with sock:
        f.write(b"getAction 0\n" + b"x" * 10_000 + b"\n")
        f.flush()
        assert f.readline() == b""  # the server hung up
    wait_for(caplog, "longer than 4096 bytes")
    _next_client_is_served(server)


def test_an_abrupt_disconnect_mid_game_is_logged(server, caplog):
    """A client that vanishes mid-game, mid-message or with a reset leaves a log line."""
    caplog.set_level(logging.INFO, logger="innatecoder.bridge")
    state = start_state()
    client = SocketAIClient(server.host, server.port)
    client.handshake(UTT)
    client.get_action(0, state)
    client.send("getAction 0")
    client.sock.sendall(state_to_json(state)[:50].encode())  # half a state, no newline
    client.close()
    wait_for(caplog, "disconnected in the middle of a line")
    client = SocketAIClient(server.host, server.port)
    client.handshake(UTT)
    client.get_action(0, state)
    client.close()
    wait_for(caplog, "disconnected mid-game (after 1 getAction, cycle 0)")
    client = SocketAIClient(server.host, server.port)
    client.handshake(UTT)
    client.sock.setsockopt(
        socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0)
    )  # close with a TCP reset
    client.send("getAction 0")
    client.close()
    wait_for(caplog, "connection lost (Connection reset by peer)")
    _next_client_is_served(server)
    assert "Traceback" not in caplog.text and "internal error" not in caplog.text


def test_shutdown_ends_the_games_in_progress_and_waits_for_them(caplog):
    """Stopping the server closes a running game's connection and joins its thread.

    A connection thread left running while the process exits can abort it (a torch
    policy's native teardown), so shutdown waits for every one of them.
    """
    caplog.set_level(logging.INFO, logger="innatecoder.bridge")
    srv = BridgeServer(lambda: make_bot("WorkerRush"), port=0, idle_timeout=60).start()
    client = SocketAIClient(srv.host, srv.port)
    client.handshake(UTT)
    client.get_action(0, start_state())  # a game in progress, its thread reading
    threads = list(srv._connections)
    assert len(threads) == 1 and threads[0].is_alive()
    srv.shutdown()
    assert not threads[0].is_alive()
    assert "disconnected mid-game (after 1 getAction" in caplog.text
    assert client.sock.recv(1) == b""  # the server closed the game's connection
    client.close()


def test_a_silent_client_is_dropped(caplog):
    """A client that sends nothing within the idle timeout is logged and dropped."""
    caplog.set_level(logging.INFO, logger="innatecoder.bridge")
    with BridgeServer(
        lambda: make_bot("PassiveAI"), port=0, idle_timeout=0.3
    ).start() as srv:
        sock, f = raw_client(srv)
        with sock:
            f.write(b"budget 100 0\n")
            f.flush()
            assert f.readline() == b"ack\n"
            assert f.readline() == b""
        wait_for(caplog, "slow client, no progress for 0.3 s")


def test_a_policy_that_cannot_be_built_costs_one_connection(caplog):
    """A factory that raises closes that connection with a log line; the server lives."""
    caplog.set_level(logging.INFO, logger="innatecoder.bridge")
    calls = []

    def factory():
        calls.append(1)
        if len(calls) == 1:
            raise RuntimeError("no weights")
        return make_bot("WorkerRush")

    with BridgeServer(factory, port=0).start() as srv:
        with socket.create_connection((srv.host, srv.port), timeout=60) as sock:
            assert sock.makefile("rb").readline() == b""
        wait_for(caplog, "could not build the policy (RuntimeError: no weights)")
        _next_client_is_served(srv)


def test_clients_beyond_the_cap_are_turned_away(caplog):
    """With max_clients=1, a second client at once is refused and logged."""
    caplog.set_level(logging.INFO, logger="innatecoder.bridge")
    with BridgeServer(
        lambda: make_bot("WorkerRush"), port=0, max_clients=1
    ).start() as srv:
        first = SocketAIClient(srv.host, srv.port)
        with socket.create_connection((srv.host, srv.port), timeout=60) as sock:
            f = sock.makefile("rb")
            assert f.readline() == b"innatecoder bridge: busy (1 games)\n"
            assert f.readline() == b""
        wait_for(caplog, "turned away, 1 games already running")
        first.handshake(UTT)
        first.close()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"port": 70000}, "port must be 0..65535"),
        ({"max_message_bytes": 3}, "max_message_bytes"),
        ({"idle_timeout": 0}, "idle_timeout"),
        ({"max_clients": 0}, "max_clients"),
    ],
)
def test_bad_settings_are_refused(kwargs, message):
    """Bad server settings raise ValueError naming the setting."""
    with pytest.raises(ValueError, match=message):
        BridgeServer(lambda: make_bot("WorkerRush"), **kwargs)
