"""After a MicroRTS sweep: the efficiency experiment, the rush-bot tournament, tables, plots.

**Efficiency** (the InnateCoder paper's MicroRTS figure): for every map, system and
seed, the policy the run had output after ``g`` games (the ``best_program`` of the last
curve row with at most ``g`` games; the empty program before the first row) plays the
*final* policies of every system of the same seed, itself included, once from each
side; its winning rate at ``g`` is the mean score (win 1, draw 0.5, loss 0) over those
games, then averaged over seeds. **Tournament**: each final policy plays WorkerRush,
LightRush, HeavyRush and RangedRush on its map from both sides.

A curve row's output is a program's text, or ``policy:FILE`` for an agent whose
output is a saved network (PPO: :mod:`innatecoder.agents.gridnet_ppo.rts_agent`),
the file relative to the run's folder; such a policy plays every game of both
experiments under the same rules as a program (``GridnetBot``, sampling seeded 0).

Every game's result is appended to ``DIR/games/<map>.jsonl`` as it is played (keyed by
the two players' texts), so a rerun plays only the games still missing, and two
identical pairs are played once. Games run in a process pool with ``workers > 1``.
"""

from __future__ import annotations

import json
import math
import multiprocessing
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from innatecoder.agents.harness.microrts_games import RUSH_BOTS
from innatecoder.agents.harness.runs import read_curve_csv, run_files_damage

__all__ = [
    "EMPTY_PROGRAM",
    "MicroRTSRun",
    "GameTable",
    "EfficiencyResult",
    "default_checkpoints",
    "load_microrts_runs",
    "program_at",
    "run_experiments",
    "run_player",
    "write_microrts_report",
]

#: The stored form of the empty program: a run's output before its first curve row.
EMPTY_PROGRAM = "S;Empty"

#: ``("program", text)``, ``("policy", file)`` (relative to the output folder) or
#: ``("bot", name)``.
Player = tuple[str, str]


@dataclass(frozen=True)
class MicroRTSRun:
    """A finished MicroRTS run: its output program after each number of games."""

    map_name: str
    agent: str
    seed: int
    games: tuple[int, ...]
    programs: tuple[str, ...]

    @property
    def final_program(self) -> str:
        """The run's output program."""
        return self.programs[-1] if self.programs else EMPTY_PROGRAM


def program_at(run: MicroRTSRun, games: float) -> str:
    """The run's output after ``games`` games (the empty program before its first row)."""
    chosen = EMPTY_PROGRAM
    for g, program in zip(run.games, run.programs, strict=True):
        if g > games:
            break
        chosen = program or EMPTY_PROGRAM
    return chosen


def default_checkpoints(games: float, count: int = 8) -> list[int]:
    """``count`` checkpoints spread evenly up to ``games`` (the last is ``games``)."""
    total = int(games)
    points = sorted({max(1, round(total * (i + 1) / count)) for i in range(count)})
    return points


def load_microrts_runs(
    out_dir: str | Path, maps: Sequence[str], agents: Sequence[str]
) -> dict[tuple[str, str, int], MicroRTSRun]:
    """The finished, undamaged runs under ``DIR/runs/<map>/<agent>/``."""
    runs: dict[tuple[str, str, int], MicroRTSRun] = {}
    for map_name in maps:
        for agent in agents:
            folder = Path(out_dir) / "runs" / map_name / agent
            for meta in sorted(folder.glob("seed_*.json")):
                csv_path = meta.with_suffix(".csv")
                if run_files_damage(csv_path, meta) is not None:
                    continue
                seed = int(meta.stem.removeprefix("seed_"))
                rows = read_curve_csv(csv_path)
                runs[map_name, agent, seed] = MicroRTSRun(
                    map_name,
                    agent,
                    seed,
                    tuple(int(r["episodes"]) for r in rows),
                    tuple(str(r["best_program"]) for r in rows),
                )
    return runs


def run_player(run: MicroRTSRun, text: str) -> Player:
    """The player a run's output text stands for (see the module docstring)."""
    from innatecoder.agents.harness.microrts_games import POLICY_PREFIX

    if not text.startswith(POLICY_PREFIX):
        return ("program", text)
    file = Path(text[len(POLICY_PREFIX) :])
    if not file.is_absolute():
        file = Path("runs") / run.map_name / run.agent / file
    return ("policy", file.as_posix())


