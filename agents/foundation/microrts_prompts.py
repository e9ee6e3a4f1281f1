"""Prompts that ask a foundation model for a MicroRTS strategy in the MicroLanguage.

The wording is this project's own; what the prompt gives follows the InnateCoder paper's
MicroRTS prompt: a description of the map (computed here from the map file: its size,
walls, each player's bases, workers and starting resources, and where the resource
cells lie), the MicroLanguage's grammar **without conditionals** (the paper leaves
``if`` out of the prompt), what every command does, and the writing guidelines (the
answer inside ``<strategy></strategy>``).

Example:
    >>> messages = build_microrts_prompt("NoWhereToRun9x8")
    >>> [m["role"] for m in messages]
    ['system', 'user']
    >>> "9 cells wide and 8 cells tall" in messages[-1]["content"]
    True
"""

from __future__ import annotations

from collections import Counter

__all__ = [
    "MICRORTS_MAPS",
    "MICRORTS_SYSTEM_MESSAGE",
    "MICRORTS_GRAMMAR_TEXT",
    "MICRORTS_COMMANDS_TEXT",
    "MICRORTS_GUIDELINES",
    "check_microrts_map",
    "describe_map",
    "build_microrts_prompt",
]

#: The four maps of the paper's MicroRTS experiment, in its order.
MICRORTS_MAPS: tuple[str, ...] = (
    "NoWhereToRun9x8",
    "basesWorkers24x24",
    "BWDistantResources32x32",
    "BloodBath64x64",
)


def _flow(text: str) -> str:
    """Join a wrapped source paragraph into one line of prose."""
    return " ".join(text.split())


MICRORTS_SYSTEM_MESSAGE = _flow(
    """
    You are an expert player of real-time strategy games and an expert programmer. You
    write strategies for the game MicroRTS in a small domain-specific language, and you
    answer with one strategy that follows the grammar and the guidelines you are given.
    """
)

_GAME = _flow(
    """
    MicroRTS is a small real-time strategy game for two players on a grid. Each player
    owns units: Bases, which train Workers and store the resources workers bring back;
    Barracks, which train Light, Heavy and Ranged soldiers; Workers, which harvest
    resources, build Bases and Barracks and can fight weakly; and the three kinds of
    soldiers. Light units are fast and cheap, Heavy units are slow, expensive and strong,
    Ranged units attack from three cells away but die easily. Resource cells hold
    resources that workers carry to a Base. Training and building cost resources: Worker
    1, Light 2, Heavy 3, Ranged 2, Barracks 5, Base 10. A player wins by destroying every
    unit of the other player; if neither has done so when the time limit is reached, the
    game is a draw. Your strategy is run for one player; it does not know in advance
    which of the two.
    """
)

_CFG = """\
    S  := for(Unit u){ S } | S S | C
    C  := u.build(T, D, N) | u.train(T, D, N) | u.moveToUnit(Tp, Op)
        | u.attack(Op) | u.harvest(N) | u.attackIfInRange() | u.moveAway()
    T  := Base | Barracks | Worker | Ranged | Light | Heavy
    N  := 0 | 1 | 2 | 3 | 4 | 5 | 6 | 7 | 8 | 9 | 10 | 15 | 20 | 25 | 50 | 100
    D  := Right | Left | Up | Down | EnemyDir
    Op := Strongest | Weakest | Closest | Farthest | LessHealthy | MostHealthy
    Tp := Ally | Enemy"""

#: The grammar without conditionals, with how a strategy is run.
MICRORTS_GRAMMAR_TEXT = "\n".join(
    [
        "Strategies are written in this language, given by a context-free grammar:",
        "",
        _CFG,
        "",
        _flow(
            """
            How a strategy runs: the whole strategy is run again from the start at
            every moment of the game. ``for(Unit u){ S }`` runs S once for each of your
            units in turn (buildings included), with u standing for that unit; loops
            can be nested. ``S S`` runs one statement after the other. Each unit obeys
            the first command that applies to it at that moment; later commands do not
            change what it does. A command that does not apply to the unit (a Worker
            asked to train, a unit too far to attack, too little money) is skipped and
            the unit stays free for the commands after it.
            """
        ),
    ]
)

