"""Run a MicroLanguage program as a player: the reference's execution model (§1–§3, §11).

Every call (every cycle the game asks) starts from an empty claim map and the player's
bank as the local resource counter, and interprets the program once from the root with
no unit bound. ``for(Unit u)`` walks the player's units (busy ones included) in engine
order. A command claims its unit for the cycle if the unit is still unclaimed and the
command applies; the first claim wins, a command that does not apply leaves the unit to
later ones. Busy units are claimed (they count toward the caps and the claim-reading
booleans, and train/build deduct the cost locally) but get no order. ``N`` is a cap on
existing units plus this pass's claims (train, build) or on this pass's harvest claims.
The claims then go through the abstraction layer the rush bots use
(:class:`~innatecoder.envs.microrts.bots.abstraction.AbstractionLayerAI`): idle units
only, in claim order, consistent with the cells and bank already reserved; every idle
unit left without an order gets NONE(10).

Fixes DESIGN.md decides (the reference's quirks): ``Farthest`` picks the farthest enemy,
``LessHealthy``/``MostHealthy`` compare current HP, a command or unit-level boolean with
no bound unit does nothing (the boolean is false) instead of crashing, cells outside the
map are never free, and ``Random`` draws from the player's seeded generator. A build with
no free site anywhere claims the worker and its cost but orders nothing (the reference
builds at bogus coordinates that never complete).

The goal cell of ``moveToUnit``/``moveAway`` is the end of the engine's A* search
(the reference's ``findPathToPositionInRange2``, ``engine.pathfinding.astar_goal``). The
pass runs that same search (same tie rules, same goal) with the bots' bucket-queue
kernel (``bots.astar_kernel.bucket_astar_goal``, compiled when numba is installed) on
one blocked map built per pass. For a busy unit only whether a goal exists matters.

A call that finds none of the player's units idle orders nothing, so it is skipped
without running the program, unless the program draws ``Random`` or usage is recorded
(both would see the skipped pass). Only a program that raises could tell: a valid
program never does, and a fault injected into a command then surfaces at the next pass
that runs.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Hashable

from ...envs.microrts.bots.abstraction import (
    AbstractAction,
    AbstractionLayerAI,
    Attack,
    Build,
    CycleClaims,
    Harvest,
    Idle,
    Move,
    Train,
)
from ...envs.microrts.bots.astar_kernel import bucket_astar_goal
from ...envs.microrts.engine import (
    DIRECTION_DOWN,
    DIRECTION_LEFT,
    DIRECTION_RIGHT,
    DIRECTION_UP,
    GameState,
    ResourceUsage,
    Unit,
    UnitAction,
)
from ...envs.microrts.engine.pathfinding import java_divmod
from ..ast import Node, Path
from .language import TARGET_POLICIES, statements

__all__ = ["ProgramBot", "Claimed", "Usage"]

_OFFSETS = {
    DIRECTION_UP: (0, -1),
    DIRECTION_RIGHT: (1, 0),
    DIRECTION_DOWN: (0, 1),
    DIRECTION_LEFT: (-1, 0),
}
_FIXED_DIRECTIONS = {
    "Up": DIRECTION_UP,
    "Right": DIRECTION_RIGHT,
    "Down": DIRECTION_DOWN,
    "Left": DIRECTION_LEFT,
}
_BARRACKS_UNITS = frozenset({"Light", "Heavy", "Ranged"})


class Claimed(AbstractAction):
    """A claim that orders nothing (no enemy to attack, no build site, a busy unit).

    Busy units get no order, so for them only the claim itself matters: a busy unit's
    command claims it (with its counts and cost) without choosing a target, cell or
    direction.
    """

    __slots__ = ("kind",)

    def __init__(self, unit: Unit, kind: str) -> None:
        super().__init__(unit)
        self.kind = kind

    def completed(self, state: GameState) -> bool:  # noqa: D102
        return True

    def key(self) -> tuple:  # noqa: D102
        return ("Claimed", self.kind)

    def execute(self, state: GameState, ru: ResourceUsage | None) -> UnitAction | None:  # noqa: D102
        return None


def _enemy(o: Unit, me: int) -> bool:
    return o.player >= 0 and o.player != me


#: The primary key of the ``Op`` rules that rank by more than distance (smaller wins).
_PRIMARY: dict[str, Callable[[Unit], int]] = {
    "Strongest": lambda o: -o.type.max_damage,
    "Weakest": lambda o: o.type.max_damage,
    "LessHealthy": lambda o: o.hp,
    "MostHealthy": lambda o: -o.hp,
}


def _select(policy: str, u: Unit, pool: list[Unit]) -> Unit | None:
    """The ``Op`` rule over the units of ``pool`` other than ``u``.

    Closest/Farthest rank by Manhattan distance, the others by their primary key and
    then distance; the first in list order wins every remaining tie (what ``min`` and
    ``max`` keep).
    """
    got = None
    best_k = best_d = 0
    ux, uy = u.x, u.y
    if policy == "Closest" or policy == "Farthest":
        sign = 1 if policy == "Closest" else -1
        for o in pool:
            if o is not u:
                d = sign * (abs(o.x - ux) + abs(o.y - uy))
                if got is None or d < best_d:
                    got, best_d = o, d
        return got
    primary = _PRIMARY.get(policy)
    if primary is None:
        raise ValueError(f"unknown target policy {policy!r}")
    for o in pool:
        if o is not u:
            k = primary(o)
            d = abs(o.x - ux) + abs(o.y - uy)
            if got is None or k < best_k or (k == best_k and d < best_d):
                got, best_k, best_d = o, k, d
    return got


class _Pass:
    """One interpretation of the program: the claim map, counters and per-pass caches.

    The state does not change during a pass, so unit counts, candidate lists, target
    choices and path answers are computed once per pass and reused (nested loops ask
    the same questions once per outer unit).
    """

    __slots__ = ("bot", "state", "me", "resources", "claims", "trained", "built")
    __slots__ += ("harvesting", "attacking", "_counts", "_pool", "_targets", "_goals")
    __slots__ += ("_padded", "_own", "_sources")

    def __init__(self, bot: ProgramBot, state: GameState, me: int) -> None:
        self.bot = bot
        self.state = state
        self.me = me
        self.resources = state.banks[me]
        self.claims = bot.actions
        self.trained: dict[str, int] = {}
        self.built: dict[str, int] = {}
        self.harvesting = 0
        self.attacking = 0
        self._counts: dict[tuple[int, str], int] | None = None
        self._pool: dict[int, list[Unit]] = {}
        self._targets: dict[tuple[str, int, int], Unit | None] = {}
        self._goals: dict[tuple[int, int], tuple[int, int] | None] = {}
        self._padded: bytearray | None = None
        self._own: list[Unit] | None = None
        self._sources: tuple[list[Unit], list[Unit]] | None = None

    # -- helpers ----------------------------------------------------------------------
    def count(self, player: int, type_name: str) -> int:
        """Units of ``type_name`` owned by ``player`` (counted once per pass)."""
        counts = self._counts
        if counts is None:
            counts = self._counts = {}
            for o in self.state.units:
                key = (o.player, o.type.name)
                counts[key] = counts.get(key, 0) + 1
        return counts.get((player, type_name), 0)

    def own_count(self, type_name: str) -> int:
        return self.count(self.me, type_name)

    def pool(self, exclude_player: int) -> list[Unit]:
        """Player units not owned by ``exclude_player``, in engine order."""
        got = self._pool.get(exclude_player)
        if got is None:
            got = self._pool[exclude_player] = [
                o
                for o in self.state.units
                if o.player >= 0 and o.player != exclude_player
            ]
        return got

    def enemies(self) -> list[Unit]:
        return self.pool(self.me)

    def target(self, policy: str, u: Unit, exclude_player: int) -> Unit | None:
        if policy == "Random":
            policy = TARGET_POLICIES[int(self.bot.rng.random() * len(TARGET_POLICIES))]
        key = (policy, id(u), exclude_player)
        targets = self._targets
        if key in targets:
            return targets[key]
        got = targets[key] = _select(policy, u, self.pool(exclude_player))
        return got

    def direction(self, name: str, u: Unit) -> int:
        """The reference's ``Direction.converte``: a free neighbour's direction, or -1."""
        state = self.state
        if name in _FIXED_DIRECTIONS:
            d = _FIXED_DIRECTIONS[name]
            dx, dy = _OFFSETS[d]
            return d if state.free(u.x + dx, u.y + dy) else -1
        others = self.pool(self.me)  # two players: the units of 1 - me
        best_dir, best = -1, 0
        for d in (DIRECTION_UP, DIRECTION_RIGHT, DIRECTION_DOWN, DIRECTION_LEFT):
            dx, dy = _OFFSETS[d]
            x, y = u.x + dx, u.y + dy
            if state.free(x, y):
                score = 0
                first = True
                for o in others:
                    e = (o.x - x) * (o.x - x) + (o.y - y) * (o.y - y)
                    if first or e < score:
                        score, first = e, False
                if best_dir == -1 or score < best:
                    best_dir, best = d, score
        return best_dir

    def goal_next_to(self, u: Unit, target: Unit) -> tuple[int, int] | None:
        """[LL] ``findPathToPositionInRange2``: the A* goal cell next to ``target``.

        None when ``u`` is already next to it or no path exists. The search is the
        engine's ``astar_goal`` (range 1, no extra blocked cells) run by the bucket
        kernel on this pass's blocked map. A busy unit gets no order, so for it only
        whether a goal exists matters (its own cell stands for the goal).
        """
        ux, uy, tx, ty = u.x, u.y, target.x, target.y
        if abs(ux - tx) + abs(uy - ty) <= 1:
            return None
        key = (id(u), id(target))
        goals = self._goals
        if key in goals:
            return goals[key]
        state = self.state
        pb = self._padded
        if pb is None:
            pb = self._padded = CycleClaims(state).padded()
        ww = state.width + 2
        found = bucket_astar_goal(pb, ww, ux + 1 + (uy + 1) * ww, tx + 1, ty + 1, 1)
        if found < 0:
            goal = None
        elif u in state.assignments:
            goal = (ux, uy)
        else:
            y, x = divmod(found, ww)
            goal = (x - 1, y - 1)
        goals[key] = goal
        return goal

    def own_units(self) -> list[Unit]:
        """The player's units in engine order (the list a ``for`` walks)."""
        got = self._own
        if got is None:
            me = self.me
            got = self._own = [o for o in self.state.units if o.player == me]
        return got

    # -- commands (each runs only on a unit its guard in _APPLIES accepts) -------------
    def train(self, u: Unit, t: str, d: str, n: int) -> None:
        utype = self.state.utt[t]
        if (
            self.resources < utype.cost
            or self.own_count(t) + self.trained.get(t, 0) >= n
        ):
            return
        if u in self.state.assignments:  # busy: the claim and its cost, no order
            self.claims[u] = Claimed(u, "Train")
        else:
            self.claims[u] = Train(u, utype, self.direction(d, u))
        self.trained[t] = self.trained.get(t, 0) + 1
        self.resources -= utype.cost

    def build(self, u: Unit, t: str, d: str, n: int) -> None:
        utype = self.state.utt[t]
        if self.resources < utype.cost or self.own_count(t) + self.built.get(t, 0) >= n:
            return
        direction = -2 if u in self.state.assignments else self.direction(d, u)
        if direction == -2:  # busy: the claim and its cost, no order
            self.claims[u] = Claimed(u, "Build")
        elif direction >= 0:
            dx, dy = _OFFSETS[direction]
            self.claims[u] = Build(u, utype, u.x + dx, u.y + dy)
        else:
            pos = self.bot.find_building_position([], u.x, u.y, self.state)
            if pos < 0:
                self.claims[u] = Claimed(u, "Build")
            else:
                x, y = java_divmod(pos, self.state.width)
                self.claims[u] = Build(u, utype, x, y)
        self.built[t] = self.built.get(t, 0) + 1
        self.resources -= utype.cost

    def harvest(self, u: Unit, n: int) -> None:
        if self.harvesting >= n:
            return
        sources = self._sources
        if sources is None:
            me = self.me
            units = self.state.units
            sources = self._sources = (
                [o for o in units if o.type.is_resource],
                [o for o in units if o.player == me and o.type.is_stockpile],
            )
        if not (sources[0] and sources[1]):
            return
        if u in self.state.assignments:  # busy: only the claim counts
            self.claims[u] = Claimed(u, "Harvest")
        else:
            resource = _nearest(sources[0], u)
            base = _nearest(sources[1], u)
            self.claims[u] = Harvest(u, resource, base)  # type: ignore[arg-type]
        self.harvesting += 1

    def attack(self, u: Unit, op: str) -> None:
        if op != "Random" and u in self.state.assignments:
            # busy: claimed whether or not there is a target (Random still draws)
            self.claims[u] = Claimed(u, "Attack")
        else:
            target = self.target(op, u, self.me)
            self.claims[u] = (
                Claimed(u, "Attack") if target is None else Attack(u, target)
            )
        self.attacking += 1

    def idle(self, u: Unit) -> None:
        r2 = u.type.attack_range**2
        ux, uy = u.x, u.y
        for o in self.enemies():
            if (o.x - ux) * (o.x - ux) + (o.y - uy) * (o.y - uy) <= r2:
                self.claims[u] = Idle(u)
                return

    def move_to_unit(self, u: Unit, tp: str, op: str) -> None:
        target = self.target(op, u, self.me if tp == "Enemy" else 1 - self.me)
        if target is None:
            return
        self.move_next_to(u, target)

    def move_next_to(self, u: Unit, target: Unit) -> None:
        goal = self.goal_next_to(u, target)
        if goal is not None:
            busy = u in self.state.assignments
            self.claims[u] = Claimed(u, "Move") if busy else Move(u, *goal)

    def move_away(self, u: Unit) -> None:
        me = self.me
        bases = [
            o for o in self.state.units if o.player == me and o.type.name == "Base"
        ]
        if not bases:
            return
        self.move_next_to(u, _select("Farthest", u, bases))  # type: ignore[arg-type]

    def pending(self, t: str) -> int:
        return self.own_count(t) + self.trained.get(t, 0) + self.built.get(t, 0)


