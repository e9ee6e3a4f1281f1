"""JSONL recordings of foundation-model calls, so any run can be replayed offline.

A recording is a JSON Lines file with two kinds of lines. A ``prompt`` line holds the
chat messages once, under a content hash (``prompt_id``); an ``answer`` line holds one
raw answer with the prompt id it answers, the call parameters, the time, where it came
from (``source``: ``"model"`` for a real call, ``"hand-written"`` for the bundled
corpus) and which call and choice of that call it was::

    {"type": "prompt", "format": 1, "prompt_id": "3f...", "task": "Seeder",
     "variant": "more", "messages": [{"role": "system", "content": "..."}, ...]}
    {"type": "answer", "prompt_id": "3f...", "task": "Seeder", "variant": "more",
     "source": "model", "call": 0, "choice": 0, "timestamp": "2026-12-13T19:30:00Z",
     "params": {"model": "gpt-4o", "temperature": 1.0, ...}, "answer": "<program>..."}

API keys are never written. A crash while a line is written leaves that line cut
off: readers skip a cut last line with a :class:`RecordingWarning` naming it, and a
writer appending to the file removes it first, so the complete lines stay usable.
"""

from __future__ import annotations

import hashlib
import json
import os
import warnings
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from innatecoder.agents.foundation.errors import RecordingError, RecordingWarning

__all__ = [
    "FORMAT_VERSION",
    "Message",
    "PromptRecord",
    "AnswerRecord",
    "Recording",
    "RecordingWriter",
    "check_messages",
    "prompt_id",
    "read_recording",
    "utc_timestamp",
]

#: Version written into every prompt line; readers reject newer versions.
FORMAT_VERSION = 1

#: One chat message: ``{"role": "system" | "user" | "assistant", "content": str}``.
Message = dict[str, str]

_ROLES = frozenset({"system", "user", "assistant"})


def check_messages(messages: object) -> list[Message]:
    """Validate chat messages and return them as a list of plain dicts.

    Raises:
        TypeError: ``messages`` is not a non-empty sequence of role/content mappings.
        ValueError: a role is unknown.
    """
    if isinstance(messages, str | bytes) or not isinstance(messages, Sequence):
        raise TypeError(
            f"messages must be a list of chat messages, got {messages!r:.80}"
        )
    if not messages:
        raise ValueError("messages must not be empty")
    checked: list[Message] = []
    for message in messages:
        if not isinstance(message, Mapping):
            raise TypeError(f"each message must be a mapping, got {message!r:.80}")
        role, content = message.get("role"), message.get("content")
        if role not in _ROLES:
            raise ValueError(
                f"message role must be one of {sorted(_ROLES)}, got {role!r}"
            )
        if not isinstance(content, str):
            raise TypeError(f"message content must be a string, got {content!r:.80}")
        try:
            content.encode("utf-8")
        except UnicodeEncodeError as exc:
            raise ValueError(
                f"message content is not valid text: {content[exc.start]!r} at "
                f"position {exc.start} is a lone surrogate"
            ) from None
        checked.append({"role": role, "content": content})
    return checked


def prompt_id(messages: Sequence[Mapping[str, str]]) -> str:
    """Hash chat messages to the short id that ties answers to their prompt."""
    canonical = json.dumps(
        check_messages(messages),
        sort_keys=True,
        ensure_ascii=False,
        separators=(",", ":"),
    )
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()[:16]


def utc_timestamp() -> str:
    """Return the current UTC time in ISO 8601 with a ``Z`` suffix."""
    return datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%S.%fZ")


@dataclass(frozen=True)
class PromptRecord:
    """The messages of one prompt, stored once per recording."""

    prompt_id: str
    messages: tuple[tuple[str, str], ...]
    task: str | None = None
    variant: str | None = None

    def as_messages(self) -> list[Message]:
        """Return the messages in the chat-completions format."""
        return [{"role": role, "content": content} for role, content in self.messages]


@dataclass(frozen=True)
class AnswerRecord:
    """One raw answer to a prompt, with how and when it was obtained."""

    prompt_id: str
    answer: str
    source: str = "model"
    call: int = 0
    choice: int = 0
    timestamp: str = ""
    task: str | None = None
    variant: str | None = None
    params: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Recording:
    """The contents of one or more recording files, in file order."""

    prompts: Mapping[str, PromptRecord]
    answers: tuple[AnswerRecord, ...]

    def select(
        self,
        *,
        task: str | None = None,
        variant: str | None = None,
        prompt: str | None = None,
    ) -> list[AnswerRecord]:
        """Return the answer records that match every filter given."""
        return [
            a
            for a in self.answers
            if (task is None or a.task == task)
            and (variant is None or a.variant == variant)
            and (prompt is None or a.prompt_id == prompt)
        ]

    def __add__(self, other: Recording) -> Recording:
        return Recording(
            {**self.prompts, **other.prompts}, self.answers + other.answers
        )


