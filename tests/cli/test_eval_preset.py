"""`hsgm eval --preset ... --set ...`: the tree reaches the planner, run.json holds it, resume compares it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.cli.in_process import run_hsgm
from tests.eval.tiny_dataset import write_tiny_dataset


def test_the_settings_tree_reaches_the_run_and_its_resume_check(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    scenes, data = write_tiny_dataset(tmp_path, n=1)
    out = tmp_path / "run"
    base = ["eval", "--dataset", str(data), "--scenes-dir", str(scenes), "--no-images", "--json", "--out", str(out),
            "--planner", "oracle", "--max-steps", "120"]
    code, stdout, err = run_hsgm([*base, "--set", "planner.stop_distance_m=0.4"], capsys, monkeypatch)
    assert code == 0, err
    assert json.loads(stdout.strip().splitlines()[-1])["episodes"] == 1
    run = json.loads((out / "run.json").read_text())
    assert run["config"]["planner"] == {**run["config"]["planner"], "kind": "oracle", "stop_distance_m": 0.4}
    assert run["config"]["env"]["max_steps"] == 120 and run["config"]["run"]["save_images"] is False
    assert run["fingerprint"]["fields"]["planner_config.stop_distance_m"] == 0.4
    code, _, err = run_hsgm([*base, "--resume", "--set", "planner.stop_distance_m=0.6"], capsys, monkeypatch)
    assert code == 2 and "planner_config.stop_distance_m 0.4 -> 0.6" in err
    code, _, err = run_hsgm([*base, "--resume", "--set", "planner.stop_distance_m=0.4"], capsys, monkeypatch)
    assert code == 0, err


def test_a_bad_set_stops_eval_before_any_episode(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    code, _, err = run_hsgm(["eval", "--out", str(tmp_path / "run"), "--set", "planner.history_length=16"],
                        capsys, monkeypatch)
    assert code == 2 and err.strip().startswith("hsgm: error: --set planner.history_length: unknown field; "
                                                "'planner' has stop_distance_m")
    assert not (tmp_path / "run").exists()
