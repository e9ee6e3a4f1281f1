"""One connection's side of the protocol, without any socket: lines in, lines out.

A :class:`BridgeSession` is fed the client's lines one at a time and returns the lines
to send back, so the exchange can be tested (and benchmarked) without a network. It
holds what one game needs: the unit table, the map constants, the units of the last
state (kept by id, so bots that remember units between calls see the same objects) and
the player being asked.

The player is any object with the scripted-bot method ``get_action(player, state)``
(:class:`~innatecoder.envs.microrts.bots.Bot`, the MicroLanguage ``ProgramBot``) or a
plain callable ``fn(player, state) -> [(unit, action), ...]``; see :func:`as_player`.
"""

from __future__ import annotations

import logging
import time as _time
from collections.abc import Callable, Sequence
from typing import Protocol, runtime_checkable

from ..bots.base import PlayerAction
from ..engine import GameState, Unit, UnitAction, UnitTypeTable, make_unit_type_table
from .convert import (
    BridgeFormatError,
    Constants,
    actions_to_json,
    state_from_json,
    utt_from_json,
)
from .protocol import ACK, PAYLOAD_COMMANDS, Command, ProtocolError, parse_command

__all__ = ["BridgeSession", "Player", "as_player", "LOGGER_NAME"]

LOGGER_NAME = "innatecoder.bridge"
_log = logging.getLogger(LOGGER_NAME)


@runtime_checkable
class Player(Protocol):
    """What the bridge asks for orders: the scripted-bot interface."""

    def get_action(self, player: int, state: GameState) -> PlayerAction:
        """The orders of ``player`` for this cycle."""
        ...  # pragma: no cover


class _CallablePlayer:
    """A plain function ``fn(player, state)`` seen as a :class:`Player`."""

    def __init__(
        self, fn: Callable[[int, GameState], Sequence[tuple[Unit, UnitAction]]]
    ):
        self.fn = fn

    def get_action(self, player: int, state: GameState) -> PlayerAction:
        return list(self.fn(player, state))

    def __repr__(self) -> str:
        return f"callable {getattr(self.fn, '__name__', repr(self.fn))}"


def as_player(policy: object) -> Player:
    """``policy`` as a :class:`Player`: a bot as it is, a callable wrapped.

    Raises:
        TypeError: Neither a ``get_action(player, state)`` object nor a callable.
    """
    if isinstance(policy, Player):
        return policy
    if callable(policy):
        return _CallablePlayer(policy)  # type: ignore[arg-type]
    raise TypeError(
        "the bridge needs a bot with get_action(player, state) or a callable "
        f"fn(player, state) -> [(unit, action), ...], got {type(policy).__name__}"
    )


