"""The Java side of the protocol in Python: what ``SocketAI`` sends, for tests and timing.

:class:`SocketAIClient` speaks to a bridge exactly as the Java ``SocketAI`` does (drain
the welcome, ``budget``, ``utt``, ``preGameAnalysis``, ``getAction`` each cycle,
``gameOver``), so a server can be checked and timed without a Java install;
:func:`play_through` plays a whole game that way, filling unordered idle units with
NONE(10) as Java's ``fillWithNones`` does.
"""

from __future__ import annotations

import socket
from collections.abc import Callable

from ..bots.base import Bot, PlayerAction, fill_with_nones
from ..engine import GameState, UnitTypeTable
from .convert import actions_from_json, state_to_json, utt_to_json
from .protocol import ACK, MAX_MESSAGE_BYTES, ProtocolError

__all__ = ["SocketAIClient", "play_through"]


class SocketAIClient:
    """A blocking loopback client that plays the Java ``SocketAI``'s part.

    Args:
        host: Server address.
        port: Server port.
        timeout: Seconds to wait for any answer.

    Attributes:
        welcome: The welcome line the server sent.
    """

    def __init__(self, host: str, port: int, timeout: float = 60.0) -> None:
        self.sock = socket.create_connection((host, port), timeout=timeout)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._file = self.sock.makefile("rwb")
        self.welcome = self.read_line()

    def send(self, *lines: str) -> None:
        """Send raw lines (each gets a newline)."""
        self._file.write(("\n".join(lines) + "\n").encode("utf-8"))
        self._file.flush()

    def read_line(self) -> str:
        """One answer line, without its newline.

        Raises:
            ConnectionError: The server closed the connection.
        """
        raw = self._file.readline(MAX_MESSAGE_BYTES + 1)
        if not raw:
            raise ConnectionError("the server closed the connection")
        return raw.decode("utf-8").rstrip("\n")

    def _expect_ack(self, what: str) -> None:
        answer = self.read_line()
        if answer != ACK:
            raise ProtocolError(f"{what}: expected {ACK!r}, got {answer[:80]!r}")

    def handshake(self, utt: UnitTypeTable, budget_ms: int = 100) -> None:
        """``budget`` then ``utt``, each acknowledged (Java's ``reset()``)."""
        self.send(f"budget {budget_ms} 0")
        self._expect_ack("budget")
        self.send("utt", utt_to_json(utt))
        self._expect_ack("utt")

    def pre_game(self, state: GameState, ms: int = 0) -> None:
        """``preGameAnalysis`` with the starting state."""
        self.send(f"preGameAnalysis {ms}", state_to_json(state))
        self._expect_ack("preGameAnalysis")

    def get_action(self, player: int, state: GameState) -> PlayerAction:
        """Ask for ``player``'s orders on ``state``; returns them as engine pairs."""
        self.send(f"getAction {player}", state_to_json(state))
        return actions_from_json(self.read_line(), state)

    def game_over(self, winner: int) -> None:
        """``gameOver`` with the winner (-1 for a draw)."""
        self.send(f"gameOver {winner}")
        self._expect_ack("gameOver")

    def close(self) -> None:
        """Close the connection."""
        try:
            self._file.close()
        finally:
            self.sock.close()

    def __enter__(self) -> SocketAIClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def play_through(
    ask: Callable[[int, GameState], PlayerAction],
    state: GameState,
    opponent: Bot,
    player: int = 0,
) -> GameState:
    """Play ``state`` to the end: ``ask`` gives ``player``'s orders, ``opponent`` the other's.

    The served side's orders get Java's ``fillWithNones(state, player, 10)``, and the
    two lists are issued player 0 first, as the Java game loop does. ``state`` is
    advanced in place and returned.
    """
    opponent.reset()
    other = 1 - player
    while not state.done:
        mine = fill_with_nones(list(ask(player, state)), state, player)
        theirs = opponent.get_action(other, state)
        if player == 0:
            state.step(mine, theirs)
        else:
            state.step(theirs, mine)
    return state
