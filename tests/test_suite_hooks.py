"""The suite's own rules (tests/conftest.py, pyproject's pytest section): markers and what a run reports."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _pytest(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", *args]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300, check=False, env=env)


def _marks(module: ModuleType, name: str) -> set[str]:
    """Marks on a test function, its module's `pytestmark` included."""
    on_module = getattr(module, "pytestmark", [])
    on_module = on_module if isinstance(on_module, list) else [on_module]
    return {m.name for m in [*on_module, *getattr(getattr(module, name), "pytestmark", [])]}


def test_ray_chromium_and_full_split_tests_are_slow_and_a_plain_run_keeps_them(pytestconfig: pytest.Config) -> None:
    from tests.datasets import test_dataset_builtin as split_tests
    from tests.eval import test_bench_eval_workers as ray_tests
    from tests.viz import test_report_browser as browser_tests

    for module, names in (
        (split_tests, ("test_r2r_split_statistics", "test_rxr_and_objectnav_split_statistics")),
        (ray_tests, ("test_two_ray_workers_run_several_episodes_each_at_once",
                     "test_a_killed_worker_is_restarted_and_its_episodes_run_again")),
        (browser_tests, ("test_index_loads_without_errors_and_sorts", "test_episode_pages_load_without_errors",
                         "test_screenshot_is_not_blank")),
    ):
        for name in names:
            assert "slow" in _marks(module, name), f"{module.__name__}.{name} is not marked slow"
    # the quick loop keeps the fast tests of those files
    assert "slow" not in _marks(ray_tests, "test_each_worker_keeps_concurrency_episodes_in_flight_and_gets_the_next_one")
    assert "slow" not in _marks(browser_tests, "test_a_missing_chromium_is_named_with_the_install_command")
    # registered, and plain `pytest` (make test) does not deselect it
    assert any(str(m).startswith("slow:") for m in pytestconfig.getini("markers"))
    assert not any("slow" in str(arg) for arg in pytestconfig.getini("addopts"))


def test_absent_shared_examples_are_named_in_the_summary_not_silently_skipped(tmp_path: Path) -> None:
    env = {**os.environ, "HSGM_SHARED_EXAMPLES": str(tmp_path / "no-such-folder")}
    done = _pytest("-q", "tests/datasets/test_dataset_formats.py", "-k", "shared_example", env=env)
    assert done.returncode == 0, done.stdout[-3000:]
    assert "hsgm: 5 optional checks marked 'shared_examples' did not run" in done.stdout
    assert "5 skipped" in done.stdout and "failed" not in done.stdout and "error" not in done.stdout
