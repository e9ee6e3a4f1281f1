"""Recordings that a crash, an editor or a wrong path left damaged."""

from __future__ import annotations

import json

import pytest

from innatecoder.agents.foundation import (
    RecordingError,
    RecordingWarning,
    RecordingWriter,
    ReplayBackend,
    ReplayError,
    build_prompt,
    generate_for_task,
    read_recording,
)


def write_three(path):
    """A recording with one prompt and three answers (calls 0 and 1)."""
    writer = RecordingWriter(path)
    messages = build_prompt("Seeder")
    writer.write_call(messages, ["a", "b"], params={}, task="Seeder", variant="more")
    writer.write_call(messages, ["c"], params={}, task="Seeder", variant="more")
    return path


def cut_last_line(path, keep: int = 20):
    """Cut the file inside its last line, as a crash mid-write would."""
    data = path.read_bytes()
    start = data.rstrip(b"\n").rfind(b"\n") + 1
    path.write_bytes(data[: start + keep])


def test_a_cut_last_line_is_skipped_with_a_warning(tmp_path):
    """The complete lines before a cut-off last line are read; a warning names it."""
    path = write_three(tmp_path / "r.jsonl")
    cut_last_line(path)
    with pytest.warns(RecordingWarning, match=r"r\.jsonl:4: .*incomplete"):
        recording = read_recording(path)
    assert [a.answer for a in recording.answers] == ["a", "b"]


def test_a_cut_inside_a_multibyte_character_is_a_cut_line(tmp_path):
    """A crash between the bytes of one UTF-8 character is still only a cut line."""
    path = tmp_path / "r.jsonl"
    RecordingWriter(path).write_call(build_prompt("Snake"), ["é"], params={})
    data = path.read_bytes()
    path.write_bytes(data[: data.rindex("é".encode()) + 1])
    with pytest.warns(RecordingWarning, match="incomplete"):
        assert read_recording(path).answers == ()


def test_a_bad_line_in_the_middle_is_still_an_error(tmp_path):
    """Only the last line may be cut; damage before it raises RecordingError."""
    path = write_three(tmp_path / "r.jsonl")
    lines = path.read_text().splitlines(keepends=True)
    lines[1] = lines[1][:30] + "\n"
    path.write_text("".join(lines))
    with pytest.raises(RecordingError, match=r"r\.jsonl:2: not valid JSON"):
        read_recording(path)


def test_a_final_line_without_newline_but_complete_is_kept(tmp_path):
    """A recording whose last line only lacks its newline reads in full."""
    path = write_three(tmp_path / "r.jsonl")
    path.write_bytes(path.read_bytes().rstrip(b"\n"))
    assert [a.answer for a in read_recording(path).answers] == ["a", "b", "c"]


def test_appending_after_a_cut_line_does_not_glue_onto_it(tmp_path):
    """A writer drops the cut tail (with a warning) and its new lines read back."""
    path = write_three(tmp_path / "r.jsonl")
    cut_last_line(path)
    with pytest.warns(RecordingWarning, match=r"r\.jsonl:4"):
        writer = RecordingWriter(path)
    writer.write_call(build_prompt("Seeder"), ["d"], params={}, task="Seeder")
    recording = read_recording(path)
    assert [(a.call, a.answer) for a in recording.answers] == [
        (0, "a"),
        (0, "b"),
        (1, "d"),
    ]


def test_appending_after_a_final_line_without_newline(tmp_path):
    """A writer ends an unterminated last line before adding its own."""
    path = write_three(tmp_path / "r.jsonl")
    path.write_bytes(path.read_bytes().rstrip(b"\n"))
    RecordingWriter(path).write_call(build_prompt("Seeder"), ["d"], params={})
    assert [a.answer for a in read_recording(path).answers] == ["a", "b", "c", "d"]


def test_a_writer_leaves_a_file_that_is_not_a_recording_untouched(tmp_path):
    """Appending to some other text file is refused and the file keeps its bytes."""
    path = tmp_path / "notes.txt"
    path.write_bytes(b"my notes\nnot json")
    with pytest.raises(RecordingError, match=r"notes\.txt:1"):
        RecordingWriter(path)
    assert path.read_bytes() == b"my notes\nnot json"


def test_non_utf8_bytes_name_the_file_and_line(tmp_path):
    """A line with bytes that are not UTF-8 is a RecordingError with its place."""
    path = write_three(tmp_path / "r.jsonl")
    lines = path.read_bytes().splitlines(keepends=True)
    lines[2] = lines[2].replace(b'"answer": "b"', b'"answer": "\xff\xfe"')
    path.write_bytes(b"".join(lines))
    with pytest.raises(RecordingError, match=r"r\.jsonl:3: not UTF-8"):
        read_recording(path)


def test_a_byte_order_mark_is_accepted(tmp_path):
    """A recording re-saved by an editor that adds a BOM still reads."""
    path = write_three(tmp_path / "r.jsonl")
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())
    assert len(read_recording(path).answers) == 3


@pytest.mark.parametrize(
    "field, value",
    [
        ("call", "three"),
        ("call", [1]),
        ("choice", 1.5),
        ("call", True),
        ("task", 5),
        ("variant", ["more"]),
        ("source", None),
        ("timestamp", {}),
    ],
)
def test_mistyped_answer_fields_are_recording_errors(tmp_path, field, value):
    """A call, choice, task or source of the wrong type names the field and line."""
    path = write_three(tmp_path / "r.jsonl")
    lines = path.read_text().splitlines()
    answer = json.loads(lines[1])
    answer[field] = value
    lines[1] = json.dumps(answer)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(RecordingError, match=rf"r\.jsonl:2: field '{field}'"):
        read_recording(path)


def test_a_directory_is_not_a_recording_path(tmp_path):
    """Writing or reading a recording at a directory is a clear error."""
    with pytest.raises(ValueError, match="is a directory"):
        RecordingWriter(tmp_path)
    with pytest.raises(ValueError, match="is a directory"):
        RecordingWriter(tmp_path, append=False)
    with pytest.raises(RecordingError, match="is a directory"):
        read_recording(tmp_path)


def test_replaying_a_recording_of_another_task_says_what_it_holds(tmp_path):
    """A ReplayError for a missing task lists the tasks the recording has."""
    path = write_three(tmp_path / "r.jsonl")
    with pytest.raises(ReplayError, match=r"has answers for Seeder/more \(3\)"):
        generate_for_task(ReplayBackend(path), "Snake", 1)
    with pytest.raises(ReplayError, match=r"has answers for Seeder/more \(3\)"):
        generate_for_task(ReplayBackend(path, match="task"), "Snake", 1, variant="less")


def test_messages_with_lone_surrogates_are_refused():
    """Message text that is not valid Unicode is a ValueError naming the place."""
    from innatecoder.agents.foundation import prompt_id

    with pytest.raises(ValueError, match="position 2 is a lone surrogate"):
        prompt_id([{"role": "user", "content": "ab\ud800"}])


@pytest.mark.parametrize("answer, error", [(5, TypeError), ("x\udc00", ValueError)])
def test_write_call_refuses_answers_that_could_not_be_read_back(
    tmp_path, answer, error
):
    """A non-string or non-Unicode answer raises before anything is written."""
    path = tmp_path / "r.jsonl"
    with pytest.raises(error, match="answer"):
        RecordingWriter(path).write_call(build_prompt("Seeder"), [answer], params={})
    assert not path.exists() or read_recording(path).answers == ()
