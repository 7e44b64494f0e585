"""Fixtures of the report tests: a fake evaluation run (see `viz_fake_run`)."""

from __future__ import annotations

import pytest

from .viz_fake_run import FakeRun, build_fake_run


@pytest.fixture(scope="module")
def fake_run(tmp_path_factory: pytest.TempPathFactory) -> FakeRun:
    return build_fake_run(tmp_path_factory.mktemp("viz"))
