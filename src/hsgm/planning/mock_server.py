"""A real local OpenAI-compatible HTTP server for tests and benchmarks (127.0.0.1, threaded).

Serves `POST /v1/chat/completions` and `GET /v1/models`. Replies come from a script (a list
of `MockReply` or strings, consumed in order), or from a callable given the request body;
optional fixed latency; injectable failures (HTTP status, malformed body). Requests are
recorded (bodies, and whether an Authorization header came; the header itself is not kept).
"""

from __future__ import annotations

import argparse
import json
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

DEFAULT_CONTENT = '{"movement": "", "observation": "", "thought": "", "plan": "", "action": "STOP"}'


@dataclass(frozen=True)
class MockReply:
    """One scripted reply: completion text, or an HTTP error status, or a raw (broken) body."""

    content: str = DEFAULT_CONTENT
    status: int = 200
    raw_body: str | None = None  # sent as is (e.g. "not json") instead of a completion
    delay_s: float = 0.0  # extra latency for this reply
    prompt_tokens: int | None = None  # usage to report (default: a length-based estimate)
    completion_tokens: int | None = None


@dataclass(frozen=True)
class RecordedRequest:
    path: str
    body: dict[str, Any]
    has_auth: bool


Responder = Callable[[dict[str, Any]], "MockReply | str"]


@dataclass
class MockVLMServer:
    """Use as a context manager; `base_url` is `http://127.0.0.1:PORT/v1`."""

    replies: Iterable[MockReply | str] = ()
    responder: Responder | None = None
    latency_s: float = 0.0
    model: str = "mock-vlm"
    port: int = 0
    requests: list[RecordedRequest] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._script: list[MockReply | str] = list(self.replies)
        self._lock = threading.Lock()
        self._server: ThreadingHTTPServer | None = None
        self._thread: threading.Thread | None = None

    @property
    def base_url(self) -> str:
        if self._server is None:
            raise RuntimeError("MockVLMServer is not running: call start() or use `with`")
        return f"http://127.0.0.1:{self._server.server_address[1]}/v1"

    def start(self) -> MockVLMServer:
        handler = _make_handler(self)
        self._server = _Server(("127.0.0.1", self.port), handler)
        self._server.daemon_threads = True
        self._thread = threading.Thread(
            target=self._server.serve_forever, args=(0.02,), daemon=True, name="mock-vlm-server"
        )
        self._thread.start()
        return self

    def stop(self) -> None:
        if self._server is not None:
            self._server.shutdown()
            self._server.server_close()
            self._server = None
        if self._thread is not None:
            self._thread.join(timeout=5)
            self._thread = None

    def __enter__(self) -> MockVLMServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def add(self, *replies: MockReply | str) -> None:
        with self._lock:
            self._script.extend(replies)

    def completions(self) -> list[RecordedRequest]:
        """The recorded chat-completion requests, in arrival order."""
        with self._lock:
            return [r for r in self.requests if r.path.endswith("/chat/completions")]

    def next_reply(self, body: dict[str, Any]) -> MockReply:
        with self._lock:
            item: MockReply | str | None = self._script.pop(0) if self._script else None
        if item is None and self.responder is not None:
            item = self.responder(body)
        if item is None:
            item = MockReply()
        return MockReply(content=item) if isinstance(item, str) else item

    def record(self, req: RecordedRequest) -> None:
        with self._lock:
            self.requests.append(req)


class _Server(ThreadingHTTPServer):
    request_queue_size = 256  # many concurrent clients (benchmarks at concurrency 16+)
    daemon_threads = True


def _completion(model: str, content: str, body: dict[str, Any], reply: MockReply) -> dict[str, Any]:
    prompt_len = len(json.dumps(body.get("messages", [])))
    p_tok = reply.prompt_tokens if reply.prompt_tokens is not None else max(1, prompt_len // 4)
    c_tok = reply.completion_tokens if reply.completion_tokens is not None else max(1, len(content) // 4)
    return {
        "id": "chatcmpl-mock",
        "object": "chat.completion",
        "created": int(time.time()),
        "model": body.get("model", model),
        "choices": [{"index": 0, "finish_reason": "stop", "message": {"role": "assistant", "content": content}}],
        "usage": {"prompt_tokens": p_tok, "completion_tokens": c_tok, "total_tokens": p_tok + c_tok},
    }


def _make_handler(server: MockVLMServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"

        def log_message(self, format: str, *args: Any) -> None:  # quiet
            return

        def _send(self, status: int, payload: str) -> None:
            data = payload.encode("utf-8")
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

        def do_GET(self) -> None:
            server.record(RecordedRequest(self.path, {}, "Authorization" in self.headers))
            if self.path.rstrip("/").endswith("/models"):
                self._send(
                    200,
                    json.dumps(
                        {"object": "list", "data": [{"id": server.model, "object": "model", "owned_by": "hsgm"}]}
                    ),
                )
            else:
                self._send(404, json.dumps({"error": {"message": f"no route {self.path}"}}))

        def do_POST(self) -> None:
            length = int(self.headers.get("Content-Length", "0") or 0)
            raw = self.rfile.read(length)
            try:
                body = json.loads(raw or b"{}")
            except json.JSONDecodeError:
                body = {}
            server.record(RecordedRequest(self.path, body, "Authorization" in self.headers))
            if not self.path.rstrip("/").endswith("/chat/completions"):
                self._send(404, json.dumps({"error": {"message": f"no route {self.path}"}}))
                return
            reply = server.next_reply(body)
            delay = server.latency_s + reply.delay_s
            if delay > 0:
                time.sleep(delay)
            if reply.raw_body is not None:
                self._send(reply.status, reply.raw_body)
            elif reply.status != 200:
                err = {"error": {"message": f"mock failure {reply.status}", "type": "mock", "code": reply.status}}
                self._send(reply.status, json.dumps(err))
            else:
                self._send(200, json.dumps(_completion(server.model, reply.content, body, reply)))

    return Handler


def first_waypoint_responder(body: dict[str, Any]) -> str:
    """A simulated VLM: picks the first legal action offered in the prompt text."""
    text = json.dumps(body.get("messages", []))
    marker = "Legal actions: "
    at = text.rfind(marker)
    first = text[at + len(marker) :].split(",")[0].split("\\n")[0].strip() if at >= 0 else "STOP"
    return json.dumps({"movement": "", "observation": "", "thought": "", "plan": "go on", "action": first})


def main(argv: list[str] | None = None) -> None:
    """`python -m hsgm.planning.mock_server --port 8000 --latency 2`: serve until interrupted."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    ap.add_argument("--port", type=int, default=0)
    ap.add_argument("--latency", type=float, default=0.0, help="seconds per reply")
    args = ap.parse_args(argv)
    with MockVLMServer(responder=first_waypoint_responder, latency_s=args.latency, port=args.port) as srv:
        print(srv.base_url, flush=True)
        try:
            while True:
                time.sleep(3600)
        except KeyboardInterrupt:
            pass


if __name__ == "__main__":
    main()
