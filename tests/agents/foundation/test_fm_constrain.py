"""The server backend sends the exported grammar (llama.cpp, vLLM) and still counts rejects."""

from __future__ import annotations

import json

import pytest

from innatecoder.agents.cli import main
from innatecoder.agents.foundation import OpenAICompatibleBackend, build_prompt
from innatecoder.agents.foundation.local import program_grammar


def _backend(server, tmp_path, **kwargs):
    return OpenAICompatibleBackend(
        "test-model",
        base_url=server.base_url,
        record_to=tmp_path / "rec.jsonl",
        timeout=5.0,
        **kwargs,
    )


def test_llama_cpp_gets_the_gbnf_in_the_grammar_field(chat_server, tmp_path):
    """constrain='llama.cpp' puts the bounded GBNF in 'grammar'; the recording names it."""
    backend = _backend(chat_server, tmp_path, constrain="llama.cpp")
    backend.generate(build_prompt("Seeder"), n=2, task="Seeder", variant="more")
    (request,) = chat_server.requests
    assert request["grammar"] == program_grammar("karel", dialect="gbnf")
    assert "guided_grammar" not in request
    line = json.loads((tmp_path / "rec.jsonl").read_text().splitlines()[1])
    assert line["params"]["constrain"] == "llama.cpp"
    assert len(line["params"]["grammar_sha256"]) == 16
    assert "extra_body" not in line["params"]  # the grammar is not copied per answer


def test_vllm_gets_structured_outputs_and_the_legacy_field(chat_server, tmp_path):
    """constrain='vllm' sends structured_outputs.grammar and guided_grammar, with extras kept."""
    backend = _backend(
        chat_server,
        tmp_path,
        constrain="vllm",
        language="microrts",
        max_depth=None,
        max_sequence=None,
        extra_body={"top_k": 5},
    )
    backend.generate([{"role": "user", "content": "hi"}], n=1)
    (request,) = chat_server.requests
    text = program_grammar("microrts", max_depth=None, max_sequence=None)
    assert request["structured_outputs"] == {"grammar": text}
    assert request["guided_grammar"] == text and request["top_k"] == 5
    line = json.loads((tmp_path / "rec.jsonl").read_text().splitlines()[1])
    assert line["params"]["extra_body"] == {"top_k": 5}


def test_no_grammar_is_sent_by_default(chat_server, tmp_path):
    """Without constrain the request carries no grammar field."""
    _backend(chat_server, tmp_path).generate(build_prompt("Seeder"), n=1)
    (request,) = chat_server.requests
    assert not {"grammar", "guided_grammar", "structured_outputs"} & set(request)


def test_unknown_constrain_mode_is_refused():
    """A mode outside none/llama.cpp/vllm is a ValueError naming the choices."""
    with pytest.raises(ValueError, match="constrain must be one of"):
        OpenAICompatibleBackend("m", base_url="http://localhost:1/v1", constrain="xgr")


def test_cli_server_that_ignores_the_grammar_still_counts_rejects(
    chat_server, tmp_path, capsys
):
    """fm generate --constrain llama.cpp sends the grammar; unparseable answers are counted."""
    chat_server.answer_fn = lambda request, choice: (
        "run { move }" if choice == 0 else "I cannot write Karel"
    )
    out = tmp_path / "r.jsonl"
    code = main(
        ["fm", "generate", "--task", "Seeder", "--n", "3", "--model", "m",
         "--base-url", chat_server.base_url, "--constrain", "llama.cpp",
         "--out", str(out)]
    )  # fmt: skip
    assert code == 0
    assert "grammar" in chat_server.requests[0]
    assert "(1 programs parse, 2 rejected)" in capsys.readouterr().out


def test_cli_refuses_mismatched_constrain_and_backend(tmp_path, capsys):
    """xgrammar is for the local backend, llama.cpp for servers: usage errors, exit 2."""
    out = str(tmp_path / "r.jsonl")
    assert (
        main(["fm", "generate", "--task", "Seeder", "--model", "m", "--base-url",
              "http://localhost:9/v1", "--constrain", "xgrammar", "--out", out])
        == 2
    )  # fmt: skip
    assert "local backend's" in capsys.readouterr().err
    assert (
        main(["fm", "generate", "--task", "Seeder", "--backend", "local", "--model",
              str(tmp_path), "--constrain", "vllm", "--out", out])
        == 2
    )  # fmt: skip
    assert "is for servers" in capsys.readouterr().err
    assert main(["fm", "generate", "--out", out, "--model", "m"]) == 2
    assert "give --task (Karel) or --map" in capsys.readouterr().err
