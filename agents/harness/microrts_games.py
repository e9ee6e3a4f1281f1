"""Games between MicroRTS players named on the command line: bots and saved strategies.

A player is a scripted bot's name (``WorkerRush``, ``LightRush``, ...),
``program:FILE``, a MicroLanguage strategy saved in a file in the printed form
(``for(Unit u){ ... }``, tags and code fences allowed) or the reference's stored
``;`` form (``S;For_S;...``), or ``policy:FILE``, a saved GridnetPPO policy
(:meth:`~innatecoder.agents.gridnet_ppo.GridnetPolicy.save`; needs torch), which
plays sampled actions seeded by the player's seed. Games use the engine's game loop
with the Java rules; a program that raises during a game loses that game (the
reference scores it -1 in search; here the game is simply lost) and the game stops
there.

Example:
    >>> from innatecoder.agents.harness.microrts_games import play_match, strategy_bot
    >>> bot = strategy_bot("for(Unit u){ u.harvest(1) u.train(Worker,EnemyDir,4) "
    ...                    "u.attack(Closest) }")
    >>> play_match("NoWhereToRun9x8", bot, "PassiveAI").winner
    0
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = [
    "POLICY_PREFIX",
    "PROGRAM_PREFIX",
    "RUSH_BOTS",
    "MatchResult",
    "parse_strategy",
    "policy_bot",
    "read_policy_file",
    "read_strategy_file",
    "strategy_bot",
    "make_player",
    "play_match",
    "run_game",
    "score_both_sides",
    "single_thread_torch",
]

#: Prefix of a player that is a strategy file.
PROGRAM_PREFIX = "program:"

#: Prefix of a player that is a saved GridnetPPO policy file.
POLICY_PREFIX = "policy:"

#: The four rush bots of the paper's tournament table.
RUSH_BOTS: tuple[str, ...] = ("WorkerRush", "LightRush", "HeavyRush", "RangedRush")


def parse_strategy(text: str, where: str = "strategy") -> Any:
    """A MicroLanguage program from its printed or stored (``S;...``) text.

    Raises:
        ValueError: the text holds no program; the message starts with ``where`` and
            says where parsing failed.
    """
    from innatecoder.dsl.errors import ParseError
    from innatecoder.dsl.microrts import from_stored, parse

    body = text.strip()
    if not body:
        raise ValueError(f"{where} is empty: it must hold one MicroLanguage strategy")
    try:
        if body.startswith("S;") or body == "S":
            return from_stored(body)
        return parse(body)
    except ParseError as exc:
        form = "stored (;)" if body.startswith("S;") else "printed"
        raise ValueError(
            f"{where} is not a MicroLanguage strategy ({form} form): {exc}"
        ) from None


def _existing_file(path: str | os.PathLike[str], kind: str) -> tuple[str, Path]:
    """``path``'s name for messages and its ``Path``, once it is known to be a file.

    Raises:
        ValueError: ``path`` is a folder or does not exist (``"<kind> file ..."``).
    """
    name = str(path)
    file = Path(path)
    if file.is_dir():
        raise ValueError(f"{kind} file {name!r} is a folder, not a file")
    if not file.is_file():
        raise ValueError(f"{kind} file {name!r} does not exist")
    return name, file


def read_strategy_file(path: str | os.PathLike[str]) -> Any:
    """Read the one strategy a file holds (printed or stored form).

    The one reader of strategy files: ``microrts play``'s ``program:FILE`` players and
    ``microrts serve --program`` both use it, so their errors read the same.

    Raises:
        ValueError: the file is missing, a folder, not UTF-8 text, empty or holds no
            valid program (the message names the file).
    """
    name, file = _existing_file(path, "program")
    try:
        text = file.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(
            f"program file {name!r} is not UTF-8 text (byte {exc.start + 1})"
        ) from None
    except OSError as exc:
        raise ValueError(f"program file {name!r} can't be read: {exc}") from None
    return parse_strategy(text, f"program file {name!r}")


def read_policy_file(path: str | os.PathLike[str]) -> Any:
    """Read a saved GridnetPPO policy (a :class:`~innatecoder.agents.gridnet_ppo.GridnetPolicy`).

    The one reader of policy files: ``policy:FILE`` players, the compare's PPO
    rows and ``microrts serve --policy`` use it, so their errors read the same.

    Raises:
        ValueError: the file is missing, a folder or not a saved gridnet policy, or
            torch is not installed (the message names the file).
    """
    name, file = _existing_file(path, "policy")
    try:
        from innatecoder.agents.gridnet_ppo.policy import GridnetPolicy, NotAPolicyFile
    except ImportError as exc:
        raise ValueError(
            f"policy file {name!r} needs torch and stable-baselines3 to play ({exc})"
        ) from None
    try:
        return GridnetPolicy.load(file)
    except NotAPolicyFile as exc:
        reason = exc.reason
    except (ValueError, OSError, KeyError, RuntimeError, TypeError) as exc:
        lines = str(exc).strip().splitlines() or [type(exc).__name__]
        reason = lines[0] if len(lines[0]) <= 200 else lines[0][:197] + "..."
    raise ValueError(
        f"policy file {name!r} is not a saved GridnetPPO policy ({reason})"
    ) from None


def policy_bot(policy: Any, seed: int | None = None, name: str | None = None) -> Any:
    """A :class:`~innatecoder.agents.gridnet_ppo.GridnetBot` of a policy or its file.

    A file is read with :func:`read_policy_file`; a policy object is copied, so
    bots made from one policy never share its sampling state.
    """
    import copy

    from innatecoder.agents.gridnet_ppo.policy import GridnetBot

    if isinstance(policy, str | os.PathLike):
        policy = read_policy_file(policy)
    else:
        policy = copy.deepcopy(policy)
    bot = GridnetBot(policy, seed=0 if seed is None else seed)
    if name:
        bot.name = name
    return bot


@contextmanager
def single_thread_torch() -> Iterator[None]:
    """Run torch on one thread inside the block (restored after).

    A policy player runs one small network call per decision; torch's default of a
    thread per core makes each call wait on its threads (measured here: a
    policy-against-policy game on basesWorkers8x8 took 46 s with the default and 3 s
    with one thread, on the loaded 2-core machine). A no-op when torch is not
    loaded yet (no policy player was made), so bot and program games never import it.
    """
    torch = sys.modules.get("torch")
    if torch is None:
        yield
        return
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)


def strategy_bot(program: Any, seed: int | None = None, name: str | None = None) -> Any:
    """A :class:`~innatecoder.dsl.microrts.ProgramBot` of a program or its text."""
    from innatecoder.dsl.microrts import ProgramBot

    node = parse_strategy(program) if isinstance(program, str) else program
    bot = ProgramBot(node, seed=seed)
    if name:
        bot.name = name
    return bot


def make_player(spec: str, seed: int | None = None) -> Any:
    """A bot from a CLI name: a scripted bot's name, ``program:FILE`` or ``policy:FILE``.

    Raises:
        ValueError: unknown bot name (the message lists the bots), or a bad file.
    """
    from innatecoder.envs.microrts.bots import BOTS, make_bot

    if not isinstance(spec, str):
        raise TypeError(f"player must be a string, got {spec!r}")
    if spec.startswith(PROGRAM_PREFIX):
        path = spec[len(PROGRAM_PREFIX) :]
        if not path:
            raise ValueError("program: needs a file, as in program:strategy.txt")
        return strategy_bot(
            read_strategy_file(path), seed, name=f"program:{Path(path).name}"
        )
    if spec.startswith(POLICY_PREFIX):
        path = spec[len(POLICY_PREFIX) :]
        if not path:
            raise ValueError("policy: needs a file, as in policy:policy.pt")
        return policy_bot(path, seed, name=f"policy:{Path(path).name}")
    try:
        return make_bot(spec, seed=seed)
    except ValueError:
        raise ValueError(
            f"unknown player {spec!r}; use a bot ({', '.join(BOTS)}), "
            "program:FILE (a saved strategy) or policy:FILE (a saved GridnetPPO policy)"
        ) from None


@dataclass(frozen=True)
class MatchResult:
    """One game's outcome.

    Attributes:
        winner: 0 or 1, or -1 for a draw.
        cycles: Game time at the end.
        error: ``(player, message)`` when a program raised (that player lost).
        state: The final state.
    """

    winner: int
    cycles: int
    error: tuple[int, str] | None
    state: Any


def play_match(
    map_name: str,
    bot0: Any,
    bot1: Any,
    *,
    utt_version: int = 2,
    max_cycles: int | None = None,
    seed: int = 0,
    skip: bool = True,
    on_cycle: Callable[[Any], object] | None = None,
) -> MatchResult:
    """Play one game on a shipped map (or map file); players are bots or CLI names.

    A program that raises loses: the other player is the winner.
    """
    from innatecoder.envs.microrts.engine import GameState, make_unit_type_table
    from innatecoder.envs.microrts.maps import load_map

    players = [
        make_player(b, seed + i) if isinstance(b, str) else b
        for i, b in enumerate((bot0, bot1))
    ]
    state = GameState.from_map(
        load_map(map_name), make_unit_type_table(utt_version), max_cycles=max_cycles
    )
    return run_game(state, players[0], players[1], skip=skip, on_cycle=on_cycle)


def run_game(
    state: Any,
    bot0: Any,
    bot1: Any,
    *,
    skip: bool = True,
    on_cycle: Callable[[Any], object] | None = None,
) -> MatchResult:
    """Play ``bot0`` against ``bot1`` from ``state``; a program that raises loses."""
    from innatecoder.envs.microrts.bots import play_game

    try:
        result = play_game(state, bot0, bot1, skip=skip, on_cycle=on_cycle)
    except Exception as exc:
        failed = [
            i
            for i, p in enumerate((bot0, bot1))
            if getattr(p, "error", None) is not None
        ]
        if not failed:
            raise
        return MatchResult(1 - failed[0], state.time, (failed[0], repr(exc)), state)
    return MatchResult(result.winner, result.cycles, None, state)


def score_both_sides(
    map_name: str,
    make_a: Callable[[], Any],
    make_b: Callable[[], Any],
    **kwargs: Any,
) -> float:
    """Mean score of A over two games, as player 0 and as player 1 (1 / 0.5 / 0)."""
    total = 0.0
    for side in (0, 1):
        a, b = make_a(), make_b()
        bots = (a, b) if side == 0 else (b, a)
        winner = play_match(map_name, *bots, **kwargs).winner
        total += 0.5 if winner < 0 else float(winner == side)
    return total / 2
