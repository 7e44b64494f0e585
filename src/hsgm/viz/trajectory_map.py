"""Top-down maps of an episode: the agent's path, the reference path, the goal and its radius.

One image per floor the episode touches, north (internal +y) up, drawn on the scene's
`hsgm.sim.topdown.navigability_map`; on a plain white grid when the scene file is missing.
Record positions are habitat y-up (m) and are converted with `hsgm.geometry.frames`.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from PIL import Image, ImageDraw, ImageFont

from hsgm.errors import HsgmError
from hsgm.geometry.frames import habitat_to_internal

_log = logging.getLogger("hsgm")

AGENT_RGB = (228, 87, 46)
REFERENCE_RGB = (37, 99, 235)
GOAL_RGB = (212, 160, 23)
START_RGB = (26, 127, 55)
SUBTASK_RGB = (130, 80, 223)
Rgb = tuple[int, int, int]


@dataclass(frozen=True)
class TrajectoryMapConfig:
    """How the maps are drawn."""

    resolution_m: float = 0.025  # metres per pixel of the scene's top-down image
    max_side_px: int = 1400  # a coarser resolution keeps big scenes under this many pixels a side
    display_width_px: int = 760  # small maps are scaled up (never down) to fit this box
    display_height_px: int = 640
    blank_margin_m: float = 1.0  # margin around the drawn points on the blank background
    line_px: float = 3.0  # path line width at display scale


@dataclass(frozen=True)
class Geo:
    """Pixel mapping of a background: internal (x, y) -> ((x - ox) / res, (oy - y) / res)."""

    origin: npt.NDArray[np.float64]  # (xmin, ymax), m
    resolution_m: float

    def to_px(self, xy: npt.NDArray[np.float64], scale: float) -> npt.NDArray[np.float64]:
        """Pixel coordinates (N, 2) of internal points (N, >=2) at `scale` x the native resolution."""
        u = (xy[:, 0] - self.origin[0]) / self.resolution_m
        v = (self.origin[1] - xy[:, 1]) / self.resolution_m
        return np.stack([u, v], axis=1) * scale


@dataclass(frozen=True)
class FloorMap:
    """One floor's map image (display resolution) and its label."""

    floor: int | None  # None on the blank background (all floors together)
    image: Image.Image
    label: str


@dataclass(frozen=True)
class EpisodeGeometry:
    """The episode's points in the internal z-up frame (m)."""

    trajectory: npt.NDArray[np.float64]  # (N, 3)
    reference: npt.NDArray[np.float64]  # (M, 3)
    goals: npt.NDArray[np.float64]  # (G, 3)
    radii: npt.NDArray[np.float64]  # (G,)
    subtask_ends: tuple[tuple[int, npt.NDArray[np.float64]], ...] = ()  # (subtask index, P_k (3,))

    @property
    def all_points(self) -> npt.NDArray[np.float64]:
        return np.concatenate([self.trajectory, self.reference, self.goals]).reshape(-1, 3)


def _points(value: object) -> npt.NDArray[np.float64]:
    """A list of habitat [x, y, z] points -> internal (N, 3); malformed entries are dropped."""
    if not isinstance(value, Sequence):
        return np.zeros((0, 3))
    rows = [p for p in value if isinstance(p, Sequence) and len(p) == 3
            and all(isinstance(c, int | float) for c in p)]
    arr = np.asarray(rows, dtype=np.float64).reshape(-1, 3)
    return habitat_to_internal(arr[np.all(np.isfinite(arr), axis=1)])


def episode_geometry(record: Mapping[str, Any], default_radius_m: float = 3.0) -> EpisodeGeometry:
    """Trajectory, reference path and goals of a record, converted to the internal frame."""
    positions: list[npt.NDArray[np.float64]] = []
    radii: list[float] = []
    for goal in record.get("goals") or []:
        point = _points([goal.get("position")]) if isinstance(goal, Mapping) else np.zeros((0, 3))
        if len(point):
            radius = goal.get("radius")
            positions.append(point[0])
            radii.append(float(radius) if isinstance(radius, int | float) and radius > 0 else default_radius_m)
    return EpisodeGeometry(_points(record.get("trajectory")), _points(record.get("reference_path")),
                           np.asarray(positions, dtype=np.float64).reshape(-1, 3), np.asarray(radii, dtype=np.float64),
                           _subtask_ends(record))