def _require(line: Mapping[str, Any], key: str, kind: type, where: str) -> Any:
    value = line.get(key)
    if not isinstance(value, kind):
        raise RecordingError(
            f"{where}: field {key!r} must be {kind.__name__}, got {value!r:.60}"
        )
    return value


def _optional(
    line: Mapping[str, Any], key: str, kind: type, default: Any, where: str
) -> Any:
    """Field ``key`` if present (of type ``kind``, never a bool), else ``default``."""
    if key not in line:
        return default
    value = line[key]
    if default is None and value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, kind):
        raise RecordingError(
            f"{where}: field {key!r} must be {kind.__name__}"
            f"{' or null' if default is None else ''}, got {value!r:.60}"
        )
    return value


def _parse_line(line: Mapping[str, Any], where: str) -> PromptRecord | AnswerRecord:
    kind = line.get("type")
    if kind == "prompt":
        version = line.get("format", FORMAT_VERSION)
        if not isinstance(version, int) or version > FORMAT_VERSION:
            raise RecordingError(f"{where}: unsupported recording format {version!r}")
        try:
            messages = check_messages(line.get("messages"))
        except (TypeError, ValueError) as exc:
            raise RecordingError(f"{where}: bad messages: {exc}") from None
        pid = _require(line, "prompt_id", str, where)
        if prompt_id(messages) != pid:
            raise RecordingError(
                f"{where}: prompt_id {pid!r} does not match its messages"
            )
        return PromptRecord(
            pid,
            tuple((m["role"], m["content"]) for m in messages),
            _optional(line, "task", str, None, where),
            _optional(line, "variant", str, None, where),
        )
    if kind == "answer":
        return AnswerRecord(
            prompt_id=_require(line, "prompt_id", str, where),
            answer=_require(line, "answer", str, where),
            source=_optional(line, "source", str, "model", where),
            call=_optional(line, "call", int, 0, where),
            choice=_optional(line, "choice", int, 0, where),
            timestamp=_optional(line, "timestamp", str, "", where),
            task=_optional(line, "task", str, None, where),
            variant=_optional(line, "variant", str, None, where),
            params=_optional(line, "params", dict, {}, where),
        )
    raise RecordingError(f"{where}: unknown line type {kind!r}")


def _lines(path: str | os.PathLike[str]) -> Iterator[tuple[str, int, bytes]]:
    """Yield ``(where, byte offset, raw line)`` for each line of ``path``."""
    if os.path.isdir(path):
        raise RecordingError(f"{path} is a directory, not a recording file")
    with open(path, "rb") as handle:
        offset = 0
        for number, raw in enumerate(handle, start=1):
            yield f"{path}:{number}", offset, raw
            offset += len(raw)


def _decode(raw: bytes, where: str) -> Any:
    """The JSON value of one raw line (``None`` for a blank line)."""
    try:
        text = raw.decode("utf-8-sig" if where.endswith(":1") else "utf-8")
    except UnicodeDecodeError as exc:
        raise RecordingError(
            f"{where}: not UTF-8 text (byte {exc.start + 1} of the line is "
            f"{raw[exc.start : exc.start + 1]!r})"
        ) from None
    if not text.strip():
        return None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise RecordingError(f"{where}: not valid JSON ({exc.msg})") from None


def _is_cut(raw: bytes) -> bool:
    """Whether ``raw`` (a line that failed to parse) is a record cut off mid-write.

    Only a last line can lack its newline; it must start like a record does, so that
    some other text file is never mistaken for a damaged recording.
    """
    return not raw.endswith(b"\n") and raw.lstrip(b"\xef\xbb\xbf \t").startswith(b"{")


def _read_file(
    path: str | os.PathLike[str],
) -> tuple[list[PromptRecord | AnswerRecord], tuple[str, int] | None]:
    """Parse one file: its records, and where its cut last line starts, if any."""
    records: list[PromptRecord | AnswerRecord] = []
    for where, offset, raw in _lines(path):
        try:
            line = _decode(raw, where)
        except RecordingError:
            if _is_cut(raw):
                return records, (where, offset)
            raise
        if line is None:
            continue
        if not isinstance(line, dict):
            raise RecordingError(f"{where}: each line must be a JSON object")
        records.append(_parse_line(line, where))
    return records, None


def _cut_message(where: str, records: int) -> str:
    return (
        f"{where}: the last line is incomplete (cut off while it was written, by a "
        f"crash or an interrupt) and is ignored; the {records} complete records "
        "before it are used"
    )


