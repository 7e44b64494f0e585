"""A run directory belongs to one run: its lock, its settings fingerprint and `run.json`.

`RunLock` holds `RUN_DIR/run.lock` (JSON `{pid, host, started}`) under an exclusive `flock` for
the whole run; a second run on the same directory refuses, naming the holder. The kernel drops
the `flock` when its holder dies (even by kill -9), so a lock file left behind by a dead process
on this host is taken over with a warning.

The settings fingerprint is the SHA-256 of the canonical JSON of the resolved settings that
decide an episode's outcome (`resolved_settings`), flattened to dotted field names so that a
`--resume` with other settings is refused naming the fields that differ. Operational settings
(timeouts, retries, the cache directory, images on or off) are left out: changing them does not
mix results. It reads the settings object that exists today (`EpisodeConfig`); pointing it at
another config tree means changing `resolved_settings` only.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import logging
import os
import socket
import time
from collections.abc import Mapping
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import Any

from hsgm.errors import ConfigError, HsgmError

LOCK_FILE = "run.lock"
RUN_FILE = "run.json"
FINGERPRINT_VERSION = 1
# fields of EpisodeConfig that do not change what an episode does (left out of the fingerprint)
OPERATIONAL_FIELDS = frozenset({
    "run_dir", "dataset_name", "save_images", "vlm.timeout_s", "vlm.retries", "vlm.backoff_s",
    "vlm.backoff_max_s", "vlm.cache_dir", "vlm.api_key_env", "vlm.prices",
})  # fmt: skip
SHOWN_DIFFERENCES = 6  # fields named in a resume refusal before "and N more"

_log = logging.getLogger("hsgm")


class RunDirBusyError(HsgmError):
    """Another run holds the run directory."""


class RunLock:
    """Exclusive hold on a run directory for one run; use as a context manager."""

    def __init__(self, run_dir: Path) -> None:
        self.run_dir = Path(run_dir)
        self.path = self.run_dir / LOCK_FILE
        self._fd: int | None = None

    def __enter__(self) -> RunLock:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    def acquire(self) -> None:
        """Take the lock, or raise `RunDirBusyError` naming the run that holds it."""
        self.run_dir.mkdir(parents=True, exist_ok=True)
        fd = self._open_locked()
        try:
            holder = _read_holder(fd)
            if holder is not None:
                self._take_over(holder)
            _write_holder(fd, {"pid": os.getpid(), "host": socket.gethostname(),
                               "started": time.strftime("%Y-%m-%dT%H:%M:%S%z")})
        except BaseException:
            os.close(fd)
            raise
        self._fd = fd

    def release(self) -> None:
        """Remove the lock file (if it is still ours) and drop the lock."""
        if self._fd is None:
            return
        try:
            if _same_file(self._fd, self.path):
                self.path.unlink()
        finally:
            os.close(self._fd)
            self._fd = None

    def _open_locked(self) -> int:
        """The lock file, open and `flock`ed; retried when a releasing run unlinked it meanwhile."""
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _read_holder(fd)
                os.close(fd)
                raise RunDirBusyError(f"{self.run_dir} is in use by another run ({_describe(holder)}); "
                                      "wait for it to end or choose another --out") from None
            except OSError as exc:  # a file system without locks
                os.close(fd)
                raise ConfigError(f"--out {self.run_dir}: cannot be locked ({exc.strerror}); choose an --out on a "
                                  "file system with file locks") from exc
            if _same_file(fd, self.path):
                return fd
            os.close(fd)

    def _take_over(self, holder: Mapping[str, Any]) -> None:
        """The lock file of a run that no longer holds it: take it over if its process is gone."""
        if not holder:
            _log.warning("hsgm: %s: taking over an unreadable lock file", self.run_dir)
            return
        pid, host = holder.get("pid"), holder.get("host")
        if host != socket.gethostname():
            raise RunDirBusyError(f"{self.path} names {_describe(holder)}, on another machine; "
                                  f"if that run has ended, delete {self.path}, else choose another --out")
        if isinstance(pid, int) and pid != os.getpid() and _alive(pid):
            raise RunDirBusyError(f"{self.path} names {_describe(holder)}, which is still running; "
                                  f"if that is no hsgm run, delete {self.path}, else choose another --out")
        _log.warning("hsgm: %s: taking over the stale lock of %s (that process has ended)", self.run_dir,
                     _describe(holder))


def _describe(holder: Mapping[str, Any] | None) -> str:
    if not holder:
        return "holder unknown"
    return f"PID {holder.get('pid')} on host {holder.get('host')}, started {holder.get('started')}"


def _read_holder(fd: int) -> dict[str, Any] | None:
    """The lock file's JSON, {} when it is there but unreadable, None when empty."""
    data = os.pread(fd, 4096, 0)
    if not data.strip():
        return None
    try:
        holder = json.loads(data)
    except ValueError:
        return {}
    return holder if isinstance(holder, dict) else {}


