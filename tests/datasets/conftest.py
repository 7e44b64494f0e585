"""Shared fixtures: the example VLN-CE files in `<repo>/../shared/examples`."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def examples_dir() -> Path:
    """The read-only example files (public layouts, made-up values) beside the clone."""
    path = Path(__file__).resolve().parents[2].parent / "shared" / "examples"
    if not path.is_dir():
        pytest.fail(f"example VLN-CE files not found at {path}; check out shared/ beside the repo")
    return path
