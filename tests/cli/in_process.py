"""Run the `hsgm` command inside the test process (fast: no interpreter start-up)."""

from __future__ import annotations

import signal
import sys

import pytest

from hsgm.cli.main import main


def run_hsgm(args: list[str], capsys: pytest.CaptureFixture[str],
             monkeypatch: pytest.MonkeyPatch) -> tuple[int, str, str]:
    """`hsgm ARGS` here: exit status, stdout, stderr."""
    monkeypatch.setattr(sys, "argv", ["hsgm", *args])
    handler = signal.getsignal(signal.SIGINT)
    try:
        main()
        code = 0
    except SystemExit as exc:
        code = int(exc.code or 0)
    finally:
        signal.signal(signal.SIGINT, handler)  # main() installs its own
    captured = capsys.readouterr()
    return code, captured.out, captured.err