_COMMANDS: tuple[tuple[str, str], ...] = (
    (
        "u.build(T, D, N)",
        "if u is a Worker, build a building of type T (Base or Barracks) next to u in "
        "direction D, as long as you have fewer than N buildings of type T and enough "
        "resources.",
    ),
    (
        "u.train(T, D, N)",
        "if u is a Base (for T = Worker) or a Barracks (for T = Light, Heavy or "
        "Ranged), train a unit of type T, placed on the side D of u, as long as you "
        "have fewer than N units of type T and enough resources.",
    ),
    (
        "u.moveToUnit(Tp, Op)",
        "move u next to a unit of the player Tp (Ally: your own units, Enemy: the "
        "opponent's) chosen by the rule Op.",
    ),
    (
        "u.attack(Op)",
        "move u towards the enemy unit chosen by the rule Op and attack it.",
    ),
    (
        "u.harvest(N)",
        "if u is a Worker, send it to the closest resource cell, harvest, and bring "
        "the resources back to your Base; at most N workers harvest at a time.",
    ),
    (
        "u.attackIfInRange()",
        "attack an enemy unit if one is within u's attack range; otherwise the command "
        "does not apply.",
    ),
    ("u.moveAway()", "move u back next to your Base, away from the fight."),
)

_TERMS: tuple[tuple[str, str], ...] = (
    (
        "D",
        "Right, Left, Up or Down: that side of the unit; EnemyDir: the free side "
        "closest to the enemy.",
    ),
    (
        "Op",
        "Strongest / Weakest: the enemy unit with the most / least attack damage; "
        "Closest / Farthest: the nearest / farthest; LessHealthy / MostHealthy: the one "
        "with the fewest / most hit points.",
    ),
    ("N", "a number from the list in the grammar, used as a limit."),
)

#: What every command and argument does.
MICRORTS_COMMANDS_TEXT = "\n".join(
    [
        "What each command does (u is the unit the command is given to):",
        *(f"- {c}: {meaning}" for c, meaning in _COMMANDS),
        "The arguments:",
        *(f"- {t}: {meaning}" for t, meaning in _TERMS),
    ]
)

_EXAMPLE = "for(Unit u){ u.harvest(1) u.train(Worker,EnemyDir,3) u.attack(Closest) }"

#: The paper's writing guidelines, in this project's words.
MICRORTS_GUIDELINES = "\n".join(
    [
        "Guidelines for writing the strategy:",
        "1. Use only the commands and arguments of the grammar above; there are no "
        "if statements, variables or other constructs.",
        "2. Give commands to units inside for(Unit u){ ... } loops.",
        "3. Put the commands that matter most first: a unit obeys the first command "
        "that applies to it.",
        "4. Write out the whole strategy; never use `...` or leave parts for the "
        "reader to fill in.",
        "5. Keep it short: at most 12 commands.",
        "6. Put the strategy, and nothing else, between <strategy> and </strategy>, "
        f"for example <strategy>{_EXAMPLE}</strategy>.",
    ]
)

_PLAYER_NAMES = ("player 0", "player 1")


def check_microrts_map(map_name: str) -> str:
    """Return the shipped map's canonical name, or raise naming the shipped maps.

    Raises:
        TypeError: ``map_name`` is not a string.
        ValueError: no shipped map has that name.
    """
    from innatecoder.envs.microrts.maps import MAP_NAMES, load_map

    if not isinstance(map_name, str):
        raise TypeError(f"map name must be a string, got {map_name!r}")
    try:
        game_map = load_map(map_name)
    except ValueError:
        close = [m for m in MAP_NAMES if m.lower() == map_name.strip().lower()]
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ValueError(
            f"unknown MicroRTS map {map_name!r}{hint}; shipped maps: "
            f"{', '.join(MAP_NAMES)}"
        ) from None
    if game_map.name not in MAP_NAMES:
        raise ValueError(
            f"{map_name!r} is not a shipped map name; shipped maps: "
            f"{', '.join(MAP_NAMES)}"
        )
    return game_map.name


