"""``innatecoder fm``: generate against a local server, show, prompt."""

from __future__ import annotations

import argparse
import json

import pytest

from innatecoder.agents.cli import fm
from innatecoder.agents.foundation import (
    ReplayBackend,
    build_prompt,
    generate_for_task,
    load_corpus,
    read_recording,
)


def run_cli(argv):
    parser = argparse.ArgumentParser(prog="innatecoder")
    fm.add_parser(parser.add_subparsers(dest="group", required=True))
    args = parser.parse_args(["fm", *argv])
    return args.handler(args)


def test_fm_generate_writes_a_replayable_recording(chat_server, tmp_path, capsys):
    """fm generate records n answers per task; replay gives them back."""
    out = tmp_path / "gen.jsonl"
    status = run_cli(
        [
            "generate",
            "--task", "Seeder",
            "--task", "Snake",
            "--n", "5",
            "--variant", "less",
            "--base-url", chat_server.base_url,
            "--model", "local-model",
            "--temperature", "0.8",
            "--out", str(out),
        ]
    )  # fmt: skip
    assert status == 0
    assert "Seeder (less): 5 answers" in capsys.readouterr().out
    recording = read_recording(out)
    assert len(recording.answers) == 10
    assert {a.params["model"] for a in recording.answers} == {"local-model"}
    assert {a.params["temperature"] for a in recording.answers} == {0.8}
    sent = [r["messages"] for r in chat_server.requests]
    assert sent == [build_prompt("Seeder", "less"), build_prompt("Snake", "less")]
    replay = ReplayBackend(out)
    seeder = [a.answer for a in recording.select(task="Seeder")]
    assert generate_for_task(replay, "Seeder", 5, variant="less") == seeder


def test_fm_generate_appends_unless_overwrite(chat_server, tmp_path):
    """A second run appends to --out; --overwrite starts the file again."""
    out = tmp_path / "gen.jsonl"
    base = ["generate", "--task", "TopOff", "--n", "2", "--model", "m"]
    base += ["--base-url", chat_server.base_url, "--out", str(out)]
    assert run_cli(base) == 0 and run_cli(base) == 0
    assert len(read_recording(out).answers) == 4
    assert run_cli([*base, "--overwrite"]) == 0
    assert len(read_recording(out).answers) == 2


def test_fm_generate_reports_server_failure(chat_server, tmp_path, capsys):
    """A server that keeps failing gives exit status 1 and a readable message."""
    chat_server.script = [("status", 400)]
    out = tmp_path / "gen.jsonl"
    status = run_cli(
        ["generate", "--task", "Seeder", "--n", "1", "--model", "m",
         "--base-url", chat_server.base_url, "--out", str(out)]
    )  # fmt: skip
    assert status == 1
    assert "BadRequestError" in capsys.readouterr().err


def test_fm_generate_rejects_unknown_task(tmp_path, capsys):
    """An unknown task is a usage error (status 2) naming the task."""
    status = run_cli(
        ["generate", "--task", "Pong", "--model", "m",
         "--base-url", "http://127.0.0.1:9/v1", "--out", str(tmp_path / "x.jsonl")]
    )  # fmt: skip
    assert status == 2 and "Pong" in capsys.readouterr().err


def test_fm_show_prints_corpus_answers_as_json(capsys):
    """fm show --corpus prints the bundled answers, labelled hand-written."""
    assert (
        run_cli(["show", "--corpus", "Harvester", "--variant", "less", "--json"]) == 0
    )
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert [x["answer"] for x in lines] == load_corpus("Harvester", "less")
    assert {x["source"] for x in lines} == {"hand-written"}


