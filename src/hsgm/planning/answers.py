"""Tolerant parsing of model answers: JSON (possibly fenced or with trailing text) or "Action: 3"."""

from __future__ import annotations

import json
import re
from typing import Any

_FENCE = re.compile(r"```(?:json|JSON)?\s*(.*?)```", re.DOTALL)
_KEY_LINE = re.compile(
    r"^\s*[*#>-]*\s*(movement|observation|thought|plan|action)\s*[*]*\s*[:=]\s*[*]*\s*(.+?)\s*$",
    re.IGNORECASE | re.MULTILINE,
)


def _balanced_objects(text: str) -> list[str]:
    """Every top-level {...} substring, found by brace matching outside strings."""
    out, depth, start, in_str, esc = [], 0, -1, False, False
    for i, ch in enumerate(text):
        if in_str:
            if esc:
                esc = False
            elif ch == "\\":
                esc = True
            elif ch == '"':
                in_str = False
            continue
        if ch == '"' and depth > 0:
            in_str, esc = True, False
        elif ch == "{":
            if depth == 0:
                start = i
            depth += 1
        elif ch == "}" and depth > 0:
            depth -= 1
            if depth == 0:
                out.append(text[start : i + 1])
    return out


def extract_json(text: str) -> dict[str, Any] | None:
    """The first JSON object in `text` (inside code fences or not), keys lower-cased."""
    if not text:
        return None
    candidates = [m.group(1) for m in _FENCE.finditer(text)] + [text]
    for cand in candidates:
        for chunk in [cand.strip(), *_balanced_objects(cand)]:
            try:
                value = json.loads(chunk)
            except (json.JSONDecodeError, ValueError):
                continue
            if isinstance(value, dict):
                return {str(k).strip().lower(): v for k, v in value.items()}
    return None


def parse_fields(text: str) -> dict[str, Any]:
    """Decision fields from JSON, else from "Key: value" lines; {} when nothing is found."""
    data = extract_json(text)
    if data is not None:
        return data
    return {m.group(1).lower(): m.group(2).strip().strip('",') for m in _KEY_LINE.finditer(text or "")}
