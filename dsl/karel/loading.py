"""Load Karel programs from model answers and option files, never crashing on garbage."""

from __future__ import annotations

import re
from collections.abc import Iterable
from os import PathLike
from pathlib import Path
from typing import NamedTuple

from ..errors import ParseError
from .language import KarelNode
from .parser import parse, parse_answer

__all__ = [
    "LoadResult",
    "OptionEntry",
    "load_option_entries",
    "load_option_file",
    "load_programs",
    "read_option_entries",
    "read_option_lines",
    "read_option_text",
]


class LoadResult(NamedTuple):
    """Programs that parsed, and why the others did not.

    Unpacks as ``programs, reasons``.

    Attributes:
        programs: the parsed programs, in input order (deduplicated if asked).
        reasons: one message per rejected candidate.
    """

    programs: list[KarelNode]
    reasons: list[str]

    @property
    def rejected(self) -> int:
        """Number of rejected candidates."""
        return len(self.reasons)


def _dedupe(programs: list[KarelNode]) -> list[KarelNode]:
    seen: set[KarelNode] = set()
    out = []
    for p in programs:
        if p not in seen:
            seen.add(p)
            out.append(p)
    return out


def load_programs(answers: Iterable[str] | str, dedupe: bool = False) -> LoadResult:
    """Every program in a batch of model answers (each may hold several programs).

    Args:
        answers: answer texts (a single string counts as one answer).
        dedupe: drop repeated programs (equal trees), keeping the first.

    Returns:
        The good programs and one reason per rejected candidate; an answer with no
        program at all counts as one rejection ("no program found").
    """
    if isinstance(answers, str):
        answers = [answers]
    programs: list[KarelNode] = []
    reasons: list[str] = []
    for answer in answers:
        if not isinstance(answer, str):
            reasons.append(f"not text: {type(answer).__name__}")
            continue
        if not answer.strip():
            reasons.append("empty answer")
            continue
        try:
            got, errors = parse_answer(answer)
        except Exception as exc:  # the loader must survive anything
            reasons.append(f"unreadable answer: {exc}")
            continue
        programs += got
        reasons += errors
        if not got and not errors:
            reasons.append("no program found")
    return LoadResult(_dedupe(programs) if dedupe else programs, reasons)


_ID_PREFIX = re.compile(r"^\s*([\w.\-]+)\s*,\s*(.*?)\s*$", re.S)


class OptionEntry(NamedTuple):
    """One program text of an option file and the line it is on (1-based)."""

    line: int
    text: str


def read_option_entries(lines: Iterable[str]) -> list[OptionEntry]:
    """Program texts of an option file's lines, with their line numbers.

    A line is a program in either syntax, or ``id,"program"`` (the text after the
    first comma, quotes stripped, as the reference reads its dictionaries). Blank lines
    and ``#`` comments are skipped.

    Example:
        >>> read_option_entries(["# two programs", 'a,"run { move }"', "", "DEF run m( m)"])
        [OptionEntry(line=2, text='run { move }'), OptionEntry(line=4, text='DEF run m( m)')]
    """
    out = []
    for number, line in enumerate(lines, 1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        m = _ID_PREFIX.match(text)
        if m and m.group(1).lower() not in ("run", "def"):
            text = m.group(2)
        if len(text) >= 2 and text[0] == text[-1] == '"':
            text = text[1:-1].replace('""', '"')
        out.append(OptionEntry(number, text.strip().strip('"')))
    return out


def read_option_lines(lines: Iterable[str]) -> list[str]:
    """Program texts of an option file's lines (see :func:`read_option_entries`)."""
    return [entry.text for entry in read_option_entries(lines)]


def read_option_text(path: str | PathLike[str]) -> list[str]:
    """The lines of an option file, refusing what is not a UTF-8 text file.

    Raises:
        FileNotFoundError: no such file.
        IsADirectoryError: the path is a folder.
        ValueError: the file is binary (a NUL byte), UTF-16 or otherwise not UTF-8; the
            message names it and the offset of the first bad byte.
    """
    file = Path(path)
    if file.is_dir():
        raise IsADirectoryError(21, "is a folder, not an option file", str(path))
    data = file.read_bytes()
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise ValueError(
            f"option file {str(path)!r} is UTF-16 text, not UTF-8 (save it as UTF-8)"
        )
    nul = data.find(b"\0")
    if nul >= 0:
        raise ValueError(
            f"option file {str(path)!r} is binary, not text (NUL byte at offset {nul})"
        )
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ValueError(
            f"option file {str(path)!r} is not UTF-8 text (byte "
            f"0x{data[exc.start]:02x} at offset {exc.start})"
        ) from None
    return text.splitlines()


def load_option_entries(
    entries: Iterable[OptionEntry], dedupe: bool = True
) -> LoadResult:
    """Parse option-file entries; each reject's reason starts with ``line N:``."""
    programs: list[KarelNode] = []
    reasons: list[str] = []
    for entry in entries:
        try:
            programs.append(parse(entry.text))
        except ParseError as exc:
            where = ""
            if exc.position is not None:  # the file's line, not the text's own
                snippet = exc.text[exc.position : exc.position + 20].split("\n")[0]
                where = f" (at {snippet!r})"
            reasons.append(f"line {entry.line}: {exc.reason}{where}")
    return LoadResult(_dedupe(programs) if dedupe else programs, reasons)


def load_option_file(path: str | PathLike[str], dedupe: bool = True) -> LoadResult:
    """Load an option file (one program per line; see :func:`read_option_entries`).

    Raises:
        FileNotFoundError: no such file.
        IsADirectoryError: the path is a folder.
        ValueError: the file is not UTF-8 text.
    """
    entries = read_option_entries(read_option_text(path))
    return load_option_entries(entries, dedupe)
