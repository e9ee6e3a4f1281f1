"""Where program answers come from: one small interface and an OpenAI-compatible client.

Every backend turns chat messages into ``n`` raw answers (strings, unparsed). The
:class:`OpenAICompatibleBackend` speaks the chat-completions protocol through the
``openai`` package, so it serves OpenAI itself and local servers that mimic it (vLLM,
Ollama, llama.cpp's ``llama-server``); every call it makes is written to a JSONL
recording that :class:`~innatecoder.agents.foundation.replay.ReplayBackend` plays back
offline.
"""

from __future__ import annotations

import email.utils
import hashlib
import json
import logging
import math
import os
import time
import urllib.parse
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol, runtime_checkable

from innatecoder.agents.foundation.errors import BackendError
from innatecoder.agents.foundation.prompts import build_prompt
from innatecoder.agents.foundation.recording import RecordingWriter, check_messages

__all__ = [
    "CONSTRAIN_MODES",
    "Backend",
    "OpenAICompatibleBackend",
    "DUMMY_API_KEY",
    "MAX_RESPONSE_BYTES",
    "generate_for_task",
    "parse_completion",
]

#: Key sent to local servers (vLLM, Ollama, llama.cpp) that need none.
DUMMY_API_KEY = "sk-no-key-required"
#: How a server can be sent the DSL's grammar (``OpenAICompatibleBackend(constrain=)``).
CONSTRAIN_MODES = ("none", "llama.cpp", "vllm")

_LOG = logging.getLogger(__name__)

_OPENAI_HOST = "api.openai.com"
_RETRY_STATUS = frozenset({408, 409, 425, 429})

#: Largest reply body read from a server; past it the reply is refused as malformed
#: (128 answers of a few thousand tokens each fit many times over).
MAX_RESPONSE_BYTES = 64 * 2**20


class _BadReply(BackendError):
    """A reply the client cannot use (retried like a server error)."""


@runtime_checkable
class Backend(Protocol):
    """Anything that answers chat messages with raw text: a model server or a replay."""

    def generate(
        self,
        messages: Sequence[Mapping[str, str]],
        n: int = 1,
        temperature: float | None = None,
        *,
        task: str | None = None,
        variant: str | None = None,
    ) -> list[str]:
        """Return ``n`` raw answers to ``messages``.

        ``task`` and ``variant`` are labels stored with recorded answers (and used by a
        replay to match them); they do not change the request.
        """
        ...


def _is_int(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value: object) -> bool:
    return _is_int(value) or isinstance(value, float)


def _check_count(n: object) -> int:
    if not _is_int(n):
        raise TypeError(f"n must be an int, got {n!r}")
    if n < 1:
        raise ValueError(f"n must be at least 1, got {n}")
    return n


def _check_temperature(temperature: object) -> float:
    if isinstance(temperature, bool) or not isinstance(temperature, int | float):
        raise TypeError(f"temperature must be a number, got {temperature!r}")
    if not 0.0 <= float(temperature) <= 2.0:
        raise ValueError(f"temperature must lie in [0, 2], got {temperature}")
    return float(temperature)


def _backoff_delay(attempt: int, initial: float, longest: float) -> float:
    """Wait after failed attempt ``attempt`` (1, 2, ...): ``initial * 2**(k-1)``, capped.

    The exponent is capped too: ``2.0**1024`` overflows a float, and a large
    ``max_retries`` would get there.
    """
    return min(longest, initial * 2.0 ** min(attempt - 1, 64))


def _retry_after(exc: Exception) -> float | None:
    """Seconds a server asked us to wait (``Retry-After``), if it said so."""
    response = getattr(exc, "response", None)
    headers = getattr(response, "headers", None)
    if not headers:
        return None
    value = headers.get("retry-after-ms")
    if value is not None:
        try:
            return float(value) / 1000.0
        except ValueError:
            return None
    value = headers.get("retry-after")
    if value is None:
        return None
    try:
        return float(value)
    except ValueError:
        pass
    try:
        parsed = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    return max(0.0, parsed.timestamp() - time.time())


