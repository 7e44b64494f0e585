"""The VLM completion cache is keyed by server as well as request: a shared cache never replays
one server's answers for another."""

from __future__ import annotations

from pathlib import Path

from hsgm.planning.vlm import VLMConfig, VLMPlanner
from hsgm.planning.vlm_cache import request_key
from hsgm.testing.mock_server import MockVLMServer

MESSAGES = [{"role": "user", "content": "Which way to the kitchen?"}]


def test_the_key_holds_the_base_url_not_its_trailing_slash() -> None:
    req = {"model": "m", "messages": MESSAGES}
    assert request_key(req, "http://a:1/v1") == request_key(req, "http://a:1/v1/")
    assert request_key(req, "http://a:1/v1") != request_key(req, "http://b:1/v1")
    assert request_key(req, "http://a:1/v1") != request_key({**req, "model": "n"}, "http://a:1/v1")


def test_a_shared_cache_asks_each_server_and_replays_only_its_own_answers(tmp_path: Path) -> None:
    cache = str(tmp_path / "cache")
    with MockVLMServer(replies=["from A"]) as a, MockVLMServer(replies=["from B"]) as b:
        def ask(server: MockVLMServer) -> str:
            planner = VLMPlanner(VLMConfig(base_url=server.base_url, model="mock-vlm", cache_dir=cache),
                                 api_key="sk-test")
            return planner.complete(MESSAGES)[0]

        assert ask(a) == "from A"
        assert ask(b) == "from B"  # same model, same request, same cache: B is asked
        assert ask(a) == "from A" and ask(b) == "from B"  # each replayed from the cache
        assert len(a.completions()) == 1 and len(b.completions()) == 1
