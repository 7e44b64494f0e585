"""`hsgm bench eval` on a tiny dataset: the simulated VLM is used as a real one, and the report is consistent."""

from __future__ import annotations

import inspect
import subprocess
import sys
from pathlib import Path

import pytest

from hsgm.errors import HsgmError
from hsgm.eval.bench_eval import CpuMeter, Phase, _report, bench_eval, usable_cores
from hsgm.eval.runner import RunConfig
from hsgm.sim.env import EnvConfig
from tests.eval.tiny_dataset import write_tiny_dataset

LATENCY_S = 0.3


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> dict:
    root = tmp_path_factory.mktemp("bench")
    scenes, data = write_tiny_dataset(root, n=2)
    return bench_eval(str(data), latency_s=LATENCY_S, concurrency=2, episodes_c1=1, episodes_cn=2, max_steps=12,
                      workers=1, scenes_dir=scenes)


def test_the_decomposition_is_accepted_and_every_decision_is_one_call(report: dict) -> None:
    for phase, episodes in (("c1", 1), ("c2", 2)):
        info = report[phase]
        assert info["episodes"] == episodes and info["failures"] == 0
        assert info["vlm_calls"]["decomposition"] == episodes  # one each: no re-ask, no rule-based fallback
        assert info["vlm_calls"]["decision"] == round(info["decisions_per_episode"] * episodes)
        assert info["mean_steps"] <= 12


def test_wall_time_covers_the_simulated_latency(report: dict) -> None:
    c1 = report["c1"]
    calls = c1["vlm_calls"]["decomposition"] + c1["vlm_calls"]["decision"]
    assert c1["wall_s_per_episode"] >= LATENCY_S * calls  # the calls of one episode come one after another
    assert 0 < c1["cpu_s_per_episode"] < c1["wall_s_per_episode"] * usable_cores()


def test_report_says_what_an_episode_was(report: dict) -> None:
    assert report["episode"]["action_space"] == "vlnce" and report["episode"]["max_steps"] == 12
    assert report["episode"]["cameras"] == ["front 640x480", "left 640x480", "right 640x480"]
    assert report["standard_setting"] is False  # 0.3 s is not the standard 2 s latency
    assert report["speedup"] == round(report["eph_c2"] / report["eph_c1"], 2)
    assert report["c2"]["engine"] == "threads in one process" and report["c2"]["concurrency_per_worker"] == 2


def test_defaults_are_the_standard_setting() -> None:
    defaults = {k: p.default for k, p in inspect.signature(bench_eval).parameters.items()}
    assert defaults["latency_s"] == 2.0 and defaults["action_space"] == "vlnce" and defaults["concurrency"] == 16


def _phase(episodes: int, wall_s: float, cpu_s: float) -> Phase:
    summary = {"episodes": episodes, "failures": 0, "decisions_per_episode": 5.0, "mean_steps": 60.0}
    return Phase(summary, wall_s, cpu_s, 1.0, 0.5, 0.5, {"decomposition": episodes, "decision": 5 * episodes})


def test_speedup_and_its_cpu_bound_by_hand() -> None:
    # c1: 2 episodes in 50 s with 20 s of CPU -> 25 s and 10 s per episode; c16: 16 episodes in 200 s
    out = _report("d", 2.0, EnvConfig(max_steps=60), 16, _phase(2, 50.0, 20.0), RunConfig(),
                  _phase(16, 200.0, 320.0), RunConfig(workers=2, concurrency=8))
    assert out["eph_c1"] == 144.0 and out["eph_c16"] == 288.0 and out["speedup"] == 2.0
    assert out["speedup_bound_cpu"] == round(usable_cores() * 25.0 / 10.0, 2)
    assert out["standard_setting"] is True
    assert out["c16"]["cpu_s_per_episode"] == 20.0 and out["c16"]["cpu_cores_used"] == 1.6
    assert out["c16"]["engine"].startswith("ray")


def test_cpu_meter_counts_a_child_process() -> None:
    meter = CpuMeter(period_s=0.05).start()
    burn = "import time\nt = time.process_time()\nwhile time.process_time() - t < 0.6: pass\ntime.sleep(0.3)"
    subprocess.run([sys.executable, "-c", burn], check=True, timeout=60)
    cpu = meter.stop()
    assert 0.5 <= cpu < 5.0  # the child's 0.6 s (sampled before it exits), plus interpreter start-up


def test_polar_episodes_run_and_are_reported_as_not_standard(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=1)
    out = bench_eval(str(data), latency_s=0.05, concurrency=2, episodes_c1=1, episodes_cn=1, max_steps=8, workers=1,
                     action_space="polar", scenes_dir=scenes)
    assert out["episode"]["action_space"] == "polar" and out["standard_setting"] is False
    assert out["c1"]["failures"] == 0 and out["c1"]["vlm_calls"]["decomposition"] == 1


def test_failed_episodes_stop_the_benchmark_with_their_error(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=1, bad_start=True)
    with pytest.raises(HsgmError, match=r"1 of 1 episodes failed in c1 .*start_position"):
        bench_eval(str(data), latency_s=0.05, concurrency=2, episodes_c1=1, episodes_cn=1, max_steps=8, workers=1,
                   scenes_dir=scenes)