def _nearest(units: list[Unit], u: Unit) -> Unit | None:
    """The first of ``units`` at the least Manhattan distance from ``u`` (min's rule)."""
    got = None
    best = 0
    ux, uy = u.x, u.y
    for o in units:
        d = abs(o.x - ux) + abs(o.y - uy)
        if got is None or d < best:
            got, best = o, d
    return got


def _within(a: Unit, b: Unit, r: int) -> bool:
    return (a.x - b.x) ** 2 + (a.y - b.y) ** 2 <= r * r


_COMMANDS: dict[str, Callable[..., None]] = {
    "Train": _Pass.train,
    "Build": _Pass.build,
    "Harvest": _Pass.harvest,
    "Attack": _Pass.attack,
    "Idle": _Pass.idle,
    "MoveToUnit": _Pass.move_to_unit,
    "MoveAway": _Pass.move_away,
}
#: Each command's guard, which reads only the unit's type and the arguments: a unit it
#: rejects is left unclaimed with nothing else read or changed. The commands above
#: assume it passed; loops test it once per unit type, a lone command per call.
_APPLIES: dict[str, Callable[..., bool]] = {
    "Train": lambda ut, t, d, n: (
        (ut.name == "Base" and t == "Worker")
        or (ut.name == "Barracks" and t in _BARRACKS_UNITS)
    ),
    "Build": lambda ut, t, d, n: ut.name == "Worker" and t in ("Base", "Barracks"),
    "Harvest": lambda ut, n: ut.can_harvest,
    "Attack": lambda ut, op: ut.can_attack,
    "Idle": lambda ut: ut.can_attack,
    "MoveToUnit": lambda ut, tp, op: ut.can_move,
    "MoveAway": lambda ut: ut.can_move,
}
_PLAYER_TESTS: dict[str, Callable[..., bool]] = {
    "HasNumberOfUnits": lambda p, t, n: p.pending(t) >= n,
    "HasLessNumberOfUnits": lambda p, t, n: p.pending(t) < n,
    "OpponentHasNumberOfUnits": lambda p, t, n: (
        sum(1 for o in p.state.units if o.player != p.me and o.type.name == t) >= n
    ),
    "HaveQtdUnitsAttacking": lambda p, n: p.attacking >= n,
    "HasNumberOfWorkersHarvesting": lambda p, n: p.harvesting >= n,
}
_UNIT_TESTS: dict[str, Callable[..., bool]] = {
    "HasUnitWithinDistanceFromOpponent": lambda p, u, n: any(
        o.player == 1 - p.me and _within(o, u, n) for o in p.state.units
    ),
    "is_Type": lambda p, u, t: u.type.name == t,
    "IsBuilder": lambda p, u: u.type.name == "Worker",
    "CanAttack": lambda p, u: u.type.can_attack,
    "CanHarvest": lambda p, u: u.type.can_harvest,
    "HasUnitThatKillsInOneAttack": lambda p, u: any(
        o.hp <= u.type.max_damage for o in p.enemies()
    ),
    "OpponentHasUnitThatKillsUnitInOneAttack": lambda p, u: any(
        o.type.max_damage >= u.hp for o in p.enemies()
    ),
    "HasUnitInOpponentRange": lambda p, u: any(
        _within(o, u, o.type.attack_range) for o in p.enemies()
    ),
    "OpponentHasUnitInPlayerRange": lambda p, u: any(
        _within(o, u, u.type.attack_range) for o in p.enemies()
    ),
}


