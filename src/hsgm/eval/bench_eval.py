"""`hsgm bench eval`: evaluation throughput with a simulated VLM of fixed latency.

A local OpenAI-compatible server (`hsgm.testing.mock_server`, `simulated_vlm_responder`) answers
every request after `latency_s` seconds: decomposition prompts with one subtask per sentence,
decision prompts with the first legal action. The VLM planner talks to it over HTTP exactly as to
a real server. Episodes per hour are measured at concurrency 1 (one episode after another, in this
process) and at concurrency C (`workers` processes x C / workers threads each; 1 worker: threads in
this process) on the first episodes of the dataset; `speedup` is their ratio.

The JSON also says what an episode was (action space, step cap, camera rig) and whether that is
the standard setting, the CPU time per episode (this process and its descendants, e.g. Ray's
workers) and the speedup bound the CPU time at concurrency 1 implies on this machine's cores:
cores x (wall per episode at C = 1) / (CPU per episode). The machine's busy cores and load
averages are reported beside each measurement (the machine may be shared).

`cpu_ms_per_step` splits the CPU time of an environment step at concurrency 1: `total` is the
process's CPU, `render` the CPU of every thread of the Embree renderer (counted by the renderers
themselves), `rest` the difference (map, decision, VLM client and simulated server, Env, Python).
The agent times its modules by the wall clock only, so the map update (IS + PU) and the decision
(WG + BR + PP) come as `map_wall` and `decision_wall`: their CPU time on a quiet machine (they
are single-threaded), more when other work takes the cores.
"""

from __future__ import annotations

import json
import os
import resource
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import psutil

from hsgm.agent.config import agent_config_for
from hsgm.errors import HsgmError
from hsgm.eval.episode import EpisodeConfig
from hsgm.eval.runner import RunConfig, run_evaluation
from hsgm.planning.vlm import VLMConfig
from hsgm.sim.env import EnvConfig
from hsgm.sim.renderer import PROCESS_BVH_CACHE
from hsgm.testing.mock_server import MockVLMServer, is_decomposition_request, simulated_vlm_responder

ActionSpace = Literal["vlnce", "polar"]
STANDARD_ACTION_SPACE: ActionSpace = "vlnce"  # the standard setting of the benchmark (issue 7)
STANDARD_LATENCY_S = 2.0
VLNCE_MAX_STEPS = 500  # VLN-CE's episode cap; the bench caps episodes lower to stay short
KEY_ENV = "HSGM_BENCH_KEY"


