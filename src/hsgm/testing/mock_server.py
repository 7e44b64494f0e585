"""A real local OpenAI-compatible HTTP server for tests and benchmarks (127.0.0.1, threaded).

Serves `POST /v1/chat/completions` and `GET /v1/models`. Replies come from a script (a list
of `MockReply` or strings, consumed in order), or from a callable given the request body;
optional fixed latency; injectable failures (HTTP status, malformed body). Requests are
recorded (bodies, and whether an Authorization header came; the header itself is not kept).
`simulated_vlm_responder` plays a VLM: a valid decomposition (one subtask per sentence) for
decomposition prompts, the first legal action for decision prompts.
"""

from __future__ import annotations

import argparse
import json
import re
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
    keep_bodies: bool = True  # False: record requests without their bodies (long runs: bodies hold images)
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
        if not self.keep_bodies:
            req = RecordedRequest(req.path, {}, req.has_auth)
        with self._lock:
            self.requests.append(req)


class _Server(ThreadingHTTPServer):
    request_queue_size = 256  # many concurrent clients (benchmarks at concurrency 16+)
    daemon_threads = True


def _completion(model: str, content: str, body: dict[str, Any], reply: MockReply, prompt_len: int) -> dict[str, Any]:
    """A chat.completion body; `prompt_len` (request bytes) gives the default prompt-token estimate."""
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
                self._send(200, json.dumps(_completion(server.model, reply.content, body, reply, len(raw))))

    return Handler


def first_waypoint_responder(body: dict[str, Any]) -> str:
    """A simulated VLM for decision prompts: the first legal action (the schema's enum, else the prompt text)."""
    return json.dumps({"movement": "", "observation": "", "thought": "", "plan": "go on", "action": _first_legal(body)})


def _first_legal(body: dict[str, Any]) -> str:
    enum = _schema(body).get("properties", {}).get("action", {}).get("enum")
    if isinstance(enum, list) and enum:
        return str(enum[0])
    text = json.dumps(body.get("messages", []))
    marker = "Legal actions: "
    at = text.rfind(marker)
    return text[at + len(marker) :].split(",")[0].split("\\n")[0].strip() if at >= 0 else "STOP"


def _schema(body: dict[str, Any]) -> dict[str, Any]:
    fmt = body.get("response_format")
    schema = fmt.get("json_schema", {}).get("schema", {}) if isinstance(fmt, dict) else {}
    return schema if isinstance(schema, dict) else {}


def _text_of(message: dict[str, Any]) -> str:
    content = message.get("content", "")
    if isinstance(content, list):
        return "\n".join(str(p.get("text", "")) for p in content if isinstance(p, dict) and p.get("type") == "text")
    return str(content)


def is_decomposition_request(body: dict[str, Any]) -> bool:
    """Whether a chat request asks to split an instruction into subtasks (hsgm's decomposition prompt)."""
    if "subtasks" in _schema(body).get("properties", {}):
        return True
    system = [_text_of(m) for m in body.get("messages", []) if isinstance(m, dict) and m.get("role") == "system"]
    return any('{"subtasks"' in s for s in system)


_INSTRUCTION_PREFIX = 'Instruction: "'


def instruction_of(body: dict[str, Any]) -> str | None:
    """The instruction quoted in the first user message (`Instruction: "..."`), or None."""
    users = [_text_of(m) for m in body.get("messages", []) if isinstance(m, dict) and m.get("role") == "user"]
    if not users or not users[0].startswith(_INSTRUCTION_PREFIX):
        return None
    text = users[0][len(_INSTRUCTION_PREFIX) :]
    return text[:-1] if text.endswith('"') else text


# a sentence: from a non-space character to sentence-final punctuation followed by a space or the end
_SENTENCE = re.compile(r"\S.*?(?:[.!?\u0964\u3002]+(?=\s|$)|$)", re.DOTALL)


def sentence_spans(instruction: str) -> list[tuple[int, int]]:
    """(start, end) of each sentence of `instruction`, whitespace-trimmed; a span without a letter
    or digit (stray punctuation) joins the previous one. Exact spans of the text, in order."""
    spans: list[tuple[int, int]] = []
    for m in _SENTENCE.finditer(instruction):
        start, end = m.start(), m.start() + len(m.group(0).rstrip())
        if spans and not any(c.isalnum() for c in instruction[start:end]):
            spans[-1] = (spans[-1][0], end)
        elif end > start:
            spans.append((start, end))
    return spans


def decomposition_answer(instruction: str) -> str:
    """A valid decomposition answer: one subtask per sentence, each text an exact span."""
    spans = sentence_spans(instruction) or [(0, len(instruction))]
    subtasks = [{"text": instruction[a:b], "end_state": f"done: {instruction[a:b]}"} for a, b in spans]
    return json.dumps({"subtasks": subtasks}, ensure_ascii=False)


def simulated_vlm_responder(body: dict[str, Any]) -> str:
    """A simulated VLM: decomposition prompts get one subtask per sentence, decision prompts the
    first legal action. Used by `hsgm bench eval` and `python -m hsgm.testing.mock_server`."""
    if is_decomposition_request(body):
        instruction = instruction_of(body)
        if instruction is not None and instruction.strip():
            return decomposition_answer(instruction)
    return first_waypoint_responder(body)


def main(argv: list[str] | None = None) -> None:
    """`python -m hsgm.testing.mock_server --port 8000 --latency 2`: serve until interrupted."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    ap.add_argument("--port", type=int, default=0)
    ap.add_argument("--latency", type=float, default=0.0, help="seconds per reply")
    args = ap.parse_args(argv)
    server = MockVLMServer(responder=simulated_vlm_responder, latency_s=args.latency, port=args.port, keep_bodies=False)
    with server as srv:
        print(srv.base_url, flush=True)
        try:
            while True:
                time.sleep(3600)
        except KeyboardInterrupt:
            pass


if __name__ == "__main__":
    main()
