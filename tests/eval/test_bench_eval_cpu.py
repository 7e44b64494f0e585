"""`hsgm bench eval`'s CPU per step: its split by hand, and the renders it counts in a real run."""

from __future__ import annotations

import json
from pathlib import Path

from hsgm.eval.bench_eval import Phase, bench_eval, cpu_per_step
from tests.eval.tiny_dataset import write_tiny_dataset


def test_cpu_per_step_splits_the_process_cpu_by_hand(tmp_path: Path) -> None:
    # 40 steps, 8 s of process CPU (200 ms a step), 2 s of it rendering (50 ms a step)
    records = [{"steps": 10, "timings_ms": {"IS": [100.0, 10], "PU": [300.0, 10], "WG": [50.0, 2], "BR": [30.0, 2],
                                            "PP": [20.0, 2], "VQ": [4000.0, 2]}},
               {"steps": 30, "timings_ms": {"IS": [200.0, 30], "PU": [600.0, 30], "WG": [100.0, 4], "BR": [60.0, 4],
                                            "PP": [140.0, 4], "VQ": [8000.0, 4]}}]
    (tmp_path / "episodes.jsonl").write_text("\n".join(json.dumps(r) for r in records) + "\n")
    phase = Phase({"episodes": 2}, wall_s=30.0, cpu_s=8.0, busy_cores=1.0, load_before=0.0, load_after=0.0, calls={})
    out = cpu_per_step(tmp_path, phase, render_cpu_s=2.0, renders=42)
    assert out == {"steps": 40, "renders": 42, "total": 200.0, "render": 50.0, "rest": 150.0, "map_wall": 30.0,
                   "decision_wall": 10.0}  # map (100+300+200+600)/40, decision (50+30+20+100+60+140)/40; VQ waits


def test_a_run_counts_one_render_per_step_and_reset(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=1)
    out = bench_eval(str(data), latency_s=0.05, concurrency=2, episodes_c1=1, episodes_cn=1, max_steps=8, workers=1,
                     scenes_dir=scenes)
    per_step = out["cpu_ms_per_step"]
    steps = round(out["c1"]["mean_steps"] * out["c1"]["episodes"])
    assert per_step["steps"] == steps and per_step["renders"] == steps + 1  # reset renders too
    assert per_step["render"] > 0.0 and per_step["map_wall"] > 0.0
    assert abs(per_step["render"] + per_step["rest"] - per_step["total"]) <= 0.1  # the parts are the whole (rounded)
    assert per_step["render"] <= per_step["total"]
