"""`hsgm report RUN_DIR`: `RUN_DIR/index.html` (summary + sortable episode table) and one page per episode.

Episode pages are `RUN_DIR/episodes/<stem>.html` with their maps and video beside them
(`<stem>.map<k>.png`, `<stem>.mp4|gif`). Everything is inline or linked relatively.
"""

from __future__ import annotations

import json
import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from hsgm.errors import HsgmError
from hsgm.eval.summary import MODULES, episode_row
from hsgm.viz.episode_page import EpisodeAssets, Neighbours, episode_html, outcome_badge
from hsgm.viz.page import as_float, badge, esc, fmt, html_page, sort_value
from hsgm.viz.run import Run, load_run, page_stem
from hsgm.viz.trajectory_map import BackgroundCache, TrajectoryMapConfig, render_maps, write_maps
from hsgm.viz.video import VideoConfig, VideoResult, write_video

_log = logging.getLogger("hsgm")
EPISODES_DIR = "episodes"
ASSET_ERRORS = (HsgmError, OSError, RuntimeError, ValueError, TypeError)


@dataclass(frozen=True)
class ReportConfig:
    """What the report draws."""

    video: bool = True  # write a video per episode (from the record's frames)
    maps: bool = True  # draw the top-down maps (loads each scene and its navmesh once)
    map: TrajectoryMapConfig = field(default_factory=TrajectoryMapConfig)
    video_config: VideoConfig = field(default_factory=VideoConfig)


@dataclass(frozen=True)
class Column:
    """One column of the episode table: key (for #sort=key), header, kind ('str' or a `fmt` kind)."""

    key: str
    header: str
    kind: str
    title: str = ""


COLUMNS = (
    Column("id", "episode", "str"), Column("scene", "scene", "str"), Column("outcome", "outcome", "str"),
    Column("success", "SR", "pct", "success (1 = within the goal radius at STOP)"),
    Column("spl", "SPL", "pct", "success weighted by path length (%)"),
    Column("ne", "NE", "float", "navigation error: geodesic distance to the goal at the end (m)"),
    Column("osr", "OSR", "pct", "oracle success (%)"), Column("ndtw", "nDTW", "pct", "normalised DTW (%)"),
    Column("sdtw", "SDTW", "pct", "success weighted DTW (%)"), Column("path_length", "path", "float", "path length (m)"),
    Column("steps", "steps", "int"), Column("decisions", "dec.", "int", "planner decisions"),
    Column("fallbacks", "fallb.", "int", "decisions where the planner's answer was replaced by a fallback"),
    Column("backtracks", "BT", "int", "backtracking triggers"),
    Column("floors", "floors", "str", "single- or multi-floor episode"),
    Column("length", "len", "int", "instruction length (tokens)"),
    Column("tokens", "tokens", "int", "planner prompt + completion tokens"), Column("wall_s", "time (s)", "s", "wall time (s)"),
    Column("instruction", "instruction", "str"),
)


def episode_values(record: Mapping[str, Any]) -> dict[str, Any]:
    """The table row of a record: errored episodes score as failures (as in the summary)."""
    row = episode_row(record)
    tokens = record.get("tokens") or {}
    log = record.get("decision_log") or []
    outcome = ("error" if record.get("error") else "timeout" if record.get("timed_out")
               else "success" if row.get("success", 0.0) >= 0.5 else "fail")
    return {"id": str(record.get("episode_id")), "scene": str(record.get("scene_id", "")), "outcome": outcome,
            **{k: row.get(k, math.nan) for k in ("success", "spl", "ne", "osr", "ndtw", "sdtw", "path_length")},
            "steps": as_float(record.get("steps")), "decisions": as_float(record.get("decisions", len(log))),
            "fallbacks": float(sum(1 for d in log if isinstance(d, Mapping) and d.get("fallback"))),
            "tokens": as_float(tokens.get("prompt", 0)) + as_float(tokens.get("completion", 0)),
            "backtracks": as_float((record.get("backtrack") or {}).get("triggers", 0)),
            "floors": "multi" if record.get("multi_floor") else "single",
            "length": as_float(record.get("instruction_tokens")),
            "wall_s": as_float(record.get("wall_s")), "instruction": str(record.get("instruction", ""))}


