"""The OpenAI-compatible backend against a local chat-completions server; replay."""

from __future__ import annotations

import json

import pytest

from innatecoder.agents.foundation import (
    DUMMY_API_KEY,
    Backend,
    BackendError,
    OpenAICompatibleBackend,
    RecordingError,
    RecordingWriter,
    ReplayBackend,
    ReplayError,
    build_prompt,
    generate_for_task,
    prompt_id,
    read_recording,
)


def make_backend(server, tmp_path, **kwargs):
    waits: list[float] = []
    kwargs.setdefault("timeout", 5.0)
    backend = OpenAICompatibleBackend(
        "test-model",
        base_url=server.base_url,
        record_to=tmp_path / "rec.jsonl",
        sleep=waits.append,
        backoff_initial=0.01,
        **kwargs,
    )
    return backend, waits


def test_generate_returns_n_answers_and_sends_the_request(chat_server, tmp_path):
    """One request carries model, messages, n and temperature; n answers come back."""
    backend, _ = make_backend(chat_server, tmp_path)
    messages = build_prompt("Seeder")
    answers = backend.generate(messages, n=3, temperature=0.7)
    assert len(answers) == 3 and len(set(answers)) == 3
    (request,) = chat_server.requests
    assert request["model"] == "test-model"
    assert request["n"] == 3 and request["temperature"] == 0.7
    assert request["messages"] == messages
    assert chat_server.headers[0]["authorization"] == f"Bearer {DUMMY_API_KEY}"
    assert isinstance(backend, Backend)


def test_api_key_comes_from_the_named_environment_variable(
    chat_server, tmp_path, monkeypatch
):
    """The key in the configured variable is sent as the bearer token."""
    monkeypatch.setenv("MY_FM_KEY", "sk-test-123")
    backend, _ = make_backend(chat_server, tmp_path, api_key_env="MY_FM_KEY")
    backend.generate(build_prompt("Snake"), n=1)
    assert chat_server.headers[0]["authorization"] == "Bearer sk-test-123"
    text = (tmp_path / "rec.jsonl").read_text()
    assert "sk-test-123" not in text


def test_openai_without_key_is_a_clear_error(monkeypatch):
    """Pointing at OpenAI with no key set raises ValueError naming the variable."""
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    with pytest.raises(ValueError, match="OPENAI_API_KEY"):
        OpenAICompatibleBackend("gpt-4o-mini")


def test_server_ignoring_n_is_topped_up_with_more_calls(chat_server, tmp_path):
    """A server that returns one choice per request gets asked until n are in."""
    chat_server.ignore_n = True
    backend, _ = make_backend(chat_server, tmp_path)
    answers = backend.generate(build_prompt("Harvester"), n=4)
    assert len(answers) == 4
    assert [r["n"] for r in chat_server.requests] == [4, 3, 2, 1]
    assert "seed" not in chat_server.requests[0]
    recording = read_recording(tmp_path / "rec.jsonl")
    assert [a.call for a in recording.answers] == [0, 1, 2, 3]


def test_max_n_per_call_splits_large_requests(chat_server, tmp_path):
    """n above max_n_per_call is spread over several requests."""
    backend, _ = make_backend(chat_server, tmp_path, max_n_per_call=3)
    assert len(backend.generate(build_prompt("TopOff"), n=7)) == 7
    assert [r["n"] for r in chat_server.requests] == [3, 3, 1]


@pytest.mark.parametrize("status", [500, 429, 503])
def test_retries_after_server_error(chat_server, tmp_path, status):
    """A 5xx or 429 is retried after a wait (Retry-After if sent), then succeeds."""
    chat_server.script = [("status", status)]
    backend, waits = make_backend(chat_server, tmp_path)
    answers = backend.generate(build_prompt("DoorKey"), n=2)
    assert len(answers) == 2
    assert len(chat_server.requests) == 2
    # the 429 reply carries retry-after-ms: 1, which wins over the 0.01 s backoff
    assert waits == pytest.approx([0.001 if status == 429 else 0.01])
    (record, _) = read_recording(tmp_path / "rec.jsonl").answers
    assert record.params["attempts"] == 2


def test_backoff_grows_exponentially_and_gives_up(chat_server, tmp_path):
    """Waits double between attempts; after max_retries a BackendError is raised."""
    chat_server.script = [("status", 500)] * 4
    backend, waits = make_backend(chat_server, tmp_path, max_retries=3)
    with pytest.raises(BackendError, match="gave up after attempt 4"):
        backend.generate(build_prompt("DoorKey"))
    assert waits == pytest.approx([0.01, 0.02, 0.04])
    assert len(chat_server.requests) == 4