#: A compiled statement or boolean: called with the pass and the bound unit.
_Code = Callable[[_Pass, "Unit | None"], None]
_Test = Callable[[_Pass, "Unit | None"], bool]


def _compile_test(node: Node) -> _Test:
    name = node.production.name
    args = tuple(k.production.value for k in node.children)
    if name in _PLAYER_TESTS:
        player_test = _PLAYER_TESTS[name]
        return lambda p, u: player_test(p, *args)
    unit_test = _UNIT_TESTS[name]
    return lambda p, u: u is not None and unit_test(p, u, *args)


class Usage:
    """What a program did in the games it played: the input of pruning (§6.5).

    Nodes are named by their path from the root (a sub-tree may occur twice).

    Attributes:
        used: Paths of the commands that claimed a unit at least once.
        true: How often each ``if``'s condition held, by path.
        false: How often it did not, by path.
    """

    __slots__ = ("used", "true", "false")

    def __init__(self) -> None:
        self.used: set[Path] = set()
        self.true: dict[Path, int] = {}
        self.false: dict[Path, int] = {}

    def __repr__(self) -> str:
        return f"Usage(used={sorted(self.used)}, true={self.true}, false={self.false})"


def _counting(test: _Test, path: Path, usage: Usage) -> _Test:
    """``test`` that counts how often it held and how often not, under ``path``."""
    true, false = usage.true, usage.false

    def run(p: _Pass, u: Unit | None) -> bool:
        got = test(p, u)
        counts = true if got else false
        counts[path] = counts.get(path, 0) + 1
        return got

    return run


