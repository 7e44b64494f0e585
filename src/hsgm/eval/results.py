"""`RUN_DIR/episodes.jsonl`: one line per finished episode, durable and exactly-once.

Each line is flushed and fsynced as it is written. A run killed mid-write can leave
a partial last line: it is cut off when the log is opened again, so `--resume`
re-runs that episode and every finished one stays recorded once.
"""

from __future__ import annotations

import json
import os
import threading
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from hsgm.errors import HsgmError

EPISODES_FILE = "episodes.jsonl"


def read_records(path: Path) -> tuple[list[dict[str, Any]], bool]:
    """Records of a results file (first occurrence of each `episode_id`, in file order), read only.

    Returns them and whether a partial last line (a write cut short) was left out.
    Raises `HsgmError` naming the line when a complete line is not an episode record.
    """
    if not path.exists():
        return [], False
    lines = path.read_text(encoding="utf-8").split("\n")
    complete, partial = lines[:-1], bool(lines[-1].strip())
    seen: set[str] = set()
    out: list[dict[str, Any]] = []
    for lineno, line in enumerate(complete, 1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as exc:
            raise HsgmError(f"{path}:{lineno}: not a JSON line ({exc}); fix or remove that line") from exc
        if not isinstance(rec, dict) or "episode_id" not in rec:
            raise HsgmError(f"{path}:{lineno}: an episode record needs an 'episode_id' field")
        key = str(rec["episode_id"])
        if key not in seen:
            seen.add(key)
            out.append(rec)
    return out, partial


class ResultsLog:
    """Append-only JSON-lines log of episode results, keyed by `episode_id`."""

    def __init__(self, run_dir: Path, resume: bool = False) -> None:
        self.run_dir = Path(run_dir)
        self.path = self.run_dir / EPISODES_FILE
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self._lock = threading.Lock()
        if self.path.exists() and not resume and self.path.stat().st_size:
            raise HsgmError(
                f"{self.path} already holds results: pass --resume to continue that run, or choose another --out"
            )
        self._cut_partial_tail()
        self._done = {str(r["episode_id"]) for r in self.records()}

    def _cut_partial_tail(self) -> None:
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):
            keep = data.rfind(b"\n") + 1
            with open(self.path, "r+b") as fh:
                fh.truncate(keep)
                fh.flush()
                os.fsync(fh.fileno())

    def records(self) -> list[dict[str, Any]]:
        """Finished episode records, first occurrence of each id, in file order."""
        return read_records(self.path)[0]

    def is_done(self, episode_id: str) -> bool:
        return str(episode_id) in self._done

    @property
    def done_ids(self) -> set[str]:
        return set(self._done)

    def append(self, record: Mapping[str, Any]) -> bool:
        """Write one finished episode durably; False (nothing written) if it is already there."""
        key = str(record["episode_id"])
        line = json.dumps(record, allow_nan=True, separators=(",", ":")) + "\n"
        with self._lock:
            if key in self._done:
                return False
            with open(self.path, "a", encoding="utf-8") as fh:
                fh.write(line)
                fh.flush()
                os.fsync(fh.fileno())
            self._done.add(key)
        return True
