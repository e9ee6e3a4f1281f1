"""Read a sweep's finished runs and draw its learning curves and final-return table.

Curves are step functions of best return so far, forward-filled onto a common grid of the
chosen x axis (evaluations, the paper's axis, or env episodes), then averaged over seeds
with a 95% confidence band (normal approximation, 1.96 standard errors, kept within
the range the seeds' returns span). The table holds
each (task, agent)'s final best return, mean ± standard error over seeds.
"""

from __future__ import annotations

import csv
import json
import math
import textwrap
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from innatecoder.agents.harness.registry import AGENTS, KAREL_TASKS
from innatecoder.agents.harness.runs import read_curve_csv, run_files_damage

__all__ = [
    "BAND_CAPTION",
    "Curve",
    "TableRow",
    "curves_figure",
    "final_table",
    "load_curves",
    "plot_curves",
    "write_report",
    "write_table",
]

X_AXES = ("evaluations", "episodes")


@dataclass(frozen=True)
class Curve:
    """One finished run's learning curve."""

    task: str
    agent: str
    seed: int
    x: dict[str, np.ndarray]
    best_return: np.ndarray
    budget: tuple[float, str] | None = None

    @property
    def final_return(self) -> float:
        """Best return at the end of the run."""
        return float(self.best_return[-1])

    def on_grid(self, axis: str, grid: np.ndarray) -> np.ndarray:
        """Best return so far at each grid value (NaN before the first evaluation)."""
        xs = self.x[axis]
        idx = np.searchsorted(xs, grid, side="right") - 1
        out = np.where(idx >= 0, self.best_return[np.clip(idx, 0, None)], np.nan)
        return out.astype(float)


def _read_csv(path: Path) -> tuple[dict[str, np.ndarray], np.ndarray]:
    rows = read_curve_csv(path)
    x = {a: np.array([float(r[a]) for r in rows]) for a in X_AXES}
    y = np.maximum.accumulate(np.array([r["best_return"] for r in rows], dtype=float))
    return x, y


def load_curves(out_dir: str | Path) -> list[Curve]:
    """Every finished run under ``out_dir/runs`` (``seed_*.csv`` with its JSON beside it)."""
    root = Path(out_dir) / "runs"
    curves = []
    for path in sorted(root.glob("*/*/seed_*.csv")):
        meta = path.with_suffix(".json")
        if path.name.endswith(".part.csv") or not meta.is_file():
            continue
        damage = run_files_damage(path, meta)
        if damage is not None:
            raise ValueError(f"{damage}; rerun the sweep to redo that run")
        seed = int(path.stem.split("_", 1)[1])
        x, y = _read_csv(path)
        try:
            b = json.loads(path.with_suffix(".json").read_text())["settings"]["budget"]
            budget = (float(b["amount"]), str(b["unit"]))
        except (OSError, ValueError, KeyError, TypeError):
            budget = None
        curves.append(
            Curve(path.parent.parent.name, path.parent.name, seed, x, y, budget)
        )
    return curves


def _group(curves: Sequence[Curve]) -> dict[tuple[str, str], list[Curve]]:
    groups: dict[tuple[str, str], list[Curve]] = defaultdict(list)
    for c in curves:
        groups[(c.task, c.agent)].append(c)
    return groups


@dataclass(frozen=True)
class TableRow:
    """Final best return of one (task, agent) over its seeds."""

    task: str
    agent: str
    n: int
    mean: float
    stderr: float

    def cell(self, digits: int = 3) -> str:
        """``mean ± stderr`` as text."""
        return f"{self.mean:.{digits}f} ± {self.stderr:.{digits}f}"


def final_table(curves: Sequence[Curve]) -> list[TableRow]:
    """Mean ± standard error of the final best return per (task, agent)."""
    rows = []
    for (task, agent), group in _group(curves).items():
        vals = np.array([c.final_return for c in group])
        se = float(vals.std(ddof=1) / math.sqrt(len(vals))) if len(vals) > 1 else 0.0
        rows.append(TableRow(task, agent, len(vals), float(vals.mean()), se))
    return rows


def _order(items: Sequence[str], preferred: Sequence[str] | None) -> list[str]:
    seen = sorted(dict.fromkeys(items))
    if not preferred:
        # The paper's order of tasks and of agents first, then the rest by name.
        preferred = [*KAREL_TASKS, *AGENTS]
    first = [p for p in preferred if p in seen]
    return first + [s for s in seen if s not in first]