def _sequence_paths(path: Path, n: int) -> list[Path]:
    """Paths of the ``n`` statements of the right-nested chain rooted at ``path``."""
    return [(*path, *([1] * i), 0) for i in range(n - 1)] + [(*path, *([1] * (n - 1)))]


def _recording(command: Callable[..., None], path: Path, usage: Usage):
    """``command`` that marks ``path`` used when it claims its unit."""
    used = usage.used

    def run(p: _Pass, v: Unit, *values: object) -> None:
        command(p, v, *values)
        if v in p.claims:
            used.add(path)

    return run


def _no_else(p: _Pass, u: Unit | None) -> None:
    """The missing else branch."""


def _compile(node: Node, path: Path = (), usage: Usage | None = None) -> _Code:
    """Closures for ``node``, built once per program (a tree walk costs more per cycle).

    With ``usage``, the closures also record which commands claimed units and how
    each ``if`` went (a little slower: used only for the games pruning reads).
    """
    name = node.production.name
    kids = node.children
    if name == "S_S":
        items = statements(node)
        parts = tuple(
            _compile(s, q, usage)
            for s, q in zip(items, _sequence_paths(path, len(items)), strict=True)
        )

        def run_sequence(p: _Pass, u: Unit | None) -> None:
            for part in parts:
                part(p, u)

        return run_sequence
    if name == "For_S":
        body = kids[0]
        if body.type == "C":  # the common shape: a loop over one command
            command = _COMMANDS[body.production.name]
            if usage is not None:
                command = _recording(command, (*path, 0), usage)
            values = tuple(k.production.value for k in body.children)
            applies = _APPLIES[body.production.name]
            fits: dict[object, bool] = {}

            def run_loop_command(p: _Pass, u: Unit | None) -> None:
                claims = p.claims
                for v in p.own_units():
                    vt = v.type
                    ok = fits.get(vt)
                    if ok is None:
                        ok = fits[vt] = applies(vt, *values)
                    if ok and v not in claims:
                        command(p, v, *values)

            return run_loop_command
        items = statements(body) if body.production.name == "S_S" else []
        if items and all(s.type == "C" for s in items):
            # a loop over a sequence of commands: a unit claimed by one of them skips
            # the rest (claims only grow during a pass), as the sequence's own checks do
            steps = []
            for s, q in zip(
                items, _sequence_paths((*path, 0), len(items)), strict=True
            ):
                name = s.production.name
                step = _COMMANDS[name]
                if usage is not None:
                    step = _recording(step, q, usage)
                values = tuple(k.production.value for k in s.children)
                steps.append((step, values, _APPLIES[name], {}))
            chain = tuple(steps)

            def run_loop_commands(p: _Pass, u: Unit | None) -> None:
                claims = p.claims
                for v in p.own_units():
                    vt = v.type
                    for step, values, applies, fits in chain:
                        ok = fits.get(vt)
                        if ok is None:
                            ok = fits[vt] = applies(vt, *values)
                        if ok:
                            if v in claims:
                                break
                            step(p, v, *values)

            return run_loop_commands
        inner = _compile(body, (*path, 0), usage)

        def run_loop(p: _Pass, u: Unit | None) -> None:
            for v in p.own_units():
                inner(p, v)

        return run_loop
    if name in ("If_B_then_S", "If_B_then_S_else_S") and usage is not None:
        test = _counting(_compile_test(kids[0]), path, usage)
        then = _compile(kids[1], (*path, 1), usage)
        other = _compile(kids[2], (*path, 2), usage) if len(kids) == 3 else _no_else

        def run_if_recorded(p: _Pass, u: Unit | None) -> None:
            (then if test(p, u) else other)(p, u)

        return run_if_recorded
    if name == "If_B_then_S":
        test, then = _compile_test(kids[0]), _compile(kids[1])

        def run_if(p: _Pass, u: Unit | None) -> None:
            if test(p, u):
                then(p, u)

        return run_if
    if name == "If_B_then_S_else_S":
        test, then, other = _compile_test(kids[0]), _compile(kids[1]), _compile(kids[2])

        def run_if_else(p: _Pass, u: Unit | None) -> None:
            (then if test(p, u) else other)(p, u)

        return run_if_else
    if name == "Empty":
        return lambda p, u: None
    command = _COMMANDS[name]
    if usage is not None:
        command = _recording(command, path, usage)
    values = tuple(k.production.value for k in kids)

    applies = _APPLIES[name]

    def run_command(p: _Pass, u: Unit | None) -> None:
        if u is not None and u not in p.claims and applies(u.type, *values):
            command(p, u, *values)

    return run_command