def _excerpt(data: bytes) -> str:
    text = data[:80].decode("utf-8", errors="replace")
    return repr(text) + ("..." if len(data) > 80 else "")


def parse_completion(body: bytes, content_type: str = "") -> list[str]:
    """Read the answers out of a chat-completions reply body, checking its shape.

    ``message.content`` of ``null`` (a refusal, a tool call) counts as an empty answer.

    Raises:
        BackendError: the body is not UTF-8 JSON, not an object, carries an ``error``,
            has no choices, or a choice lacks a message with string content.
    """
    kind = f" ({content_type})" if content_type else ""
    try:
        reply = json.loads(body.decode("utf-8"))
    except UnicodeDecodeError:
        raise _BadReply(
            f"the reply{kind} is not UTF-8 text: {_excerpt(body)}"
        ) from None
    except json.JSONDecodeError as exc:
        raise _BadReply(
            f"the reply{kind} is not valid JSON ({exc.msg}; cut short?): "
            f"{_excerpt(body)}"
        ) from None
    if not isinstance(reply, dict):
        raise _BadReply(
            f"the reply is not a JSON object but a {type(reply).__name__}: "
            f"{_excerpt(body)}"
        )
    if reply.get("error") is not None:
        error = reply["error"]
        message = error.get("message", error) if isinstance(error, dict) else error
        raise _BadReply(f"the reply is an error: {message!r:.200}")
    choices = reply.get("choices")
    if not isinstance(choices, list) or not choices:
        raise _BadReply(f"the reply has no choices: {_excerpt(body)}")
    answers: list[str] = []
    for number, choice in enumerate(choices):
        message = choice.get("message") if isinstance(choice, dict) else None
        if not isinstance(message, dict):
            raise _BadReply(f"choice {number} has no 'message' object: {choice!r:.80}")
        content = message.get("content")
        if content is not None and not isinstance(content, str):
            raise _BadReply(
                f"choice {number}'s message content is not a string: {content!r:.80}"
            )
        answers.append(_text(content or ""))
    return answers


def _text(content: str) -> str:
    """``content`` with lone surrogates (JSON escapes that are no text) as U+FFFD.

    A proxy that splits an emoji between two escapes sends them; they cannot be
    written to a UTF-8 recording.
    """
    try:
        content.encode("utf-8")
    except UnicodeEncodeError:
        return "".join("\ufffd" if "\ud800" <= c <= "\udfff" else c for c in content)
    return content


def _status_hint(status: int | None, key_from: str) -> str:
    """A likely cause for the client errors users make most."""
    if status == 404:
        return " (does base_url end in /v1, and does the server serve this model?)"
    if status in (401, 403):
        return f" (the server refused the API key: {key_from})"
    return ""