def test_client_error_is_not_retried(chat_server, tmp_path):
    """A 400 fails at once with a BackendError naming the status."""
    chat_server.script = [("status", 400)]
    backend, waits = make_backend(chat_server, tmp_path)
    with pytest.raises(BackendError, match="BadRequestError"):
        backend.generate(build_prompt("Maze" + "Sparse"))
    assert waits == [] and len(chat_server.requests) == 1


def test_timeout_is_retried(chat_server, tmp_path):
    """A request slower than the timeout is abandoned and retried."""
    chat_server.script = [("sleep", 1.5)]
    backend, waits = make_backend(chat_server, tmp_path, timeout=0.3)
    answers = backend.generate(build_prompt("OneStroke"), n=1)
    assert len(answers) == 1 and len(waits) == 1
    assert len(chat_server.requests) == 2


def test_recording_then_replay_reproduces_the_answers(chat_server, tmp_path):
    """Answers replayed from the recording equal those the server gave, in order."""
    backend, _ = make_backend(chat_server, tmp_path)
    first = generate_for_task(backend, "Seeder", 5, variant="less", temperature=0.9)
    second = generate_for_task(backend, "Seeder", 2, variant="less")
    replay = ReplayBackend(tmp_path / "rec.jsonl")
    assert generate_for_task(replay, "Seeder", 5, variant="less") == first
    assert generate_for_task(replay, "Seeder", 2, variant="less") == second
    with pytest.raises(ReplayError, match="7 answers"):
        generate_for_task(replay, "Seeder", 1, variant="less")
    replay.reset()
    assert replay.generate(build_prompt("Seeder", "less"), n=7) == first + second


def test_recording_holds_prompt_parameters_and_timestamp(chat_server, tmp_path):
    """Every answer line names its prompt, parameters, source and time."""
    backend, _ = make_backend(chat_server, tmp_path, max_tokens=64, seed=3)
    backend.generate(build_prompt("Snake"), n=2, task="Snake", variant="more")
    lines = [json.loads(x) for x in (tmp_path / "rec.jsonl").read_text().splitlines()]
    assert [x["type"] for x in lines] == ["prompt", "answer", "answer"]
    assert lines[0]["messages"] == build_prompt("Snake")
    answer = lines[1]
    assert answer["prompt_id"] == prompt_id(build_prompt("Snake"))
    assert answer["params"]["model"] == "test-model"
    assert answer["params"]["max_tokens"] == 64 and answer["params"]["seed"] == 3
    assert answer["params"]["base_url"] == chat_server.base_url
    assert answer["source"] == "model" and answer["timestamp"].endswith("Z")
    assert answer["task"] == "Snake" and answer["variant"] == "more"


def test_replay_by_task_ignores_prompt_wording(tmp_path):
    """match='task' replays answers recorded under a differently worded prompt."""
    writer = RecordingWriter(tmp_path / "r.jsonl")
    old = [{"role": "user", "content": "an older prompt for Seeder"}]
    writer.write_call(old, ["a", "b"], params={}, task="Seeder", variant="more")
    strict = ReplayBackend(tmp_path / "r.jsonl")
    with pytest.raises(ReplayError, match="no answer"):
        generate_for_task(strict, "Seeder", 1)
    loose = ReplayBackend(tmp_path / "r.jsonl", match="task", cycle=True)
    assert generate_for_task(loose, "Seeder", 3) == ["a", "b", "a"]


def test_appending_continues_call_numbers_without_repeating_prompts(tmp_path):
    """A second writer on the same file adds calls after the first one's."""
    messages = build_prompt("FourCorners")
    RecordingWriter(tmp_path / "r.jsonl").write_call(messages, ["x"], params={})
    RecordingWriter(tmp_path / "r.jsonl").write_call(messages, ["y", "z"], params={})
    recording = read_recording(tmp_path / "r.jsonl")
    assert len(recording.prompts) == 1
    assert [(a.call, a.choice, a.answer) for a in recording.answers] == [
        (0, 0, "x"),
        (1, 0, "y"),
        (1, 1, "z"),
    ]


@pytest.mark.parametrize(
    "line, message",
    [
        ("not json", "not valid JSON"),
        ('{"type": "mystery"}', "unknown line type"),
        ('{"type": "answer", "prompt_id": "abc", "answer": 3}', "'answer' must be str"),
        ('{"type": "answer", "prompt_id": "abc", "answer": "x"}', "unknown prompt_id"),
    ],
)
def test_malformed_recordings_are_rejected_clearly(tmp_path, line, message):
    """Bad lines raise RecordingError (a ValueError) naming the problem."""
    path = tmp_path / "bad.jsonl"
    path.write_text(line + "\n")
    with pytest.raises(RecordingError, match=message):
        read_recording(path)


