"""Suite-wide hooks: say plainly which marked tests a plain run did not select or could not run."""

from __future__ import annotations

import pytest


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter, exitstatus: int, config: pytest.Config) -> None:
    deselected = terminalreporter.stats.get("deselected", [])
    yolo = [item for item in deselected if "yolo" in getattr(item, "keywords", {})]
    if yolo:
        terminalreporter.write_line(
            f"hsgm: {len(yolo)} tests marked 'yolo' (torch + ultralytics) were not selected; "
            "run them with `make test-yolo` (CI does).",
            yellow=True,
        )
    skipped = terminalreporter.stats.get("skipped", [])
    examples = [rep for rep in skipped if "shared_examples" in getattr(rep, "keywords", {})]
    if examples:
        terminalreporter.write_line(
            f"hsgm: {len(examples)} optional checks marked 'shared_examples' did not run: no ../shared/examples "
            "beside the clone. The dataset tests use their own files (tests/datasets/fixtures); nothing is missing.",
            yellow=True,
        )
