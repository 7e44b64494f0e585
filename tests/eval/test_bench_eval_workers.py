"""Episodes on Ray worker processes with threads inside: the dispatch logic (a fake Ray) and a real run."""

from __future__ import annotations

import json
import os
import threading
from collections import Counter
from dataclasses import dataclass
from itertools import count
from typing import Any

import numpy as np
import pytest

from hsgm.eval.episode import EpisodeConfig
from hsgm.eval.ray_runner import _Dispatch
from hsgm.eval.records import EpisodeRecord
from hsgm.eval.runner import RunConfig, run_evaluation
from hsgm.planning.vlm import VLMConfig
from hsgm.sim.env import EnvConfig
from hsgm.testing.mock_server import (
    MockVLMServer,
    instruction_of,
    is_decomposition_request,
    simulated_vlm_responder,
)
from hsgm.types import Episode
from tests.eval.tiny_dataset import write_tiny_dataset


class RayError(Exception):
    pass


class RayActorError(RayError):
    pass


class Ref:
    seq = count()

    def __init__(self, worker: int, episode: Episode) -> None:
        self.worker, self.episode, self.n = worker, episode, next(Ref.seq)


class FakeRay:
    """`wait` returns the oldest call; calls to a worker in `dead` raise RayActorError."""

    class exceptions:  # noqa: N801 (mirrors ray.exceptions)
        RayError = RayError
        RayActorError = RayActorError

    def __init__(self, dead: set[int] = frozenset()) -> None:  # type: ignore[assignment]
        self.dead = dead
        self.outstanding: list[Ref] = []
        self.peak: Counter[int] = Counter()
        self.submitted: list[tuple[int, str]] = []

    def remote(self, worker: int, episode: Episode) -> Ref:
        ref = Ref(worker, episode)
        self.outstanding.append(ref)
        self.submitted.append((worker, episode.episode_id))
        now = sum(1 for r in self.outstanding if r.worker == worker)
        self.peak[worker] = max(self.peak[worker], now)
        return ref

    def wait(self, refs: list[Ref], num_returns: int = 1) -> tuple[list[Ref], list[Ref]]:
        oldest = min(refs, key=lambda r: r.n)
        self.outstanding.remove(oldest)
        return [oldest], [r for r in refs if r is not oldest]

    def get(self, ref: Ref) -> EpisodeRecord:
        if ref.worker in self.dead:
            raise RayActorError(f"worker {ref.worker} died")
        return {"episode_id": ref.episode.episode_id, "scene_id": f"worker{ref.worker}", "error": None}


class FakeWorker:
    def __init__(self, ray: FakeRay, k: int) -> None:
        self.run = self
        self._ray, self._k = ray, k

    def remote(self, episode: Episode) -> Ref:
        return self._ray.remote(self._k, episode)


def episodes(n: int) -> list[Episode]:
    return [Episode(str(i), "s.glb", np.zeros(3), 0.0) for i in range(n)]


def dispatch(ray: FakeRay, n_workers: int, n_episodes: int, concurrency: int) -> list[EpisodeRecord]:
    out: list[EpisodeRecord] = []
    workers = [FakeWorker(ray, k) for k in range(n_workers)]
    _Dispatch(ray, workers, iter(episodes(n_episodes)), EpisodeConfig(), out.append).run(concurrency)
    return out


def test_each_worker_keeps_concurrency_episodes_in_flight_and_gets_the_next_one() -> None:
    ray = FakeRay()
    out = dispatch(ray, n_workers=2, n_episodes=9, concurrency=3)
    assert sorted(int(r["episode_id"]) for r in out) == list(range(9))
    assert ray.peak == {0: 3, 1: 3}
    # 0-2 to worker 0, 3-5 to worker 1; then each finished call's worker gets the next episode
    assert ray.submitted[:6] == [(0, "0"), (0, "1"), (0, "2"), (1, "3"), (1, "4"), (1, "5")]
    assert ray.submitted[6:] == [(0, "6"), (0, "7"), (0, "8")]


def test_a_worker_that_died_for_good_fails_its_episodes_and_gets_no_more() -> None:
    ray = FakeRay(dead={0})
    out = dispatch(ray, n_workers=2, n_episodes=6, concurrency=2)
    by_id = {r["episode_id"]: r for r in out}
    assert sorted(by_id) == [str(i) for i in range(6)]
    failed = sorted(i for i, r in by_id.items() if r["error"])
    assert failed == ["0", "1"] and "worker failed after 2 restarts: RayActorError" in str(by_id["0"]["error"])
    assert all(w == 1 for w, _ in ray.submitted[2:])


