"""TEST DOUBLE: a scripted OpenAI-compatible HTTP server on 127.0.0.1. It is not a model.

It answers ``GET /v1/models`` from a fixed list and ``POST /v1/chat/completions`` by playing a script of
canned responses in order (text, tool calls, malformed tool-call arguments, 5xx, 429 with Retry-After,
missing usage, token log-probs, ...), and records every request so tests can assert on what a client
sent. Log-probs and progress values it returns are scripted numbers, not model outputs. Reusable by
any test that needs an endpoint::

    with ScriptedOpenAIServer() as server:
        server.script([completion("hi"), error(500, "boom"), completion(tool_calls=[("f", {"x": 1})])])
        ...  # point a client at server.url
        server.chat_bodies[0]["messages"]

A script entry is a :class:`Scripted` response or a callable ``(request_body: dict) -> Scripted`` (for
answers that depend on the request). An exhausted script answers 400 "loopback script exhausted"
(never retried, so a test that sends more than it scripted fails fast) unless ``default`` is given.
"""

from __future__ import annotations

import json
import socket
import struct
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any


@dataclass
class Scripted:
    """One canned HTTP response. ``delay_s``: seconds to wait before answering; ``reset``: close the
    connection with a TCP reset instead of answering (a crashed or restarted server)."""

    status: int = 200
    body: dict[str, Any] | str = field(default_factory=dict)
    headers: dict[str, str] = field(default_factory=dict)
    delay_s: float = 0.0
    reset: bool = False


Entry = Scripted | Callable[[dict[str, Any]], Scripted]


@dataclass
class Recorded:
    """A request as received: method, path, headers (lower-case names) and the JSON body (or None)."""

    method: str
    path: str
    headers: dict[str, str]
    body: dict[str, Any] | None


def completion(
    text: str | None = "",
    *,
    reasoning: str | None = None,
    reasoning_field: str = "reasoning_content",
    tool_calls: Sequence[tuple[str, dict[str, Any] | str]] | None = None,
    usage: tuple[int, int] | None = (10, 5),
    finish_reason: str | None = None,
    model: str = "test-model",
    delay_s: float = 0.0,
    logprobs: Sequence[Sequence[tuple[str, float]]] | None = None,
) -> Scripted:
    """A chat completion. ``tool_calls``: (name, arguments) pairs; a str argument is sent verbatim (so it
    can be malformed JSON). ``usage``: (prompt_tokens, completion_tokens), or None to omit the field.
    ``logprobs``: per completion token, its (token, log-prob) alternatives most likely first; the first
    pair is the sampled token. Sent in the OpenAI ``choices[0].logprobs.content`` shape."""
    message: dict[str, Any] = {"role": "assistant", "content": text}
    if reasoning is not None:
        message[reasoning_field] = reasoning
    if tool_calls:
        message["tool_calls"] = [
            {
                "id": f"call_{i}",
                "type": "function",
                "function": {"name": name, "arguments": args if isinstance(args, str) else json.dumps(args)},
            }
            for i, (name, args) in enumerate(tool_calls)
        ]
    body: dict[str, Any] = {
        "id": "chatcmpl-loopback",
        "object": "chat.completion",
        "created": 0,
        "model": model,
        "choices": [
            {
                "index": 0,
                "message": message,
                "finish_reason": finish_reason or ("tool_calls" if tool_calls else "stop"),
            }
        ],
    }
    if logprobs is not None:
        body["choices"][0]["logprobs"] = {"content": [_token_logprobs(alts) for alts in logprobs]}
    if usage is not None:
        body["usage"] = {"prompt_tokens": usage[0], "completion_tokens": usage[1], "total_tokens": sum(usage)}
    return Scripted(200, body, delay_s=delay_s)


def _token_logprobs(alternatives: Sequence[tuple[str, float]]) -> dict[str, Any]:
    def entry(token: str, lp: float) -> dict[str, Any]:
        return {"token": token, "logprob": lp, "bytes": list(token.encode())}

    token, lp = alternatives[0]
    return {**entry(token, lp), "top_logprobs": [entry(t, v) for t, v in alternatives]}


def image_count(body: dict[str, Any]) -> int:
    """How many image parts a chat request carries, over all its messages."""
    n = 0
    for msg in body.get("messages", []):
        content = msg.get("content")
        if isinstance(content, list):
            n += sum(isinstance(p, dict) and p.get("type") == "image_url" for p in content)
    return n


def request_text(body: dict[str, Any]) -> str:
    """All text of a chat request's messages, joined with newlines (text parts only, no image data)."""
    out = []
    for msg in body.get("messages", []):
        content = msg.get("content")
        if isinstance(content, str):
            out.append(content)
        elif isinstance(content, list):
            out += [p["text"] for p in content if isinstance(p, dict) and p.get("type") == "text"]
    return "\n".join(out)


def error(status: int, message: str, *, retry_after: float | str | None = None) -> Scripted:
    """An error response in vLLM's JSON shape; ``retry_after`` sets the Retry-After header (seconds)."""
    headers = {} if retry_after is None else {"Retry-After": str(retry_after)}
    body = {"error": {"message": message, "type": "LoopbackError", "code": status}}
    return Scripted(status, body, headers)


def has_media_in_tool_message(body: dict[str, Any]) -> bool:
    """Whether a chat request carries image parts inside a ``tool`` message."""
    for msg in body.get("messages", []):
        content = msg.get("content")
        if msg.get("role") == "tool" and isinstance(content, list):
            if any(isinstance(p, dict) and p.get("type") == "image_url" for p in content):
                return True
    return False


