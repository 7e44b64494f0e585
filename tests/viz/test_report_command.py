"""`report_command` (wired as `hsgm report RUN_DIR`): typer-compatible, clear errors for bad run dirs."""

from __future__ import annotations

from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from hsgm.cli.report import report_command
from hsgm.errors import HsgmError

from .viz_fake_run import FakeRun


def test_report_command_runs_under_typer(fake_run: FakeRun, tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "episodes.jsonl").write_text((fake_run.run_dir / "episodes.jsonl").read_text())
    app = typer.Typer()
    app.command("report")(report_command)
    app.command("noop")(lambda: None)  # two commands, so `report` is a sub-command as under `hsgm`
    result = CliRunner().invoke(app, ["report", str(run_dir), "--scenes-dir", str(fake_run.scenes_dir), "--no-video"])
    assert result.exit_code == 0, result.output
    assert f"report: {(run_dir / 'index.html').resolve()}" in result.output
    assert (run_dir / "episodes" / "ep-1.html").is_file() and not list((run_dir / "episodes").glob("*.mp4"))


def test_report_command_refuses_missing_or_empty_runs(tmp_path: Path) -> None:
    with pytest.raises(HsgmError, match="no such run directory"):
        report_command(tmp_path / "absent")
    with pytest.raises(HsgmError, match=r"not found; is .* the output directory"):
        report_command(tmp_path)
    (tmp_path / "episodes.jsonl").write_text("\n")
    with pytest.raises(HsgmError, match="holds no finished episodes"):
        report_command(tmp_path)
    assert not (tmp_path / "index.html").exists()
