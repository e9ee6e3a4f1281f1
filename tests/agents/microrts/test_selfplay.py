"""2L's opponent selection, IBR/FP acceptance and the HC, on constructed payoffs."""

from __future__ import annotations

import math
import random
from collections import Counter

import pytest

from innatecoder.agents.microrts import (
    Arena,
    FictitiousPlay,
    GameCounters,
    LocalLearner,
    greedy_cover,
    hill_climb,
    make_selfplay,
)
from innatecoder.dsl.errors import MutationError
from innatecoder.dsl.microrts import parse
from innatecoder.dsl.microrts.language import MICRORTS_GRAMMAR

EMPTY = MICRORTS_GRAMMAR.node("Empty")
A = parse("for(Unit u){u.attack(Closest)}")
B = parse("for(Unit u){u.attack(Weakest)}")
C = parse("for(Unit u){u.attack(Farthest)}")
D = parse("for(Unit u){u.harvest(1)}")


class TableArena(Arena):
    """An arena whose games come from a payoff table of two-game totals."""

    def __init__(self, totals: dict[tuple[str, str], float]) -> None:
        self.counters = GameCounters()
        self.totals = {}
        for (a, b), t in totals.items():
            self.totals[(a, b)] = t
            self.totals[(b, a)] = 2 - t
        self.played: list[tuple[str, str]] = []

    def pair(self, candidate, opponent, usage=None):
        """Split the table's total into two equal games; mark every node used."""
        a, b = candidate.canonical(), opponent.canonical()
        self.played.append((a, b))
        self.counters.games += 2
        if usage is not None:
            for path, _node in candidate.iter_nodes():
                usage.used.add(path)
                usage.true[path] = usage.false[path] = 1
        total = 1.0 if a == b else self.totals[(a, b)]
        return total / 2, total / 2

    def score(self, candidate, opponents, usage=None):
        """Sum of pair means, one evaluation pair per opponent."""
        out = 0.0
        for o in opponents:
            g0, g1 = self.pair(candidate, o, usage)
            out += g0 + g1
            self.counters.pairs += 1
        return out / 2


def names(programs):
    """Printed forms."""
    return [p.canonical() for p in programs]


E, a, b, c, d = (p.canonical() for p in (EMPTY, A, B, C, D))


def test_greedy_cover_picks_the_heaviest_until_all_are_covered():
    """Weights are counts of set bits; covered points leave; ties go to the first."""
    points = Counter(
        {
            (True, False, True, False): 3,
            (False, True, False, False): 2,
            (False, False, True, False): 2,
            (True, True, False, False): 1,
            (False, False, False, False): 7,
        }
    )
    # weights: [4, 3, 5, 0] -> 2; left (F,T,F,F):2, (T,T,F,F):1 -> [1, 3] -> 1
    assert greedy_cover(points, 3) == [3, 2, 1]
    assert greedy_cover(Counter({(True, True, False): 2}), 2) == [2, 0]
    assert greedy_cover(Counter(), 0) == [0]


def test_2l_adopts_every_older_program_that_beats_the_new_one():
    """get_stronger: members of P with a two-game total > 1 against c join Ω."""
    arena = TableArena({(a, E): 2.0, (b, E): 0.5, (b, a): 2.0})
    ll = LocalLearner(arena)
    assert ll.update(A)
    # nobody beats A: set cover over no points keeps Ω's last (e), then A
    assert names(ll.omega) == [E, a]
    assert ll.payoff == [[0.5, 0.0], [1.0, 0.5]]
    assert ll.update(B)
    # e beats B (total 1.5 > 1): e is appended
    assert names(ll.omega) == [E, a, E]
    assert ll.payoff[2] == [0.25, 1.0, 0.5]
    assert names(ll.population) == [E, a, b]
    # output: largest row sum (B: 1.75, A: 1.5), also the next start point
    assert ll.output() == B and ll.start_point() == B
    assert ll.output_value() == pytest.approx(1.75 / 3)


def test_2l_set_cover_over_the_data_points():
    """Bit i: beats Ω's last (total > 1) but not oᵢ (own total < 1); cover + c."""
    arena = TableArena(
        {
            (a, E): 2.0,
            (b, E): 0.0,
            (b, a): 2.0,
            (c, E): 0.5,
            (c, a): 2.0,
            (c, b): 2.0,
            (d, E): 2.0,
            (d, a): 2.0,
            (d, b): 2.0,
            (d, c): 2.0,
        }
    )
    ll = LocalLearner(arena)
    ll.omega = [EMPTY, A, B]
    ll.score(C)  # beats B (the latest) and A, not e: bits (1, 0, 0)
    ll.score(C)
    ll.score(D)  # beats everything: bits (0, 0, 0)
    assert ll.points == Counter({(True, False, False): 2, (False, False, False): 1})
    ll.population, ll.payoff = [EMPTY], [[0.5]]
    ll._keys = {E}
    assert ll.update(D)  # nobody beats D: Ω = [last, then cover] + [D]
    assert names(ll.omega) == [b, E, d]
    assert not ll.points


def test_2l_data_point_uses_the_opponents_own_sum():
    """DESIGN.md's fix: a later bit is set even when the running total is large."""
    arena = TableArena({(c, E): 2.0, (c, a): 0.0, (c, b): 2.0, (a, E): 1.0})
    ll = LocalLearner(arena)
    ll.omega = [EMPTY, A, B]
    ll.score(C)
    # the reference's running total (2 + 0 = 2 at A) would leave bit 1 unset
    assert ll.points == Counter({(False, True, False): 1})


