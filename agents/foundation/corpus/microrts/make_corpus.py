"""Write the hand-written MicroRTS corpus: ``<map>.jsonl`` beside this file, 120 each.

Run ``python -m innatecoder.agents.foundation.corpus.microrts.make_corpus`` to rewrite
the four files; the output is the same on every run (one seeded generator per map).

The strategies are ours, written as templates of the plans a player (or a model that
reads the prompt) would propose for each map: worker rushes, Light/Heavy/Ranged rushes
behind a Barracks, an economy that trains workers before an army, defence around the
base, expansion towards far resources, and priority tricks with nested loops. Each
template draws its numbers, directions and target rules from weighted choices that
depend on the map (a map with no starting worker trains one first; a map whose
resources lie far away builds a second Base), and each answer is written in one of the
styles model output comes in: one line or indented, ``;`` after commands, comments,
prose before or after, ``<strategy>`` tags, code fences, no wrapper at all. About one
answer in eight carries a mistake models make (a number outside the language's set, an
invented command, a lost brace, ``...``, Python syntax) or an ``if`` the guidelines
forbid, so the option loader sees realistic rejects. None was run in a game or tuned
to score.
"""

from __future__ import annotations

import json
import random
from dataclasses import dataclass
from pathlib import Path

from innatecoder.agents.foundation.microrts_prompts import (
    MICRORTS_MAPS,
    build_microrts_prompt,
)
from innatecoder.agents.foundation.recording import prompt_id

__all__ = ["ANSWERS_PER_MAP", "MapTraits", "write_corpus", "corpus_answers"]

#: Answers written per map.
ANSWERS_PER_MAP = 120
_HERE = Path(__file__).resolve().parent
_TIMESTAMP = "2026-12-16T00:00:00Z"
_METHOD = (
    "written by the innatecoder project from strategy templates per map "
    "(make_corpus.py); not model output; not tuned"
)

Item = str | tuple  # a command's text, or ("for", [items])


@dataclass(frozen=True)
class MapTraits:
    """What a strategy writer would read off the prompt's map description."""

    starts_with_worker: bool
    far_resources: bool
    large: bool
    note: str


_TRAITS: dict[str, MapTraits] = {
    "NoWhereToRun9x8": MapTraits(
        False,
        False,
        False,
        "The column of resources at x = 4 walls the two bases off from each other, "
        "so the first job is to train workers and mine a way through.",
    ),
    "basesWorkers24x24": MapTraits(
        True,
        False,
        False,
        "Each base has resources in its corner and one worker, and the bases are "
        "far apart on an open map.",
    ),
    "BWDistantResources32x32": MapTraits(
        True,
        True,
        False,
        "The resources are far from both bases, in the corners, so a second Base "
        "near them saves long trips.",
    ),
    "BloodBath64x64": MapTraits(
        False,
        False,
        True,
        "The map is huge, with walls, and the bases start with no worker and only "
        "5 resources, so the economy comes first and the army has a long way to go.",
    ),
}

_OPS = ["Closest"] * 5 + [
    "Weakest",
    "Strongest",
    "LessHealthy",
    "MostHealthy",
    "Farthest",
]
_DIRS = ["EnemyDir"] * 4 + ["Right", "Left", "Up", "Down"]
_SOLDIERS = ["Light", "Heavy", "Ranged"]


class _Writer:
    """Draws one strategy's parameters for one map."""

    def __init__(self, rng: random.Random, traits: MapTraits) -> None:
        self.rng = rng
        self.t = traits

    def pick(self, seq: list) -> object:
        return self.rng.choice(seq)

    def op(self) -> str:
        return str(self.pick(_OPS))

    def d(self) -> str:
        return str(self.pick(_DIRS))

    def n(self, lo: int, hi: int) -> int:
        values = [v for v in (*range(10), 10, 15, 20, 25, 50, 100) if lo <= v <= hi]
        return int(self.pick(values))

    def workers(self, lo: int, hi: int) -> str:
        return f"u.train(Worker,{self.d()},{self.n(lo, hi)})"

    def harvest(self, lo: int, hi: int) -> str:
        return f"u.harvest({self.n(lo, hi)})"

    def attack(self) -> str:
        if self.rng.random() < 0.2:
            return f"u.moveToUnit(Enemy,{self.op()})"
        return f"u.attack({self.op()})"

    def barracks(self, hi: int = 2) -> str:
        return f"u.build(Barracks,{self.d()},{self.n(1, hi)})"

    def soldier(self, kind: str, lo: int = 2, hi: int = 20) -> str:
        return f"u.train({kind},{self.pick(['EnemyDir', 'EnemyDir', self.d()])},{self.n(lo, hi)})"

    def maybe_guard(self, body: list[Item]) -> list[Item]:
        """Put attackIfInRange first in some answers (fight back while working)."""
        if self.rng.random() < 0.35:
            return ["u.attackIfInRange()", *body]
        return body