def _key(a: Player, b: Player) -> str:
    return json.dumps([list(a), list(b)], ensure_ascii=False)


def _play_pair(
    map_name: str,
    a: Player,
    b: Player,
    root: str = ".",
    max_cycles: int | None = None,
) -> float:
    """Score of A against B over two games, one from each side (a worker's job).

    ``root`` is the output folder that policy players' files are relative to.
    """
    from innatecoder.agents.harness.microrts_games import (
        make_player,
        parse_strategy,
        policy_bot,
        read_policy_file,
        score_both_sides,
        single_thread_torch,
        strategy_bot,
    )

    def maker(p: Player) -> Any:
        kind, text = p
        if kind == "bot":
            return lambda: make_player(text)
        if kind == "policy":
            policy = read_policy_file(Path(root) / text)
            return lambda: policy_bot(policy, seed=0)
        node = parse_strategy(text)
        return lambda: strategy_bot(node)

    # the players first: in a fresh worker, reading a policy file is what loads torch,
    # and single_thread_torch leaves torch alone while it is not loaded
    make_a, make_b = maker(a), maker(b)
    with single_thread_torch():
        return score_both_sides(map_name, make_a, make_b, max_cycles=max_cycles)


class GameTable:
    """Scores of player pairs on one map, kept in a JSONL file as they are played.

    Args:
        path: The JSONL file.
        map_name: The map of every game.
        root: The folder that policy players' files are relative to.
        max_cycles: The games' draw limit (``None``: the map's).
    """

    def __init__(
        self,
        path: Path,
        map_name: str,
        root: str | Path = ".",
        max_cycles: int | None = None,
    ) -> None:
        self.path = path
        self.map_name = map_name
        self.root = str(root)
        self.max_cycles = max_cycles
        self.scores: dict[str, float] = {}
        if path.is_file():
            text = path.read_text(encoding="utf-8")
            if text and not text.endswith("\n"):  # cut mid-write: drop the piece
                text = text[: text.rfind("\n") + 1]
                path.write_text(text, encoding="utf-8")
            for line in text.splitlines():
                try:
                    record = json.loads(line)
                    self.scores[record["key"]] = float(record["score"])
                except (ValueError, KeyError, TypeError):
                    continue  # a line cut off by an interrupted run: replayed

    def get(self, a: Player, b: Player) -> float | None:
        """A's score against B, if played (a pair of learned policies in one order)."""
        score = self.scores.get(_key(a, b))
        if score is None and a[0] != "bot" and b[0] != "bot":
            other = self.scores.get(_key(b, a))
            score = None if other is None else 1.0 - other
        return score

    def missing(
        self, pairs: Iterable[tuple[Player, Player]]
    ) -> list[tuple[Player, Player]]:
        """The distinct pairs not played yet."""
        todo: dict[str, tuple[Player, Player]] = {}
        for a, b in pairs:
            if self.get(a, b) is None and _key(b, a) not in todo:
                todo.setdefault(_key(a, b), (a, b))
        return list(todo.values())

    def add(self, a: Player, b: Player, score: float) -> None:
        """Record and append one result."""
        self.scores[_key(a, b)] = score
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self.path.open("a", encoding="utf-8") as f:
            f.write(json.dumps({"key": _key(a, b), "score": score}) + "\n")

    def _play_one(self, a: Player, b: Player) -> float:
        return _play_pair(self.map_name, a, b, self.root, self.max_cycles)

    def play(
        self,
        pairs: Sequence[tuple[Player, Player]],
        workers: int = 1,
        progress: bool = True,
        desc: str = "games",
    ) -> int:
        """Play the missing pairs (in a pool with ``workers > 1``); return how many."""
        from tqdm.auto import tqdm

        todo = self.missing(pairs)
        if not todo:
            return 0
        bar = tqdm(
            total=2 * len(todo),
            desc=f"{desc} {self.map_name}",
            unit="game",
            disable=not progress,
            dynamic_ncols=True,
        )
        try:
            if workers <= 1 or len(todo) == 1:
                for a, b in todo:
                    self.add(a, b, self._play_one(a, b))
                    bar.update(2)
            else:
                context = multiprocessing.get_context("forkserver")
                with ProcessPoolExecutor(workers, mp_context=context) as pool:
                    futures = {
                        pool.submit(
                            _play_pair,
                            self.map_name,
                            a,
                            b,
                            self.root,
                            self.max_cycles,
                        ): (a, b)
                        for a, b in todo
                    }
                    for fut in as_completed(futures):
                        a, b = futures[fut]
                        self.add(a, b, fut.result())
                        bar.update(2)
        finally:
            bar.close()
        return len(todo)


