"""The report in headless Chromium (Debian's `chromium`): no console errors, sorting runs, screenshots not blank."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from hsgm.viz.report import write_report

from .viz_fake_run import FakeRun

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--virtual-time-budget=3000", "--run-all-compositor-stages-before-draw")
MISSING = ("Chromium (`chromium`) not found on {where}: install it with `apt-get install chromium` "
           "(`make test-system-deps` does); the report's browser tests open pages in it")


def find_chromium(search_path: str | None = None) -> Path:
    """The `chromium` executable on `search_path` (default: $PATH); fails the test in one line if absent."""
    found = shutil.which("chromium", path=search_path)
    if found is None:
        pytest.fail(MISSING.format(where="PATH" if search_path is None else search_path), pytrace=False)
    return Path(found)


@pytest.fixture(scope="module")
def chromium() -> Path:
    """Checked before any report is built: every browser test fails at setup with the one line above."""
    return find_chromium()


def test_a_missing_chromium_is_named_with_the_install_command(tmp_path: Path) -> None:
    expected = r"^Chromium \(`chromium`\) not found on .*: install it with `apt-get install chromium`"
    with pytest.raises(pytest.fail.Exception, match=expected):
        find_chromium(search_path=str(tmp_path))  # an empty folder as the whole PATH
    fake = tmp_path / "bin" / "chromium"
    fake.parent.mkdir()
    fake.write_text("#!/bin/sh\n")
    fake.chmod(0o755)
    assert find_chromium(search_path=str(fake.parent)) == fake


def _chromium(tmp: Path, chromium: Path, url: str, *extra: str) -> subprocess.CompletedProcess[str]:
    cmd = [str(chromium), *FLAGS, f"--user-data-dir={tmp / 'profile'}", *extra, url]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=False)


@pytest.fixture(scope="module")
def report(fake_run: FakeRun) -> Path:
    return write_report(fake_run.run_dir, fake_run.scenes_dir)


def _dom(tmp: Path, chromium: Path, page: Path, fragment: str = "") -> str:
    done = _chromium(tmp, chromium, page.as_uri() + fragment, "--enable-logging=stderr", "--v=0", "--dump-dom")
    assert done.returncode == 0, done.stderr[-2000:]
    console = [line for line in done.stderr.splitlines() if ":CONSOLE" in line]
    assert not console, f"{page.name}: console messages: {console}"
    return done.stdout


def _errors(dom: str) -> str:
    found = re.search(r'<html[^>]*\bdata-js-errors="([^"]*)"', dom)
    assert found, "the error trap did not run (no data-js-errors attribute on <html>)"
    return found.group(1)


@pytest.mark.slow
def test_index_loads_without_errors_and_sorts(tmp_path: Path, chromium: Path, report: Path) -> None:
    dom = _dom(tmp_path, chromium, report, "#sort=ne:desc")
    assert _errors(dom) == ""
    assert 'data-report-ready="1"' in dom  # the page's script ran to its end
    assert 'data-sorted="ne:desc"' in dom
    order = re.findall(r'<tr data-id="([^"]+)"', dom)
    assert order == ["ep-3", "ep-2", "ep-4", "ep-1"]  # NE: inf (errored), 6.4, 3.5, 0.85
    assert "4 of 4 episodes" in dom


@pytest.mark.slow
def test_episode_pages_load_without_errors(tmp_path: Path, chromium: Path, report: Path, fake_run: FakeRun) -> None:
    for name in ("ep-1", "ep-2", "ep-3", "ep-4"):  # images, map, video and the error page
        dom = _dom(tmp_path, chromium, fake_run.run_dir / "episodes" / f"{name}.html")
        assert _errors(dom) == "", name
        assert 'data-report-ready="1"' in dom, name


@pytest.mark.slow
@pytest.mark.parametrize("page", ["index.html", "episodes/ep-1.html"])
def test_screenshot_is_not_blank(tmp_path: Path, chromium: Path, report: Path, fake_run: FakeRun, page: str) -> None:
    shot = tmp_path / "shot.png"
    url = (fake_run.run_dir / page).as_uri()
    done = _chromium(tmp_path, chromium, url, f"--screenshot={shot}", "--window-size=1280,900")
    assert done.returncode == 0 and shot.is_file(), done.stderr[-2000:]
    pixels = np.asarray(Image.open(shot).convert("L"), dtype=np.float64)
    assert pixels.shape == (900, 1280)
    assert pixels.std() > 20.0  # text, tables, images: not one flat colour
    assert (pixels < 128).mean() > 0.01  # dark ink covers more than 1 % of the page