def _cell(col: Column, value: Any, record: Mapping[str, Any], stem: str) -> str:
    if col.key == "id":
        return f'<td class="t" data-sort="{esc(value)}"><a href="{EPISODES_DIR}/{esc(stem)}.html">{esc(value)}</a></td>'
    if col.key == "outcome":
        return f'<td class="t" data-sort="{esc(value)}">{outcome_badge(record)}</td>'
    if col.key == "instruction":
        return f'<td class="instr" title="{esc(value)}"><div>{esc(value)}</div></td>'
    if col.key == "scene":
        return f'<td class="t" title="{esc(value)}" data-sort="{esc(value)}">{esc(Path(value).stem)}</td>'
    if col.kind == "str":
        return f'<td class="t">{esc(value)}</td>'
    return f'<td data-sort="{sort_value(value)}">{fmt(value, col.kind)}</td>'


def _table(run: Run, stems: list[str]) -> str:
    head = "".join(f'<th class="{"t" if c.kind == "str" else ""}" data-key="{c.key}" data-type="'
                   f'{"str" if c.kind == "str" else "num"}" title="{esc(c.title or "sort by " + c.header)}">'
                   f"{esc(c.header)}</th>" for c in COLUMNS)
    rows = []
    for record, stem in zip(run.records, stems, strict=True):
        values = episode_values(record)
        rows.append(f'<tr data-id="{esc(values["id"])}">'
                    + "".join(_cell(c, values[c.key], record, stem) for c in COLUMNS) + "</tr>")
    return (f'<div class="toolbar"><input id="filter" type="search" placeholder="filter rows (id, scene, outcome, '
            f'instruction)"><span id="shown" class="muted small"></span></div>'
            f'<table id="episodes"><thead><tr>{head}</tr></thead><tbody>{"".join(rows)}</tbody></table>')


def _summary_cards(s: Mapping[str, Any]) -> str:
    cards = [("episodes", fmt(s.get("episodes"), "int")), ("SR", fmt(s.get("success"), "pct")),
             ("SPL", fmt(s.get("spl"), "pct")), ("NE (m)", fmt(s.get("ne"))), ("OSR", fmt(s.get("osr"), "pct")),
             ("nDTW", fmt(s.get("ndtw"), "pct")), ("SDTW", fmt(s.get("sdtw"), "pct")),
             ("failures", fmt(s.get("failures"), "int")), ("mean steps", fmt(s.get("mean_steps"), "s"))]
    return '<div class="cards">' + "".join(
        f'<div class="card"><div class="v">{v}</div><div class="k">{esc(k)}</div></div>' for k, v in cards) + "</div>"


def _latency_table(s: Mapping[str, Any]) -> str:
    lat = s.get("latency_ms") or {}
    cols = [(m, lat.get(m)) for m in MODULES] + [("decision", lat.get("decision_step")), ("follow", lat.get("follow_step")),
                                                  ("step avg", lat.get("step"))]
    head = "".join(f"<th>{esc(k)}</th>" for k, _ in cols) + "<th>episode (s)</th>"
    body = "".join(f"<td>{fmt(v)}</td>" for _, v in cols) + f"<td>{fmt(s.get('episode_time_s'), 's')}</td>"
    return f"<h3>Latency (ms)</h3><table><thead><tr>{head}</tr></thead><tbody><tr>{body}</tr></tbody></table>"


def _groups_table(title: str, groups: object) -> str:
    if not isinstance(groups, Mapping) or not groups:
        return ""
    rows = "".join(f'<tr><td class="t">{esc(g)}</td><td>{fmt(v.get("episodes"), "int")}</td>'
                   f'<td>{fmt(v.get("success"), "pct")}</td><td>{fmt(v.get("spl"), "pct")}</td><td>{fmt(v.get("ne"))}</td></tr>'
                   for g, v in groups.items() if isinstance(v, Mapping))
    return (f'<div><h3>{esc(title)}</h3><table><thead><tr><th class="t">group</th><th>episodes</th><th>SR</th>'
            f"<th>SPL</th><th>NE</th></tr></thead><tbody>{rows}</tbody></table></div>")


