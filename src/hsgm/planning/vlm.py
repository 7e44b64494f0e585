"""The VLM planner: any OpenAI-compatible chat-completions server (GPT-5 / GPT-4o, vLLM, Ollama,
llama.cpp server, LM Studio, ...), on the `openai` package.

Transient failures (429, 5xx, timeouts, broken bodies) are retried with bounded exponential
backoff; an unparseable or illegal answer gets bounded corrective re-asks, then a safe fallback
flagged in the `Decision`. Completions are cached on disk by a hash of the server URL and the full request.
The API key is read once from the environment (or given) and never logged or written.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from hsgm.errors import ConfigError, PlannerError, require
from hsgm.planning.answers import extract_json, parse_fields
from hsgm.planning.context import AROUND, AgentTask, Decision, DecisionContext, PlannerAction
from hsgm.planning.decompose import decompose as rule_decompose
from hsgm.planning.parse import looks_english, parse_directives
from hsgm.planning.prompts import (
    Message,
    action_of,
    correction_message,
    decision_messages,
    decision_schema,
    decomposition_messages,
    decomposition_schema,
    legal_labels,
)
from hsgm.planning.subtasks import Subtask
from hsgm.planning.vlm_cache import CachedCompletion, ResponseCache, request_key

log = logging.getLogger(__name__)

# USD per million tokens (input, output); configurable through VLMConfig.prices
DEFAULT_PRICES: Mapping[str, tuple[float, float]] = MappingProxyType(
    {"gpt-5": (1.25, 10.0), "gpt-5-mini": (0.25, 2.0), "gpt-4o": (2.5, 10.0),
     "gpt-4o-mini": (0.15, 0.6), "gpt-4.1": (2.0, 8.0), "gpt-4.1-mini": (0.4, 1.6)}
)  # fmt: skip


@dataclass(frozen=True)
class VLMConfig:
    """How to reach the model and how to ask it. The key itself is never stored here."""

    base_url: str | None = None  # None: the openai package default; e.g. http://127.0.0.1:8000/v1
    model: str = "gpt-4o"  # model name as the server knows it
    api_key_env: str = "OPENAI_API_KEY"  # environment variable holding the API key
    temperature: float = 0.0  # sampling temperature
    max_tokens: int = 1024  # completion token limit per request
    timeout_s: float = 120.0  # per-request timeout
    images_per_request: int = 4  # front, left, right, BEV (fewer: drop from the end)
    image_format: str = "png"  # png (lossless) or jpeg
    retries: int = 4  # extra attempts after 429 / 5xx / timeout / broken body
    backoff_s: float = 1.0  # first backoff; doubles each retry
    backoff_max_s: float = 30.0  # backoff cap
    reasks: int = 2  # corrective re-asks after an unusable answer
    structured_output: bool = True  # send response_format json_schema (dropped if refused)
    cot: bool = True  # structured chain of thought; False: the answer is only the action
    history_length: int = 8  # earlier decisions shown in the prompt
    cache_dir: str | None = None  # completion cache directory; None: no cache
    prices: Mapping[str, tuple[float, float]] = field(default_factory=lambda: dict(DEFAULT_PRICES))

    def __post_init__(self) -> None:
        if self.retries < 0 or self.reasks < 0 or self.max_tokens < 1 or self.timeout_s <= 0:
            raise ConfigError(
                f"VLMConfig out of range (retries, reasks >= 0, max_tokens >= 1, timeout_s > 0): {self.redacted()}"
            )

    def redacted(self) -> dict[str, Any]:
        """Settings for logs and run files (they hold no key; the env var name is harmless)."""
        return {k: v for k, v in self.__dict__.items() if k != "prices"}


@dataclass(frozen=True)
class Usage:
    """Accounting of one planner call (decision or decomposition)."""

    prompt_tokens: int = 0
    completion_tokens: int = 0
    cost_usd: float = 0.0
    requests: int = 0
    cached: bool = True
    latency_s: float = 0.0

    def __add__(self, other: Usage) -> Usage:
        return Usage(
            self.prompt_tokens + other.prompt_tokens,
            self.completion_tokens + other.completion_tokens,
            self.cost_usd + other.cost_usd,
            self.requests + other.requests,
            self.cached and other.cached,
            self.latency_s + other.latency_s,
        )


def price_of(prices: Mapping[str, tuple[float, float]], model: str, p_tok: int, c_tok: int) -> float:
    """USD cost from the price table (exact model name, else the longest matching prefix)."""
    rate = prices.get(model)
    if rate is None:
        keys = sorted((k for k in prices if model.startswith(k)), key=len, reverse=True)
        rate = prices[keys[0]] if keys else (0.0, 0.0)
    return (p_tok * rate[0] + c_tok * rate[1]) / 1e6


class VLMPlanner:
    """`Planner` over an OpenAI-compatible server. `sleep` is injectable for tests."""

    name = "vlm"

    def __init__(
        self,
        settings: VLMConfig | None = None,
        api_key: str | None = None,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.settings = settings or VLMConfig()
        openai = require("openai", "vlm", "The VLM planner")
        key = api_key or os.environ.get(self.settings.api_key_env) or "EMPTY"
        self._openai: Any = openai
        self._client: Any = openai.OpenAI(  # type: ignore[attr-defined]
            api_key=key,
            base_url=self.settings.base_url,
            timeout=self.settings.timeout_s,
            max_retries=0,
        )
        self._sleep = sleep
        self._structured = self.settings.structured_output
        self._cache = ResponseCache(self.settings.cache_dir) if self.settings.cache_dir else None
        self.last_decompose_usage = Usage()

    # ------------------------------------------------------------ transport
    def _request(self, messages: list[Message], schema: dict[str, Any] | None) -> dict[str, Any]:
        req: dict[str, Any] = {
            "model": self.settings.model,
            "messages": messages,
            "temperature": self.settings.temperature,
            "max_tokens": self.settings.max_tokens,
        }
        if schema is not None and self._structured:
            req["response_format"] = schema
        return req

    def complete(self, messages: list[Message], schema: dict[str, Any] | None = None) -> tuple[str, Usage]:
        """The answer text for `messages` (cached, retried) and its usage."""
        t0 = time.perf_counter()
        req = self._request(messages, schema)
        key = request_key(req, str(self._client.base_url))
        if self._cache is not None and (hit := self._cache.get(key)) is not None:
            return hit.text, self._usage(hit.prompt_tokens, hit.completion_tokens, 0, t0)
        text, p_tok, c_tok, sent = self._send(req, schema)
        if self._cache is not None:
            self._cache.put(key, CachedCompletion(text, p_tok, c_tok, self.settings.model))
        return text, self._usage(p_tok, c_tok, sent, t0)

    def _usage(self, p_tok: int, c_tok: int, sent: int, t0: float) -> Usage:
        cost = price_of(self.settings.prices, self.settings.model, p_tok, c_tok)
        return Usage(p_tok, c_tok, cost, sent, sent == 0, time.perf_counter() - t0)

    def _send(self, req: dict[str, Any], schema: dict[str, Any] | None) -> tuple[str, int, int, int]:
        """POST with bounded exponential backoff; returns (text, prompt, completion tokens, sent)."""
        oa = self._openai
        transient = (
            oa.RateLimitError,
            oa.InternalServerError,
            oa.APITimeoutError,
            oa.APIConnectionError,
            oa.APIResponseValidationError,
            ValueError,
        )
        sent, delay, last = 0, self.settings.backoff_s, "no attempt"
        for attempt in range(self.settings.retries + 1):
            sent += 1
            try:
                resp = self._client.chat.completions.create(**req)
                return (*self._read(resp), sent)
            except oa.BadRequestError as exc:
                if "response_format" in req:
                    log.info("server refused response_format (%s); asking without it", exc.status_code)
                    self._structured = False
                    req = {k: v for k, v in req.items() if k != "response_format"}
                    continue
                raise PlannerError(f"VLM server rejected the request (400): {_brief(exc)}") from exc
            except transient as exc:
                last = f"{type(exc).__name__}: {_brief(exc)}"
            except oa.APIStatusError as exc:
                if exc.status_code < 500 and exc.status_code not in (408, 409):
                    raise PlannerError(self._status_message(exc)) from exc
                last = f"HTTP {exc.status_code}: {_brief(exc)}"
            if attempt < self.settings.retries:
                log.warning("VLM request failed (%s); retry %d in %.2f s", last, attempt + 1, delay)
                self._sleep(delay)
                delay = min(delay * 2.0, self.settings.backoff_max_s)
        raise PlannerError(
            f"VLM server at {self.settings.base_url or 'the default URL'} failed "
            f"{self.settings.retries + 1} times (last: {last}); check that it runs and that the "
            f"model '{self.settings.model}' is served"
        )

    def _status_message(self, exc: Any) -> str:
        if exc.status_code in (401, 403):
            return (
                f"VLM server refused the API key (HTTP {exc.status_code}): set the key in "
                f"${self.settings.api_key_env} (or --vlm-api-key-env NAME)"
            )
        return f"VLM server answered HTTP {exc.status_code}: {_brief(exc)}"

    @staticmethod
    def _read(resp: Any) -> tuple[str, int, int]:
        if not getattr(resp, "choices", None):
            raise ValueError("the reply has no choices")
        text = resp.choices[0].message.content or ""
        usage = getattr(resp, "usage", None)
        p_tok = int(getattr(usage, "prompt_tokens", 0) or 0)
        c_tok = int(getattr(usage, "completion_tokens", 0) or 0)
        return text, p_tok, c_tok

    # ------------------------------------------------------------ decisions
    def reset(self, task: AgentTask) -> None:
        """A new episode: the VLM keeps nothing between episodes (its history comes in each context)."""

    def decide(self, ctx: DecisionContext) -> Decision:
        """Ask for one action; re-ask on an unusable answer; fall back safely (flagged)."""
        s = self.settings
        messages = decision_messages(
            ctx,
            cot=s.cot,
            max_images=s.images_per_request,
            history_length=s.history_length,
            image_format=s.image_format,
        )
        schema = decision_schema(ctx, s.cot)
        total, problem, text = Usage(), "", ""
        for attempt in range(s.reasks + 1):
            text, usage = self.complete(messages, schema)
            total = total + usage
            fields = parse_fields(text)
            action = action_of(fields.get("action"), ctx)
            if action is not None:
                return self._decision(action, fields, text, total)
            problem = (
                "no 'action' field could be read"
                if "action" not in fields
                else f"action {fields.get('action')!r} is not legal"
            )
            log.warning("VLM answer unusable (%s), attempt %d", problem, attempt + 1)
            messages = [
                *messages,
                {"role": "assistant", "content": text},
                correction_message(problem, legal_labels(ctx)),
            ]
        action = self._fallback(ctx)
        log.warning("VLM answers unusable after %d re-asks; fallback %s", s.reasks, action.label)
        return self._decision(action, parse_fields(text), text, total, reason=f"{problem} after {s.reasks} re-asks")

    def _decision(
        self, action: PlannerAction, fields: Mapping[str, Any], text: str, u: Usage, reason: str | None = None
    ) -> Decision:
        def f(name: str) -> str:
            v = fields.get(name, "")
            return v if isinstance(v, str) else str(v)

        return Decision(
            action=action,
            movement=f("movement"),
            observation=f("observation"),
            thought=f("thought"),
            plan=f("plan"),
            raw_text=text,
            prompt_tokens=u.prompt_tokens,
            completion_tokens=u.completion_tokens,
            cost_usd=u.cost_usd,
            fallback=reason is not None,
            fallback_reason=reason,
            latency_s=u.latency_s,
            requests=u.requests,
            cached=u.cached and u.requests == 0,
        )

    @staticmethod
    def _fallback(ctx: DecisionContext) -> PlannerAction:
        """The nearest unvisited waypoint, else AROUND."""
        legal = ctx.legal_actions
        free = [w for w in ctx.waypoints if not w.visited and PlannerAction.to_waypoint(w.id) in legal]
        if not free:
            return AROUND
        here = ctx.pose.position
        w = min(free, key=lambda w: float(np.linalg.norm(np.asarray(w.position) - here)))
        return PlannerAction.to_waypoint(w.id)

    # -------------------------------------------------------- decomposition
    def decompose(self, instruction: str) -> list[Subtask]:
        """Subtasks from the model; re-asked when a text is not an exact span; rule-based fallback."""
        if not instruction or not instruction.strip():
            raise PlannerError("decompose: the instruction is empty; give the route text to follow")
        messages = decomposition_messages(instruction)
        total = Usage()
        for _ in range(self.settings.reasks + 1):
            text, usage = self.complete(messages, decomposition_schema())
            total = total + usage
            subtasks, problem = _subtasks_from_answer(instruction, text)
            if subtasks:
                self.last_decompose_usage = total
                return subtasks
            messages = [*messages, {"role": "assistant", "content": text}, correction_message(problem)]
        self.last_decompose_usage = total
        log.warning("VLM decomposition unusable (%s); using the rule-based one", problem)
        if looks_english(instruction):
            return rule_decompose(instruction)
        text = instruction.strip()
        start = instruction.find(text)
        return [Subtask(text, (), (start, start + len(text)))]


PREFLIGHT_TIMEOUT_S = 5.0  # the preflight request's timeout (capped by VLMConfig.timeout_s)


def check_server(settings: VLMConfig, api_key: str | None = None, timeout_s: float = PREFLIGHT_TIMEOUT_S) -> None:
    """One short request (`GET /models`) before a run: `PlannerError` when the server cannot be
    reached or refuses the key. Any other answer (even 404: not every server lists models) passes."""
    openai: Any = require("openai", "vlm", "The VLM planner")
    key = api_key or os.environ.get(settings.api_key_env) or "EMPTY"
    client = openai.OpenAI(api_key=key, base_url=settings.base_url, timeout=min(timeout_s, settings.timeout_s),
                           max_retries=0)
    url = str(client.base_url).rstrip("/")
    try:
        client.models.list()
    except openai.APIConnectionError as exc:  # refused, DNS, timeout (APITimeoutError is one)
        raise PlannerError(f"VLM server at {url} is unreachable ({_brief(exc)}): start it, or point "
                           "--vlm-base-url at it") from exc
    except (openai.AuthenticationError, openai.PermissionDeniedError) as exc:
        raise PlannerError(f"VLM server at {url} refused the API key (HTTP {exc.status_code}): set the key in "
                           f"${settings.api_key_env} (or --vlm-api-key-env NAME)") from exc
    except openai.APIError as exc:
        log.info("VLM preflight: %s answered %s; going on", url, _brief(exc))
    finally:
        client.close()


def _subtasks_from_answer(instruction: str, text: str) -> tuple[list[Subtask], str]:
    """Subtasks whose texts are exact, ordered spans of the instruction; else ([], problem)."""
    data = extract_json(text)
    items = data.get("subtasks") if data else None
    if not isinstance(items, list) or not items:
        return [], 'the answer must be JSON {"subtasks": [{"text": ..., "end_state": ...}]}'
    out, pos = [], 0
    english = looks_english(instruction)
    for item in items:
        sub = str(item.get("text", "")).strip() if isinstance(item, dict) else ""
        at = instruction.find(sub, pos) if sub else -1
        if at < 0:
            return [], f"subtask text {sub!r} is not an exact span of the instruction (in order)"
        pos = at + len(sub)
        ds = tuple(parse_directives(sub, offset=at)) if english else ()
        end_state = str(item.get("end_state", "")) if isinstance(item, dict) else ""
        out.append(Subtask(sub, ds, (at, pos), end_state))
    return out, ""


def _brief(exc: BaseException) -> str:
    return str(exc).splitlines()[0][:200] if str(exc) else type(exc).__name__
