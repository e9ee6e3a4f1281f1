"""Play recorded answers back, offline, through the :class:`Backend` interface."""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from typing import Literal

from innatecoder.agents.foundation.errors import ReplayError
from innatecoder.agents.foundation.recording import (
    AnswerRecord,
    Recording,
    check_messages,
    prompt_id,
    read_recording,
)

__all__ = ["ReplayBackend"]

Match = Literal["prompt", "task"]


class ReplayBackend:
    """Answer requests with the answers a recording holds, in recorded order.

    By default an answer is replayed only for the exact messages it was recorded
    for (``match="prompt"``). ``match="task"`` replays the answers recorded for the
    same task and variant whatever the prompt's wording (recordings made with other
    prompts).
    Each prompt (or task and variant) has its own cursor, so two requests of 50 replay
    the first and the second 50 answers of a 100-answer recording.

    Args:
        source: A :class:`Recording`, or the path(s) of recording files.
        match: ``"prompt"`` or ``"task"``, as above.
        cycle: Start again from the first answer when the recorded ones run out, instead
            of raising :class:`ReplayError`.
    """

    def __init__(
        self,
        source: Recording | str | os.PathLike[str] | Iterable[str | os.PathLike[str]],
        *,
        match: Match = "prompt",
        cycle: bool = False,
    ) -> None:
        if match not in ("prompt", "task"):
            raise ValueError(f"match must be 'prompt' or 'task', got {match!r}")
        self.recording = (
            source if isinstance(source, Recording) else read_recording(source)
        )
        self.match = match
        self.cycle = cycle
        self._cursors: dict[tuple[str, ...], int] = {}

    def reset(self) -> None:
        """Rewind every cursor: the next requests replay from the first answer."""
        self._cursors.clear()

    def _pool(
        self,
        messages: Sequence[Mapping[str, str]],
        task: str | None,
        variant: str | None,
    ) -> tuple[tuple[str, ...], list[AnswerRecord], str]:
        if self.match == "prompt":
            pid = prompt_id(check_messages(messages))
            label = f" of task {task!r}, variant {variant!r}" if task else ""
            return (pid,), self.recording.select(prompt=pid), f"prompt {pid}{label}"
        if task is None:
            raise ValueError("match='task' needs the task (and variant) of the request")
        pool = self.recording.select(task=task, variant=variant)
        return (str(task), str(variant)), pool, f"task {task!r}, variant {variant!r}"

    def generate(
        self,
        messages: Sequence[Mapping[str, str]],
        n: int = 1,
        temperature: float | None = None,
        *,
        task: str | None = None,
        variant: str | None = None,
    ) -> list[str]:
        """Return the next ``n`` recorded answers; ``temperature`` is ignored.

        Raises:
            ReplayError: the recording has no answer for this request, or fewer than
                ``n`` left and ``cycle`` is off.
        """
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ValueError(f"n must be a positive int, got {n!r}")
        key, pool, what = self._pool(messages, task, variant)
        if not pool:
            hint = (
                "replay with match='task' if it was recorded with another prompt"
                if self.match == "prompt"
                else "record some with 'innatecoder fm generate'"
            )
            raise ReplayError(
                f"the recording holds no answer for {what} (it has "
                f"{self._contents()}); {hint}"
            )
        start = self._cursors.get(key, 0)
        if not self.cycle and start + n > len(pool):
            raise ReplayError(
                f"the recording holds {len(pool)} answers for {what}; {start} were "
                f"replayed already and {n} more were asked for"
            )
        picked = [pool[(start + i) % len(pool)].answer for i in range(n)]
        self._cursors[key] = start + n
        return picked

    def _contents(self) -> str:
        """What the recording holds, as ``answers for Task/variant (count), ...``."""
        counts: dict[str, int] = {}
        for record in self.recording.answers:
            label = f"{record.task}/{record.variant}"
            counts[label] = counts.get(label, 0) + 1
        if not counts:
            return "no answers at all"
        items = ", ".join(f"{label} ({count})" for label, count in counts.items())
        return f"answers for {items}"

    def answers(
        self, *, task: str | None = None, variant: str | None = None
    ) -> list[str]:
        """Every recorded answer (optionally only those of one task and variant)."""
        return [a.answer for a in self.recording.select(task=task, variant=variant)]
