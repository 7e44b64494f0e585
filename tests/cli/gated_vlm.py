"""A simulated VLM server that holds back one episode's requests until released.

Tests use it to catch an `hsgm eval` process at a known point: `reached` is set when the
first request that names the gated instruction arrives (by then every earlier episode of a
serial run is on disk), and that request waits until `release` is set. Nothing is timed.
"""

from __future__ import annotations

import json
import os
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from hsgm.testing.mock_server import MockReply, MockVLMServer, simulated_vlm_responder

HOLD_LIMIT_S = 600.0  # a held request gives up after this (a broken test must not hang forever)
KEY_ENV = "HSGM_TEST_VLM_KEY"


class Gate:
    """The responder: answers like a VLM, holding the requests that contain `text`."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.reached = threading.Event()
        self.release = threading.Event()

    def __call__(self, body: dict[str, Any]) -> MockReply | str:
        if not self.release.is_set() and self.text in json.dumps(body):
            self.reached.set()
            self.release.wait(HOLD_LIMIT_S)
        return simulated_vlm_responder(body)


@contextmanager
def gated_server(text: str) -> Iterator[tuple[MockVLMServer, Gate]]:
    """A running server whose requests naming `text` wait for `gate.release`."""
    gate = Gate(text)
    server = MockVLMServer(responder=gate, keep_bodies=False)
    with server:
        try:
            yield server, gate
        finally:
            gate.release.set()


def eval_command(data: Path, scenes: Path, out: Path, *extra: str) -> list[str]:
    """`hsgm eval` of the tiny dataset (as a subprocess command line)."""
    return [sys.executable, "-m", "hsgm.cli.main", "eval", "--dataset", str(data), "--scenes-dir", str(scenes),
            "--out", str(out), "--no-images", "--json", *extra]


def vlm_flags(server: MockVLMServer, max_steps: int = 6) -> list[str]:
    return ["--planner", "vlm", "--vlm-base-url", server.base_url, "--vlm-model", "mock-vlm",
            "--vlm-api-key-env", KEY_ENV, "--max-steps", str(max_steps)]


def child_env() -> dict[str, str]:
    return {**os.environ, KEY_ENV: "sk-test-not-a-real-key"}
