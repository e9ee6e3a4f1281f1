"""Scoring a MicroLanguage program by games (microlanguage-reference §6.4).

A candidate plays each opponent twice, once as player 0 and once as player 1, on the
same map; a game scores 1 for a win, 0.5 for a draw (the cycle limit included) and 0 for
a loss, and ``Score(p) = sum over opponents of (g0 + g1) / 2``, so 0..|Ω|.

Games run in the engine's own loop (:func:`~innatecoder.envs.microrts.bots.match.play_game`
with cycle skipping, which ends every game exactly as the plain loop does), with
:class:`~innatecoder.dsl.microrts.ProgramBot` playing the programs: that reproduces the
reference's claim-order issuing, which the gridnet env cannot carry.

Differences from the reference, on purpose:

- A program error (an exception inside the program's ``get_action``) ends the game as a
  loss for the program that raised, and only for it: the other side wins. The reference
  scores −1 for the candidate, and also −1 when the *opponent* raises (quirk g).
- There are no per-action time limits (the reference's 150/100 ms; quirk i).
- Outcomes of deterministic programs are cached per (candidate, opponent, side): a
  cached game is not played again and not counted as a game. Programs that use the
  ``Random`` target policy are always played.

Counters (:class:`GameCounters`): ``games`` played, their ``cycles``, and evaluation
``pairs``, +1 per (candidate, opponent) pair scored by :meth:`Arena.score`, as the
reference's budget (games played for the payoff matrix, the 2L data points' latest-
opponent games and pruning are games, not pairs).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from innatecoder.dsl.ast import Node
from innatecoder.dsl.microrts.interpreter import ProgramBot, Usage
from innatecoder.envs.microrts.bots.base import Bot
from innatecoder.envs.microrts.bots.match import play_game
from innatecoder.envs.microrts.engine import GameState, make_unit_type_table
from innatecoder.envs.microrts.maps import load_map

__all__ = ["Arena", "GameCounters", "GameOutcome", "Opponent", "opponent_key"]

#: An opponent: a program, or a factory of a scripted bot (``lambda: make_bot(...)``).
Opponent = Node | Callable[[], Bot]

#: Cached outcomes kept before the cache is emptied (bounds memory on long runs).
_CACHE_LIMIT = 500_000


@dataclass(frozen=True)
class GameOutcome:
    """One game from the candidate's side.

    Attributes:
        result: 1 win, 0.5 draw, 0 loss, for the candidate.
        cycles: Game cycles the game lasted.
        error: ``"candidate"`` or ``"opponent"`` when that program raised (and so lost),
            else None.
        played: False when the outcome came from the cache.
    """

    result: float
    cycles: int
    error: str | None = None
    played: bool = True


class GameCounters:
    """What the evaluation has spent: games, game cycles, evaluation pairs."""

    __slots__ = ("games", "cycles", "pairs")

    def __init__(self) -> None:
        self.games = 0
        self.cycles = 0
        self.pairs = 0

    def __repr__(self) -> str:
        return f"GameCounters(games={self.games}, cycles={self.cycles}, pairs={self.pairs})"


def opponent_key(opponent: Opponent) -> str | None:
    """Cache key of an opponent: a program's printed form; None for a scripted bot."""
    if isinstance(opponent, Node):
        return opponent.canonical()
    return None


def _uses_random(program: Node) -> bool:
    cache = program.cache()
    got = cache.get("uses_random")
    if got is None:
        got = cache["uses_random"] = any(n.name == "Random" for n in program.nodes())
    return got


