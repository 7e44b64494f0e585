"""One episode's page: status and metrics, instruction and subtasks, maps, video, decision timeline.

The page lives at `RUN_DIR/episodes/<stem>.html`; images are linked relative to it.
Every string from the record (model text included) is HTML-escaped.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hsgm.viz.page import as_float, badge, esc, fmt, html_page, kv_table, rel_url
from hsgm.viz.trajectory_map import AGENT_RGB, GOAL_RGB, REFERENCE_RGB, START_RGB, SUBTASK_RGB, subtask_end
from hsgm.viz.video import VideoResult

IMAGE_ORDER = ("front", "bev", "left", "right")
IMAGE_CAPTIONS = {"front": "front view with waypoint ids", "bev": "BEV the planner saw",
                  "left": "left view", "right": "right view"}
COT_FIELDS = ("movement", "observation", "thought", "plan")
SUBTASK_BADGE = {"done": "ok", "in_progress": "info", "pending": "mute"}


@dataclass(frozen=True)
class EpisodeAssets:
    """Files written for the page (absolute paths) and notes to show beside them."""

    maps: tuple[tuple[Path, str], ...]  # (png, label)
    map_note: str | None
    video: VideoResult


@dataclass(frozen=True)
class Neighbours:
    """Page names of the previous and next episode in the run (for the arrows)."""

    previous: str | None
    next: str | None


def outcome_badge(record: Mapping[str, Any]) -> str:
    """ERROR / TIMEOUT / SUCCESS / FAIL, as a coloured badge."""
    if record.get("error"):
        return badge("ERROR", "bad")
    metrics = record.get("metrics") or {}
    success = as_float(metrics.get("success")) >= 0.5
    label = "SUCCESS" if success else "FAIL"
    out = badge(label, "ok" if success else "bad")
    if record.get("timed_out"):
        out += " " + badge("TIMED OUT", "warn")
    return out


def _point(value: object) -> str:
    if isinstance(value, Sequence) and not isinstance(value, str) and len(value) == 3:
        return "(" + ", ".join(fmt(c) for c in value) + ")"
    return "–"


def _header(record: Mapping[str, Any], nav: Neighbours) -> str:
    links = ['<a href="../index.html">&larr; all episodes</a>']
    if nav.previous:
        links.append(f'<a href="{esc(nav.previous)}">&lsaquo; previous</a>')
    if nav.next:
        links.append(f'<a href="{esc(nav.next)}">next &rsaquo;</a>')
    facts = [f"scene {esc(record.get('scene_id', '?'))}"]
    for key in ("dataset", "planner", "task", "language"):
        if record.get(key):
            facts.append(f"{key} {esc(record[key])}")
    return (f'<div class="nav">{"".join(links)}</div>'
            f"<h1>Episode {esc(record.get('episode_id'))} {outcome_badge(record)}</h1>"
            f'<div class="muted">{" &middot; ".join(facts)}</div>')


def _metrics_section(record: Mapping[str, Any]) -> str:
    m = record.get("metrics") or {}
    cards = [("SR", fmt(m.get("success"), "pct")), ("SPL", fmt(m.get("spl"), "pct")), ("NE (m)", fmt(m.get("ne"))),
             ("OSR", fmt(m.get("osr"), "pct")), ("nDTW", fmt(m.get("ndtw"), "pct")), ("SDTW", fmt(m.get("sdtw"), "pct")),
             ("path (m)", fmt(m.get("path_length"))), ("steps", fmt(record.get("steps"), "int")),
             ("decisions", fmt(record.get("decisions"), "int"))]
    html = ""
    if record.get("error"):
        html += (f'<h2>Error</h2><pre class="error">{esc(record["error"])}</pre><p class="muted small">'
                 "The episode did not finish; it counts as a failure in the summary.</p>")
    return html + '<div class="cards">' + "".join(
        f'<div class="card"><div class="v">{v}</div><div class="k">{esc(k)}</div></div>' for k, v in cards) + "</div>"


def _details_section(record: Mapping[str, Any]) -> str:
    m = record.get("metrics") or {}
    tokens = record.get("tokens") or {}
    bt = record.get("backtrack") or {}
    rows = [("oracle NE (m)", fmt(m.get("oracle_ne"))), ("collisions", fmt(m.get("collisions"), "int")),
            ("stopped by the agent", esc("yes" if record.get("stopped") else "no")),
            ("timed out", esc("yes" if record.get("timed_out") else "no")),
            ("multi-floor", esc("yes" if record.get("multi_floor") else "no")),
            ("instruction tokens", fmt(record.get("instruction_tokens"), "int")),
            ("wall time (s)", fmt(record.get("wall_s"), "s")),
            ("tokens prompt / completion", f"{fmt(tokens.get('prompt'), 'int')} / {fmt(tokens.get('completion'), 'int')}"),
            ("cost (USD)", esc(f"{as_float(record.get('cost_usd')):.4f}") if "cost_usd" in record else "–"),
            ("backtracking triggers / recoveries", f"{fmt(bt.get('triggers'), 'int')} / {fmt(bt.get('recoveries'), 'int')}")]
    timings = record.get("timings_ms") or {}
    trows = "".join(
        f"<tr><td class=\"t\">{esc(k)}</td><td>{fmt(_mean(v))}</td><td>{fmt(_count(v), 'int')}</td></tr>"
        for k, v in timings.items())
    ttable = (f'<table><thead><tr><th class="t">module</th><th>mean (ms)</th><th>calls</th></tr></thead>'
              f"<tbody>{trows}</tbody></table>") if trows else '<p class="muted">no timings recorded</p>'
    return f'<h2>Details</h2><div class="grid2"><div>{kv_table(rows)}</div><div>{ttable}</div></div>'


def _mean(pair: object) -> float:
    if isinstance(pair, Sequence) and len(pair) == 2 and as_float(pair[1]) > 0:
        return as_float(pair[0]) / as_float(pair[1])
    return float("nan")


def _count(pair: object) -> float:
    return as_float(pair[1]) if isinstance(pair, Sequence) and len(pair) == 2 else float("nan")


def _instruction_section(record: Mapping[str, Any]) -> str:
    html = f"<h2>Instruction</h2><blockquote>{esc(record.get('instruction', ''))}</blockquote>"
    subtasks = [s for s in record.get("subtasks") or [] if isinstance(s, Mapping)]
    if not subtasks:
        return html + '<p class="muted">no subtasks recorded</p>'
    items = []
    for k, s in enumerate(subtasks):
        status = str(s.get("status", "pending"))
        p_k = subtask_end(record, k)
        end = (f' <span class="muted small" title="habitat frame (x, y up, z), m">end P<sub>{k + 1}</sub> '
               f'{_point(p_k)}</span>' if p_k else "")
        directives = s.get("directives") or []
        dirs = (' <span class="muted small">directives: ' + esc("; ".join(str(d) for d in directives)) + "</span>"
                if directives else "")
        items.append(f"<li>{badge(status.replace('_', ' '), SUBTASK_BADGE.get(status, 'mute'))} "
                     f"{esc(s.get('text', ''))}{end}{dirs}</li>")
    return html + f'<h3>Subtasks</h3><ol class="subtasks">{"".join(items)}</ol>'


def _swatch(rgb: tuple[int, int, int], label: str, shape: str = "") -> str:
    style = f"background: rgb{rgb}" + ("; height: 10px; width: 10px; border-radius: 50%" if shape == "dot" else "")
    return f'<span><i style="{style}"></i>{esc(label)}</span>'


def _map_section(assets: EpisodeAssets, page_dir: Path) -> str:
    note = f'<div class="note">{esc(assets.map_note)}</div>' if assets.map_note else ""
    scene = assets.map_note is None
    legend = ('<div class="legend">' + _swatch(AGENT_RGB, "agent path (square: end)")
              + _swatch(REFERENCE_RGB, "reference path") + _swatch(START_RGB, "start", "dot")
              + _swatch(GOAL_RGB, "goal (star) and success radius")
              + _swatch(SUBTASK_RGB, "subtask end points P_k (numbered)", "dot")
              + ("<span>green tint: navigable area; faint segments: another floor</span>" if scene else "") + "</div>")
    figs = "".join(f'<figure><img src="{rel_url(p, page_dir)}" alt="top-down map, {esc(label)}">'
                   f"<figcaption>{esc(label)}</figcaption></figure>" for p, label in assets.maps)
    return f'<h2>Top-down map</h2>{note}{legend if assets.maps else ""}<div class="maps">{figs}</div>'


def _video_section(video: VideoResult, page_dir: Path) -> str:
    note = f'<div class="note">{esc(video.note)}</div>' if video.note else ""
    if video.path is None:
        return f"<h2>Video</h2>{note}"
    src = rel_url(video.path, page_dir)
    if video.path.suffix == ".mp4":
        poster = f' poster="{rel_url(video.poster, page_dir)}"' if video.poster else ""
        player = (f'<video controls preload="metadata"{poster} src="{src}"></video>'
                  f'<div class="small muted">{video.frames} frames &middot; <a href="{src}">download MP4</a></div>')
    else:
        player = f'<img class="video" src="{src}" alt="episode video ({video.frames} frames)">'
    return f"<h2>Video</h2>{note}{player}"


def _image(run_dir: Path, page_dir: Path, name: str, path: object) -> str:
    caption = IMAGE_CAPTIONS.get(name, name)
    target = run_dir / str(path) if isinstance(path, str) and path else None
    if target is None or not target.is_file():
        inner = f'<div class="missing">{esc(caption)}: missing file {esc(path)}</div>'
    else:
        url = rel_url(target, page_dir)
        inner = f'<a href="{url}" title="open full size"><img src="{url}" alt="{esc(caption)}" loading="lazy"></a>'
    return f"<figure>{inner}<figcaption>{esc(caption)}</figcaption></figure>"


def action_label(action: object) -> str:
    """'3' -> 'waypoint 3'; turns and STOP as they are."""
    text = str(action) if action is not None else "?"
    return f"waypoint {text}" if text.isdigit() else text


def _decision(run_dir: Path, page_dir: Path, d: Mapping[str, Any], index: int) -> str:
    images = d.get("images") or {}
    names = [n for n in IMAGE_ORDER if n in images] + [n for n in images if n not in IMAGE_ORDER]
    imgs = "".join(_image(run_dir, page_dir, n, images[n]) for n in names) or '<p class="muted">no images recorded</p>'
    text = "".join(f"<dt>{esc(f)}</dt><dd>{esc(d.get(f, ''))}</dd>" for f in COT_FIELDS if d.get(f))
    text += f"<dt>action</dt><dd><span class=\"action\">{esc(action_label(d.get('action')))}</span></dd>"
    fallback = bool(d.get("fallback"))
    flags = badge("FALLBACK", "warn", d.get("fallback_reason") or "the planner's answer was not usable") if fallback else ""
    reason = (f"<dt>fallback</dt><dd>{esc(d.get('fallback_reason') or 'no reason recorded')}</dd>" if fallback else "")
    meta = f"{fmt(d.get('prompt_tokens'), 'int')}+{fmt(d.get('completion_tokens'), 'int')} tokens"
    if "latency_s" in d:
        meta += f" &middot; {fmt(d.get('latency_s'))} s"
    raw = (f"<details><summary>raw reply</summary><pre class=\"raw\">{esc(d['raw_text'])}</pre></details>"
           if d.get("raw_text") else "")
    subtask = f'<span class="muted">subtask {fmt(d.get("subtask_index"), "int")}: {esc(d.get("subtask", ""))}</span>'
    return (f'<section class="decision{" fallback" if fallback else ""}" id="d{index}">'
            f'<header><span class="step">#{index + 1} &middot; step {fmt(d.get("step"), "int")}</span>'
            f'<span class="action">{esc(action_label(d.get("action")))}</span>{flags}{subtask}'
            f'<span class="muted small">{meta}</span></header>'
            f'<div class="body"><div class="imgs">{imgs}</div><div><dl>{text}{reason}</dl>{raw}</div></div></section>')


def _timeline_section(record: Mapping[str, Any], run_dir: Path, page_dir: Path) -> str:
    log = [d for d in record.get("decision_log") or [] if isinstance(d, Mapping)]
    if not log:
        return '<h2>Decisions</h2><p class="muted">no decisions recorded</p>'
    fallbacks = sum(1 for d in log if d.get("fallback"))
    head = f'<h2>Decisions <span class="muted small">{len(log)} decisions, {fallbacks} fallbacks</span></h2>'
    return head + "".join(_decision(run_dir, page_dir, d, k) for k, d in enumerate(log))


def episode_html(record: Mapping[str, Any], run_dir: Path, page_dir: Path, assets: EpisodeAssets,
                 nav: Neighbours) -> str:
    """The whole page of one episode."""
    body = (_header(record, nav) + _metrics_section(record) + _instruction_section(record)
            + _map_section(assets, page_dir) + _video_section(assets.video, page_dir)
            + _timeline_section(record, run_dir, page_dir) + _details_section(record))
    return html_page(f"hsgm episode {record.get('episode_id')}", body)
