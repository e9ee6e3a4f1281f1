"""A tiny chat-completions server on 127.0.0.1 for testing the OpenAI-compatible client."""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import pytest


class ChatServer:
    """Speaks enough of ``POST /v1/chat/completions`` for the client tests.

    Each request takes the next scripted step from ``script`` (then falls back to
    answering normally): ``("status", code)`` answers with that HTTP error,
    ``("sleep", seconds)`` stalls before answering (to trigger client timeouts),
    ``("raw", body, content_type)`` answers 200 with exactly those bytes,
    ``("json", obj)`` answers 200 with ``obj`` as JSON, ``("count", k)`` answers with
    ``k`` choices whatever ``n`` says, ``("cut",)`` announces the whole reply but
    closes the connection half way, and ``("trickle", seconds)`` sends the reply a few
    bytes at a time with that pause between them (a server that never quite stalls).
    Normal answers are ``answer_fn(request_number, choice)``; with ``ignore_n`` the
    server returns a single choice whatever ``n`` says, as Ollama and llama.cpp do.
    """

    def __init__(self) -> None:
        self.script: list[tuple[Any, ...]] = []
        self.requests: list[dict[str, Any]] = []
        self.headers: list[dict[str, str]] = []
        self.ignore_n = False
        self.answer_fn = lambda request, choice: (
            f"<program>run {{ REPEAT R={choice % 20} {{ move }} }}</program> #{request}"
        )
        self._lock = threading.Lock()
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: Any) -> None:
                pass

            def _send(
                self,
                code: int,
                body: Any,
                extra: dict[str, str],
                *,
                content_type: str = "application/json",
                step: tuple[Any, ...] = ("ok",),
            ) -> None:
                data = body if isinstance(body, bytes) else json.dumps(body).encode()
                try:
                    self.send_response(code)
                    self.send_header("Content-Type", content_type)
                    self.send_header("Content-Length", str(len(data)))
                    for key, value in extra.items():
                        self.send_header(key, value)
                    self.end_headers()
                    if step[0] == "cut":
                        self.wfile.write(data[: len(data) // 2])
                        self.wfile.flush()
                        self.close_connection = True
                    elif step[0] == "trickle":
                        for start in range(0, len(data), 8):
                            self.wfile.write(data[start : start + 8])
                            self.wfile.flush()
                            time.sleep(step[1])
                    else:
                        self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass

            def do_POST(self) -> None:
                length = int(self.headers.get("Content-Length", 0))
                body = json.loads(self.rfile.read(length) or b"{}")
                with server._lock:
                    number = len(server.requests)
                    server.requests.append(body)
                    server.headers.append(
                        {k.lower(): v for k, v in self.headers.items()}
                    )
                    step = server.script.pop(0) if server.script else ("ok",)
                if self.path != "/v1/chat/completions":
                    self._send(404, {"error": {"message": "not found"}}, {})
                    return
                if step[0] == "status":
                    extra = {"retry-after-ms": "1"} if step[1] == 429 else {}
                    error = {"message": f"scripted {step[1]}", "type": "server_error"}
                    self._send(step[1], {"error": error}, extra)
                    return
                if step[0] == "raw":
                    self._send(200, step[1], {}, content_type=step[2])
                    return
                if step[0] == "json":
                    self._send(200, step[1], {})
                    return
                if step[0] == "sleep":
                    time.sleep(step[1])
                count = 1 if server.ignore_n else int(body.get("n", 1))
                if step[0] == "count":
                    count = step[1]
                choices = [
                    {
                        "index": i,
                        "message": {
                            "role": "assistant",
                            "content": server.answer_fn(number, i),
                        },
                        "finish_reason": "stop",
                    }
                    for i in range(count)
                ]
                reply = {
                    "id": f"chatcmpl-{number}",
                    "object": "chat.completion",
                    "created": int(time.time()),
                    "model": body.get("model", "test-model"),
                    "choices": choices,
                    "usage": {
                        "prompt_tokens": 1,
                        "completion_tokens": 1,
                        "total_tokens": 2,
                    },
                }
                self._send(200, reply, {}, step=step)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.base_url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        self.thread = threading.Thread(
            target=self.httpd.serve_forever, args=(0.02,), daemon=True
        )
        self.thread.start()

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


@pytest.fixture
def chat_server(monkeypatch: pytest.MonkeyPatch) -> Iterator[ChatServer]:
    """A running local chat-completions server (no network), stopped afterwards."""
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.delenv("NO_PROXY", raising=False)
    for name in ("HTTP_PROXY", "HTTPS_PROXY", "ALL_PROXY", "http_proxy", "https_proxy"):
        monkeypatch.delenv(name, raising=False)
    server = ChatServer()
    yield server
    server.close()
