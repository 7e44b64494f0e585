"""Whole episodes through the runner: oracle success, a bad episode, kill -9 and resume."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from hsgm.eval.episode import EpisodeSettings
from hsgm.eval.runner import RunConfig, run_evaluation
from tests.eval.tiny_dataset import write_tiny_dataset


def test_oracle_episode_succeeds_in_a_two_room_house(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=1)
    settings = EpisodeSettings(planner="oracle", scenes_dir=scenes, save_images=False)
    summary = run_evaluation(str(data), settings, RunConfig(progress=False), tmp_path / "run")
    assert summary["episodes"] == 1 and summary["failures"] == 0
    assert summary["success"] == 1.0 and summary["spl"] > 0.8
    rec = json.loads((tmp_path / "run/episodes.jsonl").read_text())
    assert rec["stopped"] and rec["metrics"]["ne"] < 1.0
    assert rec["decisions"] >= 1 and rec["timings_ms"]["PU"][1] == rec["steps"]


def test_a_bad_episode_fails_alone_with_a_clear_error(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=2, bad_start=True)
    settings = EpisodeSettings(planner="oracle", scenes_dir=scenes, save_images=False)
    summary = run_evaluation(str(data), settings, RunConfig(progress=False), tmp_path / "run")
    recs = {r["episode_id"]: r for r in map(json.loads, (tmp_path / "run/episodes.jsonl").read_text().splitlines())}
    assert "episode 0: field 'start_position'" in recs["0"]["error"]
    assert recs["1"]["error"] is None and recs["1"]["metrics"]["success"] == 1.0
    assert summary["episodes"] == 2 and summary["failures"] == 1 and summary["success"] == 0.5


def test_vlm_server_down_fails_episodes_after_bounded_retries(tmp_path: Path) -> None:
    from hsgm.planning.vlm import VLMSettings

    scenes, data = write_tiny_dataset(tmp_path, n=1)
    vlm = VLMSettings(base_url="http://127.0.0.1:9/v1", retries=1, backoff_s=0.01, timeout_s=2.0)
    settings = EpisodeSettings(planner="vlm", scenes_dir=scenes, save_images=False, vlm=vlm)
    os.environ.setdefault("OPENAI_API_KEY", "sk-test-not-a-real-key")
    summary = run_evaluation(str(data), settings, RunConfig(progress=False), tmp_path / "run")
    rec = json.loads((tmp_path / "run/episodes.jsonl").read_text())
    assert rec["error"] and summary["failures"] == 1


def test_kill_minus_nine_then_resume_records_every_episode_once(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=4)
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "hsgm.cli.main", "eval", "--dataset", str(data), "--scenes-dir", str(scenes),
           "--planner", "oracle", "--out", str(out), "--no-images", "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    log = out / "episodes.jsonl"
    deadline = time.time() + 240
    while time.time() < deadline and (not log.exists() or len(log.read_text().splitlines()) < 1):
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    first = log.read_text().splitlines()
    assert 1 <= len(first) < 4, "the run should have been killed part-way"
    done = subprocess.run([*cmd, "--resume"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    ids = [json.loads(x)["episode_id"] for x in log.read_text().splitlines()]
    assert sorted(ids) == ["0", "1", "2", "3"]
    assert json.loads(done.stdout.strip().splitlines()[-1])["episodes"] == 4


@pytest.mark.parametrize("flag", ["--workers", "--concurrency"])
def test_parallel_runs_give_the_same_results(tmp_path: Path, flag: str) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=2)
    settings = EpisodeSettings(planner="oracle", scenes_dir=scenes, save_images=False)
    run = RunConfig(progress=False, **({"workers": 2} if flag == "--workers" else {"concurrency": 2}))
    summary = run_evaluation(str(data), settings, run, tmp_path / "run")
    assert summary["episodes"] == 2 and summary["failures"] == 0 and summary["success"] == 1.0


def test_images_map_and_reports_come_out_of_a_run(tmp_path: Path) -> None:
    import numpy as np

    from hsgm.viz.report import write_report
    from hsgm.viz.rerun_log import write_run_rrds

    scenes, data = write_tiny_dataset(tmp_path, n=1)
    out = tmp_path / "run"
    run_evaluation(str(data), EpisodeSettings(planner="oracle", scenes_dir=scenes), RunConfig(progress=False), out)
    rec = json.loads((out / "episodes.jsonl").read_text())
    first = rec["decision_log"][0]
    assert {"front", "bev"} <= set(first["images"]) and all((out / p).is_file() for p in first["images"].values())
    assert len(rec["frames"]) == rec["steps"] and (out / rec["frames"][-1]).is_file()
    saved = np.load(out / "episodes" / "0" / "map.npz")
    assert len(saved["nav"]) > 1000 and len(saved["obstacle"]) > 100
    assert write_report(out).is_file() and (out / "episodes" / "0.html").is_file()
    rrd = write_run_rrds(out)[0]
    assert rrd.read_bytes()[:3] == b"RRF" and b"world/map" in rrd.read_bytes()


def test_every_kth_episode_then_the_limit() -> None:
    from hsgm.datasets.dataset import Dataset
    from hsgm.errors import ConfigError
    from hsgm.eval.runner import select_episodes
    from hsgm.types import Episode

    eps = tuple(Episode(str(i), "s.glb", np.zeros(3), 0.0) for i in range(10))
    dataset = Dataset("r2r", eps)
    assert [e.episode_id for e in select_episodes(dataset, None, 4)] == ["0", "4", "8"]
    assert [e.episode_id for e in select_episodes(dataset, 2, 3)] == ["0", "3"]
    with pytest.raises(ConfigError, match="--every"):
        RunConfig(every=0)


def test_printed_json_is_strict_nan_becomes_null() -> None:
    from hsgm.cli.common import to_jsonable

    text = json.dumps(to_jsonable({"ndtw": float("nan"), "spl": np.float64(0.123456), "ne": float("inf")}),
                      allow_nan=False)  # raises on NaN / inf
    assert json.loads(text) == {"ndtw": None, "spl": 0.1235, "ne": None}
