"""One (task, agent, seed) run: execute it and write its CSV as it goes.

Files of a run, under ``DIR/runs/<task>/<agent>/``: ``seed_<s>.part.csv`` while it runs
(one row per new best), renamed to ``seed_<s>.csv`` when it ends, then ``seed_<s>.json``
(what was run and the final counters). A run counts as finished when both final files
exist and agree (every CSV row well formed, its last row the JSON's final record); a rerun
skips it. A damaged pair (a CSV cut short, a JSON that does not parse) is reported and the
run redone.
"""

from __future__ import annotations

import csv
import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, TextIO

from innatecoder.agents.callbacks import BaseCallback, RunMonitor
from innatecoder.agents.harness.registry import AgentSpec, build_agent
from innatecoder.agents.types import Budget, LearningCurvePoint, RunInfo

__all__ = [
    "CSV_COLUMNS",
    "CsvCurveWriter",
    "RunSpec",
    "RunSummary",
    "execute_run",
    "read_curve_csv",
    "run_files_damage",
]

CSV_COLUMNS = (
    "evaluations",
    "episodes",
    "steps",
    "seconds",
    "best_return",
    "best_program",
)
_INT_COLUMNS = ("evaluations", "episodes", "steps")
_FLOAT_COLUMNS = ("seconds", "best_return")