def write_table(
    rows: Sequence[TableRow],
    out_dir: str | Path,
    tasks: Sequence[str] | None = None,
    agents: Sequence[str] | None = None,
) -> str:
    """Write ``table.md`` (tasks × agents) and ``table.csv`` (long form); return the Markdown."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    task_order = _order([r.task for r in rows], tasks)
    agent_order = _order([r.agent for r in rows], agents)
    cells = {(r.task, r.agent): r for r in rows}
    lines = [
        "| task | " + " | ".join(agent_order) + " |",
        "|---|" + "---|" * len(agent_order),
    ]
    for t in task_order:
        vals = [cells[(t, a)].cell() if (t, a) in cells else "–" for a in agent_order]
        lines.append(f"| {t} | " + " | ".join(vals) + " |")
    ns = sorted({r.n for r in rows})
    lines.append("")
    lines.append(
        f"Final best return, mean ± standard error over seeds (n = {', '.join(map(str, ns))})."
    )
    text = "\n".join(lines) + "\n"
    (out / "table.md").write_text(text)
    with (out / "table.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["task", "agent", "n", "mean", "stderr"])
        for t in task_order:
            for a in agent_order:
                if (t, a) in cells:
                    r = cells[(t, a)]
                    w.writerow([t, a, r.n, f"{r.mean:.6f}", f"{r.stderr:.6f}"])
    return text


#: The plots' caption: what the lines and the shaded bands are.
BAND_CAPTION = (
    "Line: mean best return over seeds. Shaded band: 95% confidence interval of the "
    "mean (1.96 standard errors, kept within the seeds' range)."
)


def plot_curves(
    curves: Sequence[Curve],
    path: str | Path,
    x_axis: str = "evaluations",
    tasks: Sequence[str] | None = None,
    agents: Sequence[str] | None = None,
    points: int = 200,
) -> Path:
    """Draw one panel per task, one line per agent (mean, shaded 95% CI); save a PNG.

    The caption under the legend (``BAND_CAPTION``) says what the band is; the PNG's
    ``Description`` field holds it too.
    """
    import matplotlib.pyplot as plt

    fig = curves_figure(curves, x_axis, tasks, agents, points)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120, metadata={"Description": BAND_CAPTION})
    plt.close(fig)
    return out


def curves_figure(
    curves: Sequence[Curve],
    x_axis: str = "evaluations",
    tasks: Sequence[str] | None = None,
    agents: Sequence[str] | None = None,
    points: int = 200,
) -> Any:
    """The figure ``plot_curves`` saves (a matplotlib ``Figure``; close it when done)."""
    if x_axis not in X_AXES:
        raise ValueError(f"x axis must be one of {X_AXES}, got {x_axis!r}")
    if not curves:
        raise ValueError("no finished runs to plot")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = _group(curves)
    task_order = _order([c.task for c in curves], tasks)
    agent_order = _order([c.agent for c in curves], agents)
    ncols = min(5, len(task_order))
    nrows = math.ceil(len(task_order) / ncols)
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(3.6 * ncols, 2.9 * nrows), squeeze=False, sharey=False
    )
    colours = plt.get_cmap("tab10")
    for i, task in enumerate(task_order):
        ax = axes[i // ncols][i % ncols]
        # Runs that reached the target stop early; the axis still spans the budget.
        xmax = max(
            c.budget[0] if c.budget and c.budget[1] == x_axis else c.x[x_axis][-1]
            for c in curves
            if c.task == task
        )
        grid = np.linspace(0.0, max(xmax, 1.0), points)
        for j, agent in enumerate(agent_order):
            group = groups.get((task, agent))
            if not group:
                continue
            ys = np.stack([c.on_grid(x_axis, grid) for c in group])
            # A run that stopped early (solved) keeps its final value to the end.
            for row, c in zip(ys, group, strict=True):
                row[grid > c.x[x_axis][-1]] = c.final_return
            valid = ~np.isnan(ys)
            count = valid.sum(axis=0)
            keep = count > 0
            mean = np.where(keep, np.nansum(ys, axis=0) / np.maximum(count, 1), np.nan)
            with np.errstate(invalid="ignore"):
                sd = np.sqrt(
                    np.nansum((ys - mean) ** 2, axis=0) / np.maximum(count - 1, 1)
                )
            half = np.where(count > 1, 1.96 * sd / np.sqrt(np.maximum(count, 1)), 0.0)
            # The normal band can pass the returns any seed reached; keep it inside them.
            lo = np.maximum(mean - half, np.where(valid, ys, np.inf).min(axis=0))
            hi = np.minimum(mean + half, np.where(valid, ys, -np.inf).max(axis=0))
            colour = colours(j % 10)
            ax.plot(grid[keep], mean[keep], label=agent, color=colour, lw=1.5)
            ax.fill_between(
                grid[keep],
                lo[keep],
                hi[keep],
                color=colour,
                alpha=0.2,
            )
        ax.set_title(task, fontsize=10)
        ax.set_xlabel(f"Number of {x_axis}", fontsize=8)
        ax.set_ylabel("Best return", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for k in range(len(task_order), nrows * ncols):
        axes[k // ncols][k % ncols].set_visible(False)
    legend: dict[str, Any] = {}  # every agent, whichever panel it first appears in
    for ax in axes.flat:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            legend.setdefault(label, handle)
    # Under the panels: the legend, then the caption, wrapped to the figure's width.
    width, height = fig.get_size_inches()
    caption = textwrap.fill(BAND_CAPTION, width=max(40, int(width * 17)))
    caption_h = 0.14 * (caption.count("\n") + 1) + 0.05
    fig.legend(
        list(legend.values()),
        list(legend),
        loc="lower center",
        bbox_to_anchor=(0.5, caption_h / height),
        ncol=len(legend),
        frameon=False,
    )
    fig.text(0.5, 0.02 / height, caption, ha="center", va="bottom", fontsize=7)
    fig.tight_layout(rect=(0, (caption_h + 0.35) / height, 1, 1))
    return fig


def write_report(
    out_dir: str | Path,
    x_axes: Sequence[str] = ("evaluations",),
    tasks: Sequence[str] | None = None,
    agents: Sequence[str] | None = None,
) -> tuple[str, list[Path]]:
    """Write the table and one plot per x axis for everything finished under ``out_dir``.

    Returns:
        The Markdown table and the plot paths.
    """
    curves = load_curves(out_dir)
    if not curves:
        raise ValueError(f"no finished runs under {Path(out_dir) / 'runs'}")
    text = write_table(final_table(curves), out_dir, tasks, agents)
    plots = [
        plot_curves(curves, Path(out_dir) / f"curves_{axis}.png", axis, tasks, agents)
        for axis in x_axes
    ]
    return text, plots
