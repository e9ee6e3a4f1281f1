"""Prompts that ask a foundation model for Karel programs, one per task and variant.

The wording is this project's own; what each prompt gives follows the InnateCoder
paper: the task's description (a "more information" variant with the grid, start state
and reward rules, and a "less information" variant with the goal alone), the Karel
DSL's grammar in the brace syntax with a short explanation of every symbol, and the
writing guidelines (at most 8 lines, start with ``run``, no ``...``, the answer inside
``<program></program>``).

Example:
    >>> messages = build_prompt("Seeder", variant="less")
    >>> [m["role"] for m in messages]
    ['system', 'user']
    >>> "<program>" in messages[-1]["content"]
    True
"""

from __future__ import annotations

from typing import Literal

from innatecoder.envs.karel import PAPER_TASKS

__all__ = [
    "TASKS",
    "VARIANTS",
    "Variant",
    "SYSTEM_MESSAGE",
    "GRAMMAR",
    "GUIDELINES",
    "TASK_DESCRIPTIONS",
    "task_description",
    "build_prompt",
    "check_task",
    "check_variant",
]

Variant = Literal["more", "less"]

#: The ten Karel tasks of the InnateCoder paper, in the paper's order.
TASKS: tuple[str, ...] = PAPER_TASKS

#: Prompt variants: ``more`` explains the task in detail, ``less`` gives only the goal.
VARIANTS: tuple[str, ...] = ("more", "less")


def _flow(text: str) -> str:
    """Join a wrapped source paragraph into one line of prose."""
    return " ".join(text.split())


SYSTEM_MESSAGE = _flow(
    """
    You are an expert programmer who writes short programs for Karel the Robot in a
    small domain-specific language. You answer with one program that follows the
    grammar and the guidelines you are given.
    """
)

_WORLD = _flow(
    """
    Karel lives on a rectangular grid of cells. The outer border of the grid is made of
    walls, and some tasks add walls inside. Each cell holds between 0 and 10 markers.
    Karel stands on one cell and faces North, East, South or West.
    """
)

_CFG = """\
    Program    p := run { s }
    Statement  s := WHILE (b) { s } | REPEAT R=n { s } | IF (b) { s }
                  | IF (b) { s } ELSE { s } | s s | a
    Condition  b := h | not (h)
    Perception h := frontIsClear | leftIsClear | rightIsClear
                  | markersPresent | noMarkersPresent
    Number     n := an integer from 0 to 19
    Action     a := move | turnLeft | turnRight | pickMarker | putMarker"""

_SYMBOLS: tuple[tuple[str, str], ...] = (
    (
        "p, Program, run { s }",
        "the whole policy, the statement s under the name run. It runs once, from "
        "top to bottom; it does not start again when it reaches the end, and the "
        "episode ends then.",
    ),
    ("s, Statement", "something Karel does."),
    (
        "WHILE (b) { s }",
        "runs s again and again for as long as condition b holds when it is checked.",
    ),
    ("REPEAT R=n { s }", "runs s exactly n times (R=0 skips it)."),
    ("IF (b) { s }", "runs s once if b holds, otherwise does nothing."),
    ("IF (b) { s } ELSE { s2 }", "runs s if b holds, otherwise runs s2."),
    ("s s", "two statements written one after the other run in that order."),
    ("b, Condition", "a perception h, or its negation."),
    ("not (h)", "holds exactly when the perception h does not."),
    ("h, Perception", "a test of the cell Karel is on or of the cells around it."),
    (
        "frontIsClear / leftIsClear / rightIsClear",
        "the cell ahead of Karel / to its left / to its right is inside the grid and "
        "is not a wall.",
    ),
    ("markersPresent", "the cell Karel stands on holds at least one marker."),
    ("noMarkersPresent", "the cell Karel stands on holds no marker."),
    ("n, Number", "how many times a REPEAT runs, an integer from 0 to 19."),
    ("a, Action", "one step of Karel in the world."),
    (
        "move",
        "go one cell forward. Moving into a wall is a crash and ends the episode.",
    ),
    ("turnLeft / turnRight", "turn 90 degrees to the left / right without moving."),
    (
        "pickMarker",
        "take one marker from the current cell. Doing it on an empty cell is a crash.",
    ),
    (
        "putMarker",
        "put one marker on the current cell. Putting an 11th marker on a cell is a "
        "crash.",
    ),
)

_EXAMPLE = (
    "run { WHILE (frontIsClear) { move } IF (not (markersPresent)) { putMarker } "
    "ELSE { turnLeft } REPEAT R=3 { turnRight } }"
)

