"""``GridnetPPORTS``: GridnetPPO as an agent of ``microrts compare``, budget in games.

The program agents of :mod:`innatecoder.agents.microrts` spend a budget of games and
report curve rows whose ``best_program`` is the policy the run would output at that
point. This adapter gives PPO the same shape:

* **Budget.** A bare number counts games, and every game PPO's envs finish counts,
  draws at the cycle limit included. A self-play game fills two seats, so its two
  seat-episodes are one game; a bot game is one seat, one game. Steps (seats' env
  steps), episodes (seat-episodes) and seconds pass through unchanged.
* **Curve.** About ``snapshots`` rows spread evenly over the budget, each naming a
  saved copy of the policy at that point: ``best_program`` is
  ``policy:<file>``, the file relative to the folder that holds the checkpoint folder
  (the run's CSV folder under the harness), named by its games, its point and a digest
  of its weights (the games are keyed by that path). ``episodes`` is games, ``best_return``
  the mean return of the training games finished since the previous curve point of
  GridnetPPO (``nan`` when none did).
* **Resume.** The harness gives the agent ``seed_<s>.checkpoint/`` beside the CSV;
  GridnetPPO checkpoints there at each of its curve points and the snapshots are
  listed in ``snapshots.json``, so an interrupted run, rerun, keeps its rows up to the
  last snapshot (:meth:`GridnetPPORTS.checkpointed_evaluations`) and trains on. The
  clock (rows' ``seconds``, a budget in seconds) is GridnetPPO's, which goes on from
  the seconds in its ``state.json``; a checkpoint written before that file held them
  goes on from the ``clock`` of the last snapshot row (the seconds of the last point
  it had reported) instead.

A snapshot is the ``policy.pt`` that GridnetPPO wrote, labelled with the counters of
the ``state.json`` beside it (both are written at each of its points).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from innatecoder.agents.callbacks import BaseCallback, CallbackLike, as_callback
from innatecoder.agents.harness.microrts_games import POLICY_PREFIX
from innatecoder.agents.types import Budget, BudgetLike, LearningCurvePoint, RunInfo
from innatecoder.envs.microrts.bots import Bot

from .agent import GridnetPPO
from .policy import GridnetPolicy
from .vec_env import SELF_PLAY

__all__ = ["GridnetPPORTS"]

_SNAPSHOTS = "snapshots.json"
#: What a resume reads of each snapshot row (``clock``: only for a ``state.json``
#: without seconds, see the module's docstring).
_ROW_KEYS = ("evaluations", "episodes", "steps", "seconds", "clock", "file")


def _seats_per_game(opponent: str | Bot | Sequence[str | Bot]) -> int:
    """2 for self-play, 1 for bot games; a mixture has no one game size."""
    items = [opponent] if isinstance(opponent, str | Bot) else list(opponent)
    selfplay = [isinstance(o, str) and o == SELF_PLAY for o in items]
    if any(selfplay) and not all(selfplay):
        raise ValueError(
            f"opponent {opponent!r} mixes self-play and bot games, whose games fill "
            "two seats and one: a budget in games needs one kind (use 'self' or bots)"
        )
    return 2 if all(selfplay) and items else 1


class GridnetPPORTS(GridnetPPO):
    """GridnetPPO with a budget in games and policy snapshots as curve rows.

    Paper: Huang et al., 2021 (gym-microrts PPO gridnet), trained by self-play by
    default (both seats of each game share the policy).

    Args:
        opponent: ``"self"`` (default) or bot names (see :class:`GridnetPPO`).
        snapshots: Curve rows (saved policies) spread evenly over the budget.
        eval_interval: Env steps between GridnetPPO's curve points; a snapshot is
            taken at one of them, so this is the snapshots' finest spacing.
        **settings: Every other :class:`GridnetPPO` setting.
    """

    name = "GridnetPPO"

    def __init__(
        self,
        *,
        opponent: str | Bot | Sequence[str | Bot] = SELF_PLAY,
        snapshots: int = 40,
        eval_interval: int = 2048,
        **settings: Any,
    ) -> None:
        super().__init__(opponent=opponent, eval_interval=eval_interval, **settings)
        if isinstance(snapshots, bool) or not isinstance(snapshots, int):
            raise ValueError(f"snapshots must be a positive int, got {snapshots!r}")
        if snapshots < 1:
            raise ValueError(f"snapshots must be a positive int, got {snapshots!r}")
        self.seats_per_game = _seats_per_game(opponent)
        self.snapshots = snapshots

    def checkpointed_evaluations(self, env_or_id: Any, seed: int) -> int | None:
        """Curve points behind the last snapshot (``None``: no checkpoint yet)."""
        if self.checkpoint_dir is None:
            return None
        rows = _read_snapshots(Path(self.checkpoint_dir))
        if rows is None:
            return None
        return int(rows[-1]["evaluations"]) if rows else 0

    def _inner_budget(self, budget: BudgetLike) -> tuple[Budget, Budget]:
        """The run's budget (a bare number counts games) and GridnetPPO's."""
        if isinstance(budget, Budget | tuple):
            b = Budget.coerce(budget)
        else:
            b = Budget.coerce(budget, "games")
        if b.unit == "evaluations":
            raise ValueError(
                f"GridnetPPO's budget is in games, steps, episodes or seconds, got {b}"
            )
        if b.unit == "games":
            return b, Budget(b.amount * self.seats_per_game, "episodes")
        return b, b

    def _resumed_seconds(self, state: dict[str, Any]) -> float:
        """The checkpoint's seconds; for an old one without them, the rows' clock."""
        if "seconds" in state or self.checkpoint_dir is None:
            return super()._resumed_seconds(state)
        rows = _read_snapshots(Path(self.checkpoint_dir))
        return float(rows[-1]["clock"]) if rows else 0.0

    def learn(  # type: ignore[override]
        self,
        map_name: str,
        budget: BudgetLike,
        seed: int = 0,
        callback: CallbackLike = None,
    ) -> GridnetPolicy:
        """Train within ``budget`` (games by default); return the final policy.

        Args:
            map_name: A shipped map name or an XML map path.
            budget: Games (a bare number), or steps, episodes or seconds.
            seed: Seeds the network, the games and SB3's sampling.
            callback: Receives the curve rows (``episodes`` in games).

        Raises:
            ValueError: A budget in evaluations, or a checkpoint folder holding
                another run.
        """
        if not isinstance(map_name, str) or not map_name:
            raise TypeError(
                f"GridnetPPORTS learns on a map: pass its name, got {map_name!r}"
            )
        outer, inner = self._inner_budget(budget)
        info = RunInfo(self.name, map_name, int(seed), outer)
        recorder = _Snapshots(self, outer, as_callback(callback), info)
        policy = super().learn(map_name, inner, seed=seed, callback=recorder)
        policy.final = recorder.final
        return policy


def _read_snapshots(folder: Path) -> list[dict[str, Any]] | None:
    path = folder / _SNAPSHOTS
    if not path.is_file():
        return None
    try:
        rows = json.loads(path.read_text(encoding="utf-8"))["snapshots"]
        if not isinstance(rows, list):
            raise TypeError("'snapshots' is not a list")
        for i, row in enumerate(rows):
            missing = [
                k for k in _ROW_KEYS if not isinstance(row, dict) or k not in row
            ]
            if missing:
                raise KeyError(f"row {i} lacks {', '.join(missing)}")
        return rows
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"snapshot list {path} is damaged: {exc}") from None


class _Snapshots(BaseCallback):
    """GridnetPPO's callback: turns its points into snapshot rows for the harness."""

    def __init__(
        self, agent: GridnetPPORTS, budget: Budget, outer: BaseCallback, info: RunInfo
    ) -> None:
        self.agent = agent
        self.budget = budget
        self.outer = outer
        self.info = info
        self.folder = (
            None if agent.checkpoint_dir is None else Path(agent.checkpoint_dir)
        )
        self.rows: list[dict[str, Any]] = []
        self.returns: dict[int, float] = {}  # GridnetPPO point -> its mean return
        self.clock: dict[int, float] = {}  # GridnetPPO point -> its seconds
        self.final: LearningCurvePoint | None = None
        self.last_point: LearningCurvePoint | None = None
        if self.folder is not None:
            self.rows = _read_snapshots(self.folder) or []

    def _games(self, episodes: int) -> int:
        return int(episodes) // self.agent.seats_per_game

    def _point(
        self, evaluations: int, episodes: int, steps: int, seconds: float, text: str
    ) -> LearningCurvePoint:
        mean = self.returns.get(evaluations, float("nan"))
        return LearningCurvePoint(
            evaluations=evaluations,
            episodes=self._games(episodes) if self.budget.unit == "games" else episodes,
            steps=steps,
            seconds=seconds,
            best_return=mean,
            best_program=text or None,
            last_return=mean,
            improved=True,
        )

    def _due(self, counters: Sequence[int], seconds: float, final: bool) -> bool:
        """Whether the checkpoint at ``counters`` deserves a snapshot row."""
        evaluations, episodes, steps = counters
        if self.rows and self.rows[-1]["evaluations"] >= evaluations:
            return False
        if final or not self.rows:
            return True
        last = self.rows[-1]
        since = self.budget.used(
            evaluations - last["evaluations"],
            self._games(episodes - last["episodes"])
            if self.budget.unit == "games"
            else episodes - last["episodes"],
            steps - last["steps"],
            seconds - last["seconds"],
        )
        return since >= self.budget.amount / self.agent.snapshots

    def _snapshot(self, seconds: float, final: bool) -> bool:
        """Save the checkpoint's policy as a row if due; ``False``: a callback stops."""
        assert self.folder is not None
        state_path = self.folder / "state.json"
        policy_path = self.folder / "policy.pt"
        if not state_path.is_file() or not policy_path.is_file():
            return True
        counters = json.loads(state_path.read_text(encoding="utf-8"))["counters"]
        evaluations, episodes, steps = (int(c) for c in counters)
        if not self._due((evaluations, episodes, steps), seconds, final):
            return True
        seconds = self.clock.get(evaluations, seconds)
        games = self._games(episodes)
        weights = policy_path.read_bytes()
        # The games are keyed by this path: the weights' digest in the name keeps a
        # run trained again in the same folder from reading back the old scores.
        digest = hashlib.sha256(weights).hexdigest()[:12]
        name = f"games{games:06d}-point{evaluations:05d}-{digest}.pt"
        target = self.folder / "policies" / name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.with_suffix(".tmp").write_bytes(weights)
        os.replace(target.with_suffix(".tmp"), target)
        rel = target.relative_to(self.folder.parent).as_posix()
        text = POLICY_PREFIX + rel
        self.rows.append(
            {
                "evaluations": evaluations,
                "episodes": episodes,
                "steps": steps,
                "seconds": seconds,
                "clock": seconds,
                "file": text,
            }
        )
        point = self._point(evaluations, episodes, steps, seconds, text)
        self.last_point = point
        # The row first, then the list: a kill between them leaves a row the list
        # lacks, which a resume drops and writes again.
        go_on = self.outer.on_evaluation(point)
        self._save()
        return go_on

    def _save(self) -> None:
        assert self.folder is not None
        path = self.folder / _SNAPSHOTS
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps({"snapshots": self.rows}, indent=1) + "\n")
        os.replace(tmp, path)

    def _on_start(self, info: RunInfo) -> None:
        self.outer.on_start(self.info)

    def _on_evaluation(self, point: LearningCurvePoint) -> bool:
        seconds = point.seconds  # GridnetPPO's clock, resumed with its checkpoint
        self.returns[point.evaluations] = point.last_return
        self.clock[point.evaluations] = seconds
        if self.folder is None:  # no checkpoints: the rows name no policy file
            p = self._point(point.evaluations, point.episodes, point.steps, seconds, "")
            self.last_point = p
            return self.outer.on_evaluation(p)
        return self._snapshot(seconds, final=False)

    def _on_end(self, point: LearningCurvePoint) -> None:
        seconds = point.seconds
        self.clock.setdefault(point.evaluations, seconds)
        if self.folder is not None:
            self._snapshot(seconds, final=True)
        last = self.last_point
        if last is None:  # nothing trained (budget already spent): the last row
            text = self.rows[-1]["file"] if self.rows else ""
            last = self._point(
                point.evaluations, point.episodes, point.steps, seconds, text
            )
        self.final = last
        self.outer.on_end(last)
