"""Reading a run directory for the report, read-only (a run may still be writing to it)."""

from __future__ import annotations

import hashlib
import json
import logging
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hsgm.errors import HsgmError
from hsgm.eval.results import read_records as read_results

EPISODES_FILE = "episodes.jsonl"
SUMMARY_FILE = "summary.json"
SETTINGS_FILE = "run.json"
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]")
_log = logging.getLogger("hsgm")


class RunDirError(HsgmError):
    """A run directory is missing, empty or unreadable."""


@dataclass(frozen=True)
class Run:
    """A run's records (file order, first occurrence of each id) and its summary."""

    run_dir: Path
    records: tuple[dict[str, Any], ...]
    summary: dict[str, Any]
    summary_note: str | None  # why the summary was recomputed, if it was
    settings: dict[str, Any]  # `run.json` as the runner wrote it ({} when absent or unreadable)

    @property
    def scenes_dir(self) -> Path | None:
        """The scenes directory the run used, when `run.json` records one."""
        value = self.settings.get("scenes_dir")
        return Path(value) if isinstance(value, str) and value else None


def page_stem(episode_id: object) -> str:
    """File-name stem of an episode's page: the id itself when it is a safe file name.

    Unsafe characters become '_' and a short hash keeps distinct ids apart.
    """
    text = str(episode_id)
    safe = _UNSAFE.sub("_", text).strip(".") or "episode"
    if safe == text:
        return text
    return f"{safe[:80]}-{hashlib.sha1(text.encode()).hexdigest()[:8]}"


def read_records(run_dir: Path) -> list[dict[str, Any]]:
    """The records of `RUN_DIR/episodes.jsonl`; a partial last line (a run mid-write) is ignored."""
    path = Path(run_dir) / EPISODES_FILE
    if not Path(run_dir).is_dir():
        raise RunDirError(f"{run_dir}: no such run directory; give the --out directory of an `hsgm eval` run")
    if not path.is_file():
        raise RunDirError(f"{path}: not found; is {run_dir} the output directory of an `hsgm eval` run?")
    try:
        out, partial = read_results(path)
    except HsgmError as exc:
        raise RunDirError(str(exc)) from exc
    if partial:
        _log.warning("%s: ignoring a partial last line (the run may still be writing)", path)
    if not out:
        raise RunDirError(f"{path}: holds no finished episodes yet; run `hsgm eval` (or wait for it) first")
    return out


def load_run(run_dir: Path) -> Run:
    """Records plus `summary.json`, recomputed from the records when missing or out of date."""
    from hsgm.eval.summary import summarize

    run_dir = Path(run_dir)
    records = read_records(run_dir)
    path = run_dir / SUMMARY_FILE
    note: str | None = None
    summary: dict[str, Any] | None = None
    if path.is_file():
        try:
            loaded = json.loads(path.read_text(encoding="utf-8"))
            summary = loaded if isinstance(loaded, dict) else None
        except (json.JSONDecodeError, OSError) as exc:
            note = f"{SUMMARY_FILE} is unreadable ({exc}); the summary was recomputed from {EPISODES_FILE}"
    if summary is not None and summary.get("episodes") != len(records):
        note = (f"{SUMMARY_FILE} covers {summary.get('episodes')} episodes but {EPISODES_FILE} holds "
                f"{len(records)}; the summary was recomputed from {EPISODES_FILE}")
        summary = None
    if summary is None:
        note = note or f"no {SUMMARY_FILE}; the summary was computed from {EPISODES_FILE}"
        summary = summarize(records)
    return Run(run_dir, tuple(records), summary, note, _read_settings(run_dir / SETTINGS_FILE))


def _read_settings(path: Path) -> dict[str, Any]:
    if not path.is_file():
        return {}
    try:
        loaded = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, OSError) as exc:
        _log.warning("%s: unreadable (%s); the report shows no run settings", path, exc)
        return {}
    return loaded if isinstance(loaded, dict) else {}
