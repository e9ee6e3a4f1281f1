"""A threaded TCP server that plays a policy of this suite for Java's ``SocketAI``.

Each connection runs in its own thread with its own :class:`~.session.BridgeSession`
and its own policy (built by the factory), so one game's failure, a client that hangs
or one that sends garbage never reaches the other games or the server. It binds to
127.0.0.1 unless told otherwise, refuses lines longer than ``max_message_bytes``, drops
a client that sends nothing for ``idle_timeout`` seconds, and caps the number of games
at once. Every such event is one log line (logger ``innatecoder.bridge``).

Example:
    >>> from innatecoder.envs.microrts.bots import make_bot
    >>> server = BridgeServer(lambda: make_bot("WorkerRush"), port=0)
    >>> server.host
    '127.0.0.1'
    >>> server.close()
"""

from __future__ import annotations

import itertools
import logging
import socket
import socketserver
import threading
import time
from collections.abc import Callable

from ..engine import GameState, make_unit_type_table
from .client import play_through
from .convert import actions_from_json, state_to_json, utt_to_json
from .protocol import DEFAULT_HOST, DEFAULT_PORT, MAX_MESSAGE_BYTES
from .session import LOGGER_NAME, BridgeSession, as_player

__all__ = ["BridgeServer", "DEFAULT_IDLE_TIMEOUT", "DEFAULT_MAX_CLIENTS", "warm_up"]

#: Seconds a client may stay silent before it is dropped (Java asks every cycle).
DEFAULT_IDLE_TIMEOUT = 300.0
#: Games served at once; further clients are turned away with a log line.
DEFAULT_MAX_CLIENTS = 16

_log = logging.getLogger(LOGGER_NAME)
_LOOPBACK = ("127.0.0.1", "localhost", "::1")


class _Oversize(Exception):
    pass


class _Handler(socketserver.StreamRequestHandler):
    """One connection: welcome, then line in, lines out, until the client leaves."""

    server: _TCPServer

    def setup(self) -> None:  # noqa: D102
        self.request.settimeout(self.server.bridge.idle_timeout)
        self.request.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        super().setup()

    def handle(self) -> None:  # noqa: D102
        bridge = self.server.bridge
        bridge._track(self.request)
        number = next(bridge._numbers)
        peer = self.client_address
        label = f"client #{number} {peer[0]}:{peer[1]}"
        if not bridge._slots.acquire(blocking=False):
            _log.warning(
                "%s: turned away, %d games already running", label, bridge.max_clients
            )
            try:
                self._send([f"innatecoder bridge: busy ({bridge.max_clients} games)"])
            except OSError:
                pass
            return
        try:
            self._serve(bridge, label, number)
        finally:
            bridge._slots.release()

    def _read_line(self, limit: int) -> bytes:
        line = self.rfile.readline(limit + 1)
        if len(line) > limit:
            raise _Oversize
        return line

    def _serve(self, bridge: BridgeServer, label: str, number: int) -> None:
        try:
            player = as_player(bridge.factory())
        except Exception as exc:  # a broken factory costs this game only
            _log.error(
                "%s: could not build the policy (%s: %s); closing",
                label,
                type(exc).__name__,
                exc,
            )
            return
        session = BridgeSession(player, label, slow_ms=bridge.slow_ms)
        _log.info("%s: connected (policy %r)", label, player)
        limit = bridge.max_message_bytes
        try:
            self._send([f"innatecoder bridge: you are client #{number}"])
            while not session.closed:
                raw = self._read_line(limit)
                if not raw:
                    if session.mid_game or session.awaiting is not None:
                        _log.warning(
                            "%s: disconnected mid-game (after %d getAction, cycle %d)",
                            label,
                            session.actions_served,
                            session.last_time,
                        )
                    else:
                        _log.info("%s: disconnected", label)
                    return
                if not raw.endswith(b"\n"):
                    _log.warning("%s: disconnected in the middle of a line", label)
                    return
                try:
                    text = raw.decode("utf-8")
                except UnicodeDecodeError:
                    session.errors += 1
                    _log.warning("%s: a line that is not UTF-8; ignored", label)
                    if session.awaiting is not None:
                        text = ""
                    else:
                        continue
                replies = session.receive(text)
                if replies:
                    self._send(replies)
            _log.info("%s: connection closed", label)
        except _Oversize:
            _log.warning(
                "%s: a message longer than %d bytes; closing the connection",
                label,
                limit,
            )
        except TimeoutError:
            _log.warning(
                "%s: slow client, no progress for %g s (nothing received, or its "
                "answers not read); closing the connection",
                label,
                bridge.idle_timeout,
            )
        except OSError as exc:
            _log.warning(
                "%s: connection lost (%s) after %d getAction",
                label,
                exc.strerror or type(exc).__name__,
                session.actions_served,
            )
        except Exception:  # never let one game kill the server thread silently
            _log.exception("%s: internal error; closing the connection", label)

    def _send(self, lines: list[str]) -> None:
        # A client that stops reading its answers blocks this write until the same
        # idle timeout ends it (TimeoutError, logged as a slow client above).
        self.wfile.write(("\n".join(lines) + "\n").encode("utf-8"))
        self.wfile.flush()


#: Seconds :meth:`BridgeServer.shutdown` waits for each connection thread to end.
SHUTDOWN_WAIT = 5.0


class _TCPServer(socketserver.ThreadingTCPServer):
    daemon_threads = True
    allow_reuse_address = True
    bridge: BridgeServer

    def handle_error(self, request: object, client_address: object) -> None:
        _log.exception("connection from %s: unexpected error", client_address)


class _TCPServer6(_TCPServer):
    address_family = socket.AF_INET6