def read_recording(
    paths: str | os.PathLike[str] | Iterable[str | os.PathLike[str]],
) -> Recording:
    """Read one recording file (or several, concatenated in the order given).

    A last line cut off mid-write (no newline, not valid JSON or UTF-8) is skipped
    with a :class:`RecordingWarning` naming the file and line.

    Raises:
        FileNotFoundError: a file does not exist.
        RecordingError: a path is a directory, or a line (other than a cut last
            line) is not UTF-8 JSON, has a bad field, or an answer names a prompt id
            that no prompt line defines.
    """
    if isinstance(paths, str | os.PathLike):
        paths = [paths]
    prompts: dict[str, PromptRecord] = {}
    answers: list[AnswerRecord] = []
    for path in paths:
        records, cut = _read_file(path)
        if cut is not None:
            warnings.warn(
                _cut_message(cut[0], len(records)), RecordingWarning, stacklevel=2
            )
        for record in records:
            if isinstance(record, PromptRecord):
                prompts[record.prompt_id] = record
            else:
                answers.append(record)
    for record in answers:
        if record.prompt_id not in prompts:
            raise RecordingError(
                f"answer refers to unknown prompt_id {record.prompt_id!r}"
            )
    return Recording(prompts, tuple(answers))


class RecordingWriter:
    """Append prompts and answers to a JSONL recording, one flushed line at a time.

    Lines are flushed as they are written, so an interrupted generation keeps every
    answer received so far. Appending to an existing file continues its call numbers and
    does not repeat prompts already in it; a last line that a crash cut off is removed
    first (with a :class:`RecordingWarning`), so that no new line is glued onto it.

    Raises:
        ValueError: ``path`` is a directory.
        RecordingError: appending to a file that is not a valid recording (the file
            is left as it is).
    """

    def __init__(self, path: str | os.PathLike[str], *, append: bool = True) -> None:
        self.path = Path(path)
        if self.path.is_dir():
            raise ValueError(
                f"recording path {str(self.path)!r} is a directory; give a file "
                f"name such as {str(self.path / 'answers.jsonl')!r}"
            )
        self._known: set[str] = set()
        self._next_call = 0
        if append and self.path.exists() and self.path.stat().st_size > 0:
            self._open_existing()
        elif not append and self.path.exists():
            self.path.unlink()
        self.path.parent.mkdir(parents=True, exist_ok=True)

    def _open_existing(self) -> None:
        """Check the file, note its prompts and calls, and end it on a full line."""
        records, cut = _read_file(self.path)
        for record in records:
            if isinstance(record, PromptRecord):
                self._known.add(record.prompt_id)
            else:
                self._next_call = max(self._next_call, record.call + 1)
        unknown = {
            r.prompt_id for r in records if isinstance(r, AnswerRecord)
        } - self._known
        if unknown:
            raise RecordingError(
                f"{self.path}: answers refer to unknown prompt_id {min(unknown)!r}"
            )
        with open(self.path, "rb+") as handle:
            if cut is not None:
                handle.truncate(cut[1])
                warnings.warn(
                    _cut_message(cut[0], len(records)).replace(
                        "is ignored", "is removed before appending"
                    ),
                    RecordingWarning,
                    stacklevel=3,
                )
            handle.seek(0, os.SEEK_END)
            if handle.tell() > 0:
                handle.seek(-1, os.SEEK_END)
                if handle.read(1) != b"\n":
                    handle.write(b"\n")

    def _write(self, line: Mapping[str, Any]) -> None:
        with open(self.path, "a", encoding="utf-8") as handle:
            handle.write(json.dumps(line, ensure_ascii=False) + "\n")

    def write_prompt(
        self,
        messages: Sequence[Mapping[str, str]],
        *,
        task: str | None = None,
        variant: str | None = None,
    ) -> str:
        """Store ``messages`` unless the file has them already; return their id."""
        checked = check_messages(messages)
        pid = prompt_id(checked)
        if pid not in self._known:
            self._write(
                {
                    "type": "prompt",
                    "format": FORMAT_VERSION,
                    "prompt_id": pid,
                    "task": task,
                    "variant": variant,
                    "messages": checked,
                }
            )
            self._known.add(pid)
        return pid

    def write_call(
        self,
        messages: Sequence[Mapping[str, str]],
        answers: Sequence[str],
        *,
        params: Mapping[str, Any],
        source: str = "model",
        task: str | None = None,
        variant: str | None = None,
        timestamp: str | None = None,
    ) -> int:
        """Record the answers of one call, a line per answer; return the call number."""
        for number, answer in enumerate(answers):
            if not isinstance(answer, str):
                raise TypeError(f"answers must be strings, got {answer!r:.80}")
            try:
                answer.encode("utf-8")
            except UnicodeEncodeError:
                raise ValueError(
                    f"answer {number} is not valid text (it holds a lone surrogate)"
                ) from None
        pid = self.write_prompt(messages, task=task, variant=variant)
        call, stamp = self._next_call, timestamp or utc_timestamp()
        self._next_call += 1
        for choice, answer in enumerate(answers):
            self._write(
                {
                    "type": "answer",
                    "prompt_id": pid,
                    "task": task,
                    "variant": variant,
                    "source": source,
                    "call": call,
                    "choice": choice,
                    "timestamp": stamp,
                    "params": dict(params),
                    "answer": answer,
                }
            )
        return call
