"""TEST DOUBLE: an OpenAI-compatible loopback server run in its OWN process, for benchmarks. Not a model.

Every ``POST /v1/chat/completions`` waits ``latency_s`` seconds (a stand-in for generation time) and
answers the canned completion ``"ok"`` built by ``tests/loopback_server.py``'s ``completion()``;
``GET /v1/models`` lists ``test-model``. Nothing is generated: the answer and its usage numbers are
fixed, scripted values.

Why its own process: a server inside the benchmark's interpreter shares the client's GIL and event
loop, so its work is charged to the client and its threads slow the client down. Two kinds:

- ``asyncio`` (default): a small HTTP/1.1 keep-alive server on the standard library's asyncio streams;
  the latency is an ``asyncio.sleep``, so 256 waiting requests cost no threads. It parses each request
  body as JSON and counts the image parts it carries, like a real endpoint would read them.
- ``threading``: ``tests/loopback_server.py``'s ``ScriptedOpenAIServer`` (a ``ThreadingHTTPServer``,
  one thread per connection sleeping in ``time.sleep``), to compare with the in-process set-up the
  benchmark used before.

The parent talks to the child over its stdin/stdout, one JSON line each way: the child first prints
``{"url": ...}``; ``stats`` returns counters (requests, images, connections, max in flight) and
``reset`` zeroes them. Run alone: ``.venv/bin/python bench/loopback_process.py --latency 1``.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

# tests/ after the repository: its tests/ars/<name> folders would shadow the ars.<name> packages
sys.path.append(str(Path(__file__).resolve().parents[1] / "tests"))

from loopback_server import ScriptedOpenAIServer, completion, image_count  # noqa: E402

_LABEL = "loopback TEST DOUBLE (not a model)"


class _Stats:
    """Counters read by the control thread; plain ints, updated on the event loop (or under a lock)."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.requests = 0  # chat completions answered
        self.images = 0  # image parts seen in those requests
        self.connections = 0  # TCP connections accepted
        self.in_flight = 0
        self.max_in_flight = 0
        self.bad = 0  # requests answered with an error (unparsable, unknown route)

    def as_dict(self) -> dict[str, int]:
        keys = ("requests", "images", "connections", "in_flight", "max_in_flight", "bad")
        return {k: getattr(self, k) for k in keys}


def _response(status: int, payload: dict[str, Any]) -> bytes:
    data = json.dumps(payload).encode()
    reason = {200: "OK", 400: "Bad Request", 404: "Not Found"}.get(status, "Error")
    head = (
        f"HTTP/1.1 {status} {reason}\r\nContent-Type: application/json\r\n"
        f"Content-Length: {len(data)}\r\nConnection: keep-alive\r\n\r\n"
    )
    return head.encode("latin-1") + data


def _error(status: int, message: str) -> bytes:
    return _response(status, {"error": {"message": message, "type": "LoopbackError", "code": status}})