def test_fm_prompt_prints_the_messages(capsys):
    """fm prompt --json prints exactly build_prompt's messages."""
    assert run_cli(["prompt", "--task", "DoorKey", "--variant", "less", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == build_prompt("DoorKey", "less")


def test_fm_group_runs_through_the_top_level_cli(capsys):
    """'innatecoder fm prompt' works through the package's main entry point."""
    from innatecoder.agents.cli import COMMAND_GROUPS, main

    assert "fm" in COMMAND_GROUPS
    assert main(["fm", "prompt", "--task", "Seeder", "--variant", "less"]) == 0
    assert "Task (Seeder)" in capsys.readouterr().out


def test_fm_export_writes_an_options_file_the_dsl_reads(tmp_path, capsys):
    """fm export turns the corpus into one program a line, readable as options."""
    from innatecoder.dsl.karel import load_option_file, load_programs

    out = tmp_path / "seeder.txt"
    argv = ["export", "--corpus", "Seeder", "--variant", "more", "--out", str(out)]
    assert run_cli([*argv, "--dedupe"]) == 0
    expected = load_programs(load_corpus("Seeder"), dedupe=True)
    assert f"{expected.rejected} rejected" in capsys.readouterr().err
    loaded = load_option_file(out)
    assert loaded.rejected == 0
    assert loaded.programs == expected.programs


def test_fm_generate_reports_how_many_answers_parse(chat_server, tmp_path, capsys):
    """The generate summary counts the programs the Karel loader accepts."""
    chat_server.answer_fn = lambda request, choice: (
        "<program>run { move }</program>" if choice == 0 else "no program here"
    )
    argv = ["generate", "--task", "OneStroke", "--n", "2", "--model", "m"]
    argv += ["--base-url", chat_server.base_url, "--out", str(tmp_path / "g.jsonl")]
    assert run_cli(argv) == 0
    assert "(1 programs parse, 1 rejected)" in capsys.readouterr().out


def generate_argv(server, out, *extra):
    return ["generate", "--task", "Seeder", "--n", "2", "--model", "m",
            "--base-url", server.base_url, "--out", str(out), *extra]  # fmt: skip


def cut_recording(path):
    """Write a 3-answer recording, then cut it inside its last line."""
    from innatecoder.agents.foundation import RecordingWriter

    writer = RecordingWriter(path)
    for answer in ("<program>run { move }</program>", "run { turnLeft }", "x"):
        writer.write_call(
            build_prompt("Seeder"), [answer], params={}, task="Seeder", variant="more"
        )
    data = path.read_bytes()
    path.write_bytes(data[: len(data) - 15])
    return path


@pytest.mark.parametrize(
    "flag, value",
    [
        ("--n", "0"),
        ("--n", "-3"),
        ("--n", "two"),
        ("--max-n-per-call", "0"),
        ("--max-retries", "-1"),
        ("--max-tokens", "0"),
        ("--timeout", "0"),
        ("--timeout", "nan"),
        ("--timeout", "inf"),
    ],
)
def test_fm_generate_rejects_bad_numbers_as_usage_errors(tmp_path, capsys, flag, value):
    """A zero, negative, non-numeric or unbounded number is an argparse error."""
    argv = ["generate", "--task", "Seeder", "--model", "m", "--out"]
    argv += [str(tmp_path / "x.jsonl"), "--base-url", "http://127.0.0.1:9/v1"]
    with pytest.raises(SystemExit) as info:
        run_cli([*argv, flag, value])
    assert info.value.code == 2
    assert f"argument {flag}" in capsys.readouterr().err
    assert not (tmp_path / "x.jsonl").exists()


@pytest.mark.parametrize(
    "argv", [["show", "--limit", "-1"], ["export", "--show-rejects", "-2"]]
)
def test_fm_show_and_export_reject_negative_counts(argv, capsys):
    """A negative --limit or --show-rejects is refused (it used to drop answers)."""
    with pytest.raises(SystemExit):
        run_cli([*argv, "--corpus", "Seeder"])
    assert "must be at least 0" in capsys.readouterr().err


def test_fm_generate_out_directory_is_a_usage_error(chat_server, tmp_path, capsys):
    """--out naming a directory gives status 2 and says so; nothing is sent."""
    assert run_cli(generate_argv(chat_server, tmp_path)) == 2
    assert run_cli(generate_argv(chat_server, tmp_path, "--overwrite")) == 2
    assert "is a directory" in capsys.readouterr().err
    assert chat_server.requests == [] and tmp_path.is_dir()


def test_fm_export_out_directory_is_a_usage_error(tmp_path, capsys):
    """fm export --out DIR gives status 2 and a message, not a traceback."""
    assert run_cli(["export", "--corpus", "Seeder", "--out", str(tmp_path)]) == 2
    assert "is a directory" in capsys.readouterr().err


def test_fm_export_refuses_to_overwrite_the_recording_it_reads(tmp_path, capsys):
    """fm export REC --out REC is refused and the recording keeps its answers."""
    rec = cut_recording(tmp_path / "r.jsonl")
    before = rec.read_bytes()
    assert run_cli(["export", str(rec), "--out", str(rec)]) == 2
    assert "would replace it" in capsys.readouterr().err
    assert rec.read_bytes() == before


def test_fm_show_and_export_read_a_recording_with_a_cut_last_line(tmp_path, capsys):
    """The complete answers are shown and exported; a warning names file and line."""
    rec = cut_recording(tmp_path / "r.jsonl")
    assert run_cli(["show", str(rec), "--json"]) == 0
    out, err = capsys.readouterr()
    assert len(out.splitlines()) == 2
    assert f"warning: {rec}:4: the last line is incomplete" in err
    assert run_cli(["export", str(rec), "--out", str(tmp_path / "o.txt")]) == 0
    assert f"{rec}:4" in capsys.readouterr().err
    assert len((tmp_path / "o.txt").read_text().splitlines()) == 2


def test_fm_generate_appends_cleanly_after_a_cut_last_line(
    chat_server, tmp_path, capsys
):
    """fm generate onto a cut recording drops the cut line and appends whole lines."""
    rec = cut_recording(tmp_path / "r.jsonl")
    assert run_cli(generate_argv(chat_server, rec)) == 0
    assert f"{rec}:4" in capsys.readouterr().err
    answers = read_recording(rec).answers
    assert len(answers) == 4 and [a.call for a in answers] == [0, 1, 2, 2]


def test_fm_generate_records_what_it_reports_when_a_server_sends_too_many(
    chat_server, tmp_path, capsys
):
    """A server returning 5 choices for --n 2: the CLI says 2 and records 2."""
    chat_server.script = [("count", 5)]
    out = tmp_path / "g.jsonl"
    assert run_cli(generate_argv(chat_server, out)) == 0
    assert "Seeder (more): 2 answers recorded" in capsys.readouterr().out
    (first, second) = read_recording(out).answers
    assert first.params["returned"] == 5


def test_fm_generate_reports_a_server_answering_html(chat_server, tmp_path, capsys):
    """A server that answers 200 with an HTML page fails with status 1 and why."""
    chat_server.script = [("raw", b"<html>login</html>", "text/html")]
    out = tmp_path / "g.jsonl"
    assert run_cli(generate_argv(chat_server, out, "--max-retries", "0")) == 1
    err = capsys.readouterr().err
    assert "not valid JSON" in err and "text/html" in err and "Traceback" not in err


def test_fm_generate_asks_for_each_task_once(chat_server, tmp_path):
    """Repeated --task names (or 'all' beside a task) are asked for once each."""
    from innatecoder.agents.foundation import TASKS

    argv = ["generate", "--task", "Seeder", "--task", "all", "--task", "Seeder"]
    argv += ["--n", "1", "--model", "m", "--base-url", chat_server.base_url]
    assert run_cli([*argv, "--out", str(tmp_path / "g.jsonl")]) == 0
    asked = [r["messages"] for r in chat_server.requests]
    order = ["Seeder", *(t for t in TASKS if t != "Seeder")]
    assert asked == [build_prompt(t) for t in order]


def test_fm_show_refuses_a_file_and_corpus_together(tmp_path, capsys):
    """Naming a FILE and --corpus at once is a usage error, not a silent choice."""
    rec = cut_recording(tmp_path / "r.jsonl")
    assert run_cli(["show", str(rec), "--corpus", "Seeder"]) == 2
    assert "not both" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["show", "export"])
def test_fm_output_into_a_closed_pipe_ends_quietly(command):
    """'fm show|export ... | head -1' exits 141 like every command, no traceback."""
    import subprocess
    import sys

    from innatecoder.agents.cli import EXIT_READER_GONE

    code = "from innatecoder.agents.cli import main; raise SystemExit(main())"
    argv = [sys.executable, "-c", code, "fm", command, "--corpus", "all"]
    with subprocess.Popen(
        argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    ) as process:
        # show writes ~300 kB, export ~170 kB: far more than a pipe holds
        process.stdout.readline()
        process.stdout.close()
        err = process.stderr.read().decode()
        assert process.wait() == EXIT_READER_GONE, err
    assert "Traceback" not in err and "BrokenPipe" not in err


@pytest.mark.parametrize("command", ["generate", "prompt"])
@pytest.mark.parametrize(
    "choice", [[], ["--task", "Seeder", "--map", "NoWhereToRun9x8"]]
)
def test_fm_generate_and_prompt_want_a_task_or_a_map(command, choice, tmp_path, capsys):
    """Neither --task nor --map, or both, is a usage error naming the two options."""
    argv = [command, *choice]
    out = tmp_path / "r.jsonl"
    if command == "generate":
        argv += ["--model", "m", "--base-url", "http://127.0.0.1:9/v1"]
        argv += ["--out", str(out)]
    assert run_cli(argv) == 2
    assert not out.exists()
    err = capsys.readouterr().err
    assert f"fm {command}: give --task (Karel) or --map (MicroRTS), not both" in err


def test_fm_generate_overwrite_keeps_the_file_when_arguments_are_bad(tmp_path):
    """--overwrite with a bad --temperature fails before deleting the recording."""
    rec = cut_recording(tmp_path / "r.jsonl")
    before = rec.read_bytes()
    argv = ["generate", "--task", "Seeder", "--model", "m", "--overwrite"]
    argv += ["--base-url", "http://127.0.0.1:9/v1", "--out", str(rec)]
    assert run_cli([*argv, "--temperature", "7"]) == 2
    assert rec.read_bytes() == before


def test_fm_generate_prints_each_retry(chat_server, tmp_path, capsys):
    """A retried request is announced on stderr with its reason."""
    chat_server.script = [("status", 429)]
    assert run_cli(generate_argv(chat_server, tmp_path / "g.jsonl")) == 0
    err = capsys.readouterr().err
    assert "innatecoder fm generate: chat completion at" in err
    assert "attempt 1 of 6 failed (RateLimitError" in err


def test_fm_generate_counts_empty_answers(chat_server, tmp_path, capsys):
    """Empty answers (null content, a cut at max_tokens) are counted separately."""
    chat_server.answer_fn = lambda request, choice: "" if choice else "run { move }"
    argv = generate_argv(chat_server, tmp_path / "g.jsonl", "--n", "3")
    assert run_cli(argv) == 0
    assert "(1 programs parse, 2 rejected, 2 of them empty)" in capsys.readouterr().out


def test_fm_export_with_nothing_to_export_writes_nothing(tmp_path, capsys):
    """No matching answer (a variant the file lacks) is status 1, no empty file."""
    rec = cut_recording(tmp_path / "r.jsonl")
    out = tmp_path / "o.txt"
    assert run_cli(["export", str(rec), "--variant", "less", "--out", str(out)]) == 1
    assert "no program to export" in capsys.readouterr().err
    assert not out.exists()