def _write_holder(fd: int, holder: Mapping[str, Any]) -> None:
    os.ftruncate(fd, 0)
    os.pwrite(fd, json.dumps(holder).encode(), 0)
    os.fsync(fd)


def _same_file(fd: int, path: Path) -> bool:
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return False
    own = os.fstat(fd)
    return (st.st_dev, st.st_ino) == (own.st_dev, own.st_ino)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # it exists, under another user
        return True
    return True


def prepare_run_dir(out: Path) -> Path:
    """`out`, created if missing; `ConfigError` when it is a file or cannot be created."""
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {out}: is a file, not a directory; give a directory (it is created if missing)")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"--out {out}: cannot create the run directory ({exc.strerror}); choose another --out") from exc
    return out


# ------------------------------------------------------------------ settings fingerprint
def resolved_settings(dataset_spec: str, settings: Any) -> dict[str, Any]:
    """What decides an episode's outcome, as {dotted field: JSON value} (paths made absolute)."""
    flat = _flatten(_canonical(settings))
    return {"dataset": _dataset_identity(dataset_spec),
            **{k: v for k, v in flat.items() if not _operational(k)}}


def fingerprint(resolved: Mapping[str, Any]) -> str:
    """SHA-256 of the canonical JSON (sorted keys, no whitespace) of `resolved`."""
    blob = json.dumps(resolved, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


def fingerprint_entry(resolved: Mapping[str, Any]) -> dict[str, Any]:
    """The `fingerprint` object of `run.json`."""
    return {"version": FINGERPRINT_VERSION, "sha256": fingerprint(resolved), "fields": dict(resolved)}


def check_resume(run_dir: Path, resolved: Mapping[str, Any]) -> dict[str, Any]:
    """`run.json` of the run being resumed; `ConfigError` naming the fields when the settings differ."""
    path = run_dir / RUN_FILE
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"--resume: {path} is missing, so the run's settings cannot be checked; "
                          "choose another --out") from None
    except (OSError, ValueError) as exc:
        raise ConfigError(f"--resume: {path} is unreadable ({exc}); choose another --out") from exc
    entry = data.get("fingerprint") if isinstance(data, dict) else None
    if not isinstance(entry, dict) or entry.get("version") != FINGERPRINT_VERSION:
        raise ConfigError(f"--resume: {path} holds no settings fingerprint (an older hsgm wrote it), so the "
                          "run's settings cannot be checked; choose another --out")
    if entry.get("sha256") == fingerprint(resolved):
        return dict(data)
    old = entry.get("fields", {})
    keys = sorted(k for k in set(old) | set(resolved) if old.get(k, "<unset>") != resolved.get(k, "<unset>"))
    shown = [f"{k} {_short(old.get(k, '<unset>'))} -> {_short(resolved.get(k, '<unset>'))}"
             for k in keys[:SHOWN_DIFFERENCES]]
    more = f" and {len(keys) - SHOWN_DIFFERENCES} more" if len(keys) > SHOWN_DIFFERENCES else ""
    raise ConfigError(f"--resume: the settings differ from those of {path}: {'; '.join(shown)}{more}; "
                      "resume with the run's settings or choose another --out")


def write_run_file(run_dir: Path, data: Mapping[str, Any]) -> None:
    """Write `run.json` atomically (a temp file, then rename)."""
    tmp = run_dir / f".{RUN_FILE}.tmp"
    tmp.write_text(json.dumps(data, indent=1), encoding="utf-8")
    os.replace(tmp, run_dir / RUN_FILE)


def _short(value: Any) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _operational(key: str) -> bool:
    return key in OPERATIONAL_FIELDS or any(key.startswith(f + ".") for f in OPERATIONAL_FIELDS)


def _dataset_identity(spec: str) -> str:
    from hsgm.datasets.splits import BUILTIN_SPLITS

    if spec in BUILTIN_SPLITS:
        return spec
    return str(Path(spec).expanduser().resolve())


def _canonical(value: Any) -> Any:
    """JSON values only: dataclasses as dicts, paths absolute, tuples as lists; else an error."""
    if is_dataclass(value) and not isinstance(value, type):
        return _canonical(asdict(value))
    if isinstance(value, Mapping):
        return {str(k): _canonical(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_canonical(v) for v in value]
    if isinstance(value, Path):
        return str(value.expanduser().resolve())
    if isinstance(value, bool | int | float | str) or value is None:
        return value
    if hasattr(value, "item"):  # a numpy scalar
        return _canonical(value.item())
    if hasattr(value, "value") and isinstance(value.value, str | int):  # an Enum
        return value.value
    raise TypeError(f"settings fingerprint: cannot encode {type(value).__name__} {value!r}")


def _flatten(value: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(value, dict) and value:
        out: dict[str, Any] = {}
        for k, v in value.items():
            out |= _flatten(v, f"{prefix}{k}.")
        return out
    return {prefix.rstrip("."): value}
