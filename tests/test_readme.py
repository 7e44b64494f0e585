"""The README's Python examples run as written."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def _python_block(marker: str) -> str:
    """The README's one Python example that contains `marker`."""
    (block,) = [b for b in re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S) if marker in b]
    return block


def test_the_environment_example_runs() -> None:
    namespace: dict[str, object] = {}
    exec(_python_block("NavEnv("), namespace)
    assert set(namespace["views"]) == {"front", "left", "right"}  # type: ignore[arg-type]


@pytest.mark.slow  # generates the built-in R2R split on a fresh data directory, then runs a whole episode
def test_the_experiment_example_runs_one_episode(capsys: pytest.CaptureFixture[str]) -> None:
    namespace: dict[str, object] = {}
    exec(_python_block("preset("), namespace)
    record = namespace["record"]
    assert record["error"] is None and record["steps"] > 0  # type: ignore[index]
    assert set(record["metrics"]) >= {"success", "spl", "ne", "osr"}  # type: ignore[index]
    assert "'success'" in capsys.readouterr().out