class BridgeSession:
    """The server side of one ``SocketAI`` connection.

    Args:
        player: The policy answering ``getAction`` (see :func:`as_player`).
        label: How log lines name this client (``"client #3 127.0.0.1:50112"``).
        slow_ms: Log a ``getAction`` whose answer took longer than this (default: the
            time budget of the ``budget`` message; 0 never logs).

    Attributes:
        utt: The unit table of the ``utt`` message (table 2 until one arrives).
        budget_ms: The time budget of the last ``budget`` message.
        awaiting: The command whose JSON line comes next, if any.
        closed: Whether the client sent ``end``.
        actions_served: ``getAction`` messages answered by the policy.
        errors: Lines that could not be understood or made the policy fail.
        last_time: Cycle of the last state (-1 before the first of a game).
        game_over: Whether ``gameOver`` closed the current game.
    """

    def __init__(
        self, player: object, label: str = "client", slow_ms: float | None = None
    ) -> None:
        self.player = as_player(player)
        self.label = label
        self.slow_ms = slow_ms
        self.utt: UnitTypeTable = make_unit_type_table(2)
        self.budget_ms = 100
        self.constants: Constants | None = None
        self.units: dict[int, Unit] = {}
        self.awaiting: Command | None = None
        self.closed = False
        self.actions_served = 0
        self.errors = 0
        self.last_time = -1
        self.game_over = False

    # ------------------------------------------------------------------ helpers
    def _warn(self, msg: str) -> None:
        self.errors += 1
        _log.warning("%s: %s", self.label, msg)

    def _new_game(self) -> None:
        self.units.clear()
        self.constants = None
        self.game_over = False
        self.last_time = -1
        reset = getattr(self.player, "reset", None)
        if callable(reset):
            # A policy's failure is this game's, never the server's.
            try:
                reset()
            except Exception as exc:
                self._warn(f"policy reset failed: {type(exc).__name__}: {exc}")

    @property
    def mid_game(self) -> bool:
        """Whether a game was being played (a state arrived and no ``gameOver`` yet)."""
        return self.last_time >= 0 and not self.game_over

    # ------------------------------------------------------------------ protocol
    def receive(self, line: str) -> list[str]:
        """Handle one line from the client; returns the lines to send back (maybe none)."""
        if self.closed:
            return []
        if self.awaiting is not None:
            command, self.awaiting = self.awaiting, None
            return self._payload(command, line)
        if not line.strip():
            return []
        try:
            command = parse_command(line)
        except ProtocolError as exc:
            if line.lstrip().startswith(("{", "[")):
                self._warn("a JSON line where a command was expected; ignored")
            else:
                self._warn(f"{exc}; ignored")
            return []
        if command.name in PAYLOAD_COMMANDS:
            self.awaiting = command
            return []
        if command.name == "budget":
            self.budget_ms = command.numbers[0]
            self._new_game()
            return [ACK]
        if command.name == "gameOver":
            self.game_over = True
            _log.info(
                "%s: game over, winner %d, after %d getAction",
                self.label,
                command.numbers[0],
                self.actions_served,
            )
            return [ACK]
        # "end"
        _log.info("%s: sent end; closing the connection", self.label)
        self.closed = True
        return []

    def _payload(self, command: Command, line: str) -> list[str]:
        if command.name == "utt":
            try:
                self.utt = utt_from_json(line)
            except BridgeFormatError as exc:
                self._warn(f"{exc}; keeping unit type table {self.utt.version}")
            self._new_game()
            return [ACK]
        if command.name == "preGameAnalysis":
            try:
                _, self.constants = state_from_json(
                    line, self.utt, constants=self.constants, reuse=self.units
                )
            except BridgeFormatError as exc:
                self._warn(f"preGameAnalysis: {exc}")
            return [ACK]
        return [self._get_action(command.numbers[0], line)]

    def _get_action(self, player: int, line: str) -> str:
        start = _time.perf_counter()
        try:
            state, self.constants = state_from_json(
                line, self.utt, constants=self.constants, reuse=self.units
            )
        except BridgeFormatError as exc:
            self._warn(f"getAction {player}: {exc}; answered [] (all units wait)")
            return "[]"
        self.last_time = state.time
        try:
            orders = self.player.get_action(player, state)
            answer = actions_to_json(_own_idle_orders(orders, player, state))
        except Exception as exc:  # the policy failed: this game's units wait
            self._warn(
                f"getAction {player} at cycle {state.time}: the policy raised "
                f"{type(exc).__name__}: {exc}; answered [] (all units wait)"
            )
            return "[]"
        self.actions_served += 1
        ms = (_time.perf_counter() - start) * 1000.0
        limit = self.budget_ms if self.slow_ms is None else self.slow_ms
        if limit > 0 and ms > limit:
            _log.warning(
                "%s: slow getAction at cycle %d: %.1f ms (budget %s ms)",
                self.label,
                state.time,
                ms,
                limit,
            )
        return answer


def _own_idle_orders(orders: object, player: int, state: GameState) -> PlayerAction:
    """The orders Java may apply: the player's own idle live units, first order each.

    Java's ``issueSafe`` would overwrite a busy unit's action, so those are dropped here.
    """
    if orders is None:
        return []
    out: PlayerAction = []
    seen: set[int] = set()
    for pair in orders:  # type: ignore[attr-defined]
        unit, action = pair
        if not isinstance(unit, Unit) or not isinstance(action, UnitAction):
            raise TypeError(f"expected (Unit, UnitAction) pairs, got {pair!r}")
        if (
            unit.player != player
            or unit.id in seen
            or not state.contains(unit)
            or not state.is_idle(unit)
        ):
            continue
        seen.add(unit.id)
        out.append((unit, action))
    return out
