"""Episodes on Ray worker processes with threads inside: the dispatch logic (a fake Ray) and a real run."""

from __future__ import annotations

import json
import os
import threading
import time
from collections import Counter
from itertools import count
from pathlib import Path
from typing import Any

import numpy as np

from hsgm.eval.episode import EpisodeSettings
from hsgm.eval.ray_runner import _Dispatch
from hsgm.eval.records import EpisodeRecord
from hsgm.eval.runner import RunConfig, run_evaluation
from hsgm.planning.mock_server import MockVLMServer, simulated_vlm_responder
from hsgm.planning.vlm import VLMSettings
from hsgm.sim.env import EnvConfig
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
    _Dispatch(ray, workers, iter(episodes(n_episodes)), EpisodeSettings(), out.append).run(concurrency)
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


class PeakResponder:
    """The simulated VLM taking `hold_s` per answer, counting answers in progress at once."""

    def __init__(self, hold_s: float) -> None:
        self.hold_s, self.now, self.peak = hold_s, 0, 0
        self._lock = threading.Lock()

    def __call__(self, body: dict[str, Any]) -> str:
        with self._lock:
            self.now += 1
            self.peak = max(self.peak, self.now)
        time.sleep(self.hold_s)
        with self._lock:
            self.now -= 1
        return simulated_vlm_responder(body)


def test_two_ray_workers_run_several_episodes_each_at_once(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=4)
    responder = PeakResponder(hold_s=1.0)
    os.environ.setdefault("HSGM_TEST_KEY", "not-a-key")
    with MockVLMServer(responder=responder, keep_bodies=False) as srv:
        vlm = VLMSettings(base_url=srv.base_url, model="mock-vlm", api_key_env="HSGM_TEST_KEY", backoff_s=0.1)
        settings = EpisodeSettings(planner="vlm", vlm=vlm, scenes_dir=scenes, save_images=False,
                                   env=EnvConfig(max_steps=12))
        summary = run_evaluation(str(data), settings, RunConfig(workers=2, concurrency=2, progress=False),
                                 tmp_path / "run")
    recs = [json.loads(x) for x in (tmp_path / "run/episodes.jsonl").read_text().splitlines()]
    assert sorted(r["episode_id"] for r in recs) == ["0", "1", "2", "3"]
    assert summary["failures"] == 0 and all(r["steps"] == 12 or r["stopped"] for r in recs)
    assert responder.peak >= 3  # more episodes waiting on the VLM at once than there are processes


def _kill_one_worker_once_busy(responder: PeakResponder, killed: list[int]) -> None:
    import psutil

    deadline = time.time() + 120
    while time.time() < deadline and responder.peak < 2:
        time.sleep(0.05)
    while time.time() < deadline and not killed:
        for proc in psutil.Process().children(recursive=True):
            try:
                if "EpisodeWorker" in " ".join(proc.cmdline()):
                    proc.kill()  # SIGKILL
                    killed.append(proc.pid)
                    return
            except psutil.Error:
                continue
        time.sleep(0.1)


def test_a_killed_worker_is_restarted_and_its_episodes_run_again(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=4)
    responder, killed = PeakResponder(hold_s=0.5), list[int]()
    os.environ.setdefault("HSGM_TEST_KEY", "not-a-key")
    with MockVLMServer(responder=responder, keep_bodies=False) as srv:
        vlm = VLMSettings(base_url=srv.base_url, model="mock-vlm", api_key_env="HSGM_TEST_KEY", backoff_s=0.1)
        settings = EpisodeSettings(planner="vlm", vlm=vlm, scenes_dir=scenes, save_images=False,
                                   env=EnvConfig(max_steps=12))
        killer = threading.Thread(target=_kill_one_worker_once_busy, args=(responder, killed), daemon=True)
        killer.start()
        summary = run_evaluation(str(data), settings, RunConfig(workers=2, concurrency=2, progress=False),
                                 tmp_path / "run")
        killer.join(timeout=5)
    assert killed, "no Ray worker process was found to kill"
    recs = [json.loads(x) for x in (tmp_path / "run/episodes.jsonl").read_text().splitlines()]
    assert sorted(r["episode_id"] for r in recs) == ["0", "1", "2", "3"]  # each exactly once
    assert summary["failures"] == 0  # the killed worker's episodes ran again on its restart
