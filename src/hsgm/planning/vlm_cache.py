"""A disk cache of VLM completions keyed by a hash of the server and the full request.

The key covers the server's base URL, the model, the messages (images included) and the
sampling parameters, never the API key, so a re-run of an evaluation against the same server
replays for free and deterministically, and a cache shared by runs against other servers never
answers for one with another's completions. A corrupted entry is ignored with a warning and
rewritten.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import tempfile
import warnings
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)


class CacheWarning(UserWarning):
    """A cache entry could not be read and was ignored."""


@dataclass(frozen=True)
class CachedCompletion:
    """One stored completion: the answer text and the usage the server reported."""

    text: str
    prompt_tokens: int = 0
    completion_tokens: int = 0
    model: str = ""


def request_key(request: Mapping[str, Any], base_url: str) -> str:
    """SHA-256 of the server's base URL (trailing '/' ignored) and the request, as canonical JSON
    (sorted keys, no whitespace)."""
    keyed = {"base_url": base_url.rstrip("/"), "request": request}
    blob = json.dumps(keyed, sort_keys=True, separators=(",", ":"), ensure_ascii=False, default=str)
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


class ResponseCache:
    """Completions stored as `DIR/ab/abcdef....json`; safe for concurrent writers (atomic rename)."""

    def __init__(self, directory: str | os.PathLike[str]) -> None:
        self.directory = Path(directory)

    def path(self, key: str) -> Path:
        return self.directory / key[:2] / f"{key}.json"

    def get(self, key: str) -> CachedCompletion | None:
        """The stored completion, or None when absent or unreadable (then with a warning)."""
        p = self.path(key)
        if not p.is_file():
            return None
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
            return CachedCompletion(
                text=str(data["text"]),
                prompt_tokens=int(data.get("prompt_tokens", 0)),
                completion_tokens=int(data.get("completion_tokens", 0)),
                model=str(data.get("model", "")),
            )
        except (OSError, ValueError, KeyError, TypeError) as exc:
            msg = f"VLM cache entry {p} is corrupted ({exc}); ignoring it and asking the server again"
            log.warning(msg)
            warnings.warn(msg, CacheWarning, stacklevel=2)
            return None

    def put(self, key: str, completion: CachedCompletion) -> None:
        """Write atomically (temp file + rename) so a crash never leaves half an entry."""
        p = self.path(key)
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=".tmp-", suffix=".json")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                json.dump(asdict(completion), f, ensure_ascii=False)
            os.replace(tmp, p)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