#: The Karel DSL: the world, its grammar in the brace syntax, every symbol explained.
GRAMMAR = "\n".join(
    [
        _WORLD,
        "",
        "The Karel language is given by this context-free grammar:",
        "",
        _CFG,
        "",
        "What each symbol means:",
        *(f"- {symbol}: {meaning}" for symbol, meaning in _SYMBOLS),
        "",
        "A program may make at most 10000 actions and perceptions in total; after "
        "that it is stopped.",
        "Example of a program in this language:",
        "",
        f"    {_EXAMPLE}",
    ]
)

#: The paper's writing guidelines, in this project's words.
GUIDELINES = "\n".join(
    [
        "Guidelines for writing the program:",
        "1. Write at most 8 lines of code.",
        "2. The program must start with `run`.",
        "3. Write out every statement; never use `...` or leave parts for the reader "
        "to fill in.",
        "4. Use only the symbols of the grammar above.",
        "5. Put the program, and nothing else, between <program> and </program>, for "
        "example <program>run { move }</program>.",
    ]
)

#: Per task, the "more information" and the "less information" description.
TASK_DESCRIPTIONS: dict[str, dict[str, str]] = {
    "StairClimberSparse": {
        "more": _flow(
            """
            The grid is 12 by 12 cells. Inside it, walls form a staircase that climbs
            from the bottom-left towards the top-right: each step is one cell higher
            and one cell further East than the one before. Karel starts on one of the
            steps, facing East, and a single marker lies on a step higher up the
            staircase. Karel must climb the stairs until it stands on the marker. The
            reward is sparse: Karel gets 1 when it reaches the marker, and the episode
            ends then. If Karel leaves the staircase (any cell that is not a step or
            the cell right above a step), it gets -1 and the episode ends. Every other
            action gives 0.
            """
        ),
        "less": _flow(
            """
            Karel must climb a staircase to reach the marker on it.
            """
        ),
    },
    "MazeSparse": {
        "more": _flow(
            """
            The grid is 12 by 12 cells and is filled with a randomly generated maze:
            corridors one cell wide separated by walls, with exactly one path between
            any two cells. Karel starts in the bottom-left corner of the maze, facing
            East. One marker lies somewhere in the maze. Karel must find the marker
            and stand on it. The reward is sparse: 1 when Karel reaches the marker
            cell, and the episode ends then; 0 for every other action. The maze, and
            the place of the marker, change from one episode to the next.
            """
        ),
        "less": _flow(
            """
            Karel must find its way through a maze to the cell that holds a marker.
            """
        ),
    },
    "TopOff": {
        "more": _flow(
            """
            The grid is 12 by 12 cells with walls only on the border. Karel starts on
            the bottom row, in the leftmost cell, facing East. Some cells of the
            bottom row (to the right of Karel) hold one marker each; which cells, and
            how many, change from one episode to the next. Karel must top off every
            one of those cells by putting one more marker on it, so that each holds
            exactly two markers. For each cell brought to two markers Karel gets 1/k,
            where k is the number of cells that had a marker at the start. Putting a
            marker on any other cell, or a third marker on a cell, gives -1 and ends
            the episode, and so does emptying one of the marked cells. The episode
            ends when every marked cell holds two markers.
            """
        ),
        "less": _flow(
            """
            Karel must put one more marker on every cell of the bottom row that
            already holds a marker.
            """
        ),
    },
    "FourCorners": {
        "more": _flow(
            """
            The grid is 12 by 12 cells with walls only on the border, and there are no
            markers. Karel starts on the bottom row, away from the corners, facing
            East. Karel must put exactly one marker on each of the four corner cells
            of the room (the cells inside the border wall that touch two walls). Each
            corner that gets its marker gives 0.25. Putting a marker on any cell that
            is not a corner, or a second marker on a corner, gives -1 and ends the
            episode. The episode ends when all four corners hold a marker.
            """
        ),
        "less": _flow(
            """
            Karel must put a marker in each of the four corners of the room.
            """
        ),
    },
    "Harvester": {
        "more": _flow(
            """
            The grid is 8 by 8 cells with walls only on the border, so the room is 6
            by 6 cells. At the start every one of the 36 cells of the room holds one
            marker. Karel starts on the bottom row, facing East. Karel must pick up
            every marker. Each marker picked up gives 1/36. Putting a marker down
            gives -1 and ends the episode. The episode ends when no marker is left.
            """
        ),
        "less": _flow(
            """
            Karel must pick up every marker in the room; every cell holds one.
            """
        ),
    },
    "CleanHouse": {
        "more": _flow(
            """
            The grid is 14 rows by 22 columns and looks like an apartment: several
            rooms and corridors separated by inner walls. Karel starts near the top of
            the apartment, facing South. Eleven markers (pieces of garbage) lie on
            cells that touch a wall, spread over the rooms; their places change from
            one episode to the next. Karel must walk through the apartment and pick up
            every marker. Each marker picked up gives 1/11. Putting a marker down
            gives -1 and ends the episode. The episode ends when no marker is left.
            """
        ),
        "less": _flow(
            """
            Karel must clean an apartment by picking up every marker in its rooms.
            """
        ),
    },
    "DoorKey": {
        "more": _flow(
            """
            The grid is 8 by 8 cells. A wall running from North to South splits the
            room into a left part and a right part. Karel starts in the left part,
            facing East. One marker in the left part is the key; one marker in the
            right part marks the target. When Karel picks up the key, a door of two
            cells opens in the dividing wall and Karel gets 0.5. Karel must then go
            through the door into the right part and put a marker on the target cell,
            so that it holds two markers; that gives 0.5 and ends the episode. Putting
            a marker anywhere else, or picking up the target marker, gives -1 and ends
            the episode. The places of Karel, the key and the target change from one
            episode to the next.
            """
        ),
        "less": _flow(
            """
            Karel must pick up the key marker in the left room to open a door, then
            put a marker on the target marker in the right room.
            """
        ),
    },
    "OneStroke": {
        "more": _flow(
            """
            The grid is 8 by 8 cells with walls only on the border, so the room is 6
            by 6 cells, with no markers. Karel starts on some cell of the room, facing
            East. Every time Karel moves, the cell it has just left turns into a wall,
            so Karel can never go back to a cell it has been on. Karel must visit as
            many cells as it can, as if drawing a line through the room without
            lifting the pen. Each new cell Karel moves onto gives 1/36. Moving into a
            wall (including the cells Karel has already left) is a crash and ends the
            episode.
            """
        ),
        "less": _flow(
            """
            Karel must visit every cell of the room in one stroke; every cell it
            leaves becomes a wall.
            """
        ),
    },
    "Seeder": {
        "more": _flow(
            """
            The grid is 8 by 8 cells with walls only on the border, so the room is 6
            by 6 cells, with no markers. Karel starts on some cell of the room, facing
            East. Karel must put exactly one marker on every one of the 36 cells. Each
            cell that receives its first marker gives 1/36. Putting a second marker on
            a cell, or picking a marker up, gives -1 and ends the episode. The episode
            ends when all 36 cells hold one marker.
            """
        ),
        "less": _flow(
            """
            Karel must put one marker on every cell of the room.
            """
        ),
    },
    "Snake": {
        "more": _flow(
            """
            The grid is 8 by 8 cells with walls only on the border. Karel is the head
            of a snake whose body, two cells long at the start, follows the head and
            is drawn as markers. One marker elsewhere in the room is the food. When
            the head moves onto the food, Karel gets 1/20, the body grows one cell
            longer, and new food appears on a random cell. If the head moves onto the
            snake's own body, Karel gets -1 and the episode ends; moving into a wall
            is a crash. The episode ends after the snake has eaten 20 times.
            """
        ),
        "less": _flow(
            """
            Karel plays the game Snake: it must eat as much food as it can without
            running into its own body.
            """
        ),
    },
}


