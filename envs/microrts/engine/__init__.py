"""The MicroRTS game engine in pure Python (no pettingzoo, no numpy needed).

A rule-for-rule port of the Java engine's game logic (``rts.GameState`` and friends):
unit-type tables 1 and 2 (2 is the default; 3, with random damage, is available), the six
action types with their durations, effects at completion, reservations and CANCEL_BOTH
conflicts, the Java unit order, and A* with the Java tie rules.

Names:

* :func:`make_unit_type_table` (``version=2``), :class:`UnitTypeTable`, :class:`UnitType`,
  :class:`Unit`; type ids ``RESOURCE, BASE, BARRACKS, WORKER, LIGHT, HEAVY, RANGED``.
* :class:`UnitAction` with ``UnitAction.none(d)``, ``.move(dir)``, ``.harvest(dir)``,
  ``.return_(dir)``, ``.produce(dir, unit_type)``, ``.attack(x, y)``; directions
  ``DIRECTION_UP/RIGHT/DOWN/LEFT`` = 0..3, ``TYPE_*`` action codes.
* :class:`GameState`: ``from_map``, ``issue``, ``step``, ``cycle``, ``winner``, ``done``,
  ``legal_actions``, ``can_execute``, ``is_action_allowed``, ``free``, ``unit_at``,
  ``resource_usage``, ``clone``, ``to_map``; :class:`ResourceUsage`; :class:`Assignment`.
* :func:`action_claim` / :func:`action_usage`: the cell and cost an order claims (the one
  definition the engine, the bots and the env's action decoding share).
* :func:`run_skipping`: decision-point stepping, jumping over the cycles in which nobody
  can act (the bot-vs-bot loop and the env's ``decision_points`` both use it).
* :class:`AStarPathFinding` (Java-named methods) and the functions
  :func:`astar_first_step` / :func:`astar_distance`.
* :class:`GameMap`, :func:`parse_map_xml`, :func:`read_map_file`, :func:`map_to_xml`;
  shipped maps via :func:`innatecoder.envs.microrts.maps.load_map`.
* :func:`read_trace` / :func:`replay_trace` (``rts.Trace`` zip files), and
  :class:`TraceRecorder` / :func:`write_trace` to record games the Java engine can replay.

Example:
    >>> from innatecoder.envs.microrts.engine import GameState, UnitAction, make_unit_type_table
    >>> from innatecoder.envs.microrts.maps import load_map
    >>> utt = make_unit_type_table(2)
    >>> gs = GameState.from_map(load_map("basesWorkers8x8"), utt)   # max_cycles=3000
    >>> worker0 = next(u for u in gs.units if u.player == 0 and u.type.name == "Worker")
    >>> base1 = next(u for u in gs.units if u.player == 1 and u.type.name == "Base")
    >>> p0 = [(worker0, UnitAction.move(2))]                 # P0: worker steps down
    >>> p1 = [(base1, UnitAction.produce(0, utt["Worker"]))] # P1: base trains up
    >>> gs.issue(p0, player=0); gs.issue(p1, player=1)       # P0 first, then P1
    True
    True
    >>> for _ in range(10):
    ...     over = gs.cycle()
    >>> (worker0.x, worker0.y), gs.time, gs.banks, gs.winner(), gs.done
    ((1, 2), 10, [5, 5], -1, False)

Each cycle, callers query both players on the same state, issue P0's orders then P1's,
then call :meth:`GameState.cycle` (``gs.step(p0, p1)`` does all three). Orders to busy
units are ignored; ask :meth:`GameState.is_idle` first. The game ends when
:attr:`GameState.done` (elimination, or ``time`` reaching ``max_cycles``: a draw).
"""

from .actions import (
    ACTION_NAMES,
    DIRECTION_DOWN,
    DIRECTION_LEFT,
    DIRECTION_NAMES,
    DIRECTION_NONE,
    DIRECTION_OFFSET_X,
    DIRECTION_OFFSET_Y,
    DIRECTION_RIGHT,
    DIRECTION_UP,
    TYPE_ATTACK_LOCATION,
    TYPE_HARVEST,
    TYPE_MOVE,
    TYPE_NONE,
    TYPE_PRODUCE,
    TYPE_RETURN,
    UnitAction,
)
from .errors import MapFormatError, MicroRTSError, TraceFormatError
from .mapfile import GameMap, UnitSpec, map_to_xml, parse_map_xml, read_map_file
from .pathfinding import AStarPathFinding, astar_distance, astar_first_step
from .skipping import Ask, run_skipping
from .state import Assignment, GameState, ResourceUsage, default_max_cycles
from .trace import (
    ReplayResult,
    Trace,
    TraceEntry,
    TraceOrder,
    TraceRecorder,
    parse_trace_xml,
    read_trace,
    replay_trace,
    trace_to_xml,
    write_trace,
)
from .units import (
    BARRACKS,
    BASE,
    CANCEL_ALTERNATING,
    CANCEL_BOTH,
    CANCEL_RANDOM,
    HEAVY,
    LIGHT,
    RANGED,
    RESOURCE,
    TYPE_NAMES,
    VERSION_NON_DETERMINISTIC,
    VERSION_ORIGINAL,
    VERSION_ORIGINAL_FINETUNED,
    WORKER,
    Unit,
    UnitType,
    UnitTypeTable,
    make_unit_type_table,
)
from .usage import action_claim, action_usage

__all__ = [
    "ACTION_NAMES",
    "AStarPathFinding",
    "Ask",
    "Assignment",
    "BARRACKS",
    "BASE",
    "CANCEL_ALTERNATING",
    "CANCEL_BOTH",
    "CANCEL_RANDOM",
    "DIRECTION_DOWN",
    "DIRECTION_LEFT",
    "DIRECTION_NAMES",
    "DIRECTION_NONE",
    "DIRECTION_OFFSET_X",
    "DIRECTION_OFFSET_Y",
    "DIRECTION_RIGHT",
    "DIRECTION_UP",
    "GameMap",
    "GameState",
    "HEAVY",
    "LIGHT",
    "MapFormatError",
    "MicroRTSError",
    "RANGED",
    "RESOURCE",
    "ReplayResult",
    "ResourceUsage",
    "TYPE_ATTACK_LOCATION",
    "TYPE_HARVEST",
    "TYPE_MOVE",
    "TYPE_NAMES",
    "TYPE_NONE",
    "TYPE_PRODUCE",
    "TYPE_RETURN",
    "Trace",
    "TraceEntry",
    "TraceRecorder",
    "TraceFormatError",
    "TraceOrder",
    "Unit",
    "UnitAction",
    "UnitSpec",
    "UnitType",
    "UnitTypeTable",
    "VERSION_NON_DETERMINISTIC",
    "VERSION_ORIGINAL",
    "VERSION_ORIGINAL_FINETUNED",
    "WORKER",
    "action_claim",
    "action_usage",
    "astar_distance",
    "astar_first_step",
    "default_max_cycles",
    "make_unit_type_table",
    "map_to_xml",
    "parse_map_xml",
    "parse_trace_xml",
    "read_map_file",
    "read_trace",
    "replay_trace",
    "run_skipping",
    "trace_to_xml",
    "write_trace",
]