@pytest.mark.parametrize(
    "kwargs, error",
    [
        ({"n": 0}, ValueError),
        ({"n": 2.5}, TypeError),
        ({"temperature": 3.0}, ValueError),
        ({"messages": "hello"}, TypeError),
        ({"messages": [{"role": "robot", "content": "x"}]}, ValueError),
    ],
)
def test_bad_arguments_raise_before_any_request(chat_server, tmp_path, kwargs, error):
    """Bad n, temperature or messages raise TypeError/ValueError, sending nothing."""
    backend, _ = make_backend(chat_server, tmp_path)
    call = {"messages": build_prompt("Seeder"), "n": 1, "temperature": None}
    call.update(kwargs)
    with pytest.raises(error):
        backend.generate(call["messages"], call["n"], call["temperature"])
    assert chat_server.requests == []


def test_bad_constructor_arguments_are_rejected():
    """A bad URL, timeout or retry count is refused with ValueError."""
    with pytest.raises(ValueError, match="base_url"):
        OpenAICompatibleBackend("m", base_url="localhost:8000")
    with pytest.raises(ValueError, match="timeout"):
        OpenAICompatibleBackend("m", base_url="http://x/v1", timeout=0)
    with pytest.raises(ValueError, match="max_retries"):
        OpenAICompatibleBackend("m", base_url="http://x/v1", max_retries=-1)


def test_importing_the_layer_does_not_import_openai():
    """The openai package loads only when a client is first built."""
    import subprocess
    import sys

    code = (
        "import sys, innatecoder.agents.foundation as f\n"
        "f.load_corpus('Seeder'); f.build_prompt('Seeder')\n"
        "b = f.OpenAICompatibleBackend('m', base_url='http://127.0.0.1:9/v1')\n"
        "assert 'openai' not in sys.modules, 'openai imported early'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_seeded_requests_get_distinct_seeds(chat_server, tmp_path):
    """With a seed, request k sends seed + k, so top-ups are not copies."""
    chat_server.ignore_n = True
    backend, _ = make_backend(chat_server, tmp_path, seed=7)
    backend.generate(build_prompt("Harvester"), n=3)
    assert [r["seed"] for r in chat_server.requests] == [7, 8, 9]


def _completion(choices):
    return {"id": "c", "object": "chat.completion", "created": 0, "model": "m",
            "choices": choices}  # fmt: skip


_MALFORMED = {
    "truncated JSON": ("raw", b'{"id": "c", "choices": [{"index": 0, "mess', "json"),
    "HTML page": ("raw", b"<html><body>502 Bad Gateway</body></html>", "text/html"),
    "empty body": ("raw", b"", "application/json"),
    "non-UTF-8 body": ("raw", b'{"choices": "\xff\xfe"}', "application/json"),
    "JSON list": ("json", [1, 2, 3]),
    "no choices": ("json", _completion([])),
    "choice without message": ("json", _completion([{"index": 0}])),
    "choice that is a string": ("json", _completion(["run { move }"])),
    "content that is a number": (
        "json",
        _completion([{"index": 0, "message": {"role": "assistant", "content": 5}}]),
    ),
    "error object with status 200": ("json", {"error": {"message": "model busy"}}),
    "connection closed mid-reply": ("cut",),
}


@pytest.mark.parametrize("step", _MALFORMED.values(), ids=list(_MALFORMED))
def test_malformed_answer_is_retried_then_succeeds(chat_server, tmp_path, step):
    """A 200 reply the client cannot use is retried like a server error."""
    if step[0] == "raw" and step[2] == "json":
        step = ("raw", step[1], "application/json")
    chat_server.script = [step]
    backend, waits = make_backend(chat_server, tmp_path)
    answers = backend.generate(build_prompt("Seeder"), n=2)
    assert len(answers) == 2 and all(isinstance(a, str) for a in answers)
    assert len(chat_server.requests) == 2 and len(waits) == 1
    assert read_recording(tmp_path / "rec.jsonl").answers[0].params["attempts"] == 2


@pytest.mark.parametrize(
    "step, reason",
    [
        (("raw", b'{"choices": [', "application/json"), "not valid JSON"),
        (("raw", b"<html>oops</html>", "text/html"), "text/html"),
        (("json", [1, 2]), "not a JSON object"),
        (("json", _completion([{"index": 0}])), "choice 0 has no 'message'"),
        (("json", {"error": {"message": "model busy"}}), "model busy"),
    ],
)
def test_malformed_answers_end_in_backend_error(chat_server, tmp_path, step, reason):
    """A server that keeps answering nonsense gives a BackendError saying why."""
    chat_server.script = [step] * 3
    backend, waits = make_backend(chat_server, tmp_path, max_retries=2)
    with pytest.raises(BackendError, match="gave up after attempt 3") as info:
        backend.generate(build_prompt("Seeder"))
    assert reason in str(info.value)
    assert len(waits) == 2
    assert not (tmp_path / "rec.jsonl").exists()


def test_surplus_choices_are_dropped_and_counted(chat_server, tmp_path):
    """A server sending 5 choices for n=2 yields and records exactly 2."""
    chat_server.script = [("count", 5)]
    backend, _ = make_backend(chat_server, tmp_path)
    answers = backend.generate(build_prompt("Snake"), n=2)
    records = read_recording(tmp_path / "rec.jsonl").answers
    assert [r.answer for r in records] == answers and len(answers) == 2
    assert records[0].params["returned"] == 5 and records[0].params["n"] == 2


def test_a_server_trickling_bytes_is_timed_out(chat_server, tmp_path):
    """A reply that arrives a few bytes at a time is abandoned after the timeout."""
    chat_server.script = [("trickle", 0.05)]
    backend, waits = make_backend(chat_server, tmp_path, timeout=0.3)
    assert len(backend.generate(build_prompt("Seeder"), n=1)) == 1
    assert len(waits) == 1 and len(chat_server.requests) == 2


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"timeout": float("inf")}, "timeout"),
        ({"timeout": float("nan")}, "timeout"),
        ({"backoff_max": float("nan")}, "backoff"),
        ({"max_tokens": 0}, "max_tokens"),
        ({"seed": "7"}, "seed"),
        ({"max_retries": True}, "max_retries"),
    ],
)
def test_unbounded_or_mistyped_settings_are_refused(kwargs, match):
    """Infinite/NaN timeouts, a zero max_tokens or a string seed raise at once."""
    with pytest.raises((TypeError, ValueError), match=match):
        OpenAICompatibleBackend("m", base_url="http://127.0.0.1:9/v1", **kwargs)


