"""HTML building blocks of the report pages: escaping, number formats, the page shell.

Everything is inline (CSS and JS, no CDN), so a report opens from disk anywhere.
Every piece of text that comes from a record goes through `esc` (`html.escape`).
"""

from __future__ import annotations

import html
import math
import os
from collections.abc import Sequence
from pathlib import Path
from urllib.parse import quote

CSS = """
:root { --fg:#1f2328; --muted:#656d76; --line:#d0d7de; --bg:#ffffff; --panel:#f6f8fa;
  --ok:#1a7f37; --bad:#cf222e; --warn:#9a6700; --accent:#0969da; }
* { box-sizing: border-box; }
body { margin: 0; font: 14px/1.45 -apple-system, "Segoe UI", Helvetica, Arial, sans-serif;
  color: var(--fg); background: var(--bg); }
main { max-width: 1240px; margin: 0 auto; padding: 18px 22px 60px; }
h1 { font-size: 22px; margin: 4px 0 6px; }
h2 { font-size: 17px; margin: 26px 0 8px; padding-bottom: 4px; border-bottom: 1px solid var(--line); }
h3 { font-size: 14px; margin: 14px 0 6px; }
a { color: var(--accent); text-decoration: none; } a:hover { text-decoration: underline; }
.muted { color: var(--muted); } .small { font-size: 12px; }
.nav { display: flex; gap: 14px; font-size: 13px; margin-bottom: 6px; }
.cards { display: flex; flex-wrap: wrap; gap: 10px; margin: 10px 0 4px; }
.card { background: var(--panel); border: 1px solid var(--line); border-radius: 8px;
  padding: 8px 14px; min-width: 92px; }
.card .v { font-size: 21px; font-weight: 600; font-variant-numeric: tabular-nums; }
.card .k { font-size: 11px; color: var(--muted); text-transform: uppercase; letter-spacing: .04em; }
table { border-collapse: collapse; font-variant-numeric: tabular-nums; }
th, td { border-bottom: 1px solid var(--line); padding: 4px 7px; text-align: right; vertical-align: top; }
th { background: var(--panel); font-weight: 600; white-space: nowrap; }
td.t, th.t { text-align: left; }
table.kv td:first-child { text-align: left; color: var(--muted); }
.grid2 { display: grid; grid-template-columns: repeat(auto-fit, minmax(360px, 1fr)); gap: 8px 28px; }
#episodes { width: 100%; }
#episodes th, #episodes td { padding: 4px 6px; }
#episodes th { cursor: pointer; user-select: none; position: sticky; top: 0; }
#episodes th:hover { background: #eaeef2; }
#episodes th[aria-sort=ascending]::after { content: " \\25B2"; font-size: 10px; }
#episodes th[aria-sort=descending]::after { content: " \\25BC"; font-size: 10px; }
#episodes td:not(.instr) { white-space: nowrap; }
#episodes tbody tr:hover { background: #f3f8ff; }
td.instr { text-align: left; }
td.instr div { min-width: 180px; max-width: 380px; overflow: hidden; display: -webkit-box;
  -webkit-line-clamp: 2; -webkit-box-orient: vertical; font-size: 13px; }
.toolbar { display: flex; align-items: center; gap: 12px; margin: 6px 0; }
.toolbar input { font: inherit; padding: 4px 8px; border: 1px solid var(--line); border-radius: 6px; width: 280px; }
.badge { display: inline-block; padding: 0 7px; border-radius: 10px; font-size: 12px; font-weight: 600;
  line-height: 18px; white-space: nowrap; border: 1px solid transparent; }
.b-ok { color: var(--ok); background: #dafbe1; border-color: #aceebb; }
.b-bad { color: var(--bad); background: #ffebe9; border-color: #ffcecb; }
.b-warn { color: var(--warn); background: #fff8c5; border-color: #f2e08a; }
.b-info { color: #0550ae; background: #ddf4ff; border-color: #b6e3ff; }
.b-mute { color: var(--muted); background: var(--panel); border-color: var(--line); }
blockquote { margin: 6px 0; padding: 8px 14px; background: var(--panel); border-left: 4px solid var(--accent);
  border-radius: 0 6px 6px 0; font-size: 15px; }
pre { background: #fff5f5; border: 1px solid #ffcecb; border-radius: 6px; padding: 10px; overflow-x: auto;
  white-space: pre-wrap; font-size: 12px; }
pre.raw { background: var(--panel); border-color: var(--line); }
ol.subtasks { padding-left: 22px; margin: 6px 0; } ol.subtasks li { margin: 3px 0; }
figure { margin: 0; } figcaption { font-size: 12px; color: var(--muted); margin-top: 3px; }
.maps { display: flex; flex-wrap: wrap; gap: 16px; align-items: flex-start; }
.maps img { max-width: 100%; border: 1px solid var(--line); border-radius: 6px; }
.legend { display: flex; flex-wrap: wrap; gap: 14px; font-size: 12px; color: var(--muted); margin: 6px 0; }
.legend i { display: inline-block; width: 18px; height: 4px; vertical-align: middle; margin-right: 5px; border-radius: 2px; }
.note { color: var(--warn); background: #fff8c5; border: 1px solid #f2e08a; border-radius: 6px; padding: 6px 10px;
  font-size: 13px; margin: 6px 0; }
video, img.video { max-width: 640px; width: 100%; border: 1px solid var(--line); border-radius: 6px; background: #000; }
.decision { border: 1px solid var(--line); border-radius: 8px; margin: 12px 0; overflow: hidden; }
.decision.fallback { border-color: #f2e08a; box-shadow: inset 4px 0 0 #d4a72c; }
.decision > header { display: flex; flex-wrap: wrap; gap: 10px; align-items: center; background: var(--panel);
  padding: 6px 12px; border-bottom: 1px solid var(--line); }
.decision > header .step { font-weight: 700; }
.decision .body { display: grid; grid-template-columns: minmax(0, 1.35fr) minmax(0, 1fr); gap: 12px; padding: 10px 12px; }
.decision .imgs { display: flex; flex-wrap: wrap; gap: 8px; align-items: flex-start; }
.decision .imgs figure { flex: 1 1 200px; max-width: 100%; }
.decision .imgs img { width: 100%; border: 1px solid var(--line); border-radius: 4px; display: block; }
.decision dl { margin: 0; display: grid; grid-template-columns: 96px 1fr; gap: 3px 10px; }
.decision dt { color: var(--muted); font-size: 12px; text-transform: uppercase; letter-spacing: .03em; padding-top: 1px; }
.decision dd { margin: 0; white-space: pre-wrap; }
.action { font-family: ui-monospace, Menlo, Consolas, monospace; font-weight: 700; font-size: 13px;
  background: #1f2328; color: #fff; border-radius: 5px; padding: 1px 8px; }
.missing { display: flex; align-items: center; justify-content: center; min-height: 80px; color: var(--muted);
  border: 1px dashed var(--line); border-radius: 4px; font-size: 12px; }
details.settings { margin: 14px 0 0; }
details summary { cursor: pointer; color: var(--muted); font-size: 12px; }
@media (max-width: 800px) { .decision .body { grid-template-columns: 1fr; } }
"""

