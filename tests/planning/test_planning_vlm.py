"""VLMPlanner against a real local OpenAI-compatible HTTP server replaying scripted replies."""

from __future__ import annotations

import base64
import io
import json
import logging
import threading
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image
from planning_builders import make_context

from hsgm.errors import PlannerError
from hsgm.planning import AROUND, DecisionContext, DecisionImages, PlannerAction, VLMConfig, VLMPlanner
from hsgm.planning.vlm_cache import CacheWarning
from hsgm.testing.mock_server import MockReply, MockVLMServer

KEY = "sk-test-SECRET-5f3a9c"
WP = PlannerAction.to_waypoint


def answer(action: str | int, **fields: str) -> str:
    return json.dumps({"movement": "m", "observation": "o", "thought": "t", "plan": "p", **fields, "action": action})


def context(**kw: Any) -> DecisionContext:
    images = DecisionImages(
        front=np.full((12, 16, 3), 10, np.uint8),
        left=np.full((12, 16, 3), 20, np.uint8),
        right=np.full((12, 16, 3), 30, np.uint8),
        bev=np.full((20, 20, 3), 40, np.uint8),
    )
    return make_context(
        "Walk past the sofa and stop at the table.", points=[(2, 0), (0, 2), (1, -1)], images=images, **kw
    )


class Sleeps(list[float]):
    def __call__(self, s: float) -> None:
        self.append(s)


def planner(srv: MockVLMServer, tmp: Path | None = None, sleeps: Sleeps | None = None, **kw: Any) -> VLMPlanner:
    kw.setdefault("backoff_s", 0.01)
    settings = VLMConfig(base_url=srv.base_url, model="gpt-4o", cache_dir=str(tmp / "cache") if tmp else None, **kw)
    return VLMPlanner(settings, api_key=KEY, sleep=sleeps if sleeps is not None else Sleeps())


def user_parts(body: dict[str, Any]) -> list[dict[str, Any]]:
    return next(m for m in body["messages"] if m["role"] == "user")["content"]


def test_images_arrive_as_data_urls_with_a_json_schema() -> None:
    with MockVLMServer([answer("2")]) as srv:
        d = planner(srv).decide(context())
        (req,) = srv.completions()
    assert d.action == WP(2) and (d.movement, d.plan) == ("m", "p") and not d.fallback
    urls = [p["image_url"]["url"] for p in user_parts(req.body) if p["type"] == "image_url"]
    assert len(urls) == 4 and all(u.startswith("data:image/png;base64,") for u in urls)
    sizes = [Image.open(io.BytesIO(base64.b64decode(u.split(",", 1)[1]))).size for u in urls]
    assert sizes == [(16, 12), (16, 12), (16, 12), (20, 20)]
    schema = req.body["response_format"]["json_schema"]["schema"]
    assert schema["properties"]["action"]["enum"] == ["1", "2", "3", "LEFT", "RIGHT", "AROUND", "STOP"]
    assert req.has_auth


def test_images_per_request_limits_the_images() -> None:
    with MockVLMServer([answer("1")]) as srv:
        planner(srv, images_per_request=2).decide(context())
        (req,) = srv.completions()
    assert sum(p["type"] == "image_url" for p in user_parts(req.body)) == 2


@pytest.mark.parametrize("bad", ["I think we should go on.", answer("9"), "{broken json"])
def test_unusable_answer_is_re_asked(bad: str) -> None:
    with MockVLMServer([bad, "```json\n" + answer("3") + "\n```\nhope that helps"]) as srv:
        d = planner(srv).decide(context())
        first, second = srv.completions()
    assert d.action == WP(3) and not d.fallback and d.requests == 2
    msgs = second.body["messages"]
    assert msgs[-2] == {"role": "assistant", "content": bad}
    assert "could not be used" in msgs[-1]["content"] and len(msgs) == len(first.body["messages"]) + 2


def test_fallback_after_bounded_re_asks_is_flagged() -> None:
    ctx = context()
    with MockVLMServer(["nope"] * 5) as srv:
        d = planner(srv, reasks=2).decide(ctx)
        assert len(srv.completions()) == 3
    assert d.fallback and d.fallback_reason and "re-asks" in d.fallback_reason
    assert d.action == WP(3)  # nearest unvisited waypoint: (1, -1)


