"""Episodes on Ray worker processes: this machine (`--workers N`) or a cluster (`--ray-address`).

Each worker is a threaded Ray actor holding one CPU: one process with its own scene cache (and
its own GIL) that runs up to `concurrency` episodes at once on its threads, so network-bound
episodes overlap inside a process while CPU-bound work spreads over processes. The driver keeps
at most `concurrency` episodes in flight per worker and hands the next episode to the worker that
finished one. Ray restarts a killed worker and runs its episodes again; the driver writes each
result as it arrives, so nothing finished is lost. On a cluster, the scenes directory and
RUN_DIR must be reachable at the same paths on every machine (or pass --no-images).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any

from hsgm.datasets.dataset import Dataset
from hsgm.errors import require
from hsgm.eval.episode import EpisodeConfig, run_episode
from hsgm.eval.records import EpisodeRecord
from hsgm.eval.scenes import SceneCache
from hsgm.types import Episode

RESTARTS = 2  # times Ray restarts a dead worker (and retries its episodes) before they fail


class EpisodeWorker:
    """One worker process: runs episodes on Ray's actor threads, sharing one scene cache.

    `dataset` may be the dataset's file (with its kind): a restarted worker reloads it from there.
    """

    def __init__(self, dataset: Dataset | tuple[str, str], settings: EpisodeConfig) -> None:
        from hsgm.datasets.formats import load_dataset
        from hsgm.sim.renderer import limit_blas_threads

        limit_blas_threads()
        self.dataset = load_dataset(dataset[0], dataset[1]) if isinstance(dataset, tuple) else dataset
        self.settings, self.scenes = settings, SceneCache()

    def run(self, episode: Episode) -> EpisodeRecord:
        return run_episode(episode, self.dataset, self.settings, self.scenes)


def run_on_ray(episodes: Sequence[Episode], dataset: Dataset, settings: EpisodeConfig, run: Any,
               finished: Callable[[EpisodeRecord], None]) -> None:
    """Run `episodes` on `run.workers` worker processes, `run.concurrency` at once in each; hand
    each record to `finished` as it completes."""
    ray: Any = require("ray", "ray", "--workers / --ray-address")
    started_here = not ray.is_initialized()
    if started_here:
        if run.ray_address:
            ray.init(address=run.ray_address, log_to_driver=False)
        else:
            ray.init(num_cpus=run.workers, include_dashboard=False, log_to_driver=False, configure_logging=False)
    try:
        worker_cls = ray.remote(num_cpus=1, max_concurrency=run.concurrency, max_restarts=RESTARTS,
                                max_task_retries=RESTARTS)(EpisodeWorker)
        # a file is passed by name (not through the object store, which a restarted worker may have lost)
        source: Dataset | tuple[str, str] = (str(dataset.path), dataset.kind) if dataset.path else dataset
        workers = [worker_cls.remote(source, settings) for _ in range(min(run.workers, len(episodes)))]
        _Dispatch(ray, workers, iter(episodes), settings, finished).run(run.concurrency)
        for w in workers:
            ray.kill(w)
    finally:
        if started_here:
            ray.shutdown()


class _Dispatch:
    """Keeps `concurrency` episodes in flight per live worker; a worker that died for good gets no more."""

    def __init__(self, ray: Any, workers: list[Any], queue: Iterator[Episode], settings: EpisodeConfig,
                 finished: Callable[[EpisodeRecord], None]) -> None:
        self.ray, self.workers, self.queue, self.settings, self.finished = ray, workers, queue, settings, finished
        self.in_flight: dict[Any, tuple[int, Episode]] = {}
        self.dead: set[int] = set()

    def run(self, concurrency: int) -> None:
        for k in range(len(self.workers)):
            for _ in range(concurrency):
                self._submit(k)
        while self.in_flight:
            done, _ = self.ray.wait(list(self.in_flight), num_returns=1)
            for ref in done:
                k, episode = self.in_flight.pop(ref)
                self.finished(self._result(ref, k, episode))
                self._submit(k)
        for episode in self.queue:  # every worker died for good: the rest fail, recorded
            self.finished(failed_record(episode, self.settings, "every Ray worker died; nothing left to run it"))

    def _submit(self, k: int) -> None:
        if k in self.dead:
            live = [j for j in range(len(self.workers)) if j not in self.dead]
            if not live:
                return
            k = min(live, key=lambda j: sum(1 for w, _ in self.in_flight.values() if w == j))
        episode = next(self.queue, None)
        if episode is not None:
            self.in_flight[self.workers[k].run.remote(episode)] = (k, episode)

    def _result(self, ref: Any, k: int, episode: Episode) -> EpisodeRecord:
        try:
            record: EpisodeRecord = self.ray.get(ref)
            return record
        except self.ray.exceptions.RayError as exc:  # the worker died on every retry
            if isinstance(exc, self.ray.exceptions.RayActorError):
                self.dead.add(k)
            return failed_record(episode, self.settings,
                                 f"worker failed after {RESTARTS} restarts: {type(exc).__name__}: {str(exc)[:300]}")


def failed_record(episode: Episode, settings: EpisodeConfig, error: str) -> EpisodeRecord:
    """The record of an episode that never ran to the end (it counts as a failure)."""
    return {"episode_id": episode.episode_id, "scene_id": episode.scene_id, "planner": settings.planner,
            "dataset": settings.dataset_name, "metrics": {}, "steps": 0, "decisions": 0, "error": error}