def _worker_rush(w: _Writer) -> tuple[list[Item], str]:
    body: list[Item] = [
        w.workers(4, 25 if not w.t.large else 10),
        w.harvest(1, 2),
        w.attack(),
    ]
    if w.rng.random() < 0.4:
        return [("for", w.maybe_guard(body))], "worker rush"
    return [
        ("for", [w.harvest(1, 2), w.workers(3, 20)]),
        ("for", w.maybe_guard([w.attack()])),
    ], "worker rush"


def _soldier_rush(w: _Writer, kind: str) -> tuple[list[Item], str]:
    eco: list[Item] = [w.harvest(1, 3)]
    if not w.t.starts_with_worker or w.rng.random() < 0.7:
        eco.append(w.workers(1, 4))
    body = [*eco, w.barracks(1), w.soldier(kind), w.attack()]
    if w.rng.random() < 0.5:
        return [("for", w.maybe_guard(body))], f"{kind} rush"
    return [
        ("for", eco + [w.barracks(1)]),
        ("for", [w.soldier(kind), *w.maybe_guard([w.attack()])]),
    ], f"{kind} rush"


def _economy_army(w: _Writer) -> tuple[list[Item], str]:
    first, second = w.rng.sample(_SOLDIERS, 2)
    eco: list[Item] = [w.harvest(2, 5), w.workers(4, 9), w.barracks(2)]
    army: list[Item] = [w.soldier(first, 3, 25)]
    if w.rng.random() < 0.6:
        army.append(w.soldier(second, 2, 15))
    if w.t.far_resources and w.rng.random() < 0.5:
        eco.insert(0, f"u.build(Base,{w.d()},2)")
    return [("for", eco + army + w.maybe_guard([w.attack()]))], "economy then army"


def _defend(w: _Writer) -> tuple[list[Item], str]:
    kind = str(w.pick(_SOLDIERS))
    fallback = str(
        w.pick(
            [
                "u.moveToUnit(Ally,Closest)",
                "u.moveAway()",
                "u.moveToUnit(Ally,Strongest)",
            ]
        )
    )
    items: list[Item] = [
        ("for", [w.harvest(1, 3), w.workers(2, 5), w.barracks(1)]),
        ("for", ["u.attackIfInRange()", w.soldier(kind, 3, 10)]),
    ]
    if w.rng.random() < 0.5:
        items.append(("for", [fallback]))
        why = "defend the base"
    else:
        items.append(("for", [w.attack()]))
        why = "defend, then counter-attack"
    return items, why


def _expand(w: _Writer) -> tuple[list[Item], str]:
    eco: list[Item] = [
        w.workers(3, 8),
        f"u.build(Base,{w.d()},{w.n(2, 3)})",
        w.harvest(2, 6),
        w.barracks(1),
    ]
    return [
        ("for", eco),
        ("for", [w.soldier(str(w.pick(_SOLDIERS)), 2, 20), w.attack()]),
    ], "expand to more resources"


def _nested(w: _Writer) -> tuple[list[Item], str]:
    kind = str(w.pick(_SOLDIERS))
    inner: list[Item] = [("for", [w.harvest(1, 3)])]
    body: list[Item] = [
        *inner,
        w.workers(2, 6),
        w.barracks(1),
        w.soldier(kind, 2, 15),
        w.attack(),
    ]
    return [("for", body)], "harvesters first (nested loop)"


