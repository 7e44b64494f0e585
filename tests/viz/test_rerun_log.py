"""`write_rrd`: one rerun log per episode; a clear error without rerun-sdk."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from hsgm.cli.report import report_command
from hsgm.errors import HsgmError, MissingDependencyError

from .viz_fake_run import FakeRun

HAVE_RERUN = importlib.util.find_spec("rerun") is not None


@pytest.mark.skipif(not HAVE_RERUN, reason="rerun-sdk (extra 'viz') is not installed")
def test_rrd_holds_the_scene_paths_images_and_planner_text(fake_run: FakeRun, tmp_path: Path) -> None:
    from hsgm.viz.rerun_log import write_rrd

    path = write_rrd(fake_run.run_dir, "ep-1", fake_run.scenes_dir, out=tmp_path / "ep-1.rrd")
    data = path.read_bytes()
    assert data.startswith(b"RRF")  # rerun's file header
    for entity in (b"world/scene", b"world/reference_path", b"world/goals/radius", b"world/agent_path",
                   b"world/waypoints", b"camera/front", b"planner/front", b"planner/bev", b"planner/text",
                   b"instruction"):
        assert entity in data, entity
    points = np.random.default_rng(0).uniform(0, 4, (50, 3))
    cloud = write_rrd(fake_run.run_dir, "ep-2", fake_run.scenes_dir, out=tmp_path / "ep-2.rrd", map_points=points,
                      map_colors=np.full((50, 3), 200, np.uint8)).read_bytes()
    assert b"world/map" in cloud and b"world/scene" not in cloud  # the given map replaces the scene mesh
    with pytest.raises(HsgmError, match="no episode 'nope'"):
        write_rrd(fake_run.run_dir, "nope", fake_run.scenes_dir)


@pytest.mark.skipif(not HAVE_RERUN, reason="rerun-sdk (extra 'viz') is not installed")
def test_report_command_with_rerun_writes_one_log_per_episode(fake_run: FakeRun, tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "episodes.jsonl").write_text((fake_run.run_dir / "episodes.jsonl").read_text())
    report_command(run_dir, rerun=True, scenes_dir=fake_run.scenes_dir, video=False)
    assert sorted(p.name for p in (run_dir / "rerun").glob("*.rrd")) == ["ep-1.rrd", "ep-2.rrd", "ep-3.rrd", "ep-4.rrd"]
    out = capsys.readouterr().out
    assert f"report: {(run_dir / 'index.html').resolve()}" in out and out.count("rerun log: ") == 4


def test_missing_rerun_names_the_extra(monkeypatch: pytest.MonkeyPatch, fake_run: FakeRun) -> None:
    monkeypatch.setitem(sys.modules, "rerun", None)  # makes `import rerun` raise ImportError
    from hsgm.viz.rerun_log import write_rrd

    with pytest.raises(MissingDependencyError, match=r"the --rerun log needs the Python package 'rerun'.*hsgm\[viz\]"):
        write_rrd(fake_run.run_dir, "ep-1", fake_run.scenes_dir)
