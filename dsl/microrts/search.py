"""The MicroLanguage as a search language (:class:`~innatecoder.dsl.search.SearchLanguage`).

What the MicroRTS agents need from the DSL: parsing model answers, random programs
(§6.1), the reference mutation (§6.2), typed sub-programs for options and the node
replacement a library mutation makes, and the behaviour signature InnateCoder filters
options by: the orders (the reference's ``PlayerAction``) a program issues on a list of
game states, as [LISS]'s filter compares them (§8), a program kept only if its orders
differ from every kept program's on at least one state (``filter_mode="signature"``).

The probe states are gathered by playing the candidate programs against each other on
the map (self-play rollouts), keeping every state where some unit of either player is
idle, as [LISS]'s ``generate_input_stats``; a program probes each state as player 0 when
player 0 has an idle unit, else as player 1.

The reference puts no size limit on MicroRTS programs, so neither the syntax mutation
nor the node replacement has one here. The node replacement may pick the root (a whole
program of the option set then replaces the candidate), which the Karel one never does.

>>> import random
>>> from innatecoder.dsl.microrts.search import MicroLanguage
>>> lang = MicroLanguage("NoWhereToRun9x8")
>>> programs, reasons = lang.load(["for(Unit u){u.harvest(1)}", "u.fly()"])
>>> [lang.key(p) for p in programs], len(reasons)
(['for(Unit u){u.harvest(1)}'], 1)
"""

from __future__ import annotations

import random
from collections.abc import Hashable, Iterable, Mapping, Sequence
from typing import Any

from ..ast import Node
from ..errors import MutationError
from ..grammar import Slot
from ..search import Proposal, Score, Scorer, Tracer
from ..subprograms import options_for_slot
from .language import MICRORTS_GRAMMAR
from .mutation import mutate
from .parser import parse_answer
from .sampling import DEFAULT_BUDGET, sample_program

__all__ = ["MicroLanguage", "action_signature", "gather_states"]

#: States gathered per rollout game at most (spread over the game).
_STATES_PER_GAME = 200


def _probe_player(state: Any) -> int:
    """Player 0 if it has an idle unit, else player 1 ([LISS]'s filter)."""
    assignments = state.assignments
    for u in state.units:
        if u.player == 0 and u not in assignments:
            return 0
    return 1


def _orders_key(bot: Any, state: Any) -> Hashable:
    try:
        orders = bot.get_action(_probe_player(state), state)
    except Exception:  # noqa: BLE001 - an erroring program is one more behaviour
        return ("error",)
    return tuple(
        (
            u.id,
            a.type,
            a.parameter,
            a.x,
            a.y,
            None if a.unit_type is None else a.unit_type.name,
        )
        for u, a in orders
    )


def action_signature(program: Node, state: Any) -> Hashable:
    """The orders ``program`` issues on ``state`` (a ``GameState``), as a hashable tuple.

    It plays player 0 if player 0 has an idle unit, else player 1. A program that
    raises gets the signature ``("error",)``.
    """
    from .interpreter import ProgramBot

    return _orders_key(ProgramBot(program, 0), state)


