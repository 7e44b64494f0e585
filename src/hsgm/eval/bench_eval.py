"""`hsgm bench eval`: evaluation throughput with a simulated VLM of fixed latency.

A local OpenAI-compatible server (`hsgm.planning.mock_server`) answers every
request after `latency_s` seconds with the first legal action; the VLM planner
talks to it over HTTP exactly as to a real server. Episodes per hour are measured
at concurrency 1 and at concurrency C on the same kind of episodes (capped at
`max_steps` so that the run is short); `speedup` is their ratio.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from hsgm.eval.episode import EpisodeSettings
from hsgm.eval.runner import RunConfig, run_evaluation
from hsgm.planning.mock_server import MockVLMServer, first_waypoint_responder
from hsgm.planning.vlm import VLMSettings
from hsgm.sim.env import EnvConfig


def _episodes_per_hour(dataset: str, settings: EpisodeSettings, run: RunConfig, out: Path) -> tuple[float, dict[str, Any]]:
    t0 = time.perf_counter()
    summary = run_evaluation(dataset, settings, run, out)
    wall = time.perf_counter() - t0
    return summary["episodes"] * 3600.0 / wall, {"wall_s": round(wall, 1), "episodes": summary["episodes"],
                                                   "failures": summary["failures"],
                                                   "decisions_per_episode": summary["decisions_per_episode"],
                                                   "mean_steps": summary["mean_steps"]}


def bench_eval(dataset: str = "synth-r2r/val_unseen", latency_s: float = 2.0, concurrency: int = 16,
               episodes_c1: int = 2, episodes_cn: int = 16, max_steps: int = 60, workers: int = 1) -> dict[str, Any]:
    """Throughput at concurrency 1 and `concurrency`, with a simulated VLM of `latency_s` per call."""
    with MockVLMServer(responder=first_waypoint_responder, latency_s=latency_s) as server, \
            tempfile.TemporaryDirectory(prefix="hsgm-bench-eval-") as tmp:
        vlm = VLMSettings(base_url=server.base_url, model="mock-vlm", api_key_env="HSGM_BENCH_KEY", retries=2,
                          backoff_s=0.2, timeout_s=60.0)
        import os

        os.environ.setdefault("HSGM_BENCH_KEY", "bench-not-a-key")
        settings = EpisodeSettings(planner="vlm", vlm=vlm, env=EnvConfig(max_steps=max_steps), save_images=False)
        eph_1, info_1 = _episodes_per_hour(dataset, settings, RunConfig(limit=episodes_c1, progress=False),
                                           Path(tmp) / "c1")
        run_n = RunConfig(limit=episodes_cn, concurrency=concurrency if workers == 1 else max(1, concurrency // workers),
                          workers=workers, progress=False)
        eph_n, info_n = _episodes_per_hour(dataset, replace(settings), run_n, Path(tmp) / "cn")
        requests = len(server.completions())
    return {
        "dataset": dataset, "vlm_latency_s": latency_s, "max_steps": max_steps, "workers": workers,
        "eph_c1": round(eph_1, 1), f"eph_c{concurrency}": round(eph_n, 1), "eph_c16": round(eph_n, 1),
        "speedup": round(eph_n / eph_1, 2) if eph_1 else None,
        "c1": info_1, f"c{concurrency}": info_n, "vlm_requests": requests,
    }
