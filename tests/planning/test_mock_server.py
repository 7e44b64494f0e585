"""The simulated VLM of the mock server, against the real VLMPlanner over HTTP."""

from __future__ import annotations

import json
import subprocess
import sys
import time

import numpy as np
from planning_builders import make_context

from hsgm.planning import DecisionContext, DecisionImages, PlannerAction, VLMConfig, VLMPlanner, decompose
from hsgm.testing.mock_server import (
    MockVLMServer,
    decomposition_answer,
    sentence_spans,
    simulated_vlm_responder,
)

KEY = "sk-test-mock-server"
# the rule-based parser cuts at "and" and ","; the simulated VLM cuts at sentence ends only
INSTRUCTION = "Walk past the sofa and turn left, go through the door. Stop at the wooden table!"
SENTENCES = ["Walk past the sofa and turn left, go through the door.", "Stop at the wooden table!"]


def planner(url: str) -> VLMPlanner:
    return VLMPlanner(VLMConfig(base_url=url, model="mock-vlm", backoff_s=0.01), api_key=KEY)


def test_sentence_spans_are_exact_trimmed_spans() -> None:
    text = "  Go out. Turn left at 3.5 m!\nStop?  "
    spans = sentence_spans(text)
    assert [text[a:b] for a, b in spans] == ["Go out.", "Turn left at 3.5 m!", "Stop?"]
    assert spans[0] == (2, 9)


def test_stray_punctuation_joins_the_previous_sentence() -> None:
    text = "Go out. ... Stop"
    assert [text[a:b] for a, b in sentence_spans(text)] == ["Go out. ...", "Stop"]


def test_decomposition_is_accepted_by_the_vlm_planner_without_a_reask() -> None:
    assert [s.text for s in decompose(INSTRUCTION)] != SENTENCES  # so a rule-based fallback would show
    with MockVLMServer(responder=simulated_vlm_responder) as srv:
        subtasks = planner(srv.base_url).decompose(INSTRUCTION)
        requests = srv.completions()
    assert [s.text for s in subtasks] == SENTENCES
    assert [s.span for s in subtasks] == [(0, 54), (55, 80)]
    assert subtasks[1].end_state == "done: Stop at the wooden table!"
    assert len(requests) == 1  # accepted at once: no corrective re-ask, no fallback


def test_non_english_decomposition_is_one_subtask_per_sentence() -> None:
    text = "सोफे के पास से चलो। रसोई में रुको।"
    with MockVLMServer(responder=simulated_vlm_responder) as srv:
        subtasks = planner(srv.base_url).decompose(text)
        assert len(srv.completions()) == 1
    assert [s.text for s in subtasks] == ["सोफे के पास से चलो।", "रसोई में रुको।"]
    assert [s.span for s in subtasks] == [(0, 19), (20, 34)]


def test_instruction_with_quotes_round_trips() -> None:
    text = 'Go to the room marked "B". Stop there.'
    answer = json.loads(decomposition_answer(text))
    assert [t["text"] for t in answer["subtasks"]] == ['Go to the room marked "B".', "Stop there."]
    with MockVLMServer(responder=simulated_vlm_responder) as srv:
        assert [s.text for s in planner(srv.base_url).decompose(text)] == ['Go to the room marked "B".', "Stop there."]


def _context(points: list[tuple[float, float]]) -> DecisionContext:
    img = np.zeros((8, 8, 3), np.uint8)
    return make_context(INSTRUCTION, points=points, images=DecisionImages(front=img, bev=img))


def test_decision_is_the_first_legal_action_and_not_a_fallback() -> None:
    with MockVLMServer(responder=simulated_vlm_responder) as srv:
        d = planner(srv.base_url).decide(_context([(2, 0), (0, 2)]))
        d_none = planner(srv.base_url).decide(_context([]))
        assert len(srv.completions()) == 2
    assert d.action == PlannerAction.to_waypoint(1) and not d.fallback and d.plan == "go on"
    assert d_none.action.label == "LEFT" and not d_none.fallback  # no waypoints: the first turn


def test_decision_without_a_schema_reads_the_legal_actions_from_the_prompt() -> None:
    body = {
        "messages": [
            {"role": "system", "content": "planner"},
            {
                "role": "user",
                "content": [{"type": "text", "text": 'Instruction: "x"\nLegal actions: 3, 4, STOP\nAnswer'}],
            },
        ]
    }
    assert json.loads(simulated_vlm_responder(body))["action"] == "3"


def test_module_entry_point_serves_the_simulated_vlm_over_http() -> None:
    proc = subprocess.Popen(
        [sys.executable, "-m", "hsgm.testing.mock_server", "--port", "0"], stdout=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout is not None
        url = proc.stdout.readline().strip()
        assert url.startswith("http://127.0.0.1:") and url.endswith("/v1")
        t0 = time.perf_counter()
        subtasks = planner(url).decompose(INSTRUCTION)
        assert time.perf_counter() - t0 < 10
        assert [s.text for s in subtasks] == SENTENCES
    finally:
        proc.terminate()
        proc.wait(timeout=10)