def usable_cores() -> int:
    """CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def default_workers() -> int:
    """One worker process per core when Ray is installed, else 1 (threads in this process)."""
    try:
        import ray  # noqa: F401
    except ImportError:
        return 1
    return usable_cores()


class CountingResponder:
    """The simulated VLM, counting decomposition and decision requests (thread-safe)."""

    def __init__(self) -> None:
        self.counts = {"decomposition": 0, "decision": 0}
        self._lock = threading.Lock()

    def __call__(self, body: dict[str, Any]) -> str:
        kind = "decomposition" if is_decomposition_request(body) else "decision"
        with self._lock:
            self.counts[kind] += 1
        return simulated_vlm_responder(body)

    def snapshot(self) -> dict[str, int]:
        with self._lock:
            return dict(self.counts)


@dataclass(frozen=True)
class Phase:
    """What one measurement saw: wall and CPU seconds (this process and its descendants), the
    machine's busy cores (every process, ours and others'), load averages."""

    summary: dict[str, Any]
    wall_s: float
    cpu_s: float
    busy_cores: float
    load_before: float
    load_after: float
    calls: dict[str, int]

    def eph(self) -> float:
        return float(self.summary["episodes"]) * 3600.0 / self.wall_s if self.wall_s > 0 else 0.0

    def info(self, run: RunConfig) -> dict[str, Any]:
        n = max(1, int(self.summary["episodes"]))
        in_process = run.workers == 1 and run.ray_address is None
        return {
            "episodes": self.summary["episodes"], "failures": self.summary["failures"],
            "workers": run.workers, "concurrency_per_worker": run.concurrency,
            "engine": "threads in one process" if in_process else "ray: a process per worker, threads inside",
            "wall_s": round(self.wall_s, 1), "wall_s_per_episode": round(self.wall_s / n, 2),
            "cpu_s_per_episode": round(self.cpu_s / n, 2), "cpu_cores_used": round(self.cpu_s / self.wall_s, 2),
            "machine_busy_cores": round(self.busy_cores, 2),
            "load_avg_1m": [round(self.load_before, 2), round(self.load_after, 2)],
            "decisions_per_episode": self.summary["decisions_per_episode"], "mean_steps": self.summary["mean_steps"],
            "vlm_calls": self.calls,
        }


class CpuMeter:
    """CPU seconds (user + system) of this process and its descendants (Ray's workers and daemons)
    since `start()`; descendants are sampled every `period_s`, so a process that exits loses at
    most its last period."""

    def __init__(self, period_s: float = 0.5) -> None:
        self.period_s = period_s
        self._me = psutil.Process()
        self._base: dict[tuple[int, float], float] = {}
        self._last: dict[tuple[int, float], float] = {}
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._self0 = 0.0

    def start(self) -> CpuMeter:
        self._base = self._descendants()
        self._last = dict(self._base)
        self._self0 = _self_cpu_s()
        self._thread = threading.Thread(target=self._loop, daemon=True, name="bench-cpu-meter")
        self._thread.start()
        return self

    def stop(self) -> float:
        """Stops sampling; the CPU seconds used since `start()`."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        self._last.update(self._descendants())
        children = sum(t - self._base.get(k, 0.0) for k, t in self._last.items())
        return _self_cpu_s() - self._self0 + children

    def _loop(self) -> None:
        while not self._stop.wait(self.period_s):
            self._last.update(self._descendants())

    def _descendants(self) -> dict[tuple[int, float], float]:
        out: dict[tuple[int, float], float] = {}
        for proc in self._me.children(recursive=True):
            try:
                t = proc.cpu_times()
                out[(proc.pid, proc.create_time())] = float(t.user + t.system)
            except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
                continue
        return out


def _self_cpu_s() -> float:
    ru = resource.getrusage(resource.RUSAGE_SELF)
    return ru.ru_utime + ru.ru_stime


def _busy_s() -> float:
    t = psutil.cpu_times()
    return float(sum(t)) - float(t.idle) - float(getattr(t, "iowait", 0.0))


def measure(dataset: str, settings: EpisodeConfig, run: RunConfig, out: Path, responder: CountingResponder) -> Phase:
    """Run one evaluation and time it (wall, CPU of this process and its descendants, machine load)."""
    calls0, load0 = responder.snapshot(), os.getloadavg()[0]
    meter = CpuMeter().start()
    t0, b0 = time.perf_counter(), _busy_s()
    summary = run_evaluation(dataset, settings, run, out)
    wall, busy = time.perf_counter() - t0, _busy_s() - b0
    cpu = meter.stop()
    _refuse_failures(out, summary)
    calls = {k: v - calls0[k] for k, v in responder.snapshot().items()}
    return Phase(summary, wall, cpu, busy / wall if wall > 0 else 0.0, load0, os.getloadavg()[0], calls)


def _refuse_failures(out: Path, summary: dict[str, Any]) -> None:
    """Throughput of failed episodes means nothing: raise with the first error instead."""
    if not summary["failures"]:
        return
    errors = [r["error"] for r in map(json.loads, (out / "episodes.jsonl").read_text().splitlines()) if r.get("error")]
    raise HsgmError(f"bench eval: {summary['failures']} of {summary['episodes']} episodes failed in {out.name} "
                    f"(first: {errors[0] if errors else 'unknown'}); fix that before measuring throughput")


def bench_eval(dataset: str = "synth-r2r/val_unseen", latency_s: float = STANDARD_LATENCY_S, concurrency: int = 16,
               episodes_c1: int = 2, episodes_cn: int = 16, max_steps: int = 60, workers: int = 0,
               action_space: ActionSpace = STANDARD_ACTION_SPACE, scenes_dir: Path | None = None) -> dict[str, Any]:
    """Throughput at concurrency 1 and `concurrency` with a simulated VLM of `latency_s` per call.

    `workers` 0: one process per core (Ray installed) else threads in this process; the
    `concurrency` episodes in flight are split evenly over the workers.
    """
    workers = workers or default_workers()
    env = EnvConfig(max_steps=max_steps, action_space=action_space)
    agent = agent_config_for(action_space)
    responder = CountingResponder()
    os.environ.setdefault(KEY_ENV, "bench-not-a-key")
    with MockVLMServer(responder=responder, latency_s=latency_s, keep_bodies=False) as server, \
            tempfile.TemporaryDirectory(prefix="hsgm-bench-eval-") as tmp:
        vlm = VLMConfig(base_url=server.base_url, model="mock-vlm", api_key_env=KEY_ENV, retries=2,
                          backoff_s=0.2, timeout_s=60.0)
        settings = EpisodeConfig(planner="vlm", vlm=vlm, agent=agent, env=env, save_images=False,
                                   scenes_dir=scenes_dir)
        run_1 = RunConfig(limit=episodes_c1, progress=False)
        render0 = PROCESS_BVH_CACHE.stats.snapshot()
        c1 = measure(dataset, settings, run_1, Path(tmp) / "c1", responder)
        render1 = PROCESS_BVH_CACHE.stats.snapshot()
        per_step = cpu_per_step(Path(tmp) / "c1", c1, render1["cpu_s"] - render0["cpu_s"],
                                int(render1["renders"] - render0["renders"]))
        run_n = RunConfig(limit=episodes_cn, workers=workers, concurrency=max(1, concurrency // workers),
                          progress=False)
        cn = measure(dataset, settings, run_n, Path(tmp) / "cn", responder)
    return _report(dataset, latency_s, env, concurrency, c1, run_1, cn, run_n, per_step)


def cpu_per_step(out: Path, phase: Phase, render_cpu_s: float, renders: int) -> dict[str, Any]:
    """CPU ms per environment step of a run at concurrency 1 in this process: total, render, the rest; the
    map update's and the decision's wall ms."""
    records = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    steps = sum(int(r["steps"]) for r in records)
    if steps == 0:
        return {"steps": 0}

    def module_ms(*keys: str) -> float:
        return sum(float(r["timings_ms"][k][0]) for r in records for k in keys if k in r.get("timings_ms", {}))

    total = phase.cpu_s * 1e3 / steps
    render = render_cpu_s * 1e3 / steps
    map_ms = module_ms("IS", "PU") / steps
    decision = module_ms("WG", "BR", "PP") / steps
    return {
        "steps": steps, "renders": renders, "total": round(total, 1), "render": round(render, 1),
        "rest": round(total - render, 1), "map_wall": round(map_ms, 1), "decision_wall": round(decision, 1),
    }


def _report(dataset: str, latency_s: float, env: EnvConfig, concurrency: int, c1: Phase, run_1: RunConfig,
            cn: Phase, run_n: RunConfig, per_step: dict[str, Any] | None = None) -> dict[str, Any]:
    cores = usable_cores()
    n1 = max(1, int(c1.summary["episodes"]))
    bound = cores * (c1.wall_s / n1) / (c1.cpu_s / n1) if c1.cpu_s > 0 else None
    eph_1, eph_n = c1.eph(), cn.eph()
    rig = [f"{c.name} {c.width}x{c.height}" for c in env.rig.cameras]
    standard = env.action_space == STANDARD_ACTION_SPACE and latency_s == STANDARD_LATENCY_S
    return {
        "dataset": dataset, "vlm_latency_s": latency_s, "cores": cores,
        "episode": {"action_space": env.action_space, "max_steps": env.max_steps,
                    "max_steps_vlnce": VLNCE_MAX_STEPS, "cameras": rig},
        "standard_setting": standard,
        "concurrency": concurrency, "eph_c1": round(eph_1, 1), f"eph_c{concurrency}": round(eph_n, 1),
        "speedup": round(eph_n / eph_1, 2) if eph_1 else None,
        "speedup_bound_cpu": round(bound, 2) if bound else None,
        "speedup_over_bound": round(eph_n / eph_1 / bound, 3) if bound and eph_1 else None,
        "cpu_ms_per_step": per_step or {},
        "workers": run_n.workers,
        "c1": c1.info(run_1),
        f"c{concurrency}": cn.info(run_n),
    }
