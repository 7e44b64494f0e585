"""Whole episodes through the runner: oracle success, a bad episode, kill -9 and resume, parallel = serial."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest

from hsgm.eval.episode import EpisodeConfig
from hsgm.eval.runner import RunConfig, run_evaluation
from hsgm.planning.vlm import VLMConfig
from hsgm.testing.mock_server import MockReply, MockVLMServer
from tests.cli.gated_vlm import child_env, eval_command, gated_server, vlm_flags
from tests.eval.tiny_dataset import ROUTES, write_tiny_dataset


def test_oracle_episode_succeeds_in_a_two_room_house(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=1)
    settings = EpisodeConfig(planner="oracle", scenes_dir=scenes, save_images=False)
    summary = run_evaluation(str(data), settings, RunConfig(progress=False), tmp_path / "run")
    assert summary["episodes"] == 1 and summary["failures"] == 0
    assert summary["success"] == 1.0 and summary["spl"] > 0.8
    rec = json.loads((tmp_path / "run/episodes.jsonl").read_text())
    assert rec["stopped"] and rec["metrics"]["ne"] < 1.0
    assert rec["decisions"] >= 1 and rec["timings_ms"]["PU"][1] == rec["steps"]


def test_a_bad_episode_fails_alone_with_a_clear_error(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=2, bad_start=True)
    settings = EpisodeConfig(planner="oracle", scenes_dir=scenes, save_images=False)
    summary = run_evaluation(str(data), settings, RunConfig(progress=False), tmp_path / "run")
    recs = {r["episode_id"]: r for r in map(json.loads, (tmp_path / "run/episodes.jsonl").read_text().splitlines())}
    assert "episode 0: field 'start_position'" in recs["0"]["error"]
    # internal (1.3, 1.2, 0.0) is written in the file as habitat's [1.3, 0.0, -1.2]: the error speaks the file's frame
    assert "[1.3, 0.0, -1.2] is off the navigable surface" in recs["0"]["error"]
    assert recs["1"]["error"] is None and recs["1"]["metrics"]["success"] == 1.0
    assert summary["episodes"] == 2 and summary["failures"] == 1 and summary["success"] == 0.5


def test_ndtw_without_a_reference_stays_undefined_and_summary_json_is_strict(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=2, bad_start=True)  # no _gt file: nDTW has no reference
    settings = EpisodeConfig(planner="oracle", scenes_dir=scenes, save_images=False)
    summary = run_evaluation(str(data), settings, RunConfig(progress=False), tmp_path / "run")
    assert summary["failures"] == 1 and math.isnan(summary["ndtw"]) and math.isnan(summary["sdtw"])

    def refuse(constant: str) -> None:
        raise ValueError(f"summary.json holds {constant}")

    written = json.loads((tmp_path / "run/summary.json").read_text(), parse_constant=refuse)
    assert written["ndtw"] is None and written["sdtw"] is None and written["success"] == 0.5
    assert "| 2 | 50.0 | " in (tmp_path / "run/summary.md").read_text() and "| - | - |" in (tmp_path / "run/summary.md").read_text()


def test_vlm_failing_mid_run_fails_episodes_after_bounded_retries(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=1)
    with MockVLMServer(responder=lambda body: MockReply(status=503)) as server:  # /models answers: preflight passes
        vlm = VLMConfig(base_url=server.base_url, retries=1, backoff_s=0.01, timeout_s=5.0)
        settings = EpisodeConfig(planner="vlm", scenes_dir=scenes, save_images=False, vlm=vlm)
        os.environ.setdefault("OPENAI_API_KEY", "sk-test-not-a-real-key")
        summary = run_evaluation(str(data), settings, RunConfig(progress=False), tmp_path / "run")
        sent = len(server.completions())
    rec = json.loads((tmp_path / "run/episodes.jsonl").read_text())
    assert "failed 2 times" in rec["error"] and summary["failures"] == 1
    assert sent == 2  # one request and its one retry, then the episode failed


def test_kill_minus_nine_then_resume_records_every_episode_once(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=4)
    out = tmp_path / "run"
    log = out / "episodes.jsonl"
    with gated_server(ROUTES[1][2]) as (server, gate):  # episode 1's requests wait: the run is caught there
        cmd = eval_command(data, scenes, out, *vlm_flags(server))
        with open(tmp_path / "stderr.txt", "wb") as err:
            proc = subprocess.Popen(cmd, env=child_env(), stdout=subprocess.DEVNULL, stderr=err, start_new_session=True)
            reached = gate.reached.wait(300)
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        assert reached, f"episode 1 never asked the VLM: {(tmp_path / 'stderr.txt').read_text()[-2000:]}"
        assert [json.loads(x)["episode_id"] for x in log.read_text().splitlines()] == ["0"]
        gate.release.set()
        done = subprocess.run([*cmd, "--resume"], env=child_env(), capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "taking over the stale lock of PID" in done.stderr  # kill -9 left its lock file behind
    ids = [json.loads(x)["episode_id"] for x in log.read_text().splitlines()]
    assert sorted(ids) == ["0", "1", "2", "3"]
    assert json.loads(done.stdout.strip().splitlines()[-1])["episodes"] == 4
    assert not (out / "run.lock").exists()


def _outcome(run_dir: Path) -> dict[str, dict[str, object]]:
    keys = ("error", "metrics", "steps", "decisions", "stopped", "trajectory")
    recs = map(json.loads, (run_dir / "episodes.jsonl").read_text().splitlines())
    return {r["episode_id"]: {k: r.get(k) for k in keys} for r in recs}


@pytest.mark.slow
def test_parallel_runs_give_the_same_results_as_a_serial_run(tmp_path: Path) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=2)
    settings = EpisodeConfig(planner="oracle", scenes_dir=scenes, save_images=False)
    run_evaluation(str(data), settings, RunConfig(progress=False), tmp_path / "serial")
    serial = _outcome(tmp_path / "serial")
    assert sorted(serial) == ["0", "1"] and all(r["error"] is None for r in serial.values())
    for name, run in (("threads", RunConfig(progress=False, concurrency=2)),
                      ("ray", RunConfig(progress=False, workers=2))):
        run_evaluation(str(data), settings, run, tmp_path / name)
        assert _outcome(tmp_path / name) == serial, name


def test_images_map_and_reports_come_out_of_a_run(tmp_path: Path) -> None:
    import numpy as np

    from hsgm.viz.report import write_report
    from hsgm.viz.rerun_log import write_run_rrds

    scenes, data = write_tiny_dataset(tmp_path, n=1)
    out = tmp_path / "run"
    run_evaluation(str(data), EpisodeConfig(planner="oracle", scenes_dir=scenes), RunConfig(progress=False), out)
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