def subtask_end(record: Mapping[str, Any], index: int) -> object:
    """P_k of subtask `index` (habitat frame): its `end`, else the record's `subtask_ends[index]`."""
    subtasks = record.get("subtasks") or []
    if index < len(subtasks) and isinstance(subtasks[index], Mapping) and subtasks[index].get("end"):
        return subtasks[index]["end"]
    ends = record.get("subtask_ends") or []
    return ends[index] if index < len(ends) else None


def _subtask_ends(record: Mapping[str, Any]) -> tuple[tuple[int, npt.NDArray[np.float64]], ...]:
    n = max(len(record.get("subtasks") or []), len(record.get("subtask_ends") or []))
    out = []
    for k in range(n):
        point = _points([subtask_end(record, k)])
        if len(point):
            out.append((k, point[0]))
    return tuple(out)


class BackgroundCache:
    """Scenes, navmeshes and per-floor navigability images, loaded once per report."""

    def __init__(self, config: TrajectoryMapConfig = TrajectoryMapConfig()) -> None:
        from hsgm.eval.scenes import SceneCache

        self.config = config
        self._scenes = SceneCache(capacity=2)
        self._images: dict[tuple[Path, int], tuple[npt.NDArray[np.uint8], Geo]] = {}
        self._heights: dict[Path, list[float]] = {}

    def floor_heights(self, scene_path: Path) -> list[float]:
        """Floor surface heights (internal z, m) of a scene, lowest first."""
        from hsgm.sim.topdown import floor_heights

        key = scene_path.resolve()
        if key not in self._heights:
            self._heights[key] = floor_heights(self._scenes.get(scene_path).scene)
        return self._heights[key]

    def background(self, scene_path: Path, floor: int) -> tuple[npt.NDArray[np.uint8], Geo]:
        """The navigability image of one floor (H x W x 3, north up) and its pixel mapping."""
        key = (scene_path.resolve(), floor)
        if key not in self._images:
            from hsgm.sim.topdown import navigability_map, topdown_grid

            loaded = self._scenes.get(scene_path)
            span = loaded.scene.bounds[1, :2] - loaded.scene.bounds[0, :2] + 1.0
            res = max(self.config.resolution_m, float(span.max()) / self.config.max_side_px)
            image = navigability_map(loaded.scene, loaded.navmesh, floor, res)
            origin, _, _ = topdown_grid(loaded.scene, res)
            self._images[key] = (image, Geo(origin, res))
        return self._images[key]


def resolve_scene(record: Mapping[str, Any], scenes_dir: Path | None) -> tuple[Path | None, str | None]:
    """The scene file of a record, or None and a note saying why there is none."""
    from hsgm.datasets.splits import scene_path

    scene_id = record.get("scene_id")
    if not isinstance(scene_id, str) or not scene_id:
        return None, "the record names no scene_id"
    try:
        path = scene_path(scene_id, scenes_dir)
    except HsgmError as exc:
        return None, f"scene '{scene_id}' could not be resolved ({exc})"
    if not path.is_file():
        return None, f"scene file {path} not found"
    return path, None


def render_maps(record: Mapping[str, Any], scenes_dir: Path | None, cache: BackgroundCache) -> tuple[list[FloorMap], str | None]:
    """The episode's maps, one per floor it touches, and a note when the scene was not usable."""
    geom = episode_geometry(record)
    path, note = resolve_scene(record, scenes_dir)
    if path is not None:
        try:
            return _scene_maps(geom, path, cache), None
        except HsgmError as exc:
            note = f"scene {path} could not be loaded ({exc})"
            _log.warning("report: %s", note)
    if not len(geom.all_points):
        return [], f"{note}; the record has no positions to draw"
    return [_blank_map(geom, cache.config)], f"{note}; the paths are drawn on a blank 1 m grid"


def _floors_of(heights: list[float], points: npt.NDArray[np.float64]) -> npt.NDArray[np.int64]:
    from hsgm.sim.topdown import floor_index_of_heights

    return floor_index_of_heights(heights, points[:, 2]) if len(points) else np.zeros(0, dtype=np.int64)


