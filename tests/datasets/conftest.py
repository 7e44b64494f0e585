"""Shared fixtures: small VLN-CE files of our own, in the public datasets' layouts and schemas.

`tests/datasets/fixtures/` holds readable `.json` files written for these tests (invented
scenes and values; see its README). `vlnce_dir` gzips them into a temporary folder laid
out as the public datasets ship (`r2r/val_unseen/val_unseen.json.gz`, ...), so the tests
read the same compressed files a user downloads. `shared_examples_dir` is the optional
`../shared/examples` beside the clone (or `$HSGM_SHARED_EXAMPLES`): tests using it are
marked `shared_examples` and, when it is absent, skipped and named in the terminal summary
(tests/conftest.py).
"""

from __future__ import annotations

import gzip
import os
from pathlib import Path

import pytest

FIXTURES = Path(__file__).resolve().parent / "fixtures"
SHARED_EXAMPLES = Path(__file__).resolve().parents[2] / ".." / "shared" / "examples"
SHARED_EXAMPLES_ENV = "HSGM_SHARED_EXAMPLES"  # another place for the optional files


@pytest.fixture(scope="session")
def vlnce_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The fixture files as `.json.gz` in VLN-CE's folder layout (read-only: copy before editing)."""
    root = tmp_path_factory.mktemp("vlnce")
    sources = sorted(FIXTURES.rglob("*.json"))
    if not sources:
        raise FileNotFoundError(f"{FIXTURES}: no fixture .json files; restore tests/datasets/fixtures from git")
    for src in sources:
        dst = root / src.relative_to(FIXTURES).with_name(src.name + ".gz")
        dst.parent.mkdir(parents=True, exist_ok=True)
        dst.write_bytes(gzip.compress(src.read_bytes(), mtime=0))
    return root


@pytest.fixture(scope="session")
def shared_examples_dir() -> Path:
    """`../shared/examples` beside the clone (optional; skipped, and reported, when absent)."""
    path = Path(os.environ.get(SHARED_EXAMPLES_ENV) or SHARED_EXAMPLES).resolve()
    if not path.is_dir():
        pytest.skip(f"optional example files not found at {path}")
    return path