class ProgramBot(AbstractionLayerAI):
    """A MicroLanguage program as a scripted player of the engine's game loop.

    It plugs into :func:`~innatecoder.envs.microrts.bots.match.play_game` like any rush
    bot; :class:`~.policy.ProgramPolicy` wraps it for the PettingZoo env.

    Args:
        program: The program (a statement tree of the MicroLanguage).
        seed: Seeds the generator of the ``Random`` target policy.
        usage: Record into it which commands claimed units and how each ``if`` went,
            over every game this bot plays (what pruning reads, §6.5).

    Attributes:
        error: The exception the program raised in its last ``get_action``, if any
            (it is re-raised: the caller decides what a program error costs).
    """

    name = "Program"

    def __init__(
        self, program: Node, seed: int | None = None, usage: Usage | None = None
    ) -> None:
        super().__init__(seed)
        if not isinstance(program, Node) or program.type not in ("S", "C"):
            raise TypeError(
                f"program must be a MicroLanguage statement, got {program!r}"
            )
        self.program = program
        self._seed = seed
        self.rng = random.Random(seed)
        self._uses_random = any(n.name == "Random" for n in program.nodes())
        if usage is not None and not isinstance(usage, Usage):
            raise TypeError(f"usage must be a Usage, got {usage!r}")
        self.usage = usage
        self.error: Exception | None = None
        self._code = _compile(program, (), usage)
        self._skip_busy = usage is None and not self._uses_random

    def reset(self, seed: int | None = None) -> None:
        """Start a game (reseed the ``Random`` policy: ``seed``, else the constructor's)."""
        super().reset()
        self.rng = random.Random(self._seed if seed is None else seed)
        self.error = None

    def plan(self, player: int, state: GameState) -> None:
        """Interpret the program once from the root with a fresh claim map."""
        self.actions.clear()
        try:
            self._code(_Pass(self, state, player), None)
        except Exception as e:
            self.error = e
            raise

    def get_action(
        self, player: int, state: GameState
    ) -> list[tuple[Unit, UnitAction]]:
        """This cycle's orders; a call with none of the player's units idle orders nothing.

        Such a call is answered without running the program when the program draws no
        ``Random`` and no usage is recorded (see the module docstring).
        """
        if self._skip_busy:
            assignments = state.assignments
            for u in state.units:
                if u.player == player and u not in assignments:
                    break
            else:
                return []
        return super().get_action(player, state)

    def needs_next_cycle(self) -> bool:
        """Nothing is kept between calls (the claim map starts empty every cycle)."""
        return False

    def repeat_key(self, state: GameState) -> Hashable | None:
        """The program keeps no state between cycles, unless it draws ``Random``."""
        return None if self._uses_random else ()

    def __repr__(self) -> str:
        return f"ProgramBot({self.program.canonical()!r})"