def _other_facts(s: Mapping[str, Any]) -> str:
    bt = s.get("backtracking") or {}
    rows = [("tokens per decision", fmt(s.get("tokens_per_decision"), "int")),
            ("tokens per episode", fmt(s.get("tokens_per_episode"), "int")),
            ("decisions per episode", fmt(s.get("decisions_per_episode"))),
            ("cost (USD)", esc(f"{as_float(s.get('cost_usd')):.4f}")),
            ("backtracking trigger rate (%)", fmt(bt.get("trigger_rate"), "pct")),
            ("backtracking recovery SR (%)", fmt(bt.get("recovery_sr"), "pct")),
            ("oracle NE (m)", fmt(s.get("oracle_ne"))), ("collisions per episode", fmt(s.get("collisions_per_episode")))]
    body = "".join(f'<tr><td class="t">{esc(k)}</td><td>{v}</td></tr>' for k, v in rows)
    return f'<div><h3>Tokens, cost, backtracking</h3><table class="kv">{body}</table></div>'


def _run_facts(run: Run) -> str:
    """Planner(s), dataset(s) and the report's time, one muted line."""
    facts = [esc(run.run_dir)]
    for key in ("planner", "dataset"):
        values = sorted({str(r[key]) for r in run.records if r.get(key)})
        if values:
            facts.append(f"{key} {esc(', '.join(values[:4]))}{' ...' if len(values) > 4 else ''}")
    facts.append(f"report written {datetime.now(UTC).strftime('%Y-%m-%d %H:%M')} UTC")
    return f'<div class="muted">{" &middot; ".join(facts)}</div>'


def _settings_block(run: Run) -> str:
    """`run.json` (the runner's settings), folded."""
    if not run.settings:
        return ""
    text = json.dumps(run.settings, indent=1, default=str)
    return f'<details class="settings"><summary>run settings (run.json)</summary><pre class="raw">{esc(text)}</pre></details>'


def index_html(run: Run, stems: list[str]) -> str:
    """The run's front page: summary tables on top, then the sortable episode table."""
    s = run.summary
    note = f'<div class="note">{esc(run.summary_note)}</div>' if run.summary_note else ""
    unreachable = s.get("unreachable_final")
    foot = (f'<p class="muted small">SR, SPL, OSR, nDTW, SDTW in %; NE in metres. Errored episodes count as failures'
            f'{"; unreachable final positions: " + esc(unreachable) + " (NE counted as " + fmt(s.get("unreachable_stand_in_m"), "int") + " m)" if unreachable else ""}. '
            f"Click a column header to sort; link a sorted view with <code>index.html#sort=ne:desc</code>.</p>")
    body = (f"<h1>hsgm evaluation {badge(run.run_dir.name, 'info')}</h1>"
            f"{_run_facts(run)}{note}{_summary_cards(s)}"
            f'{_latency_table(s)}<div class="grid2">'
            f'{_groups_table("By instruction length (tokens)", s.get("by_instruction_length"))}'
            f'{_groups_table("By floors", s.get("by_floors"))}{_other_facts(s)}</div>'
            f"{_settings_block(run)}<h2>Episodes</h2>{foot}{_table(run, stems)}")
    return html_page(f"hsgm report: {run.run_dir.name}", body, SORT_JS)


def _episode_assets(record: Mapping[str, Any], run_dir: Path, stem: str, scenes_dir: Path | None,
                    config: ReportConfig, cache: BackgroundCache | None) -> EpisodeAssets:
    out_stem = run_dir / EPISODES_DIR / stem
    maps: tuple[tuple[Path, str], ...] = ()
    note: str | None = "maps were not drawn (disabled)"
    if cache is not None:
        try:
            floor_maps, note = render_maps(record, scenes_dir, cache)
            maps = tuple(zip(write_maps(floor_maps, out_stem), [m.label for m in floor_maps], strict=True))
        except ASSET_ERRORS as exc:  # one bad record or scene must not stop the report
            note = f"the map could not be drawn: {type(exc).__name__}: {exc}"
            _log.warning("report: episode %s: %s", record.get("episode_id"), note)
    video = VideoResult(None, 0, "no video (disabled)")
    if config.video:
        try:
            video = write_video(run_dir, record.get("frames") or [], out_stem, config.video_config)
        except ASSET_ERRORS as exc:
            video = VideoResult(None, 0, f"the video could not be written: {type(exc).__name__}: {exc}")
            _log.warning("report: episode %s: %s", record.get("episode_id"), video.note)
    return EpisodeAssets(maps, note, video)