class ScriptedOpenAIServer:
    """The test double described in the module docstring. Thread-safe; use as a context manager.

    ``models``: ids listed by GET /models. ``reject_media_in_tool``: answer 400 (without consuming the
    script) to any chat request with images inside a tool message, like servers that only take text
    there. ``latency_s``: seconds every chat answer waits (simulated model time). ``api_key``: when set,
    requests without ``Authorization: Bearer <api_key>`` get 401.
    """

    def __init__(
        self,
        models: Sequence[str] = ("test-model",),
        *,
        reject_media_in_tool: bool = False,
        latency_s: float = 0.0,
        default: Entry | None = None,
        api_key: str | None = None,
    ) -> None:
        self.models = list(models)
        self.reject_media_in_tool = reject_media_in_tool
        self.latency_s = latency_s
        self.default = default
        self.api_key = api_key
        self.requests: list[Recorded] = []
        self.max_in_flight = 0  # most chat requests being answered at the same time
        self._in_flight = 0
        self._queue: deque[Entry] = deque()
        self._lock = threading.Lock()
        self._httpd: ThreadingHTTPServer | None = None
        self._thread: threading.Thread | None = None

    # ------------------------------------------------------------------------------------ lifecycle

    def start(self) -> ScriptedOpenAIServer:
        handler = _make_handler(self)
        httpd = _Server(("127.0.0.1", 0), handler)
        self._httpd = httpd
        self._thread = threading.Thread(
            target=httpd.serve_forever, kwargs={"poll_interval": 0.02}, name="loopback-openai", daemon=True
        )
        self._thread.start()
        return self

    def close(self) -> None:
        if self._httpd is not None:
            self._httpd.shutdown()
            self._httpd.server_close()
            self._httpd = None

    def __enter__(self) -> ScriptedOpenAIServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------------------------ scripting

    @property
    def url(self) -> str:
        """Base URL to give a client, ending in /v1."""
        if self._httpd is None:
            raise RuntimeError("the loopback server is not started")
        return f"http://127.0.0.1:{self._httpd.server_address[1]}/v1"

    def script(self, responses: Sequence[Entry]) -> ScriptedOpenAIServer:
        """Replace the queue of chat responses; returns self."""
        with self._lock:
            self._queue = deque(responses)
        return self

    @property
    def remaining(self) -> int:
        """Script entries not yet played."""
        with self._lock:
            return len(self._queue)

    @property
    def chat_bodies(self) -> list[dict[str, Any]]:
        """JSON bodies of the chat requests received, in order."""
        with self._lock:
            return [r.body or {} for r in self.requests if r.path.endswith("/chat/completions")]

    def _next(self, body: dict[str, Any]) -> Scripted:
        with self._lock:
            entry = self._queue.popleft() if self._queue else self.default
        if entry is None:
            return error(400, "loopback script exhausted: the test sent more requests than it scripted")
        return entry(body) if callable(entry) else entry


class _Server(ThreadingHTTPServer):
    request_queue_size = 256  # the stdlib's 5 drops connections when many clients connect at once
    daemon_threads = True

    def handle_error(self, request: Any, client_address: Any) -> None:
        import sys

        if isinstance(sys.exc_info()[1], OSError):  # a client that hung up, or a reset we injected
            return
        super().handle_error(request, client_address)


def _make_handler(server: ScriptedOpenAIServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"

        def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - the stdlib's signature
            pass  # keep test output clean

        def _record(self, body: dict[str, Any] | None) -> None:
            headers = {k.lower(): v for k, v in self.headers.items()}
            with server._lock:
                server.requests.append(Recorded(self.command, self.path, headers, body))

        def _send(self, resp: Scripted) -> None:
            if resp.reset:  # SO_LINGER 0: close() sends RST, the client sees "connection reset by peer"
                self.connection.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
                self.close_connection = True
                self.connection.close()
                return
            payload = resp.body if isinstance(resp.body, str) else json.dumps(resp.body)
            data = payload.encode()
            self.send_response(resp.status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            for k, v in resp.headers.items():
                self.send_header(k, v)
            self.end_headers()
            self.wfile.write(data)

        def _authorized(self) -> bool:
            if server.api_key is None:
                return True
            if self.headers.get("Authorization") == f"Bearer {server.api_key}":
                return True
            self._send(error(401, "missing or wrong API key"))
            return False

        def do_GET(self) -> None:  # noqa: N802 - the stdlib's name
            self._record(None)
            if not self._authorized():
                return
            if self.path.rstrip("/").endswith("/models"):
                data = [
                    {"id": m, "object": "model", "created": 0, "owned_by": "loopback"} for m in server.models
                ]
                self._send(Scripted(200, {"object": "list", "data": data}))
            else:
                self._send(error(404, f"no route {self.path}"))

        def do_POST(self) -> None:  # noqa: N802 - the stdlib's name
            length = int(self.headers.get("Content-Length") or 0)
            raw = self.rfile.read(length) if length else b""
            try:
                body = json.loads(raw or b"{}")
            except json.JSONDecodeError:
                body = {"_unparsable": raw.decode(errors="replace")}
            self._record(body)
            if not self._authorized():
                return
            if not self.path.rstrip("/").endswith("/chat/completions"):
                self._send(error(404, f"no route {self.path}"))
                return
            if server.reject_media_in_tool and has_media_in_tool_message(body):
                self._send(error(400, "image content is not supported in tool messages"))
                return
            with server._lock:
                server._in_flight += 1
                server.max_in_flight = max(server.max_in_flight, server._in_flight)
            try:
                resp = server._next(body)
                wait = server.latency_s + resp.delay_s
                if wait > 0:
                    time.sleep(wait)
            finally:
                with server._lock:
                    server._in_flight -= 1
            self._send(resp)

    return Handler