def test_when_every_worker_died_the_rest_are_recorded_as_failures() -> None:
    ray = FakeRay(dead={0, 1})
    out = dispatch(ray, n_workers=2, n_episodes=5, concurrency=1)
    assert sorted(r["episode_id"] for r in out) == ["0", "1", "2", "3", "4"]
    assert all(r["error"] for r in out)
    # worker 0 fails first, so episode 2 goes to worker 1, which then fails too: 3 and 4 never run
    assert ray.submitted == [(0, "0"), (1, "1"), (1, "2")]
    assert "every Ray worker died" in str(out[-1]["error"])


class GatedResponder:
    """The simulated VLM holding every answer until `open()`; counts the requests held, and
    the decomposition requests (one per episode start) per instruction."""

    def __init__(self) -> None:
        self.waiting = 0
        self.starts: Counter[str] = Counter()
        self._cond = threading.Condition()
        self._open = threading.Event()

    def __call__(self, body: dict[str, Any]) -> str:
        with self._cond:
            if is_decomposition_request(body):
                self.starts[instruction_of(body) or ""] += 1
            self.waiting += 1
            self._cond.notify_all()
        self._open.wait()
        with self._cond:
            self.waiting -= 1
        return simulated_vlm_responder(body)

    def wait_until_waiting(self, n: int, guard_s: float) -> int:
        """Block until `n` answers are held at once (or `guard_s` passed: a hang guard); how many are."""
        with self._cond:
            self._cond.wait_for(lambda: self.waiting >= n, timeout=guard_s)
            return self.waiting

    def open(self) -> None:
        self._open.set()


@dataclass
class KilledRun:
    """A two-worker Ray run of four episodes in which one worker was SIGKILLed mid-episode."""

    records: list[EpisodeRecord]
    summary: dict[str, Any]
    waiting_at_kill: int  # VLM answers held when the worker was killed
    killed: list[int]  # pids
    starts: Counter[str]  # episode starts (decomposition requests) per instruction


def _kill_one_worker_while_every_episode_waits(gate: GatedResponder, held: list[int], killed: list[int]) -> None:
    """Once all four episodes wait on the VLM (two in each worker), SIGKILL one worker, then answer."""
    import psutil

    try:
        held.append(gate.wait_until_waiting(4, guard_s=300.0))
        if held[0] < 4:
            return
        for proc in psutil.Process().children(recursive=True):
            try:
                if "EpisodeWorker" in " ".join(proc.cmdline()):
                    proc.kill()  # SIGKILL
                    proc.wait(timeout=60)
                    killed.append(proc.pid)
                    return
            except psutil.Error:
                continue
    finally:
        gate.open()


@pytest.fixture(scope="module")
def killed_run(tmp_path_factory: pytest.TempPathFactory) -> KilledRun:
    """One Ray run for both tests below (starting Ray is the expensive part)."""
    root = tmp_path_factory.mktemp("ray_workers")
    scenes, data = write_tiny_dataset(root, n=4)
    gate, held, killed = GatedResponder(), list[int](), list[int]()
    os.environ.setdefault("HSGM_TEST_KEY", "not-a-key")
    with MockVLMServer(responder=gate, keep_bodies=False) as srv:
        vlm = VLMConfig(base_url=srv.base_url, model="mock-vlm", api_key_env="HSGM_TEST_KEY", backoff_s=0.1)
        settings = EpisodeConfig(planner="vlm", vlm=vlm, scenes_dir=scenes, save_images=False,
                                   env=EnvConfig(max_steps=6))
        killer = threading.Thread(target=_kill_one_worker_while_every_episode_waits, args=(gate, held, killed),
                                  daemon=True)
        killer.start()
        try:
            summary = run_evaluation(str(data), settings, RunConfig(workers=2, concurrency=2, progress=False),
                                     root / "run")
        finally:
            gate.open()
            killer.join(timeout=60)
    records = [json.loads(x) for x in (root / "run/episodes.jsonl").read_text().splitlines()]
    return KilledRun(records, summary, held[0] if held else 0, killed, gate.starts)


@pytest.mark.slow
def test_two_ray_workers_run_several_episodes_each_at_once(killed_run: KilledRun) -> None:
    # four episodes waited on the VLM at the same time: more than there are worker processes
    assert killed_run.waiting_at_kill == 4
    assert all(r["steps"] == 6 or r["stopped"] for r in killed_run.records)


@pytest.mark.slow
def test_a_killed_worker_is_restarted_and_its_episodes_run_again(killed_run: KilledRun) -> None:
    assert killed_run.killed, "no Ray worker process was found to kill"
    assert sorted(r["episode_id"] for r in killed_run.records) == ["0", "1", "2", "3"]  # each exactly once
    assert killed_run.summary["failures"] == 0
    # the killed worker's two episodes started again on its restart; the other two started once
    assert sorted(killed_run.starts.values()) == [1, 1, 2, 2]