def write_report(run_dir: Path, scenes_dir: Path | None = None, config: ReportConfig = ReportConfig()) -> Path:
    """Write `RUN_DIR/index.html` and every episode page; returns the index path.

    `scenes_dir`: where the records' `scene_id`s resolve (default: `run.json`'s `scenes_dir`, else
    the built-in scenes directory).
    """
    run_dir = Path(run_dir)
    run = load_run(run_dir)
    scenes_dir = scenes_dir or run.scenes_dir
    stems = _unique_stems([str(r["episode_id"]) for r in run.records])
    page_dir = run_dir / EPISODES_DIR
    page_dir.mkdir(parents=True, exist_ok=True)
    cache = BackgroundCache(config.map) if config.maps else None
    for k, (record, stem) in enumerate(zip(run.records, stems, strict=True)):
        assets = _episode_assets(record, run_dir, stem, scenes_dir, config, cache)
        nav = Neighbours(f"{stems[k - 1]}.html" if k else None, f"{stems[k + 1]}.html" if k + 1 < len(stems) else None)
        (page_dir / f"{stem}.html").write_text(episode_html(record, run_dir, page_dir, assets, nav), encoding="utf-8")
    index = run_dir / "index.html"
    index.write_text(index_html(run, stems), encoding="utf-8")
    _log.info("report: %d episode pages, index %s", len(stems), index)
    return index


def _unique_stems(ids: list[str]) -> list[str]:
    """Page stems, unique even when two ids sanitise alike."""
    out: list[str] = []
    used: set[str] = set()
    for eid in ids:
        stem, n = page_stem(eid), 1
        while stem.lower() in used:  # case-insensitive file systems
            n += 1
            stem = f"{page_stem(eid)}-{n}"
        used.add(stem.lower())
        out.append(stem)
    return out


SORT_JS = """
(function () {
  var table = document.getElementById('episodes');
  if (!table) { return; }
  var heads = table.tHead.rows[0].cells;
  function value(row, col, numeric) {
    var cell = row.cells[col];
    var v = cell.getAttribute('data-sort');
    if (v === null) { v = cell.textContent.trim(); }
    return numeric ? parseFloat(v) : v.toLowerCase();
  }
  function sortBy(col, dir) {
    var numeric = heads[col].getAttribute('data-type') === 'num';
    var body = table.tBodies[0];
    var rows = Array.prototype.slice.call(body.rows);
    rows.sort(function (a, b) {
      var x = value(a, col, numeric), y = value(b, col, numeric);
      if (numeric) {
        var xn = isNaN(x), yn = isNaN(y);
        if (xn || yn) { return (xn ? 1 : 0) - (yn ? 1 : 0); }
      }
      return dir * (x < y ? -1 : x > y ? 1 : 0);
    });
    rows.forEach(function (r) { body.appendChild(r); });
    for (var i = 0; i < heads.length; i++) { heads[i].removeAttribute('aria-sort'); }
    heads[col].setAttribute('aria-sort', dir > 0 ? 'ascending' : 'descending');
    table.setAttribute('data-sorted', heads[col].getAttribute('data-key') + ':' + (dir > 0 ? 'asc' : 'desc'));
  }
  Array.prototype.forEach.call(heads, function (th, col) {
    th.addEventListener('click', function () {
      var numeric = th.getAttribute('data-type') === 'num';
      var current = th.getAttribute('aria-sort');
      var dir = current ? (current === 'ascending' ? -1 : 1) : (numeric ? -1 : 1);
      sortBy(col, dir);
    });
  });
  var filter = document.getElementById('filter'), shown = document.getElementById('shown');
  function applyFilter() {
    var q = filter.value.toLowerCase(), n = 0, rows = table.tBodies[0].rows;
    for (var i = 0; i < rows.length; i++) {
      var hit = !q || rows[i].textContent.toLowerCase().indexOf(q) >= 0;
      rows[i].style.display = hit ? '' : 'none';
      if (hit) { n++; }
    }
    shown.textContent = n + ' of ' + rows.length + ' episodes';
  }
  filter.addEventListener('input', applyFilter);
  applyFilter();
  var m = /sort=([A-Za-z_]+)(?::(asc|desc))?/.exec(window.location.hash);
  if (m) {
    for (var c = 0; c < heads.length; c++) {
      if (heads[c].getAttribute('data-key') === m[1]) { sortBy(c, m[2] === 'desc' ? -1 : 1); }
    }
  }
})();
"""
