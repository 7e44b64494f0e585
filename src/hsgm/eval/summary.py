"""Run summaries: the paper's Table 1 columns, its latency table, tokens, breakdowns, backtracking.

Every episode counts: one that raised is recorded with its error and scores as a
failure (success, SPL, OSR, nDTW, SDTW 0; NE the documented unreachable stand-in).
nDTW and SDTW stay undefined (NaN; null in `summary.json`) when no episode that ran
defines them (no reference path, e.g. no `_gt` file): a failed episode does not make
them 0. `summary.json` is strict JSON: every NaN or infinity is written as null.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from hsgm.eval.metrics import UNREACHABLE_DISTANCE_M, aggregate

MODULES = ("ID", "IS", "PU", "WG", "BR", "VQ", "PP")
STEP_KINDS = ("decision_step", "follow_step", "step")
TABLE_KEYS = ("success", "spl", "ne", "osr", "ndtw", "sdtw")
LENGTH_BINS = ((0, 29, "0-29"), (30, 39, "30-39"), (40, 10**9, ">=40"))
FAILED_METRICS = {"success": 0.0, "spl": 0.0, "ne": math.inf, "oracle_ne": math.inf, "osr": 0.0,
                  "ndtw": math.nan, "sdtw": math.nan, "path_length": 0.0, "steps": 0.0, "collisions": 0.0}
# (a failed episode's own nDTW / SDTW are undefined; over a run they count 0 where the ran episodes define them)
REFERENCE_KEYS = ("ndtw", "sdtw")  # defined only where a reference path is known


def failed(record: Mapping[str, Any]) -> bool:
    """Whether the episode did not run to the end (it has an error or no metrics)."""
    return bool(record.get("error")) or not record.get("metrics")


def episode_row(record: Mapping[str, Any]) -> dict[str, float]:
    """The metric row of one record; an errored episode is a failure with no distance."""
    if failed(record):
        return dict(FAILED_METRICS)
    return {k: (math.nan if v is None else float(v)) for k, v in record["metrics"].items()
            if isinstance(v, int | float) or v is None}


def _rows(records: Sequence[Mapping[str, Any]]) -> list[dict[str, float]]:
    """Metric rows; a failed episode's nDTW / SDTW count 0 where the episodes that ran define them
    (VLN-CE), and stay undefined where none does (no reference paths)."""
    rows = [episode_row(r) for r in records]
    defined = {k for rec, row in zip(records, rows, strict=True) if not failed(rec)
               for k in REFERENCE_KEYS if math.isfinite(row.get(k, math.nan))}
    for rec, row in zip(records, rows, strict=True):
        if failed(rec):
            row.update({k: 0.0 for k in REFERENCE_KEYS if k in defined})
    return rows


def _timing_means(records: Sequence[Mapping[str, Any]], keys: Iterable[str]) -> dict[str, float]:
    out: dict[str, float] = {}
    for key in keys:
        total = sum(float(r.get("timings_ms", {}).get(key, (0.0, 0))[0]) for r in records)
        count = sum(int(r.get("timings_ms", {}).get(key, (0.0, 0))[1]) for r in records)
        out[key] = round(total / count, 3) if count else math.nan
    return out


def _group(records: Sequence[Mapping[str, Any]], rows: Sequence[Mapping[str, float]], member: Any) -> dict[str, float]:
    picked = [row for rec, row in zip(records, rows, strict=True) if member(rec)]
    agg = aggregate(picked) if picked else {"episodes": 0.0}
    return {"episodes": int(agg["episodes"]), **{k: agg[k] for k in ("success", "spl", "ne", "osr", "ndtw") if k in agg}}


def summarize(records: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The summary of a run from its episode records (see `hsgm.eval.runner` for the record)."""
    rows = _rows(records)
    agg = aggregate(rows, UNREACHABLE_DISTANCE_M)
    n = len(records)
    decisions = sum(int(r.get("decisions", 0)) for r in records)
    tokens = sum(int(r.get("tokens", {}).get("prompt", 0)) + int(r.get("tokens", {}).get("completion", 0))
                 for r in records)
    triggered = [r for r in records if r.get("backtrack", {}).get("triggers", 0) > 0]
    summary: dict[str, Any] = {
        "episodes": n,
        **{k: agg.get(k, math.nan) for k in TABLE_KEYS},
        "oracle_ne": agg.get("oracle_ne", math.nan),
        "path_length": agg.get("path_length", math.nan),
        "failures": sum(1 for r in records if r.get("error")),
        "unreachable_final": int(agg.get("unreachable", 0)),
        "unreachable_stand_in_m": UNREACHABLE_DISTANCE_M,
        "mean_steps": (sum(int(r.get("steps", 0)) for r in records) / n) if n else math.nan,
        "collisions_per_episode": agg.get("collisions", math.nan),
        "latency_ms": _timing_means(records, MODULES + STEP_KINDS),
        "episode_time_s": (sum(float(r.get("wall_s", 0.0)) for r in records) / n) if n else math.nan,
        "decisions_per_episode": decisions / n if n else math.nan,
        "tokens_per_decision": tokens / decisions if decisions else 0.0,
        "tokens_per_episode": tokens / n if n else 0.0,
        "cost_usd": sum(float(r.get("cost_usd", 0.0)) for r in records),
        "by_instruction_length": {label: _group(records, rows, lambda r, lo=lo, hi=hi: lo <= int(r.get("instruction_tokens", 0)) <= hi)
                                  for lo, hi, label in LENGTH_BINS},
        "by_floors": {"single": _group(records, rows, lambda r: not r.get("multi_floor")),
                      "multi": _group(records, rows, lambda r: bool(r.get("multi_floor")))},
        "backtracking": {
            "trigger_rate": len(triggered) / n if n else math.nan,
            "triggered_episodes": len(triggered),
            "recovery_sr": (sum(episode_row(r)["success"] for r in triggered) / len(triggered)) if triggered else math.nan,
        },
    }
    return summary


