"""Where generated data (houses, episodes, navmeshes, caches) is kept: outside git."""

from __future__ import annotations

import os
from pathlib import Path


def data_dir() -> Path:
    """`$HSGM_DATA`, else `~/.cache/hsgm`; created on first use."""
    root = Path(os.environ.get("HSGM_DATA") or Path.home() / ".cache" / "hsgm").expanduser()
    root.mkdir(parents=True, exist_ok=True)
    return root