def test_2l_skips_a_program_already_in_the_population():
    """A candidate whose pruned form is in P changes nothing ([LISS])."""
    arena = TableArena({(a, E): 2.0})
    ll = LocalLearner(arena)
    assert ll.update(A)
    assert not ll.update(A)
    assert names(ll.population) == [E, a]


def test_ibr_accepts_only_a_better_program_and_keeps_one_opponent():
    """IBR: accepted iff its score vs Ω beats best; Ω = [it]; best = its self score."""
    arena = TableArena({(a, E): 2.0, (b, a): 1.0, (c, a): 2.0, (b, E): 2.0})
    ibr = FictitiousPlay(arena, 1)
    assert ibr.output() == EMPTY and ibr.output_value() == 0.5
    assert ibr.update(A)
    assert names(ibr.omega) == [a] and ibr.best == 0.5
    assert not ibr.update(B)  # 0.5 vs A is not better than 0.5
    assert ibr.update(C)
    assert names(ibr.omega) == [c] and ibr.output() == C


def test_fp_keeps_every_accepted_program():
    """FP: Ω grows; best is the new program's score against the grown Ω."""
    arena = TableArena(
        {(a, E): 2.0, (c, a): 2.0, (c, E): 2.0, (b, a): 0.0, (b, E): 2.0}
    )
    fp = make_selfplay("fp", arena)
    assert fp.update(A)
    assert names(fp.omega) == [E, a] and fp.best == 1.5
    assert not fp.update(B)  # 1.0 + 0.0 < 1.5
    assert fp.update(C)
    assert names(fp.omega) == [E, a, c] and fp.best == 2.5
    with pytest.raises(ValueError, match="selfplay must be one of"):
        make_selfplay("do", arena)


def test_hc_is_a_greedy_chain_from_the_first_neighbour():
    """The first neighbour always becomes nb; only better mutants of nb replace it."""
    scores = {0: 5.0, 1: 1.0, 2: 3.0, 3: 2.0, 4: 4.0, 5: 9.0}
    fresh = iter(range(1, 6))
    mutated = []

    def neighbour(p, rng):
        mutated.append(p)
        return next(fresh)

    best, value = hill_climb(
        0,
        scores.__getitem__,
        neighbour,
        random.Random(0),
        stop_value=lambda: 8.9,
        should_stop=lambda: False,
        chain=10,
    )
    # 1 is taken though worse than the start (nb starts at -inf), 2 beats it, 3 does
    # not (nb stays 2), 4 does; 5 passes the stop value and ends the climb
    assert mutated == [0, 1, 2, 2, 4]
    assert (best, value) == (5, 9.0)


def test_hc_improves_and_respects_the_budget():
    """A climb on a toy score improves on its start and stops when told."""
    evaluations = []

    def score(p):
        evaluations.append(p)
        return -abs(p - 50)

    def neighbour(p, rng):
        return p + rng.choice((-3, -1, 1, 3))

    best, value = hill_climb(
        0,
        score,
        neighbour,
        random.Random(1),
        stop_value=lambda: math.inf,
        should_stop=lambda: len(evaluations) >= 300,
        chain=20,
    )
    assert value > -50 and best != 0
    assert len(evaluations) == 300


def test_hc_survives_a_program_with_no_neighbour():
    """Neighbours that fail with MutationError are skipped; the climb ends."""

    def neighbour(p, rng):
        raise MutationError("nothing to mutate")

    best, value = hill_climb(
        7,
        float,
        neighbour,
        random.Random(0),
        stop_value=lambda: math.inf,
        should_stop=lambda: False,
    )
    assert (best, value) == (7, 7.0)
    with pytest.raises(ValueError, match="chain must be a positive int"):
        hill_climb(
            0,
            float,
            neighbour,
            random.Random(0),
            stop_value=float,
            should_stop=bool,
            chain=0,
        )


def test_a_climb_of_only_cached_games_ends():
    """Neighbours whose games are all cached cannot spin a game budget forever."""
    from innatecoder.agents.microrts import SelfPlayMonitor, run_selfplay
    from innatecoder.agents.types import Budget, RunInfo

    class NoGames(TableArena):
        def pair(self, candidate, opponent, usage=None):
            """Nothing is ever played (every outcome cached)."""
            return 0.5, 0.5

    arena = NoGames({})
    driver = make_selfplay("ibr", arena)
    budget = Budget(10, "games")
    monitor = SelfPlayMonitor(
        budget, None, RunInfo("t", "m", 0, budget), arena.counters
    )
    monitor.start()
    run_selfplay(
        driver,
        lambda p, rng: A if p != A else B,
        random.Random(0),
        monitor,
        budget,
        chain=50,
    )
    assert arena.counters.games == 0


def test_hc_with_real_games_climbs_from_empty_to_a_win():
    """From e (draws PassiveAI), the climb finds a program that wins both sides."""
    from innatecoder.dsl.microrts import mutate
    from innatecoder.envs.microrts.bots import make_bot

    arena = Arena("basesWorkers8x8", max_cycles=1000)
    scored = []

    def score(p):
        scored.append(p)
        return arena.score(p, [lambda: make_bot("PassiveAI")])

    assert score(EMPTY) == 0.5
    best, value = hill_climb(
        EMPTY,
        score,
        mutate,
        random.Random(2),
        stop_value=lambda: 0.9,
        should_stop=lambda: len(scored) >= 80,
    )
    assert value == 1.0 and best != EMPTY
    assert len(scored) < 80  # stopped by the stop value, not the budget
