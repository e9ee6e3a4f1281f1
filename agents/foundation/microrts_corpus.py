"""The bundled MicroRTS corpus: answers to the MicroRTS prompt, one file per paper map.

``corpus/microrts/<map>.jsonl`` holds 120 answers to :func:`build_microrts_prompt` for
each of the paper's four maps, in the recording format of
:mod:`~innatecoder.agents.foundation.recording`. They were **written by this project**
(``"source": "hand-written"``), not by a model; ``corpus/microrts/README.md`` says how.
A corpus is named: ``"hand"`` is the bundled one; a path to a recording file (or a
folder of ``<map>.jsonl`` files) recorded from a real model is a corpus too.

Example:
    >>> answers = load_microrts_corpus("NoWhereToRun9x8")
    >>> len(answers)
    120
"""

from __future__ import annotations

from pathlib import Path

from innatecoder.agents.foundation.microrts_prompts import (
    MICRORTS_MAPS,
    check_microrts_map,
)
from innatecoder.agents.foundation.recording import Recording, read_recording

__all__ = [
    "MICRORTS_CORPORA",
    "MICRORTS_CORPUS_DIR",
    "microrts_corpus_path",
    "load_microrts_corpus_recording",
    "load_microrts_corpus",
]

#: Folder of the bundled (hand-written) corpus.
MICRORTS_CORPUS_DIR = Path(__file__).resolve().parent / "corpus" / "microrts"

#: Named corpora -> their folder of ``<map>.jsonl`` files.
MICRORTS_CORPORA: dict[str, Path] = {"hand": MICRORTS_CORPUS_DIR}


def _unknown(corpus: object) -> ValueError:
    return ValueError(
        f"unknown MicroRTS corpus {corpus!r}; available: "
        f"{', '.join(MICRORTS_CORPORA)} (or the path of a recording file or of a "
        "folder of <map>.jsonl recordings)"
    )


def microrts_corpus_path(map_name: str, corpus: str = "hand") -> Path:
    """The recording file that holds ``corpus``'s answers for ``map_name``.

    Raises:
        ValueError: an unknown map (the message lists the shipped maps), an unknown
            corpus (it lists the named ones), or a corpus with no file for the map
            (it lists the maps the corpus covers).
    """
    if not isinstance(corpus, str) or not corpus:
        raise _unknown(corpus)
    name = check_microrts_map(map_name)
    folder = MICRORTS_CORPORA.get(corpus)
    if folder is None:
        given = Path(corpus).expanduser()
        if given.is_file():
            return given
        if not given.is_dir():
            raise _unknown(corpus)
        folder = given
    path = folder / f"{name}.jsonl"
    if not path.is_file():
        covered = sorted(p.stem for p in folder.glob("*.jsonl"))
        raise ValueError(
            f"MicroRTS corpus {corpus!r} has no answers for map {name!r}; it covers "
            f"{', '.join(covered) or 'no map'}"
            + (f" (the paper's maps: {', '.join(MICRORTS_MAPS)})" if covered else "")
        )
    return path


def load_microrts_corpus_recording(map_name: str, corpus: str = "hand") -> Recording:
    """The corpus file of ``map_name`` as a :class:`Recording` (prompt and answers)."""
    return read_recording(microrts_corpus_path(map_name, corpus))


def load_microrts_corpus(map_name: str, corpus: str = "hand") -> list[str]:
    """The raw answers of ``corpus`` for ``map_name``, in file order.

    The answers are unparsed text, as a model returns it (some with prose, code
    fences or mistakes); read them with
    :func:`innatecoder.dsl.microrts.parse_answer`.

    Raises:
        ValueError: unknown map or corpus, or a recording with no answer for the map.
    """
    name = check_microrts_map(map_name)
    recording = load_microrts_corpus_recording(name, corpus)
    answers = [a.answer for a in recording.select(task=name)]
    if not answers:
        raise ValueError(
            f"MicroRTS corpus {corpus!r} holds no answers for map {name!r} "
            '(answer lines must carry "task": the map name)'
        )
    return answers