def _fmt(value: Any, pct: bool = False) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return "-"
        return f"{100 * value:.1f}" if pct else f"{value:.2f}"
    return str(value)


def summary_markdown(summary: Mapping[str, Any], title: str = "hsgm evaluation") -> str:
    """Paper-style tables: results (SR/SPL/OSR/nDTW/SDTW in %), latency per module, breakdowns."""
    lines = [f"# {title}", "", "| Episodes | SR | SPL | NE (m) | OSR | nDTW | SDTW | Failures | Mean steps |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
             f"| {summary['episodes']} | {_fmt(summary['success'], True)} | {_fmt(summary['spl'], True)} | "
             f"{_fmt(summary['ne'])} | {_fmt(summary['osr'], True)} | {_fmt(summary['ndtw'], True)} | "
             f"{_fmt(summary['sdtw'], True)} | {summary['failures']} | {_fmt(float(summary['mean_steps']))} |", ""]
    lat = summary["latency_ms"]
    lines += ["## Latency (ms)", "", "| " + " | ".join(MODULES) + " | Decision | Follow | Step avg | Episode (s) |",
              "|" + "---:|" * (len(MODULES) + 4),
              "| " + " | ".join(_fmt(lat[m]) for m in MODULES) + f" | {_fmt(lat['decision_step'])} | "
              f"{_fmt(lat['follow_step'])} | {_fmt(lat['step'])} | {_fmt(summary['episode_time_s'])} |", ""]
    lines += ["## Tokens and cost", "", f"- tokens per decision: {summary['tokens_per_decision']:.0f}",
              f"- tokens per episode: {summary['tokens_per_episode']:.0f}",
              f"- decisions per episode: {_fmt(summary['decisions_per_episode'])}",
              f"- cost: ${summary['cost_usd']:.4f}", ""]
    for name, groups in (("instruction length (tokens)", summary["by_instruction_length"]),
                         ("floors", summary["by_floors"])):
        lines += [f"## By {name}", "", "| group | episodes | SR | SPL | NE |", "|---|---:|---:|---:|---:|"]
        lines += [f"| {g} | {v['episodes']} | {_fmt(v.get('success', math.nan), True)} | "
                  f"{_fmt(v.get('spl', math.nan), True)} | {_fmt(v.get('ne', math.nan))} |" for g, v in groups.items()]
        lines.append("")
    bt = summary["backtracking"]
    lines += ["## Backtracking", "", f"- trigger rate: {_fmt(bt['trigger_rate'], True)} %",
              f"- recovery SR: {_fmt(bt['recovery_sr'], True)} %", "",
              f"Unreachable final positions: {summary['unreachable_final']} "
              f"(NE counted as {summary['unreachable_stand_in_m']:.0f} m).", ""]
    return "\n".join(lines)


def write_summary(run_dir: Path, records: Sequence[Mapping[str, Any]], title: str = "hsgm evaluation") -> dict[str, Any]:
    """Write `summary.json` and `summary.md` into `run_dir`; returns the summary."""
    summary = summarize(records)
    (run_dir / "summary.json").write_text(json.dumps(strict_json(summary), indent=1, allow_nan=False))
    (run_dir / "summary.md").write_text(summary_markdown(summary, title))
    return summary


def strict_json(value: Any) -> Any:
    """`value` with every non-finite float (NaN: undefined; infinity) replaced by None."""
    if isinstance(value, Mapping):
        return {k: strict_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [strict_json(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