def gather_states(
    map_name: str,
    programs: Sequence[Node],
    rng: random.Random,
    n: int,
    games: int = 8,
    max_cycles: int | None = None,
) -> list[Any]:
    """``n`` states where some unit is idle, from games among ``programs`` on the map.

    Pairs are drawn with ``rng`` (a program may meet itself); each game keeps up to
    ``_STATES_PER_GAME`` of its decision states, and ``n`` are drawn from the pooled
    states (all of them when fewer).

    Raises:
        ValueError: ``programs`` is empty or ``n``/``games`` is not positive.
    """
    from ...envs.microrts.bots.match import play_game
    from ...envs.microrts.engine import GameState
    from ...envs.microrts.maps import load_map
    from .interpreter import ProgramBot

    if not programs:
        raise ValueError("gather_states needs at least one program to play")
    for name, v in (("n", n), ("games", games)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ValueError(f"{name} must be a positive int, got {v!r}")
    start = GameState.from_map(load_map(map_name), max_cycles=max_cycles)
    pool: list[Any] = []
    for g in range(games):
        a = programs[int(rng.random() * len(programs))]
        b = programs[int(rng.random() * len(programs))]
        found: list[Any] = []

        def keep(s: Any, found: list[Any] = found) -> None:
            if not s.gameover() and any(
                u.player >= 0 and u not in s.assignments for u in s.units
            ):
                found.append(s.clone())

        state = start.clone()
        keep(state)
        try:  # with skipping, on_cycle sees exactly the decision points
            play_game(
                state, ProgramBot(a, g), ProgramBot(b, g + 1), skip=True, on_cycle=keep
            )
        except Exception:  # noqa: BLE001 - a program error ends that rollout only
            pass
        if len(found) > _STATES_PER_GAME:
            step = len(found) / _STATES_PER_GAME
            found = [found[int(i * step)] for i in range(_STATES_PER_GAME)]
        pool += found
    if len(pool) <= n:
        return pool
    return rng.sample(pool, n)


class MicroLanguage:
    """The MicroLanguage bound to one map, for the search agents.

    Args:
        map_name: The map the programs play on (a shipped name or an XML path).
        max_cycles: Draw limit of evaluation and rollout games (map height's default).
        sample_budget: Budget of random programs (§6.1; 9, the largest a mutation
            draws, by default).
        rollout_games: Self-play games played to gather probe states.
    """

    name = "microrts"
    filter_mode = "signature"
    grammar = MICRORTS_GRAMMAR

    def __init__(
        self,
        map_name: str,
        *,
        max_cycles: int | None = None,
        sample_budget: int = DEFAULT_BUDGET,
        rollout_games: int = 8,
    ) -> None:
        if not isinstance(map_name, str) or not map_name:
            raise TypeError(f"map_name must be a map name or path, got {map_name!r}")
        if isinstance(sample_budget, bool) or not isinstance(sample_budget, int):
            raise TypeError(f"sample_budget must be an int, got {sample_budget!r}")
        self.map_name = map_name
        self.max_cycles = max_cycles
        self.sample_budget = sample_budget
        self.rollout_games = rollout_games

    # Parsing and printing ----------------------------------------------------------
    def load(self, texts: Sequence[str]) -> tuple[list[Node], list[str]]:
        """Every program in the answers (tolerant parsing); one reason per failed block."""
        programs: list[Node] = []
        reasons: list[str] = []
        for i, text in enumerate(texts):
            if not isinstance(text, str):
                raise TypeError(f"answer {i} is not a string: {text!r}")
            got, errors = parse_answer(text)
            programs += got
            reasons += [_short(e) for e in errors]
        return programs, reasons

    def key(self, program: Node) -> str:
        """The printed form (``for(Unit u){...}``)."""
        return program.canonical()

    # Random programs and the syntax neighbourhood ----------------------------------
    def sample(self, rng: random.Random) -> Node:
        """A random program of ``sample_budget`` (§6.1)."""
        return sample_program(rng, budget=self.sample_budget)

    def sample_capped(self, rng: random.Random) -> Node:
        """Same as :meth:`sample` (the MicroLanguage has no neighbour limits)."""
        return self.sample(rng)

    def mutate(self, program: Node, rng: random.Random) -> Node:
        """One reference mutation, redrawn until the program changes ([LISS])."""
        return mutate(program, rng)

    # Typed sub-programs and the semantic neighbourhood -----------------------------
    def subprograms(self, program: Node) -> Iterable[tuple[Hashable, Node]]:
        """Every sub-program but the whole one, with its type, in pre-order."""
        for path, node in program.iter_nodes():
            if path:
                yield node.type, node

    def slot_options(
        self, groups: Mapping[Hashable, Sequence[Node]], slot: Hashable
    ) -> list[Node]:
        """The sub-programs in ``groups`` that may fill ``slot`` (a grammar ``Slot``)."""
        if not isinstance(slot, Slot):
            raise TypeError(f"slot must be a grammar Slot, got {slot!r}")
        return options_for_slot(dict(groups), MICRORTS_GRAMMAR, slot)  # type: ignore[arg-type]

    def replace_node(
        self, program: Node, rng: random.Random, propose: Proposal, max_tries: int
    ) -> Node:
        """``program`` with one uniformly chosen node (the root too) replaced.

        Raises:
            MutationError: ``propose`` gave nothing new within ``max_tries`` tries.
        """
        n = program.n_nodes
        for _ in range(max_tries):
            path = program.locate(int(rng.random() * n))
            current = program.at(path)
            new = propose(program.slot_at(path), current, rng)
            if new is None or new == current:
                continue
            return program.replace(path, new)
        raise MutationError(
            f"no option replaced a node of {program!r} in {max_tries} tries"
        )

    # Behaviour signature -----------------------------------------------------------
    def behaviour_states(
        self, rng: random.Random, n: int, programs: Sequence[Node] = ()
    ) -> list[Any]:
        """``n`` states from self-play games among ``programs`` (random ones if none)."""
        if not programs:
            programs = [self.sample(rng) for _ in range(4)]
        return gather_states(
            self.map_name, programs, rng, n, self.rollout_games, self.max_cycles
        )

    def tracer(self) -> Tracer:
        """:func:`action_signature`, with one compiled bot per program, reused."""
        from .interpreter import ProgramBot

        bots: dict[Node, Any] = {}

        def trace(program: Node, state: Any) -> Hashable:
            bot = bots.get(program)
            if bot is None:
                bot = bots[program] = ProgramBot(program, 0)
            bot.reset()
            return _orders_key(bot, state)

        return trace

    # Model answers -----------------------------------------------------------------
    def check_corpus(self, corpus: str) -> str:
        """Return ``corpus`` if it is a corpus name; the corpus itself is read per map.

        Whether the map has answers in it is known only when they are read
        (:meth:`model_answers` then names the corpora there are).
        """
        if not isinstance(corpus, str) or not corpus:
            raise TypeError(f"corpus must be a corpus name (a string), got {corpus!r}")
        return corpus

    def model_answers(
        self, task: Any, corpus: str = "hand", variant: str = "more"
    ) -> tuple[list[str], str]:
        """The bundled answers for map ``task`` (the MicroRTS corpus has one variant).

        Raises:
            ValueError: no corpus for that map (the loader's message says which exist).
        """
        from innatecoder.agents.foundation.microrts_corpus import (
            load_microrts_corpus,
        )

        name = self.map_name if task is None else str(task)
        return list(load_microrts_corpus(name, corpus)), f"corpus:{name}/{corpus}"

    # Policies and evaluation -------------------------------------------------------
    def policy(self, program: Node) -> Any:
        """The program as a policy (an engine bot and a PettingZoo env player)."""
        from innatecoder.agents.microrts.policy import RTSPolicy

        return RTSPolicy(program)

    def scorer(self, task: Any) -> Scorer:
        """Score programs by games against ``task``, a list of opponents (§6.4).

        Opponents are programs or bot factories; the value is the mean result per game
        (1 win, 0.5 draw, 0 loss), both sides against each opponent.
        """
        from innatecoder.agents.microrts.evaluation import Arena

        opponents = list(task)
        if not opponents:
            raise ValueError("a MicroRTS scorer needs at least one opponent")
        arena = Arena(self.map_name, max_cycles=self.max_cycles)

        def score(program: Any) -> Score:
            c = arena.counters
            games, cycles = c.games, c.cycles
            value = arena.score(program, opponents) / len(opponents)
            return Score(value, c.games - games, c.cycles - cycles)

        return score


def _short(reason: str) -> str:
    """A parse error without its position and offending text, for counting."""
    head, sep, tail = reason.partition("): ")
    text = tail if sep else reason
    return text.split(", got ")[0].strip() or reason