def test_fallback_without_unvisited_waypoints_turns_around() -> None:
    from planning_builders import waypoints

    ctx = make_context("stop at the sofa", wps=waypoints([(1, 0)], visited=[True]))
    with MockVLMServer(["?"] * 3) as srv:
        assert planner(srv, reasks=1).decide(ctx).action == AROUND


def test_429_then_200_is_retried_with_backoff() -> None:
    sleeps = Sleeps()
    with MockVLMServer([MockReply(status=429), answer("LEFT")]) as srv:
        d = planner(srv, sleeps=sleeps).decide(context())
        assert len(srv.completions()) == 2
    assert d.action == PlannerAction.parse("LEFT") and d.requests == 2
    assert sleeps == [0.01]


def test_broken_body_and_5xx_are_retried() -> None:
    with MockVLMServer([MockReply(raw_body="<html>oops"), MockReply(status=503), answer(1)]) as srv:
        d = planner(srv).decide(context())
    assert d.action == WP(1) and d.requests == 3


def test_server_down_fails_after_bounded_retries() -> None:
    sleeps = Sleeps()
    with MockVLMServer([MockReply(status=500)] * 10) as srv:
        p = planner(srv, sleeps=sleeps, retries=3, backoff_s=1.0, backoff_max_s=3.0)
        with pytest.raises(PlannerError, match="failed 4 times"):
            p.decide(context())
        assert len(srv.completions()) == 4
    assert sleeps == [1.0, 2.0, 3.0]


def test_unauthorised_is_a_clear_error_naming_the_env_var() -> None:
    with MockVLMServer([MockReply(status=401)]) as srv, pytest.raises(PlannerError, match="OPENAI_API_KEY"):
        planner(srv).decide(context())


def test_cached_rerun_sends_no_request(tmp_path: Path) -> None:
    with MockVLMServer([answer("2")]) as srv:
        first = planner(srv, tmp_path).decide(context())
        second = planner(srv, tmp_path).decide(context())  # a fresh planner, same cache
        assert len(srv.completions()) == 1
    assert first.action == second.action == WP(2)
    assert second.cached and second.requests == 0 and not first.cached
    assert second.prompt_tokens == first.prompt_tokens > 0


def test_corrupted_cache_entry_is_ignored_with_a_warning(tmp_path: Path) -> None:
    with MockVLMServer([answer("2"), answer("1")]) as srv:
        planner(srv, tmp_path).decide(context())
        (entry,) = (tmp_path / "cache").rglob("*.json")
        entry.write_text("{half an ent")
        with pytest.warns(CacheWarning, match="corrupted"):
            d = planner(srv, tmp_path).decide(context())
        assert len(srv.completions()) == 2
    assert d.action == WP(1)
    assert json.loads(entry.read_text())["text"] == answer("1")  # rewritten


