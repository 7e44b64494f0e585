"""`RUN_DIR/episodes.jsonl`: one line per finished episode, durable and exactly-once.

Each line is flushed and fsynced as it is written. A run killed mid-write can leave
a partial last line: it is cut off when the log is opened again, so `--resume`
re-runs that episode and every finished one stays recorded once.

`--retry-failed` runs failed episodes again: the new record is appended (the old line
stays) and carries the earlier attempts' errors in `history`; readers take the last
record of each episode, at the place of its first.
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
    """Records of a results file (the last record of each `episode_id`, in the order of the
    first), read only.

    Returns them and whether a partial last line (a write cut short) was left out.
    Raises `HsgmError` naming the line when a complete line is not an episode record.
    """
    if not path.exists():
        return [], False
    lines = path.read_text(encoding="utf-8").split("\n")
    complete, partial = lines[:-1], bool(lines[-1].strip())
    latest: dict[str, dict[str, Any]] = {}
    for lineno, line in enumerate(complete, 1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as exc:
            raise HsgmError(f"{path}:{lineno}: not a JSON line ({exc}); fix or remove that line") from exc
        if not isinstance(rec, dict) or "episode_id" not in rec:
            raise HsgmError(f"{path}:{lineno}: an episode record needs an 'episode_id' field")
        latest[str(rec["episode_id"])] = rec  # a dict keeps the place of the first
    return list(latest.values()), partial


class ResultsLog:
    """Append-only JSON-lines log of episode results, keyed by `episode_id`."""

    def __init__(self, run_dir: Path, resume: bool = False, retry_failed: bool = False) -> None:
        self.run_dir = Path(run_dir)
        self.path = self.run_dir / EPISODES_FILE
        self.run_dir.mkdir(parents=True, exist_ok=True)
        self._lock = threading.Lock()
        if self.path.exists() and not resume and self.path.stat().st_size:
            raise HsgmError(
                f"{self.path} already holds results: pass --resume to continue that run, or choose another --out"
            )
        self._cut_partial_tail()
        records = self.records()
        self._failed = {str(r["episode_id"]): r for r in records if retry_failed and r.get("error")}
        self._done = {str(r["episode_id"]) for r in records} - set(self._failed)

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
        """Finished episode records, the last of each id, in the order of the first."""
        return read_records(self.path)[0]

    def is_done(self, episode_id: str) -> bool:
        return str(episode_id) in self._done

    @property
    def done_ids(self) -> set[str]:
        return set(self._done)

    @property
    def retry_ids(self) -> set[str]:
        """Failed episodes that run again (`retry_failed`) and have not finished yet."""
        return set(self._failed)

    def append(self, record: Mapping[str, Any]) -> bool:
        """Write one finished episode durably; False (nothing written) if it is already there.

        The record of a retried episode gets `history`: the earlier attempts, oldest first.
        """
        key = str(record["episode_id"])
        with self._lock:
            if key in self._done:
                return False
            earlier = self._failed.pop(key, None)
            if earlier is not None:
                record = {**record, "history": [*earlier.get("history", []), _attempt(earlier)]}
            line = json.dumps(record, allow_nan=True, separators=(",", ":")) + "\n"
            with open(self.path, "a", encoding="utf-8") as fh:
                fh.write(line)
                fh.flush()
                os.fsync(fh.fileno())
            self._done.add(key)
        return True


def _attempt(record: Mapping[str, Any]) -> dict[str, Any]:
    """What `history` keeps of a failed attempt."""
    return {k: record[k] for k in ("error", "traceback", "wall_s", "planner") if k in record}
