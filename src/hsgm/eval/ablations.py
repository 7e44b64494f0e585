"""Comparison tables of the paper's ablations (one row per preset, same episodes)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from hsgm.presets import ABLATION_GROUPS

_COLUMNS = (("SR", "success", True), ("SPL", "spl", True), ("NE", "ne", False), ("OSR", "osr", True),
            ("nDTW", "ndtw", True))


def _cell(value: Any, pct: bool) -> str:
    if not isinstance(value, int | float) or math.isnan(float(value)):
        return "-"
    return f"{100 * value:.1f}" if pct else f"{value:.2f}"


def ablation_markdown(results: Mapping[str, Mapping[str, Any]]) -> str:
    lines = ["# Ablations", ""]
    for group, names in ABLATION_GROUPS.items():
        rows = [n for n in names if n in results]
        if group == "all" or not rows:
            continue
        lines += [f"## {group}", "", "| preset | episodes | " + " | ".join(c for c, _, _ in _COLUMNS) + " |",
                  "|---|---:|" + "---:|" * len(_COLUMNS)]
        for n in rows:
            s = results[n]
            lines.append(f"| {n} | {s.get('episodes', 0)} | " + " | ".join(_cell(s.get(k), p) for _, k, p in _COLUMNS) + " |")
        lines.append("")
    return "\n".join(lines)


def write_ablation_tables(out: Path, results: Mapping[str, Mapping[str, Any]]) -> Path:
    path = out / "ablations.md"
    path.write_text(ablation_markdown(results))
    return path