def test_api_key_appears_in_no_output_file(tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    caplog.set_level(logging.DEBUG)
    script: list[MockReply | str] = [
        MockReply(status=429),
        "garbage",
        answer("2"),
        json.dumps({"subtasks": [{"text": "Walk past the sofa", "end_state": "past it"}]}),
    ]
    with MockVLMServer(script) as srv:
        p = planner(srv, tmp_path)
        p.decide(context())
        p.decompose("Walk past the sofa")
        (tmp_path / "run.json").write_text(json.dumps(p.settings.redacted()))
        assert all(r.has_auth for r in srv.completions())
    files = [f for f in tmp_path.rglob("*") if f.is_file()]
    assert len(files) >= 4
    assert not [f for f in files if KEY in f.read_text(errors="replace")]
    assert KEY not in caplog.text and KEY not in repr(p.settings)


def test_cot_false_asks_for_the_action_only() -> None:
    with MockVLMServer(['{"action": "STOP"}']) as srv:
        d = planner(srv, cot=False).decide(context())
        (req,) = srv.completions()
    schema = req.body["response_format"]["json_schema"]["schema"]
    assert d.action == PlannerAction.parse("STOP") and list(schema["properties"]) == ["action"]
    assert "thought" not in user_parts(req.body)[0]["text"]


def test_refused_response_format_is_dropped() -> None:
    def responder(body: dict[str, Any]) -> MockReply | str:
        return MockReply(status=400) if "response_format" in body else "Action: 2"

    with MockVLMServer(responder=responder) as srv:
        p = planner(srv)
        assert p.decide(context()).action == WP(2)
        assert p.decide(context()).action == WP(2)
        bodies = [r.body for r in srv.completions()]
    assert ["response_format" in b for b in bodies] == [True, False, False]


def test_tokens_and_cost_are_recorded() -> None:
    with MockVLMServer([MockReply(answer("1"), prompt_tokens=1000, completion_tokens=100)]) as srv:
        d = planner(srv).decide(context())
    assert (d.prompt_tokens, d.completion_tokens) == (1000, 100)
    assert d.cost_usd == pytest.approx((1000 * 2.5 + 100 * 10.0) / 1e6)


def test_vlm_decomposition_uses_exact_spans_and_re_asks() -> None:
    text = "Exit the bedroom and stop at the sofa."
    bad = json.dumps({"subtasks": [{"text": "Leave the bedroom", "end_state": "out"}]})
    good = json.dumps(
        {
            "subtasks": [
                {"text": "Exit the bedroom", "end_state": "out of it"},
                {"text": "stop at the sofa", "end_state": "at the sofa"},
            ]
        }
    )
    with MockVLMServer([bad, good]) as srv:
        p = planner(srv)
        subtasks = p.decompose(text)
        assert len(srv.completions()) == 2
    assert [s.text for s in subtasks] == ["Exit the bedroom", "stop at the sofa"]
    assert [text[a:b] for a, b in (s.span for s in subtasks)] == [s.text for s in subtasks]
    assert subtasks[1].directives[0].landmark == "sofa" and subtasks[0].end_state == "out of it"
    assert p.last_decompose_usage.requests == 2


def test_vlm_decomposition_falls_back_to_the_rules() -> None:
    with MockVLMServer(["no idea"] * 3) as srv:
        subtasks = planner(srv, reasks=2).decompose("Turn left, then stop at the sofa.")
    assert [s.text for s in subtasks] == ["Turn left", "stop at the sofa"]


def test_server_serves_concurrent_requests_in_parallel() -> None:
    """Six decisions are inside the server at once: each reply waits at a barrier only all six can pass.

    A server answering one request at a time would hold the first at the barrier until its
    timeout broke it, and every reply would record `False`.
    """
    n = 6
    barrier = threading.Barrier(n, timeout=30.0)
    passed: list[bool] = []

    def responder(body: dict[str, Any]) -> str:
        try:
            barrier.wait()
            passed.append(True)
        except threading.BrokenBarrierError:
            passed.append(False)
        return answer("1")

    decisions = []
    with MockVLMServer(responder=responder) as srv:
        p = planner(srv)
        threads = [threading.Thread(target=lambda: decisions.append(p.decide(context()))) for _ in range(n)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert len(srv.completions()) == n
    assert passed == [True] * n
    assert len(decisions) == n and all(d.action == WP(1) and not d.fallback for d in decisions)


def test_models_endpoint() -> None:
    import urllib.request

    with MockVLMServer(model="qwen2.5-vl") as srv, urllib.request.urlopen(srv.base_url + "/models", timeout=5) as r:
        data = json.loads(r.read())
    assert data["data"][0]["id"] == "qwen2.5-vl"


def test_simulated_vlm_responder_picks_the_first_legal_action() -> None:
    from hsgm.testing.mock_server import first_waypoint_responder

    with MockVLMServer(responder=first_waypoint_responder) as srv:
        assert planner(srv).decide(context()).action == WP(1)


def test_non_english_instruction_goes_through_the_vlm() -> None:
    text = "सोफे के पास से चलो। रसोई में रुको।"
    reply = json.dumps(
        {
            "subtasks": [
                {"text": "सोफे के पास से चलो।", "end_state": "past the sofa"},
                {"text": "रसोई में रुको।", "end_state": "in the kitchen"},
            ]
        }
    )
    with MockVLMServer([reply]) as srv:
        subtasks = planner(srv).decompose(text)
    assert [s.text for s in subtasks] == ["सोफे के पास से चलो।", "रसोई में रुको।"]
    assert all(s.directives == () for s in subtasks) and subtasks[1].span == (20, 34)


def test_prompt_history_is_bounded() -> None:
    from hsgm.planning import HistoryEntry

    history = tuple(HistoryEntry(0, f"plan number {i}", PlannerAction.to_waypoint(1)) for i in range(12))
    with MockVLMServer([answer("1")]) as srv:
        planner(srv, history_length=3).decide(context(history=history))
        (req,) = srv.completions()
    text = user_parts(req.body)[0]["text"]
    assert "plan number 11" in text and "plan number 9" in text and "plan number 8" not in text