def read_curve_csv(path: Path) -> list[dict[str, Any]]:
    """The rows of a run's CSV, typed; every row must be complete.

    Raises:
        ValueError: The file is not a run CSV or a row is damaged (a cut-off write);
            the message names the file and the line.
    """
    try:
        with path.open(newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None or tuple(header) != CSV_COLUMNS:
                raise ValueError(f"{path} is not a run CSV (header {header})")
            raw = [(reader.line_num, row) for row in reader]
    except (UnicodeDecodeError, csv.Error) as exc:
        raise ValueError(f"{path} is damaged: {exc}") from None
    if not raw:
        raise ValueError(f"{path} has no rows")
    rows = []
    for line, row in raw:
        if len(row) != len(CSV_COLUMNS):
            raise ValueError(
                f"{path}, line {line}: {len(row)} fields where a row has "
                f"{len(CSV_COLUMNS)} (cut off?)"
            )
        values: dict[str, Any] = dict(zip(CSV_COLUMNS, row, strict=True))
        try:
            for c in _INT_COLUMNS:
                values[c] = int(values[c])
            for c in _FLOAT_COLUMNS:
                values[c] = float(values[c])
        except ValueError as exc:
            raise ValueError(f"{path}, line {line}: {exc}") from None
        if rows and values["evaluations"] < rows[-1]["evaluations"]:
            raise ValueError(f"{path}, line {line}: evaluations go down")
        rows.append(values)
    return rows


def _sound_rows(path: Path) -> list[dict[str, Any]]:
    """The rows of a run CSV without a last row cut off by a kill mid-write.

    Rows are appended and flushed one at a time, so only the last can be partial;
    a file damaged elsewhere gives no rows (the curve starts afresh).
    """
    try:
        return read_curve_csv(path)
    except ValueError:
        pass
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines(True)
    path.write_text("".join(lines[:-1]), encoding="utf-8")
    try:
        return read_curve_csv(path)
    except ValueError:
        return []


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep.

    Args:
        task: Task label used in paths and tables (e.g. ``"Seeder"``).
        env_id: Gymnasium id the agent learns in.
        agent: How to build the agent.
        seed: The run's seed.
        budget: The run's budget.
        out_dir: The sweep's output folder.
        domain: ``"karel"`` (``env_id`` is a gymnasium id) or ``"microrts"``
            (``env_id`` is a map; a row is written whenever the output program
            changes, since a self-play score is not a best-so-far).
    """

    task: str
    env_id: str
    agent: AgentSpec
    seed: int
    budget: Budget
    out_dir: str
    domain: str = "karel"

    @property
    def folder(self) -> Path:
        """Folder of this run's files."""
        return Path(self.out_dir) / "runs" / self.task / self.agent.label

    @property
    def csv_path(self) -> Path:
        """The finished learning-curve CSV."""
        return self.folder / f"seed_{self.seed}.csv"

    @property
    def part_path(self) -> Path:
        """The CSV while the run is in progress."""
        return self.folder / f"seed_{self.seed}.part.csv"

    @property
    def meta_path(self) -> Path:
        """The JSON written once the run is finished."""
        return self.folder / f"seed_{self.seed}.json"

    def describe(self) -> dict[str, Any]:
        """What identifies the run's settings (compared on resume)."""
        settings = {
            "task": self.task,
            "env_id": self.env_id,
            "agent": self.agent.target,
            "agent_kwargs": _jsonable(dict(self.agent.kwargs)),
            "seed": self.seed,
            "budget": {"amount": self.budget.amount, "unit": self.budget.unit},
        }
        if self.domain != "karel":  # Karel runs on disk keep their old settings
            settings["domain"] = self.domain
        return settings

    def finished(self) -> bool:
        """Whether a finished, undamaged run with the same settings is on disk.

        Raises:
            ValueError: A finished run with other settings is there.
        """
        return self.meta_path.is_file() and self.check_files() is None

    def check_files(self) -> str | None:
        """Why this run's final files can't be trusted (``None``: absent or sound).

        See ``run_files_damage``; a CSV alone is an unfinished run, not damage.

        Raises:
            ValueError: The JSON holds a run with other settings.
        """
        if not self.meta_path.is_file():
            return None
        try:
            settings = json.loads(self.meta_path.read_text(encoding="utf-8"))[
                "settings"
            ]
        except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as exc:
            return f"{self.meta_path} is damaged ({type(exc).__name__}: {exc})"
        if settings != self.describe():
            raise ValueError(
                f"{self.meta_path} holds a run with other settings "
                f"({settings} vs {self.describe()}); use another output folder"
            )
        return run_files_damage(self.csv_path, self.meta_path)


def run_files_damage(csv_path: Path, meta_path: Path) -> str | None:
    """What is wrong with a finished run's CSV and JSON (``None``: they agree).

    Sound means: the JSON parses and holds a summary, every CSV row is well formed, and
    the CSV's last row is the JSON's final record (same evaluations, best return and best
    program). A cut-off write of either file fails one of these.
    """
    try:
        summary = json.loads(meta_path.read_text(encoding="utf-8"))["summary"]
        final = (
            int(summary["evaluations"]),
            float(summary["final_return"]),
            summary["best_program"] or "",
        )
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as exc:
        return f"{meta_path} is damaged ({type(exc).__name__}: {exc})"
    if not csv_path.is_file():
        return f"{csv_path} is missing beside {meta_path.name}"
    try:
        last = read_curve_csv(csv_path)[-1]
    except ValueError as exc:
        return str(exc)
    if not (
        last["evaluations"] == final[0]
        and _same_float(last["best_return"], final[1])
        and last["best_program"] == final[2]
    ):
        return (
            f"{csv_path} does not end with the final record of {meta_path.name} "
            "(cut short?)"
        )
    return None


@dataclass(frozen=True)
class RunSummary:
    """What a finished run reports back to the sweep."""

    task: str
    agent: str
    seed: int
    final_return: float
    evaluations: int
    episodes: int
    steps: int
    seconds: float
    best_program: str | None


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        if len(value) > 20:  # long option lists: record their size, not their text
            return f"<{len(value)} items>"
        return [_jsonable(v) for v in value]
    if isinstance(value, str | int | float | bool) or value is None:
        return value
    return repr(value)


def _same_float(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


class CsvCurveWriter(BaseCallback):
    """Append a row per new best to a CSV file, flushed at once, plus a final row.

    With ``on_program_change``, a point whose best program differs from the last row's
    is written too (self-play: the output program changes without a "new best").
    With ``keep_upto``, an existing file's first sound rows of at most that many
    evaluations are kept and the run's points follow them (a resumed checkpoint).
    """

    def __init__(
        self, path: Path, on_program_change: bool = False, keep_upto: int | None = None
    ) -> None:
        self.path = path
        self.on_program_change = on_program_change
        self.keep_upto = keep_upto
        self.kept = 0
        self.rows = 0
        self.last: LearningCurvePoint | None = None
        self.latest: LearningCurvePoint | None = None
        self.ended = False
        self._file: TextIO | None = None
        self._writer: Any = None

    def _open(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        kept = []
        if self.keep_upto is not None and self.path.is_file():
            kept = [
                r for r in _sound_rows(self.path) if r["evaluations"] <= self.keep_upto
            ]
        self.keep_upto = None
        self._file = self.path.open("w", newline="", encoding="utf-8")
        self._writer = csv.writer(self._file)
        self._writer.writerow(CSV_COLUMNS)
        for row in kept:
            self._writer.writerow([row[c] for c in CSV_COLUMNS])
        self._file.flush()
        if kept:
            self.rows = self.kept = len(kept)
            self.last = LearningCurvePoint(
                **{**kept[-1], "best_program": kept[-1]["best_program"] or None}
            )

    def write(self, point: LearningCurvePoint) -> None:
        """Write one point."""
        if self._file is None:
            self._open()
        row = point.as_row()
        self._writer.writerow([row[c] for c in CSV_COLUMNS])
        self._file.flush()  # type: ignore[union-attr]
        self.rows += 1
        self.last = point

    def _on_start(self, info: RunInfo) -> None:
        self._open()

    def _on_evaluation(self, point: LearningCurvePoint) -> bool:
        self.latest = point
        changed = (
            self.on_program_change
            and self.last is not None
            and point.best_program != self.last.best_program
        )
        if point.improved or self.rows == 0 or changed:
            self.write(point)
        return True

    def finish(self) -> None:
        """Write the latest point if the agent never called ``on_end``."""
        if not self.ended and self.latest is not None and self.latest is not self.last:
            self.write(self.latest)

    def _on_end(self, point: LearningCurvePoint) -> None:
        self.ended = True
        if self.last is None or self.last.evaluations != point.evaluations:
            self.write(point)
        elif self.last != point:  # same count, fresher clock: keep the final record
            self.last = point

    def close(self) -> None:
        """Close the file."""
        if self._file is not None:
            self._file.close()
            self._file = None


class _ProgressReporter(BaseCallback):
    """Pass the budget spent so far to ``report``, at most every ``interval`` seconds."""

    def __init__(
        self, budget: Budget, report: Callable[[float], None], interval: float
    ) -> None:
        self.budget = budget
        self.report = report
        self.interval = interval
        self._next = 0.0

    def _on_evaluation(self, point: LearningCurvePoint) -> bool:
        now = time.monotonic()
        if now >= self._next:
            self._next = now + self.interval
            self.report(
                self.budget.used(
                    point.evaluations, point.episodes, point.steps, point.seconds
                )
            )
        return True


def _checkpoint_resume(agent: Any, spec: RunSpec) -> int | None:
    """Curve points an agent with checkpoints (the deep-RL ones) resumes after.

    Such an agent (one with ``checkpoint_dir`` and ``checkpointed_evaluations``) not
    given a folder checkpoints into ``seed_<s>.checkpoint/`` beside the run's CSV, so
    an interrupted run, rerun, goes on from its checkpoint and keeps its curve.
    """
    points = getattr(agent, "checkpointed_evaluations", None)
    if not callable(points) or not hasattr(agent, "checkpoint_dir"):
        return None
    if agent.checkpoint_dir is None:
        agent.checkpoint_dir = spec.folder / f"seed_{spec.seed}.checkpoint"
    return points(spec.env_id, spec.seed)


def execute_run(
    spec: RunSpec,
    progress: Callable[[float], None] | None = None,
    progress_interval: float = 0.2,
) -> RunSummary:
    """Run one (task, agent, seed) and write its files; used in workers and in-process.

    An agent that never calls its callback still gets a one-row curve: its returned policy
    is evaluated on the fixed initial states after ``learn``.

    Args:
        spec: The run.
        progress: Called with the budget spent so far (in the budget's unit) as the run
            goes, at most every ``progress_interval`` seconds; the sweep's bar uses it.
        progress_interval: Seconds between two ``progress`` calls.
    """
    import innatecoder.envs  # noqa: F401  (registers the Karel ids in this process)

    agent = build_agent(spec.agent)
    writer = CsvCurveWriter(
        spec.part_path,
        on_program_change=spec.domain != "karel",
        keep_upto=_checkpoint_resume(agent, spec),
    )
    callback: list[BaseCallback] = [writer]
    if progress is not None:
        callback.append(_ProgressReporter(spec.budget, progress, progress_interval))
    t0 = time.perf_counter()
    try:
        policy = agent.learn(
            spec.env_id, budget=spec.budget, seed=spec.seed, callback=callback
        )
        if writer.latest is None and spec.domain != "karel":
            raise ValueError(
                f"agent {spec.agent.label!r} reported no learning-curve point on "
                f"{spec.env_id}; a MicroRTS agent must call its callback"
            )
        if writer.latest is None and not writer.kept:
            from innatecoder.agents.evaluation import evaluate_policy

            info = RunInfo(spec.agent.label, spec.env_id, spec.seed, spec.budget)
            monitor = RunMonitor(spec.budget, None, info, target_return=None)
            result = evaluate_policy(policy, spec.env_id)
            monitor.report(result.mean_return, result.episodes, result.steps)
            writer.write(monitor.point(result.mean_return, True))
        writer.finish()
    finally:
        writer.close()
    final = writer.last
    assert final is not None
    os.replace(spec.part_path, spec.csv_path)
    summary = RunSummary(
        task=spec.task,
        agent=spec.agent.label,
        seed=spec.seed,
        final_return=final.best_return,
        evaluations=final.evaluations,
        episodes=final.episodes,
        steps=final.steps,
        seconds=time.perf_counter() - t0,
        best_program=final.best_program,
    )
    meta = {"settings": spec.describe(), "summary": asdict(summary)}
    tmp = spec.meta_path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(meta, indent=1))
    os.replace(tmp, spec.meta_path)
    return summary