def _cells(points: list[tuple[int, int]], limit: int = 12) -> str:
    shown = ", ".join(f"({x}, {y})" for x, y in points[:limit])
    more = len(points) - limit
    return shown + (f" and {more} more" if more > 0 else "")


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "es" if word.endswith("s") else "s")


def describe_map(map_name: str) -> str:
    """Describe a shipped map from its file: size, walls, units, resources, positions."""
    from innatecoder.envs.microrts.maps import load_map

    game_map = load_map(check_microrts_map(map_name))
    w, h = game_map.width, game_map.height
    walls = sum(game_map.terrain)
    lines = [
        f"The map, {game_map.name}, is a grid {w} cells wide and {h} cells tall. "
        f"Positions are written (x, y): x counts columns from 0 on the left, y counts "
        f"rows from 0 at the top.",
        (
            f"{walls} of its cells are walls that no unit can enter."
            if walls
            else "It has no walls."
        ),
    ]
    for player in (0, 1):
        own = [u for u in game_map.units if u.player == player]
        counts = Counter(u.type_name for u in own)
        parts = []
        for kind in ("Base", "Barracks", "Worker", "Light", "Heavy", "Ranged"):
            where = [(u.x, u.y) for u in own if u.type_name == kind]
            if where:
                parts.append(
                    f"{_plural(counts[kind], kind)} at {_cells(where)}"
                    if kind != "Barracks"
                    else f"{counts[kind]} Barracks at {_cells(where)}"
                )
        units = "; ".join(parts) if parts else "no units"
        no_worker = "" if counts["Worker"] else " and no Worker"
        lines.append(
            f"{_PLAYER_NAMES[player].capitalize()} starts with "
            f"{game_map.banks[player]} resources{no_worker}: {units}."
        )
    resources = [u for u in game_map.units if u.type_name == "Resource"]
    total = sum(u.resources for u in resources)
    lines.append(
        f"There are {len(resources)} resource cells holding {total} resources in all, "
        f"at {_cells([(u.x, u.y) for u in resources])}."
    )
    bases = {
        p: [
            (u.x, u.y)
            for u in game_map.units
            if u.player == p and u.type_name == "Base"
        ]
        for p in (0, 1)
    }
    if bases[0] and bases[1]:
        (x0, y0), (x1, y1) = bases[0][0], bases[1][0]
        lines.append(
            f"The two first Bases are {abs(x0 - x1) + abs(y0 - y1)} steps apart "
            "(counting moves along rows and columns)."
        )
    return " ".join(lines[:2]) + "\n" + "\n".join(f"- {line}" for line in lines[2:])


def build_microrts_prompt(map_name: str) -> list[dict[str, str]]:
    """Build the chat messages that ask a model for one strategy on ``map_name``.

    Args:
        map_name: A shipped map (:data:`MICRORTS_MAPS` are the paper's four).

    Returns:
        A system and a user message, in the OpenAI chat-completions format.

    Raises:
        ValueError: ``map_name`` is not a shipped map (the message lists them).
    """
    user = "\n\n".join(
        [
            _GAME,
            describe_map(map_name),
            MICRORTS_GRAMMAR_TEXT,
            MICRORTS_COMMANDS_TEXT,
            "Write a strategy in this language that wins as many games as possible on "
            "this map, playing either side, against strong opponents.",
            MICRORTS_GUIDELINES,
        ]
    )
    return [
        {"role": "system", "content": MICRORTS_SYSTEM_MESSAGE},
        {"role": "user", "content": user},
    ]