ERROR_TRAP_JS = """
(function () {
  var errs = [];
  var root = document.documentElement;
  function note(msg) { errs.push(String(msg)); root.setAttribute('data-js-errors', errs.join(' | ')); }
  root.setAttribute('data-js-errors', '');
  window.addEventListener('error', function (e) {
    var t = e.target;
    if (t && t !== window && (t.src || t.href || t.currentSrc)) { note('failed to load ' + (t.currentSrc || t.src || t.href)); }
    else { note((e.message || 'error') + ' at ' + (e.filename || '?') + ':' + (e.lineno || '?')); }
  }, true);
  window.addEventListener('unhandledrejection', function (e) { note('unhandled rejection: ' + e.reason); });
  var original = console.error;
  console.error = function () { note(Array.prototype.join.call(arguments, ' ')); return original.apply(console, arguments); };
})();
"""

READY_JS = "document.body.setAttribute('data-report-ready', '1');"


def esc(value: object) -> str:
    """HTML-escape any value (quotes included), so model text can never become markup."""
    return html.escape("" if value is None else str(value), quote=True)


def as_float(value: object) -> float:
    """A number from a record field; NaN when it is missing or not numeric."""
    if isinstance(value, bool):
        return float(value)
    if isinstance(value, int | float):
        return float(value)
    return math.nan


def fmt(value: object, kind: str = "float") -> str:
    """Display text of a number: kind 'pct' (x100, 1 decimal), 'float' (2), 'int', 's' (1 decimal)."""
    x = as_float(value)
    if math.isnan(x):
        return "–"
    if math.isinf(x):
        return "∞" if x > 0 else "-∞"
    if kind == "pct":
        return f"{100.0 * x:.1f}"
    if kind == "int":
        return f"{x:.0f}"
    if kind == "s":
        return f"{x:.1f}"
    return f"{x:.2f}"


def sort_value(value: object) -> str:
    """The `data-sort` text of a numeric cell: NaN sorts last, inf as 'Infinity'."""
    x = as_float(value)
    if math.isnan(x):
        return "NaN"
    if math.isinf(x):
        return "Infinity" if x > 0 else "-Infinity"
    return repr(x)


def badge(text: str, kind: str = "mute", title: str | None = None) -> str:
    """A small coloured label; kind is ok / bad / warn / info / mute."""
    tip = f' title="{esc(title)}"' if title else ""
    return f'<span class="badge b-{kind}"{tip}>{esc(text)}</span>'


def rel_url(target: Path, from_dir: Path) -> str:
    """A percent-encoded relative URL from the directory `from_dir` to the file `target`."""
    rel = os.path.relpath(Path(target).resolve(), Path(from_dir).resolve())
    return quote(Path(rel).as_posix())


def kv_table(rows: Sequence[tuple[str, str]]) -> str:
    """A two-column key/value table; values are already HTML."""
    body = "".join(f"<tr><td>{esc(k)}</td><td>{v}</td></tr>" for k, v in rows)
    return f'<table class="kv">{body}</table>'


def html_page(title: str, body: str, script: str = "") -> str:
    """A complete HTML document: inline CSS, the error trap first, `script` after the body."""
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{esc(title)}</title>\n<script>{ERROR_TRAP_JS}</script>\n<style>{CSS}</style>\n</head>\n"
        f"<body>\n<main>\n{body}\n</main>\n<script>{script}\n{READY_JS}</script>\n</body>\n</html>\n"
    )
