"""`write_report` on a fake run: files, table values, escaping, links, maps, error pages."""

from __future__ import annotations

import json
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlparse

import numpy as np
import pytest
from PIL import Image

from hsgm.errors import HsgmError
from hsgm.geometry.frames import internal_to_habitat
from hsgm.viz.report import COLUMNS, ReportConfig, write_report
from hsgm.viz.run import RunDirError, load_run, page_stem, read_records
from hsgm.viz.trajectory_map import AGENT_RGB, BackgroundCache, render_maps

from .viz_fake_run import HOSTILE, FakeRun


class _Collect(HTMLParser):
    """Links, the episode table's rows (cells' text and data-sort) and script tags of a page."""

    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []
        self.rows: list[list[tuple[str, str | None]]] = []
        self.scripts = 0
        self._cell: list[str] | None = None
        self._sort: str | None = None
        self._in_body = False
        self._in_table = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        for key in ("src", "href"):
            if a.get(key):
                self.links.append(str(a[key]))
        if tag == "script":
            self.scripts += 1
        if tag == "table":
            self._in_table = a.get("id") == "episodes"
        if tag == "tbody" and self._in_table:
            self._in_body = True
        if tag == "tr" and self._in_body:
            self.rows.append([])
        if tag == "td" and self._in_body:
            self._cell, self._sort = [], a.get("data-sort")

    def handle_endtag(self, tag: str) -> None:
        if tag == "td" and self._cell is not None:
            self.rows[-1].append(("".join(self._cell).strip(), self._sort))
            self._cell = None
        if tag == "tbody":
            self._in_body = False

    def handle_data(self, data: str) -> None:
        if self._cell is not None:
            self._cell.append(data)


def _parse(path: Path) -> _Collect:
    p = _Collect()
    p.feed(path.read_text(encoding="utf-8"))
    return p


@pytest.fixture(scope="module")
def report(fake_run: FakeRun) -> Path:
    return write_report(fake_run.run_dir, fake_run.scenes_dir)


def test_writes_index_and_one_page_per_episode(fake_run: FakeRun, report: Path) -> None:
    assert report == fake_run.run_dir / "index.html"
    pages = sorted(p.name for p in (fake_run.run_dir / "episodes").glob("*.html"))
    assert pages == ["ep-1.html", "ep-2.html", "ep-3.html", "ep-4.html"]
    episodes = fake_run.run_dir / "episodes"
    assert (episodes / "ep-1.map0.png").is_file() and (episodes / "ep-4.map0.png").is_file()
    videos = sorted(p.name for p in episodes.glob("*.mp4")) + sorted(p.name for p in episodes.glob("*.gif"))
    assert videos in (["ep-1.mp4"], ["ep-1.gif"])  # only ep-1 has frames


def test_table_has_one_row_per_episode_with_its_values(report: Path) -> None:
    rows = _parse(report).rows
    assert len(rows) == 4
    col = {c.key: k for k, c in enumerate(COLUMNS)}
    by_id = {r[col["id"]][0]: r for r in rows}
    assert list(by_id) == ["ep-1", "ep-2", "ep-3", "ep-4"]
    ep1 = by_id["ep-1"]
    assert ep1[col["spl"]] == ("90.0", repr(0.9))
    assert ep1[col["ne"]] == ("0.85", repr(0.85))
    assert ep1[col["success"]][0] == "100.0"
    assert ep1[col["steps"]][0] == "5" and ep1[col["decisions"]][0] == "2"
    assert ep1[col["tokens"]][0] == "2560"
    assert by_id["ep-2"][col["fallbacks"]][0] == "1"
    assert by_id["ep-2"][col["ndtw"]][0] == "21.0"
    errored = by_id["ep-3"]
    assert errored[col["outcome"]] == ("ERROR", "error")
    assert errored[col["ne"]] == ("∞", "Infinity")  # an errored episode is a failure with no distance
    assert errored[col["success"]][0] == "0.0"


def test_summary_on_top_matches_the_records(report: Path) -> None:
    text = report.read_text(encoding="utf-8")
    cards = text[: text.index("<h2>Episodes")]
    assert '<div class="v">4</div><div class="k">episodes</div>' in cards
    assert '<div class="v">25.0</div><div class="k">SR</div>' in cards  # 1 success of 4
    assert '<div class="v">1</div><div class="k">failures</div>' in cards  # the errored one
    assert "no summary.json" in cards  # it was computed from episodes.jsonl, and says so


def test_model_text_is_escaped_everywhere(fake_run: FakeRun, report: Path) -> None:
    pages = [report, *sorted((fake_run.run_dir / "episodes").glob("*.html"))]
    for page in pages:
        text = page.read_text(encoding="utf-8")
        assert "<script>alert(1)" not in text, page
        assert "<b>bold</b>" not in text and "<x>" not in text, page
        assert _parse(page).scripts == 2, page  # only the report's own two inline scripts
    ep2 = (fake_run.run_dir / "episodes" / "ep-2.html").read_text(encoding="utf-8")
    escaped = "&lt;script&gt;alert(1)&lt;/script&gt; &amp; &quot;quotes&quot;"
    assert ep2.count(escaped) >= 3  # instruction, subtask, thought
    assert "unparseable reply &lt;b&gt;bold&lt;/b&gt;" in ep2
    assert escaped in report.read_text(encoding="utf-8")
    assert HOSTILE.startswith("<script>")