async def _serve_asyncio(latency_s: float, stats: _Stats, ready: threading.Event, out: dict) -> None:
    ok = _response(200, completion("ok").body)  # built once: the answer is canned
    models = _response(
        200,
        {"object": "list", "data": [{"id": "test-model", "object": "model", "created": 0, "owned_by": "x"}]},
    )

    async def handle(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        stats.connections += 1
        try:
            while True:
                try:
                    head = await reader.readuntil(b"\r\n\r\n")
                except (asyncio.IncompleteReadError, ConnectionError):
                    return  # the client closed its keep-alive connection
                lines = head.decode("latin-1").split("\r\n")
                method, path = lines[0].split(" ", 2)[:2]
                headers = {}
                for line in lines[1:]:
                    if ":" in line:
                        k, v = line.split(":", 1)
                        headers[k.strip().lower()] = v.strip()
                if "chunked" in headers.get("transfer-encoding", "").lower():
                    stats.bad += 1
                    writer.write(_error(400, "chunked request bodies are not supported by this test double"))
                    await writer.drain()
                    return
                length = int(headers.get("content-length") or 0)
                raw = await reader.readexactly(length) if length else b""
                route = path.split("?", 1)[0].rstrip("/")
                if method == "POST" and route.endswith("/chat/completions"):
                    try:
                        body = json.loads(raw or b"{}")
                    except json.JSONDecodeError:
                        stats.bad += 1
                        writer.write(_error(400, "request body is not JSON"))
                    else:
                        stats.images += image_count(body)
                        stats.in_flight += 1
                        stats.max_in_flight = max(stats.max_in_flight, stats.in_flight)
                        try:
                            await asyncio.sleep(latency_s)
                        finally:
                            stats.in_flight -= 1
                        stats.requests += 1
                        writer.write(ok)
                elif method == "GET" and route.endswith("/models"):
                    writer.write(models)
                else:
                    stats.bad += 1
                    writer.write(_error(404, f"no route {method} {path}"))
                await writer.drain()
                if headers.get("connection", "").lower() == "close":
                    return
        except ConnectionError:
            return
        finally:
            writer.close()

    server = await asyncio.start_server(handle, "127.0.0.1", 0, backlog=4096, limit=2**22)
    out["url"] = f"http://127.0.0.1:{server.sockets[0].getsockname()[1]}/v1"
    ready.set()
    async with server:
        await server.serve_forever()


def _child(kind: str, latency_s: float) -> None:
    """Body of the server process: serve, and answer control lines on stdin until it closes."""
    stats = _Stats()
    if kind == "asyncio":
        ready, out = threading.Event(), {}
        threading.Thread(
            target=lambda: asyncio.run(_serve_asyncio(latency_s, stats, ready, out)), daemon=True
        ).start()
        ready.wait()
        url, read = out["url"], stats.as_dict
        reset = stats.reset
    else:
        server = ScriptedOpenAIServer(latency_s=latency_s, default=completion("ok")).start()
        url = server.url
        lock = threading.Lock()

        def drain() -> None:  # it records every request body: fold them into counters, keep memory flat
            while True:
                with server._lock:
                    chat = [r.body or {} for r in server.requests if r.path.endswith("/chat/completions")]
                    server.requests.clear()
                with lock:
                    stats.requests += len(chat)
                    stats.images += sum(image_count(b) for b in chat)
                time.sleep(0.2)

        threading.Thread(target=drain, daemon=True).start()

        def read() -> dict[str, int]:
            time.sleep(0.3)  # let the drain thread fold in the last requests
            with lock:
                return {
                    "requests": stats.requests,
                    "images": stats.images,
                    "max_in_flight": server.max_in_flight,
                }

        def reset() -> None:
            time.sleep(0.3)
            with lock:
                stats.reset()
            server.max_in_flight = 0

    print(json.dumps({"url": url, "kind": kind, "latency_s": latency_s, "label": _LABEL}), flush=True)
    for line in sys.stdin:
        cmd = line.strip()
        if cmd == "stats":
            print(json.dumps(read()), flush=True)
        elif cmd == "reset":
            reset()
            print("{}", flush=True)


class LoopbackProcess:
    """Starts the server process; use as a context manager. ``pid`` lets the caller measure its CPU."""

    def __init__(self, latency_s: float, kind: str = "asyncio") -> None:
        if kind not in ("asyncio", "threading"):
            raise ValueError(f"server kind {kind!r} is unknown; use asyncio or threading")
        self.latency_s, self.kind = latency_s, kind
        self._proc: subprocess.Popen[str] | None = None
        self.url = ""

    def __enter__(self) -> LoopbackProcess:
        self._proc = subprocess.Popen(
            [
                sys.executable,
                str(Path(__file__).resolve()),
                "--kind",
                self.kind,
                "--latency",
                str(self.latency_s),
            ],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        first = self._proc.stdout.readline()
        if not first:
            raise RuntimeError(f"the loopback server process exited with {self._proc.wait()}")
        self.url = json.loads(first)["url"]
        return self

    def __exit__(self, *exc: object) -> None:
        if self._proc is not None:
            self._proc.stdin.close()  # the child leaves its stdin loop and exits
            try:
                self._proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
            self._proc = None

    @property
    def pid(self) -> int:
        if self._proc is None:
            raise RuntimeError("the loopback server process is not started")
        return self._proc.pid

    def _ask(self, cmd: str) -> dict[str, int]:
        if self._proc is None:
            raise RuntimeError("the loopback server process is not started")
        self._proc.stdin.write(cmd + "\n")
        self._proc.stdin.flush()
        return json.loads(self._proc.stdout.readline())

    def stats(self) -> dict[str, int]:
        return self._ask("stats")

    def reset(self) -> None:
        self._ask("reset")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kind", choices=("asyncio", "threading"), default="asyncio")
    ap.add_argument("--latency", type=float, default=1.0, help="seconds every chat answer waits")
    args = ap.parse_args()
    _child(args.kind, args.latency)


if __name__ == "__main__":
    main()
