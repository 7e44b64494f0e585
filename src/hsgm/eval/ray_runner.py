"""Episodes as Ray tasks: worker processes on this machine (`--workers`) or a cluster (`--ray-address`).

Each task takes 1/concurrency of a CPU, so a worker runs `concurrency` network-bound
episodes at once. Ray schedules and retries (a killed worker's episode runs again);
the driver writes each result as it arrives, so nothing finished is lost. On a
cluster, the scenes directory and RUN_DIR must be reachable at the same paths on
every machine (or pass --no-images).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from hsgm.datasets.dataset import Dataset
from hsgm.errors import require
from hsgm.eval.episode import EpisodeSettings, run_episode
from hsgm.eval.records import EpisodeRecord
from hsgm.eval.scenes import SceneCache
from hsgm.types import Episode

_WORKER_SCENES: SceneCache | None = None  # one cache per Ray worker process


def _episode_task(episode: Episode, dataset: Dataset, settings: EpisodeSettings) -> EpisodeRecord:
    global _WORKER_SCENES
    if _WORKER_SCENES is None:
        _WORKER_SCENES = SceneCache()
    return run_episode(episode, dataset, settings, _WORKER_SCENES)


def run_on_ray(episodes: Sequence[Episode], dataset: Dataset, settings: EpisodeSettings, run: Any,
               finished: Callable[[EpisodeRecord], None]) -> None:
    """Run `episodes` as Ray tasks and hand each record to `finished` as it completes."""
    ray: Any = require("ray", "ray", "--workers / --ray-address")
    started_here = not ray.is_initialized()
    if started_here:
        if run.ray_address:
            ray.init(address=run.ray_address, log_to_driver=False)
        else:
            ray.init(num_cpus=run.workers, include_dashboard=False, log_to_driver=False,
                     configure_logging=False)
    try:
        task = ray.remote(num_cpus=1.0 / run.concurrency, max_retries=2)(_episode_task)
        dataset_ref, settings_ref = ray.put(dataset), ray.put(settings)
        owner = {}
        for ep in episodes:
            owner[task.remote(ep, dataset_ref, settings_ref)] = ep
        pending = list(owner)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                finished(_result(ray, ref, owner[ref], settings))
    finally:
        if started_here:
            ray.shutdown()


def _result(ray: Any, ref: Any, episode: Episode, settings: EpisodeSettings) -> EpisodeRecord:
    try:
        record: EpisodeRecord = ray.get(ref)
        return record
    except ray.exceptions.RayError as exc:  # the worker died on every retry
        return {"episode_id": episode.episode_id, "scene_id": episode.scene_id, "planner": settings.planner,
                "dataset": settings.dataset_name, "metrics": {}, "steps": 0, "decisions": 0,
                "error": f"worker failed after retries: {type(exc).__name__}: {str(exc)[:300]}"}
