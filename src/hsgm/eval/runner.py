"""`hsgm eval`: run a dataset's episodes serially, on threads, or over Ray; resumable.

Set-up errors (an unknown planner or segmenter, a missing scenes directory, an
unreachable VLM server, `--out` naming a file) stop the run before its first episode.
A run holds RUN_DIR for itself (`run_dir.RunLock`) and records its settings and their
fingerprint in `run.json`; `resume=True` refuses other settings, naming the fields.
Every finished episode is appended (flushed, fsynced) to `RUN_DIR/episodes.jsonl`
as it finishes; `resume=True` skips the episodes already there, and with
`retry_failed=True` runs the failed ones again. Planners that
wait on a network run `concurrency` episodes at once per worker (threads), so
throughput grows with concurrency rather than cores. `workers > 1` or a Ray
address spreads episodes over Ray worker processes / machines: one process per
worker (its own GIL and scene cache), `concurrency` threads inside each. CPU-bound
work (rendering holds the GIL) therefore scales with workers, waiting with
concurrency.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import asdict, dataclass, is_dataclass
from pathlib import Path
from typing import Any

from hsgm.datasets.dataset import Dataset
from hsgm.datasets.splits import load_named
from hsgm.errors import ConfigError
from hsgm.eval.episode import EpisodeConfig, run_episode
from hsgm.eval.metrics import OBJECTNAV_SUCCESS_DISTANCE_M
from hsgm.eval.records import EpisodeRecord
from hsgm.eval.results import ResultsLog
from hsgm.eval.run_dir import (
    RunLock,
    check_resume,
    fingerprint_entry,
    prepare_run_dir,
    resolved_settings,
    write_run_file,
)
from hsgm.eval.scenes import SceneCache
from hsgm.eval.setup import check_settings, preflight
from hsgm.eval.summary import write_summary
from hsgm.types import Episode


@dataclass(frozen=True)
class RunConfig:
    """How the episodes are spread: worker processes, episodes in flight per worker, Ray."""

    workers: int = 1  # worker processes, 1 CPU each (> 1 uses Ray on this machine; about one per core)
    concurrency: int = 1  # episodes in flight per worker, on its threads (for network-bound planners)
    ray_address: str | None = None  # join this Ray cluster ("auto" or host:port)
    resume: bool = False  # skip episodes already in RUN_DIR/episodes.jsonl
    retry_failed: bool = False  # with resume: run the episodes that failed again (their errors kept in history)
    limit: int | None = None  # the first N episodes only (after `every`)
    every: int = 1  # every K-th episode of the split (a sample spread over its scenes)
    progress: bool = True  # a progress bar with ETA and running SR
    dataset: str = "synth-r2r/val_unseen"  # a built-in split name or a VLN-CE file
    scenes_dir: Path | None = None  # where episode scene_ids resolve (None: the built-in data directory)
    episode_time_limit_s: float = 1800.0  # wall-clock limit per episode (s)
    objectnav_success_m: float = OBJECTNAV_SUCCESS_DISTANCE_M  # ObjectNav success distance: habitat 0.1 m, paper 0.3 m
    save_images: bool = True  # write the decision images and video frames under RUN_DIR/episodes/<id>/

    def __post_init__(self) -> None:
        if self.workers < 1 or self.concurrency < 1:
            raise ConfigError(f"--workers and --concurrency must be >= 1, got {self.workers} and {self.concurrency}")
        if self.limit is not None and self.limit < 1:
            raise ConfigError(f"--limit must be >= 1, got {self.limit}")
        if self.every < 1:
            raise ConfigError(f"--every must be >= 1, got {self.every}")
        if self.retry_failed and not self.resume:
            raise ConfigError("--retry-failed continues a run: pass --resume too")


def select_episodes(dataset: Dataset, limit: int | None, every: int = 1) -> tuple[Episode, ...]:
    """Every `every`-th episode in split order, then the first `limit` of those."""
    sample = dataset.episodes[::every]
    return sample if limit is None else sample[:limit]


def run_evaluation(dataset_spec: str, settings: EpisodeConfig, run: RunConfig, out: Path,
                   config: dict[str, Any] | None = None) -> dict[str, Any]:
    """Evaluate and write episodes.jsonl, summary.json and summary.md under `out`; returns the summary.
    `config`: the resolved experiment tree the settings came from, kept in run.json.

    Raises `HsgmError` before the first episode for a set-up error, a run directory another run
    holds, or a resume with other settings.
    """
    check_settings(settings)
    dataset = load_named(dataset_spec)
    episodes = select_episodes(dataset, run.limit, run.every)
    preflight(settings)
    with RunLock(prepare_run_dir(out)):
        log = ResultsLog(out, resume=run.resume, retry_failed=run.retry_failed)
        resolved = resolved_settings(dataset_spec, settings)
        previous = check_resume(out, resolved) if run.resume and log.records() else None
        settings = _with_run_dir(settings, out, dataset_spec)
        _write_run_file(out, dataset_spec, settings, run, resolved, previous, config)
        todo = [e for e in episodes if not log.is_done(e.episode_id)]
        _run_all(todo, dataset, settings, run, log, done=len(episodes) - len(todo))
        wanted = {e.episode_id for e in episodes}
        records = [r for r in log.records() if str(r["episode_id"]) in wanted]
        return write_summary(out, records, title=f"hsgm: {settings.planner} on {dataset_spec}")


def _run_all(todo: Sequence[Episode], dataset: Dataset, settings: EpisodeConfig, run: RunConfig, log: ResultsLog,
             done: int) -> None:
    """Run `todo` here or on Ray, appending each record to `log` as it finishes."""
    with _Progress(done + len(todo), done, run.progress) as progress:
        def finished(record: EpisodeRecord) -> None:
            if log.append(record):
                progress.advance(record)

        if run.workers > 1 or run.ray_address:
            from hsgm.eval.ray_runner import run_on_ray

            run_on_ray(todo, dataset, settings, run, finished)
        else:
            run_local(todo, dataset, settings, run.concurrency, finished)


def run_local(episodes: Sequence[Episode], dataset: Dataset, settings: EpisodeConfig, concurrency: int,
              finished: Callable[[EpisodeRecord], None]) -> None:
    """In this process: one after another, or `concurrency` at once on threads."""
    scenes = SceneCache()
    if concurrency == 1:
        for ep in episodes:
            finished(run_episode(ep, dataset, settings, scenes))
        return
    pool = ThreadPoolExecutor(max_workers=concurrency, thread_name_prefix="episode")
    try:
        pending: set[Future[EpisodeRecord]] = set()
        queue = iter(episodes)
        _fill(pool, pending, queue, concurrency, lambda ep: run_episode(ep, dataset, settings, scenes))
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                finished(fut.result())
            _fill(pool, pending, queue, concurrency, lambda ep: run_episode(ep, dataset, settings, scenes))
    except BaseException:  # Ctrl-C, a full disk: do not wait for the episodes in flight
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()


def _fill(pool: ThreadPoolExecutor, pending: set[Future[EpisodeRecord]], queue: Iterable[Episode], n: int,
          fn: Callable[[Episode], EpisodeRecord]) -> None:
    it = iter(queue)
    while len(pending) < n:
        ep = next(it, None)
        if ep is None:
            return
        pending.add(pool.submit(fn, ep))


def _with_run_dir(settings: EpisodeConfig, out: Path, name: str) -> EpisodeConfig:
    from dataclasses import replace

    return replace(settings, run_dir=out, dataset_name=name)


def _jsonable(value: Any) -> Any:
    if is_dataclass(value) and not isinstance(value, type):
        return _jsonable(asdict(value))
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, float | int | str | bool) or value is None:
        return value
    return repr(value)


def _write_run_file(out: Path, dataset_spec: str, settings: EpisodeConfig, run: RunConfig,
                    resolved: dict[str, Any], previous: dict[str, Any] | None, config: dict[str, Any] | None) -> None:
    """RUN_DIR/run.json: what was run and its settings fingerprint (VLM settings redacted: no key
    is ever written); a resumed run keeps its first start and lists its resumptions."""
    now = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    data = {"dataset": dataset_spec, "planner": settings.planner, "segmenter": settings.segmenter,
            "scenes_dir": str(settings.scenes_dir) if settings.scenes_dir else None,
            "vlm": _jsonable(settings.vlm.redacted()), "run": _jsonable(run), "env": _jsonable(settings.env),
            "fingerprint": fingerprint_entry(resolved), "started": now}
    if config is not None:
        data["config"] = config
    if previous is not None:
        data |= {"started": previous.get("started", now), "resumed": [*previous.get("resumed", []), now]}
    write_run_file(out, data)


class _Progress:
    """A rich progress bar: episodes done, ETA and the running success rate."""

    def __init__(self, total: int, done: int, enabled: bool) -> None:
        self.total, self.done, self.enabled = total, done, enabled
        self.successes = 0.0
        self.counted = 0
        self._bar: Any = None
        self._task: Any = None

    def __enter__(self) -> _Progress:
        if self.enabled:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

            self._bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                                 TimeRemainingColumn(), transient=False)
            self._bar.__enter__()
            self._task = self._bar.add_task("episodes", total=self.total, completed=self.done)
        return self

    def advance(self, record: EpisodeRecord) -> None:
        self.counted += 1
        self.successes += float(record.get("metrics", {}).get("success", 0.0) or 0.0)
        if self._bar is not None:
            sr = 100.0 * self.successes / self.counted
            err = " (error)" if record.get("error") else ""
            self._bar.update(self._task, advance=1, description=f"episodes, SR {sr:.1f}%{err}")

    def __exit__(self, *exc: object) -> None:
        if self._bar is not None:
            self._bar.__exit__(None, None, None)
