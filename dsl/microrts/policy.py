"""A MicroLanguage program as a policy over the MicroRTS PettingZoo env.

Each step the policy reads the :class:`~innatecoder.envs.microrts.snapshot.GameSnapshot`
the env publishes in ``infos[agent]["state"]``, rebuilds the engine state from it (units
in engine order, pending actions with their reservations), runs the program on it with
:class:`~.interpreter.ProgramBot` and returns the gridnet action, shape ``(H*W, 7)``.

The reference parks every idle unit that gets no order for 10 cycles; a gridnet action
cannot carry that duration, so build the env with ``none_duration=10`` to reproduce the
reference's decision rhythm exactly (the env's default, 1, re-asks such units every
cycle). A program that raises is disqualified for the rest of the game: its error is
kept in :attr:`ProgramPolicy.error` and all its units wait, so the evaluation can score
the game a loss for that program alone instead of crashing the search.
"""

from __future__ import annotations

import numpy as np

from ...envs.microrts.engine import (
    TYPE_ATTACK_LOCATION,
    TYPE_NONE,
    TYPE_PRODUCE,
    GameState,
    Unit,
    UnitAction,
    UnitTypeTable,
    make_unit_type_table,
)
from ...envs.microrts.snapshot import GameSnapshot
from ..ast import Node
from .interpreter import ProgramBot

__all__ = ["ProgramPolicy", "state_from_snapshot", "encode_orders"]

_ATTACK_RADIUS = 3  # the gridnet 7x7 relative attack grid


def state_from_snapshot(
    snap: GameSnapshot, utt: UnitTypeTable | None = None
) -> GameState:
    """Rebuild an engine state from ``snap``: units in order, pending actions reserved.

    Each pending action is re-issued at the cycle it was issued, so it ends when the
    snapshot says and holds its cell and cost as in the game.

    Raises:
        TypeError: ``snap`` is not a GameSnapshot.
    """
    if not isinstance(snap, GameSnapshot):
        raise TypeError(f"expected a GameSnapshot, got {type(snap).__name__}")
    if utt is None:
        utt = make_unit_type_table(snap.utt_version)
    units = [
        Unit(utt[u.type], u.id, u.owner, u.x, u.y, u.resources, u.hp)
        for u in snap.units
    ]
    state = GameState(
        utt,
        snap.width,
        snap.height,
        snap.terrain,
        snap.banks,
        units,
        max_cycles=snap.max_cycles,
    )
    for unit, info in zip(units, snap.units, strict=True):
        a = info.action
        if a is None:
            continue
        utype = None if a.unit_type is None else utt[a.unit_type]
        if a.type == TYPE_ATTACK_LOCATION:
            action = UnitAction(a.type, -1, a.x, a.y)
        else:
            action = UnitAction(a.type, a.parameter, unit_type=utype)
        state.time = a.issued
        state.issue([(unit, action)], unit.player)
    state.time = snap.time
    return state


def encode_orders(
    orders: list[tuple[Unit, UnitAction]], width: int, height: int
) -> np.ndarray:
    """Gridnet action ``(H*W, 7)`` of ``orders`` (NONE orders stay all-zero rows)."""
    out = np.zeros((width * height, 7), dtype=np.int64)
    for u, ua in orders:
        t = ua.type
        if t == TYPE_NONE:
            continue
        row = out[u.x + u.y * width]
        row[0] = t
        if t == TYPE_PRODUCE:
            row[4] = ua.parameter
            row[5] = ua.unit_type.id  # type: ignore[union-attr]
        elif t == TYPE_ATTACK_LOCATION:
            row[6] = (ua.y - u.y + _ATTACK_RADIUS) * 7 + (ua.x - u.x + _ATTACK_RADIUS)
        else:
            row[t] = ua.parameter
    return out


class ProgramPolicy:
    """Play ``program`` as ``player`` in ``microrts.parallel_env``.

    Args:
        program: A MicroLanguage program.
        player: 0 or 1 (``player_0`` / ``player_1``).
        seed: Seeds the ``Random`` target policy (pass the episode seed).

    Attributes:
        error: The exception the program raised this game, else None.

    Example:
        >>> from innatecoder.envs import microrts
        >>> from innatecoder.dsl.microrts import parse, ProgramPolicy
        >>> env = microrts.parallel_env(map_name="basesWorkers8x8", none_duration=10)
        >>> obs, infos = env.reset(seed=0)
        >>> me = ProgramPolicy(parse("for(Unit u){u.harvest(1) u.train(Worker,Up,3)}"), 0)
        >>> me.act(infos["player_0"]["state"]).shape
        (64, 7)
    """

    def __init__(self, program: Node, player: int, seed: int | None = None) -> None:
        if player not in (0, 1) or isinstance(player, bool):
            raise ValueError(f"player must be 0 or 1, got {player!r}")
        self.bot = ProgramBot(program, seed)
        self.player = player
        self.error: Exception | None = None
        self._utt: UnitTypeTable | None = None

    @property
    def program(self) -> Node:
        """The program played."""
        return self.bot.program

    def reset(self, seed: int | None = None) -> None:
        """Start a game: forget the error, reseed ``Random`` (``seed`` or the constructor's)."""
        self.bot.reset(seed)
        self.error = None

    def act(self, state: GameSnapshot) -> np.ndarray:
        """The gridnet action for this step, from ``infos[agent]["state"]``.

        Raises:
            TypeError: ``state`` is not a GameSnapshot (a caller's mistake, not the
                program's).
        """
        if not isinstance(state, GameSnapshot):
            raise TypeError(
                f"act takes the GameSnapshot of infos[agent]['state'], got "
                f"{type(state).__name__}"
            )
        if self.error is not None:
            return np.zeros((state.width * state.height, 7), dtype=np.int64)
        utt = self._utt
        if utt is None or utt.version != state.utt_version:
            utt = self._utt = make_unit_type_table(state.utt_version)
        live = state_from_snapshot(state, utt)
        try:
            orders = self.bot.get_action(self.player, live)
        except Exception as e:  # noqa: BLE001 - a program error loses this game only
            self.error = e
            return np.zeros((state.width * state.height, 7), dtype=np.int64)
        return encode_orders(orders, state.width, state.height)

    def __repr__(self) -> str:
        return f"ProgramPolicy({self.program.canonical()!r}, player={self.player})"