def _scene_maps(geom: EpisodeGeometry, path: Path, cache: BackgroundCache) -> list[FloorMap]:
    heights = cache.floor_heights(path)
    floors = sorted(set(_floors_of(heights, geom.all_points).tolist())) or [0]
    start = _floors_of(heights, geom.trajectory[:1])
    if len(start):  # the start floor first
        floors.sort(key=lambda f: (f != int(start[0]), f))
    maps = []
    for floor in floors:
        image, geo = cache.background(path, floor)
        label = f"floor {floor} (z = {heights[min(floor, len(heights) - 1)]:.2f} m)" if len(heights) > 1 else "scene"
        maps.append(FloorMap(floor, _draw(image, geo, geom, cache.config, lambda p, f=floor: _floors_of(heights, p) == f), label))
    return maps


def _blank_map(geom: EpisodeGeometry, config: TrajectoryMapConfig) -> FloorMap:
    pts = geom.all_points
    lo = pts[:, :2].min(axis=0) - config.blank_margin_m
    hi = pts[:, :2].max(axis=0) + config.blank_margin_m
    if len(geom.goals):
        lo = np.minimum(lo, (geom.goals[:, :2] - geom.radii[:, None]).min(axis=0) - 0.2)
        hi = np.maximum(hi, (geom.goals[:, :2] + geom.radii[:, None]).max(axis=0) + 0.2)
    res = max(float((hi - lo).max()) / 600.0, 0.005)
    w, h = (int(np.ceil(s / res)) for s in hi - lo)
    geo = Geo(np.array([lo[0], hi[1]]), res)
    image = np.full((h, w, 3), 255, dtype=np.uint8)
    gx = np.arange(np.ceil(lo[0]), hi[0])
    gy = np.arange(np.ceil(lo[1]), hi[1])
    cols = geo.to_px(np.stack([gx, np.full_like(gx, hi[1])], axis=1), 1.0)[:, 0].astype(int)
    rows = geo.to_px(np.stack([np.full_like(gy, lo[0]), gy], axis=1), 1.0)[:, 1].astype(int)
    image[:, np.clip(cols, 0, w - 1)] = 225
    image[np.clip(rows, 0, h - 1), :] = 225
    return FloorMap(None, _draw(image, geo, geom, config, lambda p: np.ones(len(p), dtype=bool)), "no scene: 1 m grid")