def test_every_link_resolves_to_an_existing_file(fake_run: FakeRun, report: Path) -> None:
    pages = [report, *sorted((fake_run.run_dir / "episodes").glob("*.html"))]
    checked = 0
    for page in pages:
        for link in _parse(page).links:
            url = urlparse(link)
            assert not url.scheme and not url.netloc, f"{page.name}: external link {link}"
            if not url.path:
                continue
            target = (page.parent / unquote(url.path)).resolve()
            assert target.is_file(), f"{page.name}: {link} -> {target} does not exist"
            checked += 1
    ep1 = _parse(fake_run.run_dir / "episodes" / "ep-1.html").links
    assert "ep-1/step_000_front.jpg" in ep1 and "ep-1/step_004_bev.png" in ep1
    assert checked >= 20


def test_decision_timeline_shows_text_action_and_fallback(fake_run: FakeRun, report: Path) -> None:
    ep1 = (fake_run.run_dir / "episodes" / "ep-1.html").read_text(encoding="utf-8")
    assert ep1.count('<section class="decision"') == 2
    for text in ("I moved forward 1 m.", "A doorway ahead, a sofa on the left.", "Go through the doorway, then stop.",
                 "waypoint 2", "STOP", "front view with waypoint ids", "BEV the planner saw"):
        assert text in ep1
    ep2 = (fake_run.run_dir / "episodes" / "ep-2.html").read_text(encoding="utf-8")
    assert '<section class="decision fallback"' in ep2 and "FALLBACK" in ep2


def test_errored_episode_page_shows_the_error(fake_run: FakeRun, report: Path) -> None:
    ep3 = (fake_run.run_dir / "episodes" / "ep-3.html").read_text(encoding="utf-8")
    assert "PlannerError: the VLM server at localhost:9 refused the connection &lt;x&gt;" in ep3
    assert "ERROR" in ep3 and "no decisions recorded" in ep3 and "no video" in ep3


def test_missing_scene_falls_back_to_a_blank_map_and_says_so(fake_run: FakeRun, report: Path) -> None:
    ep4 = (fake_run.run_dir / "episodes" / "ep-4.html").read_text(encoding="utf-8")
    assert "not_there.glb not found" in ep4 and "blank 1 m grid" in ep4
    ep1 = (fake_run.run_dir / "episodes" / "ep-1.html").read_text(encoding="utf-8")
    assert "blank 1 m grid" not in ep1


def _near(image: np.ndarray, uv: tuple[float, float], rgb: tuple[int, int, int], radius: int = 3) -> bool:
    u, v = round(uv[0]), round(uv[1])
    patch = image[v - radius: v + radius + 1, u - radius: u + radius + 1].reshape(-1, 3).astype(int)
    return bool(np.any(np.abs(patch - np.array(rgb)).sum(axis=1) < 60))


def test_map_draws_the_path_where_it_is_north_up(fake_run: FakeRun) -> None:
    cache = BackgroundCache()
    start = internal_to_habitat(np.array([1.0, 2.0, 0.0])).tolist()
    north = internal_to_habitat(np.array([1.0, 3.5, 0.0])).tolist()
    record = {"scene_id": "test/two_room_house.glb", "trajectory": [start, north]}
    maps, note = render_maps(record, fake_run.scenes_dir, cache)
    assert note is None and len(maps) == 1
    image = np.asarray(maps[0].image)
    # two_room_house spans x [-0.1, 8.1], y [-0.1, 4.1]; the grid adds 0.5 m: origin (-0.6, 4.6), 9.2 m wide.
    px_per_m = image.shape[1] / (8.2 + 1.0)
    def uv(x: float, y: float) -> tuple[float, float]:
        return ((x + 0.6) * px_per_m, (4.6 - y) * px_per_m)
    assert _near(image, uv(1.0, 2.8), AGENT_RGB)  # on the path, north of the start
    assert not _near(image, uv(1.0, 1.2), AGENT_RGB)  # south of the start: nothing drawn
    assert not _near(image, uv(3.0, 2.8), AGENT_RGB)


def test_gif_video_and_disabled_parts(fake_run: FakeRun, tmp_path: Path) -> None:
    from hsgm.viz.video import VideoConfig, write_video

    frames = fake_run.records[0]["frames"]
    result = write_video(fake_run.run_dir, [*frames, "episodes/ep-1/gone.jpg"], tmp_path / "v", VideoConfig(format="gif"))
    assert result.path == tmp_path / "v.gif" and result.frames == 6
    assert result.note is not None and "1 of the listed frame files is missing" in result.note
    with Image.open(result.path) as gif:
        assert getattr(gif, "n_frames", 1) == 6
    empty = write_video(fake_run.run_dir, [], tmp_path / "none")
    assert empty.path is None and empty.note is not None and "no readable frames" in empty.note
    assert not list(tmp_path.glob("none*"))