class OpenAICompatibleBackend:
    """Chat-completions client for OpenAI, vLLM, Ollama and llama.cpp servers.

    Servers that ignore ``n`` (answer one choice per request) are topped up with further
    calls until ``n`` answers are in hand; a server that sends more choices than asked
    for has the surplus dropped (the recording's ``returned`` says how many came).
    Failed requests (timeouts, connection errors, HTTP 408/409/425/429 and 5xx, and
    200 replies that are not a usable chat completion: cut-off JSON, an HTML page, a
    choice without a message) are retried with exponential backoff, honouring a
    server's ``Retry-After``; the ``openai`` client's own retries are switched off so
    the schedule is the one configured here and every attempt is counted in the
    recording.

    Args:
        model: Model name as the server knows it (``gpt-4o-mini``, ``llama3.1:8b``).
        base_url: Server URL ending in ``/v1`` (``None`` means OpenAI). Examples:
            vLLM ``http://localhost:8000/v1``, Ollama ``http://localhost:11434/v1``,
            llama.cpp ``http://localhost:8080/v1``.
        api_key_env: Environment variable holding the API key. When it is unset and
            the server is not OpenAI's, :data:`DUMMY_API_KEY` is sent; ``None`` always
            sends it.
        temperature: Default sampling temperature.
        max_tokens: Cap on answer length (``None``: the server's default).
        seed: Sampling seed for servers that accept one; request k of this backend
            sends ``seed + k``, so top-up requests do not repeat one sample.
        timeout: Seconds before one request is abandoned (and retried), also when
            the server keeps sending its reply a byte at a time.
        max_retries: Retries of one request before :class:`BackendError` is raised.
        backoff_initial: Wait before the first retry, in seconds; doubles each retry.
        backoff_max: Longest wait between two attempts, in seconds.
        max_n_per_call: Most choices asked for in one request (OpenAI allows 128).
        record_to: A JSONL path or :class:`RecordingWriter` every call is written to.
        extra_body: Extra JSON fields for the request (server-specific options).
        sleep: Function used to wait between retries (tests pass a fake).
        constrain: ``"none"``; ``"llama.cpp"`` sends the DSL's grammar as GBNF in
            the request's ``grammar`` field (llama.cpp's server); ``"vllm"`` sends
            it as ``structured_outputs.grammar`` (vLLM 0.10.2 on) and as
            ``guided_grammar`` (older vLLM), which each server ignores if it does
            not know it. A server that ignores the grammar still gets its answers
            parsed and rejects counted.
        language: whose grammar to send (``"karel"`` or ``"microrts"``).
        max_depth, max_sequence: bounds the sent grammar is unrolled to.
    """

    def __init__(
        self,
        model: str,
        *,
        base_url: str | None = None,
        api_key_env: str | None = "OPENAI_API_KEY",
        temperature: float = 1.0,
        max_tokens: int | None = None,
        seed: int | None = None,
        timeout: float = 120.0,
        max_retries: int = 5,
        backoff_initial: float = 1.0,
        backoff_max: float = 60.0,
        max_n_per_call: int = 128,
        record_to: str | os.PathLike[str] | RecordingWriter | None = None,
        extra_body: Mapping[str, Any] | None = None,
        sleep: Callable[[float], None] = time.sleep,
        constrain: str = "none",
        language: str = "karel",
        max_depth: int | None = 4,
        max_sequence: int | None = 6,
    ) -> None:
        if constrain not in CONSTRAIN_MODES:
            raise ValueError(
                f"constrain must be one of {CONSTRAIN_MODES}, got {constrain!r}"
            )
        if not isinstance(model, str) or not model:
            raise ValueError(f"model must be a non-empty string, got {model!r}")
        if base_url is not None and (
            not isinstance(base_url, str)
            or not base_url.startswith(("http://", "https://"))
            or not urllib.parse.urlsplit(base_url).hostname
        ):
            raise ValueError(
                "base_url must be an http:// or https:// URL with a host, such as "
                f"http://localhost:8000/v1; got {base_url!r}"
            )
        if not _is_number(timeout) or not 0 < timeout < math.inf:
            raise ValueError(
                f"timeout must be a positive, finite number of seconds, got {timeout!r}"
            )
        if not _is_int(max_retries) or max_retries < 0:
            raise ValueError(
                f"max_retries must be a non-negative int, got {max_retries!r}"
            )
        for name, value in (
            ("backoff_initial", backoff_initial),
            ("backoff_max", backoff_max),
        ):
            if not _is_number(value) or not 0 <= value < math.inf:
                raise ValueError(
                    f"{name} (seconds) must be a finite number >= 0, got {value!r}"
                )
        if max_tokens is not None and (not _is_int(max_tokens) or max_tokens < 1):
            raise ValueError(
                f"max_tokens must be a positive int or None, got {max_tokens!r}"
            )
        if seed is not None and not _is_int(seed):
            raise TypeError(f"seed must be an int or None, got {seed!r}")
        self.model = model
        self.base_url = base_url
        self.temperature = _check_temperature(temperature)
        self.max_tokens = max_tokens
        self.seed = seed
        self.timeout = float(timeout)
        self.max_retries = max_retries
        self.backoff_initial = float(backoff_initial)
        self.backoff_max = float(backoff_max)
        self.max_n_per_call = _check_count(max_n_per_call)
        self.extra_body = dict(extra_body or {})
        self.constrain = constrain
        self._grammar_fields: dict[str, Any] = {}
        self.grammar_sha256: str | None = None
        if constrain != "none":
            from innatecoder.agents.foundation.constrain import program_grammar

            dialect = "gbnf" if constrain == "llama.cpp" else "ebnf"
            text = program_grammar(
                language,
                dialect=dialect,
                max_depth=max_depth,
                max_sequence=max_sequence,
            )
            self.grammar_sha256 = hashlib.sha256(text.encode()).hexdigest()[:16]
            if constrain == "llama.cpp":
                self._grammar_fields = {"grammar": text}
            else:
                self._grammar_fields = {
                    "structured_outputs": {"grammar": text},
                    "guided_grammar": text,
                }
        self._sleep = sleep
        if record_to is None or isinstance(record_to, RecordingWriter):
            self.recorder = record_to
        else:
            self.recorder = RecordingWriter(record_to)
        self._api_key = self._resolve_key(api_key_env)
        self._key_from = (
            f"the key in ${api_key_env}"
            if self._api_key != DUMMY_API_KEY
            else "no key was set (api_key_env names the variable to read)"
        )
        self._client: Any = None
        self._requests = 0

    def _resolve_key(self, env: str | None) -> str:
        is_openai = self.base_url is None or _OPENAI_HOST in self.base_url
        key = os.environ.get(env) if env else None
        if key:
            return key
        if is_openai:
            where = (
                f"environment variable {env!r} holds no API key"
                if env
                else ("api_key_env is None, so no API key is read")
            )
            raise ValueError(
                f"OpenAI needs an API key but the {where}; set it, or point "
                "base_url at a local server (vLLM, Ollama, llama.cpp) that needs none"
            )
        return DUMMY_API_KEY

    @property
    def client(self) -> Any:
        """The ``openai.OpenAI`` client, built on first use (imported lazily)."""
        if self._client is None:
            try:
                import openai
            except ImportError as exc:  # pragma: no cover - openai is a declared extra
                raise ImportError(
                    "OpenAICompatibleBackend needs the 'openai' package: "
                    "pip install 'innatecoder[llm]'"
                ) from exc
            self._client = openai.OpenAI(
                api_key=self._api_key,
                base_url=self.base_url,
                timeout=self.timeout,
                max_retries=0,
            )
        return self._client

    def _is_retryable(self, exc: Exception) -> bool:
        import openai

        if isinstance(exc, openai.APIConnectionError):  # includes APITimeoutError
            return True
        if isinstance(exc, openai.APIStatusError):
            return exc.status_code in _RETRY_STATUS or exc.status_code >= 500
        return False

    def _attempt(self, kwargs: Mapping[str, Any]) -> list[str]:
        """Send one request and read its reply, within ``timeout`` seconds in all.

        The body is streamed so that a server sending a byte now and then cannot hold
        the request open past the deadline (the ``openai`` client's timeout bounds
        each wait for a byte, not the whole reply).
        """
        deadline = time.monotonic() + self.timeout
        completions = self.client.chat.completions
        body = bytearray()
        with completions.with_streaming_response.create(**kwargs) as response:
            content_type = response.headers.get("content-type", "")
            try:
                for chunk in response.iter_bytes():
                    body += chunk
                    if len(body) > MAX_RESPONSE_BYTES:
                        raise _BadReply(
                            f"the reply is longer than {MAX_RESPONSE_BYTES} bytes"
                        )
                    if time.monotonic() > deadline:
                        raise _BadReply(
                            f"the reply took longer than the timeout of "
                            f"{self.timeout:g} s ({len(body)} bytes had arrived)"
                        )
            except _BadReply:
                raise
            except Exception as exc:
                # the HTTP transport's own errors (a read timeout, a connection
                # closed mid-body), whichever package the openai client uses
                raise _BadReply(
                    f"reading the reply failed after {len(body)} bytes "
                    f"({type(exc).__name__}: {exc})"
                ) from exc
        return parse_completion(bytes(body), content_type)

    def _request(self, kwargs: Mapping[str, Any]) -> tuple[list[str], int]:
        """One request with retries; returns its answers and the attempts it took."""
        import openai

        attempt = 0
        while True:
            attempt += 1
            try:
                return self._attempt(kwargs), attempt
            except (openai.OpenAIError, _BadReply) as exc:
                retryable = isinstance(exc, _BadReply) or self._is_retryable(exc)
                where = (
                    f"chat completion at {self.base_url or 'OpenAI'!r} "
                    f"(model {self.model!r})"
                )
                why = "" if isinstance(exc, _BadReply) else f"{type(exc).__name__}: "
                why += str(exc)
                cause = exc.__cause__
                if isinstance(exc, openai.APIConnectionError) and cause is not None:
                    why += f" ({cause})"  # the reason: refused, unknown host, ...
                why += _status_hint(getattr(exc, "status_code", None), self._key_from)
                if not retryable or attempt > self.max_retries:
                    what = "gave up after" if retryable else "failed on"
                    raise BackendError(
                        f"{where} {what} attempt {attempt}: {why}"
                    ) from exc
                delay = _backoff_delay(attempt, self.backoff_initial, self.backoff_max)
                hinted = _retry_after(exc)
                if hinted is not None:
                    delay = min(self.backoff_max, max(0.0, hinted))
                _LOG.warning(
                    "%s: attempt %d of %d failed (%s); retrying in %.3g s",
                    where,
                    attempt,
                    self.max_retries + 1,
                    why,
                    delay,
                )
                self._sleep(delay)

    def generate(
        self,
        messages: Sequence[Mapping[str, str]],
        n: int = 1,
        temperature: float | None = None,
        *,
        task: str | None = None,
        variant: str | None = None,
    ) -> list[str]:
        """Ask the server for ``n`` answers; record every call; see :class:`Backend`."""
        checked = check_messages(messages)
        n = _check_count(n)
        temp = (
            self.temperature if temperature is None else _check_temperature(temperature)
        )
        answers: list[str] = []
        while len(answers) < n:
            ask = min(n - len(answers), self.max_n_per_call)
            kwargs: dict[str, Any] = {
                "model": self.model,
                "messages": checked,
                "n": ask,
                "temperature": temp,
            }
            if self.max_tokens is not None:
                kwargs["max_tokens"] = self.max_tokens
            if self.seed is not None:
                # a new seed per request, or a server that ignores n would answer
                # every top-up request with the same sample
                kwargs["seed"] = self.seed + self._requests
            self._requests += 1
            if self.extra_body or self._grammar_fields:
                kwargs["extra_body"] = {**self.extra_body, **self._grammar_fields}
            got, attempts = self._request(kwargs)
            # a server may send more choices than were asked for: keep exactly the
            # number asked, and record how many came (``returned``)
            returned, got = len(got), got[:ask]
            if self.recorder is not None:
                params = {k: v for k, v in kwargs.items() if k != "messages"}
                if self.extra_body:  # the grammar text is named, not repeated
                    params["extra_body"] = dict(self.extra_body)
                else:
                    params.pop("extra_body", None)
                if self.constrain != "none":
                    params["constrain"] = self.constrain
                    params["grammar_sha256"] = self.grammar_sha256
                params.update(
                    backend="openai-compatible",
                    base_url=self.base_url,
                    attempts=attempts,
                    returned=returned,
                )
                self.recorder.write_call(
                    checked, got, params=params, task=task, variant=variant
                )
            answers.extend(got)
        return answers


def generate_for_task(
    backend: Backend,
    task: str,
    n: int,
    *,
    variant: str = "more",
    temperature: float | None = None,
) -> list[str]:
    """Ask ``backend`` for ``n`` answers to the paper-style prompt for ``task``."""
    messages = build_prompt(task, variant)
    return backend.generate(messages, n, temperature, task=task, variant=variant)