def check_task(task: str) -> str:
    """Return ``task`` if it names one of the ten paper tasks; else raise."""
    if not isinstance(task, str):
        raise TypeError(f"task must be a string, got {task!r}")
    if task not in TASK_DESCRIPTIONS:
        close = [t for t in TASKS if t.lower() == task.strip().lower()]
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ValueError(
            f"unknown Karel task {task!r}{hint}; expected one of {', '.join(TASKS)}"
        )
    return task


def check_variant(variant: str) -> Variant:
    """Return ``variant`` if it is ``"more"`` or ``"less"``; else raise ValueError."""
    if variant not in VARIANTS:
        raise ValueError(
            f"unknown prompt variant {variant!r}; expected 'more' or 'less'"
        )
    return variant  # type: ignore[return-value]


def task_description(task: str, variant: str = "more") -> str:
    """Describe ``task`` with the detail of ``variant`` (more or less information)."""
    return TASK_DESCRIPTIONS[check_task(task)][check_variant(variant)]


def build_prompt(task: str, variant: str = "more") -> list[dict[str, str]]:
    """Build the chat messages that ask a model for one program solving ``task``.

    Args:
        task: One of :data:`TASKS`.
        variant: ``"more"`` for the detailed description, ``"less"`` for the goal.

    Returns:
        A system and a user message, in the OpenAI chat-completions format.
    """
    description = task_description(task, variant)
    user = "\n\n".join(
        [
            GRAMMAR,
            f"Task ({task}): {description}",
            "Write a program in the Karel language that solves this task as well as "
            "possible.",
            GUIDELINES,
        ]
    )
    return [
        {"role": "system", "content": SYSTEM_MESSAGE},
        {"role": "user", "content": user},
    ]