def test_report_without_maps_or_video(fake_run: FakeRun, tmp_path: Path) -> None:
    run_dir = tmp_path / "copy"
    run_dir.mkdir()
    (run_dir / "episodes.jsonl").write_text((fake_run.run_dir / "episodes.jsonl").read_text())
    write_report(run_dir, fake_run.scenes_dir, ReportConfig(video=False, maps=False))
    page = (run_dir / "episodes" / "ep-1.html").read_text(encoding="utf-8")
    assert "maps were not drawn (disabled)" in page and "no video (disabled)" in page
    assert "missing file episodes/ep-1/step_000_front.jpg" in page  # images were not copied: said, not broken


def test_reading_a_run(tmp_path: Path) -> None:
    with pytest.raises(RunDirError, match="no such run directory"):
        read_records(tmp_path / "nope")
    with pytest.raises(RunDirError, match=r"episodes\.jsonl: not found"):
        read_records(tmp_path)
    log = tmp_path / "episodes.jsonl"
    log.write_text("")
    with pytest.raises(RunDirError, match="no finished episodes"):
        read_records(tmp_path)
    rec = {"episode_id": "a", "metrics": {"success": 1.0}}
    log.write_text(json.dumps(rec) + "\n" + json.dumps(rec) + "\n" + '{"episode_id": "b", "metr')
    assert [r["episode_id"] for r in read_records(tmp_path)] == ["a"]  # duplicate and partial tail dropped
    (tmp_path / "summary.json").write_text(json.dumps({"episodes": 7}))
    run = load_run(tmp_path)
    assert run.summary["episodes"] == 1 and run.summary_note is not None and "covers 7 episodes" in run.summary_note
    assert run.settings == {} and run.scenes_dir is None
    (tmp_path / "run.json").write_text(json.dumps({"planner": "vlm", "scenes_dir": "/data/scenes"}))
    assert load_run(tmp_path).scenes_dir == Path("/data/scenes")
    log.write_text("not json\n")
    with pytest.raises(HsgmError, match=r"episodes.jsonl:1: not a JSON line"):
        read_records(tmp_path)


def test_page_stems_are_safe_file_names() -> None:
    assert page_stem("ep-1") == "ep-1" and page_stem("12") == "12"
    odd = page_stem("../house 0/ep?1")
    assert "/" not in odd and " " not in odd and not odd.startswith(".")
    assert page_stem("a/b") != page_stem("a_b")


def test_multi_floor_episode_gets_one_map_per_floor_start_floor_first(tmp_path: Path) -> None:
    from hsgm.scenes.io import save_scene
    from hsgm.scenes.samples import staircase

    save_scene(staircase(), tmp_path / "s" / "stairs.glb")  # floors at z 0 and 2.88 m
    up = [[1.0, 1.5, 0.0], [4.0, 1.5, 0.0], [6.0, 1.5, 1.44], [8.6, 1.5, 2.88], [10.0, 1.5, 2.88]]
    record = {"scene_id": "stairs.glb", "trajectory": internal_to_habitat(np.array(up)).tolist(),
              "goals": [{"position": internal_to_habitat(np.array([10.5, 1.5, 2.88])).tolist(), "radius": 3.0}]}
    maps, note = render_maps(record, tmp_path / "s", BackgroundCache())
    assert note is None
    assert [m.floor for m in maps] == [0, 1]
    assert maps[0].label.startswith("floor 0") and "2.88" in maps[1].label
    down = {**record, "trajectory": record["trajectory"][::-1]}
    assert [m.floor for m in render_maps(down, tmp_path / "s", BackgroundCache())[0]] == [1, 0]


def test_malformed_fields_do_not_stop_the_report(fake_run: FakeRun, tmp_path: Path) -> None:
    bad = {"episode_id": "odd/one", "scene_id": "test/two_room_house.glb", "trajectory": [[1.0, 2.0], "x"],
           "goals": ["x", {"position": [1, "a", 2]}], "frames": ["episodes/none.jpg", 7], "decision_log": ["bad", {}],
           "subtasks": [5, {"text": "go"}], "metrics": {"success": 0.0, "ne": None}}
    (tmp_path / "episodes.jsonl").write_text(json.dumps(bad) + "\n")
    write_report(tmp_path, fake_run.scenes_dir)
    page = (tmp_path / "episodes" / f"{page_stem('odd/one')}.html").read_text(encoding="utf-8")
    assert "Episode odd/one" in page and "1 of the listed frame files is missing" in page
    assert '<section class="decision"' in page  # the one mapping entry of the log