class Arena:
    """Plays programs against opponents on one map and keeps the counters.

    Args:
        map_name: A shipped map name (``"NoWhereToRun9x8"``) or a path to a MicroRTS
            XML map.
        max_cycles: The draw limit; by default the map height's (DESIGN.md).
        utt_version: Unit-type table (2, the reference's FINETUNED, by default).
        seed: Seeds the ``Random`` target policy of the programs (side 0 gets ``seed``,
            side 1 ``seed + 1``), so every game is reproducible.
        cache: Reuse the outcome of a deterministic game already played.

    Raises:
        ValueError: an unknown map, or a bad ``max_cycles``.
    """

    def __init__(
        self,
        map_name: str,
        *,
        max_cycles: int | None = None,
        utt_version: int = 2,
        seed: int = 0,
        cache: bool = True,
    ) -> None:
        if not isinstance(map_name, str) or not map_name:
            raise TypeError(f"map_name must be a map name or path, got {map_name!r}")
        if isinstance(seed, bool) or not isinstance(seed, int):
            raise TypeError(f"seed must be an int, got {seed!r}")
        self.map_name = map_name
        self._start = GameState.from_map(
            load_map(map_name),
            make_unit_type_table(utt_version),
            max_cycles=max_cycles,
        )
        self.max_cycles = self._start.max_cycles
        self.seed = seed
        self.counters = GameCounters()
        self._cache: dict[tuple[str, str, int], GameOutcome] | None = (
            {} if cache else None
        )

    # -- one game ---------------------------------------------------------------------
    def new_state(self) -> GameState:
        """A fresh copy of the map's start state."""
        return self._start.clone()

    def game(
        self,
        candidate: Node,
        opponent: Opponent,
        side: int,
        usage: Usage | None = None,
    ) -> GameOutcome:
        """Play ``candidate`` as player ``side`` against ``opponent``; count the game.

        Args:
            candidate: The program scored.
            opponent: A program or a bot factory.
            side: The candidate's player index (0 or 1).
            usage: Record the candidate's command and ``if`` usage here (the game is
                then always played, never read from the cache).

        Raises:
            ValueError: ``side`` is not 0 or 1.
            Exception: whatever a scripted opponent bot raised (a bot bug, not a
                program error).
        """
        if side not in (0, 1) or isinstance(side, bool):
            raise ValueError(f"side must be 0 or 1, got {side!r}")
        key = None
        okey = opponent_key(opponent)
        cache = self._cache
        if (
            cache is not None
            and okey is not None
            and not _uses_random(candidate)
            and not _uses_random(opponent)  # type: ignore[arg-type]
        ):
            key = (candidate.canonical(), okey, side)
            hit = cache.get(key) if usage is None else None
            if hit is not None:
                return GameOutcome(hit.result, hit.cycles, hit.error, played=False)
        outcome = self._play(candidate, opponent, side, usage)
        if key is not None:
            if len(cache) >= _CACHE_LIMIT:  # type: ignore[arg-type]
                cache.clear()  # type: ignore[union-attr]
            cache[key] = outcome  # type: ignore[index]
        return outcome

    def _play(
        self, candidate: Node, opponent: Opponent, side: int, usage: Usage | None
    ) -> GameOutcome:
        state = self.new_state()
        try:  # a program that cannot even be built (nested too deep) loses
            me = ProgramBot(candidate, self.seed + side, usage)
        except Exception:  # noqa: BLE001 - a program error is a loss for it only
            return self._count(GameOutcome(0.0, 0, "candidate"))
        if isinstance(opponent, Node):
            try:
                other: Bot = ProgramBot(opponent, self.seed + 1 - side)
            except Exception:  # noqa: BLE001
                return self._count(GameOutcome(1.0, 0, "opponent"))
        else:
            other = opponent()
            if not isinstance(other, Bot):
                raise TypeError(f"an opponent factory must return a Bot, got {other!r}")
        bots = (me, other) if side == 0 else (other, me)
        error = None
        try:
            result = play_game(state, *bots, skip=True)
            winner = result.winner
        except Exception:
            if me.error is not None:
                error, winner = "candidate", 1 - side
            elif isinstance(other, ProgramBot) and other.error is not None:
                error, winner = "opponent", side
            else:
                raise
        value = 0.5 if winner == -1 else (1.0 if winner == side else 0.0)
        return self._count(GameOutcome(value, state.time, error))

    def _count(self, outcome: GameOutcome) -> GameOutcome:
        self.counters.games += 1
        self.counters.cycles += outcome.cycles
        return outcome

    # -- pairs and scores ---------------------------------------------------------------
    def pair(
        self, candidate: Node, opponent: Opponent, usage: Usage | None = None
    ) -> tuple[float, float]:
        """The candidate's results as player 0 and as player 1 (not counted as a pair)."""
        return (
            self.game(candidate, opponent, 0, usage).result,
            self.game(candidate, opponent, 1, usage).result,
        )

    def score(
        self,
        candidate: Node,
        opponents: Sequence[Opponent],
        usage: Usage | None = None,
    ) -> float:
        """``Σ_o (g0 + g1) / 2`` over ``opponents``; +1 evaluation pair per opponent."""
        total = 0.0
        for opponent in opponents:
            g0, g1 = self.pair(candidate, opponent, usage)
            total += g0 + g1
            self.counters.pairs += 1
        return total / 2