def test_lone_surrogates_in_an_answer_are_recorded_as_replacement_chars(
    chat_server, tmp_path
):
    """A reply escaping half an emoji is kept (as U+FFFD) and the recording reads."""
    chat_server.answer_fn = lambda request, choice: "run { move } \ud83d"
    backend, _ = make_backend(chat_server, tmp_path)
    assert backend.generate(build_prompt("Seeder")) == ["run { move } \ufffd"]
    (record,) = read_recording(tmp_path / "rec.jsonl").answers
    assert record.answer == "run { move } \ufffd"


def test_base_url_without_a_host_is_refused():
    """'http://:8000/v1' (a host left out) is a ValueError, not 31 s of retries."""
    with pytest.raises(ValueError, match="with a host"):
        OpenAICompatibleBackend("m", base_url="http://:8000/v1")


@pytest.mark.parametrize(
    "status, hint", [(404, "end in /v1"), (401, "refused the API key: no key")]
)
def test_client_errors_carry_a_hint(chat_server, tmp_path, status, hint):
    """A 404 asks about /v1 and the model; a 401 says where the key came from."""
    chat_server.script = [("status", status)]
    backend, _ = make_backend(chat_server, tmp_path)
    with pytest.raises(BackendError, match=hint):
        backend.generate(build_prompt("Seeder"))


def test_a_refused_connection_names_the_reason(tmp_path):
    """A server that is not running gives a BackendError saying 'refused'."""
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    backend = OpenAICompatibleBackend(
        "m", base_url=f"http://127.0.0.1:{port}/v1", max_retries=0
    )
    with pytest.raises(BackendError, match="(?i)refused"):
        backend.generate(build_prompt("Seeder"))


def test_each_retry_is_logged_with_its_reason(chat_server, tmp_path, caplog):
    """A failed attempt logs a warning naming the error and the wait."""
    chat_server.script = [("raw", b"<html/>", "text/html")]
    backend, _ = make_backend(chat_server, tmp_path)
    with caplog.at_level("WARNING", logger="innatecoder.agents.foundation.backends"):
        backend.generate(build_prompt("Seeder"))
    (message,) = caplog.messages
    assert "attempt 1 of 6 failed" in message and "not valid JSON" in message
    assert "retrying in 0.01 s" in message


def test_backoff_stays_finite_after_a_thousand_attempts():
    """The wait after attempt 2000 is backoff_max, not an OverflowError."""
    from innatecoder.agents.foundation.backends import _backoff_delay

    assert _backoff_delay(1, 1.0, 60.0) == 1.0 and _backoff_delay(3, 1.0, 60.0) == 4.0
    assert _backoff_delay(2000, 1.0, 60.0) == 60.0
    assert _backoff_delay(2000, 0.0, 60.0) == 0.0