@dataclass(frozen=True)
class EfficiencyResult:
    """What the two experiments measured on one map.

    Attributes:
        map_name: The map.
        checkpoints: Games played at which each system's policy was taken.
        rates: ``rates[agent][i]``: per-seed winning rates at ``checkpoints[i]``.
        head_to_head: ``head_to_head[a][b]``: per-seed scores of a's final policy
            against b's final policy.
        tournament: ``tournament[agent][bot]``: per-seed scores of the final policy.
        seeds: The seeds every system finished.
    """

    map_name: str
    checkpoints: tuple[int, ...]
    rates: dict[str, list[list[float]]]
    head_to_head: dict[str, dict[str, list[float]]]
    tournament: dict[str, dict[str, list[float]]]
    seeds: tuple[int, ...]


def run_experiments(
    out_dir: str | Path,
    map_name: str,
    agents: Sequence[str],
    seeds: Sequence[int],
    checkpoints: Sequence[int],
    workers: int = 1,
    progress: bool = True,
    bots: Sequence[str] = RUSH_BOTS,
    max_cycles: int | None = None,
) -> EfficiencyResult:
    """Play (or read back) every game of both experiments on ``map_name``.

    Only seeds that every system finished are used, so each checkpoint's opponents
    are the same for all systems. ``max_cycles`` sets the games' draw limit (the
    map's by default); games under another limit are kept in a file of their own,
    ``games/<map>.cycles<N>.jsonl``.

    Raises:
        ValueError: no seed has a finished run of every system.
    """
    runs = load_microrts_runs(out_dir, [map_name], agents)
    usable = tuple(s for s in seeds if all((map_name, a, s) in runs for a in agents))
    if not usable:
        raise ValueError(
            f"no seed of {list(seeds)} has a finished run of every agent on {map_name}"
        )
    name = map_name if max_cycles is None else f"{map_name}.cycles{int(max_cycles)}"
    table = GameTable(
        Path(out_dir) / "games" / f"{name}.jsonl",
        map_name,
        root=out_dir,
        max_cycles=max_cycles,
    )

    def final(agent: str, seed: int) -> Player:
        run = runs[map_name, agent, seed]
        return run_player(run, run.final_program)

    def at(agent: str, seed: int, g: int) -> Player:
        run = runs[map_name, agent, seed]
        return run_player(run, program_at(run, g))

    efficiency = [
        (at(a, s, g), final(b, s))
        for s in usable
        for a in agents
        for g in checkpoints
        for b in agents
    ]
    # a run may end past its budget, so its final policy need not be any checkpoint's
    finals = [
        (final(a, s), final(b, s)) for s in usable for a in agents for b in agents
    ]
    rush = [(final(a, s), ("bot", bot)) for s in usable for a in agents for bot in bots]
    table.play(efficiency + finals, workers, progress, "efficiency")
    table.play(rush, workers, progress, "tournament")

    def score(a: Player, b: Player) -> float:
        value = table.get(a, b)
        assert value is not None  # every pair was just played
        return value

    rates = {
        a: [
            [
                sum(score(at(a, s, g), final(b, s)) for b in agents) / len(agents)
                for s in usable
            ]
            for g in checkpoints
        ]
        for a in agents
    }
    head = {
        a: {b: [score(final(a, s), final(b, s)) for s in usable] for b in agents}
        for a in agents
    }
    tour = {
        a: {bot: [score(final(a, s), ("bot", bot)) for s in usable] for bot in bots}
        for a in agents
    }
    return EfficiencyResult(map_name, tuple(checkpoints), rates, head, tour, usable)


def _mean(values: Sequence[float]) -> float:
    return sum(values) / len(values)