def _draw(background: npt.NDArray[np.uint8], geo: Geo, geom: EpisodeGeometry, config: TrajectoryMapConfig,
          on_floor: Any) -> Image.Image:
    """Overlay the goal radius, reference path, agent path and markers; 2x supersampled."""
    h, w = background.shape[:2]
    display = max(1.0, min(config.display_width_px / max(w, 1), config.display_height_px / max(h, 1)))
    s = 2.0 * display
    base = Image.fromarray(background).resize((round(w * s), round(h * s)), Image.Resampling.BILINEAR).convert("RGBA")
    layer = Image.new("RGBA", base.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(layer)
    lw = 2.0 * config.line_px
    for goal, radius in zip(geom.goals, geom.radii, strict=True):
        c = geo.to_px(goal[None], s)[0]
        r = radius / geo.resolution_m * s
        alpha = 255 if on_floor(goal[None])[0] else 90
        draw.ellipse([c[0] - r, c[1] - r, c[0] + r, c[1] + r], fill=(*GOAL_RGB, 45 * alpha // 255),
                     outline=(*GOAL_RGB, alpha), width=round(lw * 0.7))
    _polyline(draw, geo.to_px(geom.reference, s), on_floor(geom.reference), REFERENCE_RGB, lw * 1.4, 150)
    _polyline(draw, geo.to_px(geom.trajectory, s), on_floor(geom.trajectory), AGENT_RGB, lw, 235)
    for goal in geom.goals:
        _star(draw, geo.to_px(goal[None], s)[0], 5.5 * lw, GOAL_RGB, 255 if on_floor(goal[None])[0] else 90)
    font = ImageFont.load_default(size=round(3.2 * lw))
    for k, end in geom.subtask_ends:
        c = geo.to_px(end[None], s)[0]
        alpha = 255 if on_floor(end[None])[0] else 80
        r = 2.2 * lw
        draw.polygon([(c[0], c[1] - r), (c[0] + r, c[1]), (c[0], c[1] + r), (c[0] - r, c[1])],
                     fill=(*SUBTASK_RGB, alpha), outline=(255, 255, 255, alpha))
        draw.text((c[0] + r + 2, c[1] - r - 2), str(k + 1), fill=(*SUBTASK_RGB, alpha), font=font,
                  stroke_width=3, stroke_fill=(255, 255, 255, alpha))
    if len(geom.trajectory):
        ends = geom.trajectory[[0, -1]]
        px, here = geo.to_px(ends, s), on_floor(ends)
        _dot(draw, px[0], 2.6 * lw, START_RGB, 255 if here[0] else 80)
        _square(draw, px[1], 2.4 * lw, AGENT_RGB, 255 if here[1] else 80)
    _scale_bar(draw, geo, s, base.size)
    out = Image.alpha_composite(base, layer).convert("RGB")
    return out.resize((round(out.width / 2), round(out.height / 2)), Image.Resampling.LANCZOS)


def _polyline(draw: ImageDraw.ImageDraw, px: npt.NDArray[np.float64], here: npt.NDArray[np.bool_],
              rgb: Rgb, width: float, alpha: int) -> None:
    """Segments with both ends on this floor opaque, the others faint."""
    for k in range(len(px) - 1):  # one segment per agent step: hundreds at most
        a = alpha if here[k] and here[k + 1] else alpha // 4
        draw.line([tuple(px[k]), tuple(px[k + 1])], fill=(*rgb, a), width=round(width), joint="curve")


def _dot(draw: ImageDraw.ImageDraw, c: npt.NDArray[np.float64], r: float, rgb: Rgb, alpha: int) -> None:
    draw.ellipse([c[0] - r, c[1] - r, c[0] + r, c[1] + r], fill=(*rgb, alpha), outline=(255, 255, 255, alpha),
                 width=round(r / 3))


def _square(draw: ImageDraw.ImageDraw, c: npt.NDArray[np.float64], r: float, rgb: Rgb, alpha: int) -> None:
    draw.rectangle([c[0] - r, c[1] - r, c[0] + r, c[1] + r], fill=(*rgb, alpha), outline=(30, 30, 30, alpha),
                   width=round(r / 3))


def _star(draw: ImageDraw.ImageDraw, c: npt.NDArray[np.float64], r: float, rgb: Rgb, alpha: int) -> None:
    ang = -np.pi / 2 + np.arange(10) * np.pi / 5
    rad = np.where(np.arange(10) % 2 == 0, r, r * 0.45)
    pts = [(float(c[0] + q * np.cos(a)), float(c[1] + q * np.sin(a))) for a, q in zip(ang, rad, strict=True)]
    draw.polygon(pts, fill=(*rgb, alpha), outline=(60, 40, 0, alpha), width=max(1, round(r / 8)))


def _scale_bar(draw: ImageDraw.ImageDraw, geo: Geo, s: float, size: tuple[int, int]) -> None:
    """A 1 m bar (2 or 5 m when 1 m is too short to read) and a north arrow, bottom left."""
    metres = 1.0 if s / geo.resolution_m >= 60 else 2.0 if s / geo.resolution_m >= 30 else 5.0
    length = metres / geo.resolution_m * s
    x0, y0 = 24.0, size[1] - 28.0
    ink = (20, 20, 20, 255)
    draw.rectangle([x0 - 8, y0 - 40, x0 + length + 64, y0 + 12], fill=(255, 255, 255, 210))
    draw.line([(x0, y0), (x0 + length, y0)], fill=ink, width=6)
    for x in (x0, x0 + length):
        draw.line([(x, y0 - 10), (x, y0 + 6)], fill=ink, width=4)
    font = ImageFont.load_default(size=26)
    draw.text((x0 + length / 2, y0 - 10), f"{metres:g} m", fill=ink, font=font, anchor="ms")
    ax = x0 + length + 30
    draw.polygon([(ax, y0 - 36), (ax - 10, y0 - 14), (ax + 10, y0 - 14)], fill=ink)
    draw.text((ax, y0 + 8), "N", fill=ink, font=font, anchor="ms")


def write_maps(maps: Sequence[FloorMap], out_stem: Path) -> list[Path]:
    """Save the maps as `<out_stem>.map<k>.png`; returns the paths."""
    out_stem.parent.mkdir(parents=True, exist_ok=True)
    paths = []
    for k, m in enumerate(maps):
        path = out_stem.with_name(f"{out_stem.name}.map{k}.png")
        m.image.save(path, optimize=True)
        paths.append(path)
    return paths