class BridgeServer:
    """Serve ``factory()``'s policy to every ``SocketAI`` client that connects.

    Args:
        factory: Builds a fresh policy for each connection (a bot or a callable; see
            :func:`~.session.as_player`).
        host: Address to bind; 127.0.0.1 by default (another host exposes the policy
            to the network, which the log warns about).
        port: TCP port (9898 is ``SocketAI``'s default; 0 picks a free one).
        max_message_bytes: Longest line accepted; a longer one closes that connection.
        idle_timeout: Seconds of silence before a client is dropped.
        max_clients: Games served at once.
        slow_ms: Log a ``getAction`` slower than this (default: the client's budget).

    Raises:
        ValueError: A bad size, timeout or client count.
        OSError: The address cannot be bound (say, the port is taken).
    """

    def __init__(
        self,
        factory: Callable[[], object],
        host: str = DEFAULT_HOST,
        port: int = DEFAULT_PORT,
        *,
        max_message_bytes: int = MAX_MESSAGE_BYTES,
        idle_timeout: float = DEFAULT_IDLE_TIMEOUT,
        max_clients: int = DEFAULT_MAX_CLIENTS,
        slow_ms: float | None = None,
    ) -> None:
        if not callable(factory):
            raise TypeError(f"factory must be callable, got {factory!r}")
        if not isinstance(port, int) or not 0 <= port <= 65535:
            raise ValueError(f"port must be 0..65535, got {port!r}")
        if not isinstance(max_message_bytes, int) or max_message_bytes < 64:
            raise ValueError(
                f"max_message_bytes must be an int of at least 64, got {max_message_bytes!r}"
            )
        if not idle_timeout > 0:
            raise ValueError(f"idle_timeout must be positive, got {idle_timeout!r}")
        if not isinstance(max_clients, int) or max_clients < 1:
            raise ValueError(f"max_clients must be a positive int, got {max_clients!r}")
        self.factory = factory
        self.max_message_bytes = max_message_bytes
        self.idle_timeout = float(idle_timeout)
        self.max_clients = max_clients
        self.slow_ms = slow_ms
        self._numbers = itertools.count(1)
        self._slots = threading.BoundedSemaphore(max_clients)
        server_class = _TCPServer6 if ":" in host else _TCPServer
        self._server = server_class((host, port), _Handler)
        self._server.bridge = self
        self._thread: threading.Thread | None = None
        # The connection threads and their sockets, so shutdown can end their games
        # and wait for them (a daemon thread still tearing down a policy's native
        # state, torch's, while the interpreter exits aborts the process).
        self._connections: dict[threading.Thread, socket.socket] = {}
        self._connections_lock = threading.Lock()
        if host not in _LOOPBACK:
            _log.warning(
                "listening on %s: any machine that can reach it can play this policy",
                host,
            )

    @property
    def host(self) -> str:
        """The bound address."""
        return str(self._server.server_address[0])

    @property
    def port(self) -> int:
        """The bound port (the real one when 0 was asked for)."""
        return int(self._server.server_address[1])

    def serve_forever(self) -> None:
        """Accept clients until :meth:`shutdown` (blocks)."""
        self._server.serve_forever(poll_interval=0.2)

    def start(self) -> BridgeServer:
        """Serve from a background thread (tests, benchmarks); returns ``self``."""
        self._thread = threading.Thread(
            target=self.serve_forever, name="microrts-bridge", daemon=True
        )
        self._thread.start()
        return self

    def _track(self, request: socket.socket) -> None:
        """Note the calling connection thread and its socket (finished ones leave)."""
        with self._connections_lock:
            for t in [t for t in self._connections if not t.is_alive()]:
                del self._connections[t]
            self._connections[threading.current_thread()] = request

    def shutdown(self) -> None:
        """Stop accepting, end the games still running, wait for them, close the socket.

        A game in progress is ended by closing its connection (its client sees the
        server go); each connection thread gets ``SHUTDOWN_WAIT`` seconds to finish.
        """
        if self._thread is not None:
            self._server.shutdown()
            self._thread.join()
            self._thread = None
        self._server.server_close()
        with self._connections_lock:
            connections = list(self._connections.items())
            self._connections.clear()
        for thread, request in connections:
            if thread.is_alive():
                try:
                    request.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass  # already closed by its client
        for thread, _ in connections:
            if thread is not threading.current_thread():
                thread.join(SHUTDOWN_WAIT)

    def close(self) -> None:
        """Close the listening socket (for a server that was never started)."""
        self.shutdown()

    def __enter__(self) -> BridgeServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.shutdown()


def warm_up(factory: Callable[[], object], cycles: int = 300) -> float:
    """Play a short game through a session so first-call costs are paid before a client.

    The first path-finding query of a process compiles the A* kernel (seconds), which
    a real game would otherwise pay inside its first ``getAction``. The policy plays
    player 0 against LightRush on basesWorkers8x8 for ``cycles`` cycles.

    Returns:
        The seconds it took.
    """
    from ..bots import make_bot
    from ..maps import load_map

    start = time.perf_counter()
    utt = make_unit_type_table(2)
    session = BridgeSession(factory(), "warm-up", slow_ms=0)
    session.receive("budget 100 0")
    session.receive("utt")
    session.receive(utt_to_json(utt))

    def ask(player: int, state: GameState) -> list:
        session.receive(f"getAction {player}")
        return actions_from_json(session.receive(state_to_json(state))[0], state)

    state = GameState.from_map(load_map("basesWorkers8x8"), utt, max_cycles=cycles)
    play_through(ask, state, make_bot("LightRush"))
    return time.perf_counter() - start