def _cell(values: Sequence[float]) -> str:
    """``mean ± standard error`` (the error only with two or more seeds)."""
    m = _mean(values)
    if len(values) < 2:
        return f"{m:.3f}"
    var = sum((v - m) ** 2 for v in values) / (len(values) - 1)
    return f"{m:.3f} ± {math.sqrt(var / len(values)):.3f}"


def _markdown(header: Sequence[str], rows: Iterable[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return lines


def _plot(result: EfficiencyResult, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    x = list(result.checkpoints)
    for agent, per_checkpoint in result.rates.items():
        means = [_mean(v) for v in per_checkpoint]
        half = []
        for v in per_checkpoint:
            if len(v) < 2:
                half.append(0.0)
                continue
            m = _mean(v)
            sd = math.sqrt(sum((e - m) ** 2 for e in v) / (len(v) - 1))
            half.append(1.96 * sd / math.sqrt(len(v)))
        ax.plot(x, means, marker="o", label=agent)
        ax.fill_between(
            x,
            [max(0.0, m - h) for m, h in zip(means, half, strict=True)],
            [min(1.0, m + h) for m, h in zip(means, half, strict=True)],
            alpha=0.15,
        )
    ax.set_xlabel("games played")
    ax.set_ylabel("winning rate vs final policies")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(f"{result.map_name} ({len(result.seeds)} seeds; band: 95% CI)")
    ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_microrts_report(
    out_dir: str | Path, results: Sequence[EfficiencyResult], focus: str = "ic"
) -> tuple[str, list[Path]]:
    """Write ``efficiency.md``/``.csv``, ``tournament.md``/``.csv`` and one plot per map.

    Returns:
        The Markdown text (both tables) and the files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    eff: list[str] = [
        "# Efficiency: winning rate against the final policies of all systems",
        "",
        "Each system's policy after g games plays the final policy of every system "
        "(itself included) of the same seed, from both sides; win 1, draw 0.5, loss "
        "0; mean ± standard error over seeds.",
    ]
    tour: list[str] = [
        "# Tournament: final policies against the rush bots (both sides)",
        "",
    ]
    eff_csv = ["map,agent,games,winning_rate,seeds"]
    tour_csv = ["map,agent,opponent,score,seeds"]
    files: list[Path] = []
    tour_rows = []
    for r in results:
        agents = list(r.rates)
        eff += ["", f"## {r.map_name} (seeds {', '.join(map(str, r.seeds))})", ""]
        eff += _markdown(
            ["system", *(f"{g} games" for g in r.checkpoints)],
            ([a, *(_cell(v) for v in r.rates[a])] for a in agents),
        )
        if focus in agents:
            others = [a for a in agents if a != focus]
            eff += ["", f"Final {focus} against each final policy:", ""]
            eff += _markdown(
                [f"{focus} vs", *others],
                [[focus, *(_cell(r.head_to_head[focus][b]) for b in others)]],
            )
        for a in agents:
            for g, v in zip(r.checkpoints, r.rates[a], strict=True):
                eff_csv.append(f"{r.map_name},{a},{g},{_mean(v):.6f},{len(v)}")
            bots = list(r.tournament[a])
            tour_rows.append(
                [
                    r.map_name,
                    a,
                    *(_cell(r.tournament[a][b]) for b in bots),
                    f"{_mean([_mean(r.tournament[a][b]) for b in bots]):.3f}",
                ]
            )
            for b in bots:
                tour_csv.append(
                    f"{r.map_name},{a},{b},{_mean(r.tournament[a][b]):.6f},{len(r.seeds)}"
                )
        plot = out / f"efficiency_{r.map_name}.png"
        _plot(r, plot)
        files.append(plot)
    bots = (
        list(next(iter(results[0].tournament.values()))) if results else list(RUSH_BOTS)
    )
    tour += _markdown(["map", "system", *bots, "mean"], tour_rows)
    texts = {
        "efficiency.md": "\n".join(eff) + "\n",
        "efficiency.csv": "\n".join(eff_csv) + "\n",
        "tournament.md": "\n".join(tour) + "\n",
        "tournament.csv": "\n".join(tour_csv) + "\n",
    }
    for name, text in texts.items():
        (out / name).write_text(text, encoding="utf-8")
        files.append(out / name)
    return texts["efficiency.md"] + "\n" + texts["tournament.md"], files