def _all_in(w: _Writer) -> tuple[list[Item], str]:
    kinds = w.rng.sample(_SOLDIERS, 3)
    body: list[Item] = [
        w.harvest(1, 4),
        w.workers(1, 5),
        w.barracks(3),
        *(w.soldier(k, 1, 50) for k in kinds),
        "u.attackIfInRange()",
        w.attack(),
    ]
    return [("for", body)], "every soldier type"


_FAMILIES = [
    (_worker_rush, 4),
    (lambda w: _soldier_rush(w, "Light"), 4),
    (lambda w: _soldier_rush(w, "Heavy"), 2),
    (lambda w: _soldier_rush(w, "Ranged"), 3),
    (_economy_army, 4),
    (_defend, 2),
    (_expand, 1),
    (_nested, 2),
    (_all_in, 1),
]

_PROSE = {
    "worker rush": [
        "Workers are cheap and come out fast, so flood the enemy with them.",
        "A worker rush: keep one or two harvesting and send every other worker at the "
        "enemy.",
        "Strategy: mass workers and attack early before the opponent has an army.",
    ],
    "rush": [
        "Build one Barracks as soon as possible and pump {kind} units at the enemy.",
        "A {kind} rush: a small economy, one Barracks, then every {kind} attacks.",
        "{kind} units win the early fights here; the workers only feed the Barracks.",
    ],
    "economy then army": [
        "First grow the economy, then build Barracks and a mixed army.",
        "More workers mean more resources; the army comes once the Barracks stand.",
    ],
    "defend the base": [
        "Play defensively: soldiers stay near the base and hit anything that comes "
        "in range.",
    ],
    "defend, then counter-attack": [
        "Hold the base first, then attack with everything that is not needed at home.",
    ],
    "expand to more resources": [
        "Expand: a second Base near the resources, then an army.",
        "Building another Base shortens the trips of the harvesters.",
    ],
    "harvesters first (nested loop)": [
        "The inner loop gives harvesting priority over every other command, so the "
        "economy never stops.",
    ],
    "every soldier type": [
        "Train every soldier type and attack with all of them.",
    ],
}


def _render(items: list[Item], style: str, rng: random.Random, depth: int = 0) -> str:
    sep = ";" if style == "semicolon" else ""
    if style == "line":
        parts = [
            it
            if isinstance(it, str)
            else f"for(Unit u){{{_render(it[1], style, rng)}}}"
            for it in items
        ]
        return " ".join(parts)
    pad = "    " * depth
    lines: list[str] = []
    for it in items:
        if isinstance(it, str):
            comment = ""
            if style == "comments" and rng.random() < 0.5:
                comment = "  // " + _comment(it)
            lines.append(f"{pad}{it}{sep}{comment}")
        else:
            lines.append(f"{pad}for(Unit u) {{")
            lines.append(_render(it[1], style, rng, depth + 1))
            lines.append(f"{pad}}}")
    return "\n".join(lines)


def _comment(command: str) -> str:
    name = command.split("(", 1)[0].removeprefix("u.")
    return {
        "train": "train units",
        "harvest": "gather resources",
        "build": "build",
        "attack": "go for the enemy",
        "attackIfInRange": "fight back",
        "moveToUnit": "move",
        "moveAway": "retreat",
    }.get(name, name)


def _mistake(items: list[Item], kind: str, rng: random.Random) -> list[Item]:
    """A copy of ``items`` with one mistake of the kind a model makes."""

    def edit(item_list: list[Item], change) -> list[Item]:
        out: list[Item] = []
        done = False
        for it in item_list:
            if not done and isinstance(it, str):
                new = change(it)
                if new is not None:
                    out.append(new)
                    done = True
                    continue
            if not done and isinstance(it, tuple):
                inner = edit(it[1], change)
                done = inner != it[1]
                out.append(("for", inner))
                continue
            out.append(it)
        return out

    if kind == "number":
        bad = str(rng.choice([12, 30, 40, 200, 11]))

        def change(c: str) -> str | None:
            if c.startswith(("u.train", "u.harvest", "u.build")):
                head, _, _ = c.rstrip(")").rpartition(",") if "," in c else (c, "", "")
                if "," in c:
                    return f"{head},{bad})"
                return f"u.harvest({bad})"
            return None

        return edit(items, change)
    if kind == "invented":
        extra = rng.choice(
            ["u.gather(2)", "u.patrol(Enemy)", "u.scout()", "u.defend()"]
        )
        return [*items[:-1], ("for", [extra]), *items[-1:]]
    if kind == "if":
        cond = rng.choice(
            [
                "HasNumberOfUnits(Worker,4)",
                "OpponentHasNumberOfUnits(Light,2)",
                "u.HasUnitWithinDistanceFromOpponent(5)",
            ]
        )
        return [("for", [f"if({cond}) then {{u.attack(Closest)}}"])] + items
    return items


def _wrap(program: str, prose: str, note: str, rng: random.Random) -> str:
    form = rng.choices(
        ["tags", "prose-tags", "fence", "plain", "tags-after"],
        weights=[5, 4, 2, 1, 2],
    )[0]
    if form == "tags":
        return f"<strategy>\n{program}\n</strategy>"
    if form == "prose-tags":
        return f"{prose}\n\n<strategy>\n{program}\n</strategy>"
    if form == "fence":
        lang = rng.choice(["", "java", "text", "cpp"])
        return f"{prose} {note}\n\n```{lang}\n{program}\n```"
    if form == "plain":
        return program
    return f"<strategy>{program}</strategy>\n\nWhy: {prose} {note}"


def corpus_answers(map_name: str) -> list[tuple[str, str]]:
    """The ``(strategy family, answer text)`` pairs of one map, in file order."""
    traits = _TRAITS[map_name]
    rng = random.Random(f"innatecoder-microrts-corpus:{map_name}")
    families, weights = zip(*_FAMILIES, strict=True)
    answers: list[tuple[str, str]] = []
    for _ in range(ANSWERS_PER_MAP):
        items, family = rng.choices(families, weights=weights)[0](_Writer(rng, traits))
        style = rng.choices(["line", "indent", "semicolon", "comments"], [3, 4, 2, 2])[
            0
        ]
        roll = rng.random()
        broken = ""
        for limit, mistake in ((0.04, "number"), (0.08, "invented"), (0.12, "if")):
            if limit - 0.04 <= roll < limit:
                items = _mistake(items, mistake, rng)
                broken = mistake
        program = _render(items, style, rng)
        if 0.12 <= roll < 0.14:
            program = program[: program.rstrip().rfind("}")]  # a lost brace
            broken = "brace"
        elif 0.14 <= roll < 0.155:
            lines = program.split("\n")
            lines.insert(len(lines) // 2 + 1, "    ...")
            program = "\n".join(lines) if len(lines) > 2 else program + " ..."
            broken = "dots"
        elif 0.155 <= roll < 0.165:
            program = "for u in units:\n    u.harvest(2)\n    u.attack(Closest)"
            broken = "python"
        key = "rush" if family.endswith(" rush") and family != "worker rush" else family
        kind = family.split()[0]
        prose = str(rng.choice(_PROSE[key])).format(kind=kind)
        answers.append(
            (
                family + (f" ({broken})" if broken else ""),
                _wrap(program, prose, traits.note, rng),
            )
        )
    return answers


def write_corpus(folder: Path = _HERE) -> list[Path]:
    """Write ``<map>.jsonl`` for the paper's four maps into ``folder``."""
    paths = []
    for map_name in MICRORTS_MAPS:
        messages = build_microrts_prompt(map_name)
        pid = prompt_id(messages)
        lines = [
            {
                "type": "prompt",
                "format": 1,
                "prompt_id": pid,
                "task": map_name,
                "messages": messages,
            }
        ]
        for call, (family, text) in enumerate(corpus_answers(map_name)):
            lines.append(
                {
                    "type": "answer",
                    "prompt_id": pid,
                    "task": map_name,
                    "source": "hand-written",
                    "call": call,
                    "choice": 0,
                    "timestamp": _TIMESTAMP,
                    "params": {
                        "backend": "none",
                        "author": "innatecoder project",
                        "method": _METHOD,
                        "strategy": family,
                    },
                    "answer": text,
                }
            )
        path = folder / f"{map_name}.jsonl"
        path.write_text(
            "".join(json.dumps(line, ensure_ascii=False) + "\n" for line in lines),
            encoding="utf-8",
        )
        paths.append(path)
    return paths


if __name__ == "__main__":
    for written in write_corpus():
        print(written)
