"""The planner's bird's-eye view: the HSGM rasterised around the agent, heading up.

Image frame: row 0 at the top, the agent at the image centre, its forward direction
(base +x) pointing to the top and its left (base +y) to the left. Pixel (u, v) =
(column, row) has its centre at (u + 0.5, v + 0.5); one pixel is `resolution_m`
metres. World coordinates are the internal z-up frame (m); only x, y are drawn.

Channels (each switchable, for the paper's map ablation none / geo / geo+sem /
geo+sem+dec): geometric (obstacles black, navigable grey, stairs sand, unknown
white), semantic (a class marker and label at each instance centre), decision
(agent arrow, trajectory, subtask end points P1..Pk, numbered local waypoints:
visited red, unvisited grey).
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import numpy.typing as npt
from PIL import Image, ImageDraw

from hsgm.errors import ConfigError
from hsgm.mapping.layers import DecisionLayer, GeometricLayer, SemanticLayer
from hsgm.mapping.markers import (
    Box,
    PromptStyle,
    category_marker,
    draw_badge,
    draw_label,
    draw_marker,
    draw_tag,
    place_label,
    tag_box,
)
from hsgm.types import FloatArray, Pose

UNKNOWN, NAVIGABLE, STAIRS, OBSTACLE = 0, 1, 2, 3  # raster classes, in drawing priority

ABLATIONS = ("none", "geo", "geo+sem", "geo+sem+dec")


@dataclass(frozen=True)
class BevChannels:
    """Which map levels the BEV shows (the paper's Tab. map ablation)."""

    geometric: bool = True  # obstacles, navigable floor, stairs
    semantic: bool = True  # object markers and labels
    decision: bool = True  # agent, trajectory, P1..Pk, local waypoints

    @staticmethod
    def from_ablation(name: str) -> BevChannels:
        """Channels of an ablation name: 'none', 'geo', 'geo+sem' or 'geo+sem+dec'."""
        if name not in ABLATIONS:
            raise ConfigError(f"BEV ablation '{name}' is unknown: use one of {', '.join(ABLATIONS)}.")
        parts = set(name.split("+"))
        return BevChannels("geo" in parts, "sem" in parts, "dec" in parts)


@dataclass(frozen=True)
class BevConfig:
    """BEV raster settings (authors' code: 16 m crop at 2.5 cm/px, labels for >= 100 points).

    640 px (16 m / 2.5 cm) is the front view's width and passes a VLM's image pipeline
    without downscaling, so 14-16 px labels stay legible; 16 m covers a room and its
    neighbours around the agent.
    """

    size_m: float = 16.0  # side of the square crop around the agent (m)
    resolution_m: float = 0.025  # metres per pixel
    channels: BevChannels = field(default_factory=BevChannels)
    min_instance_points: int = 100  # instances with fewer points are not drawn
    trajectory_points: int = 150  # how many of the latest trajectory points are drawn
    same_floor_only: bool = True  # draw only instances on the geometric layer's floor
    scale_bar_m: float = 1.0  # length of the scale bar (0: none), drawn with the geometric channel
    style: PromptStyle = field(default_factory=PromptStyle)

    @property
    def size_px(self) -> int:
        return round(self.size_m / self.resolution_m)

    def validate(self) -> None:
        if not (self.size_m > 0 and self.resolution_m > 0 and self.size_px >= 16):
            raise ConfigError(
                f"BevConfig: size_m={self.size_m} and resolution_m={self.resolution_m} must be "
                "positive and give at least 16 px; e.g. 16.0 m at 0.025 m/px."
            )
        if self.min_instance_points < 0 or self.trajectory_points < 0:
            raise ConfigError("BevConfig.min_instance_points and trajectory_points must be >= 0.")


@dataclass(frozen=True)
class BevImage:
    """A rendered BEV and its world <-> pixel transform."""

    image: npt.NDArray[np.uint8]  # H x W x 3 sRGB
    resolution_m: float  # metres per pixel
    center_world: FloatArray  # (2,) world xy at the image centre (the agent), m
    yaw: float  # agent yaw (rad); it points to the top of the image
    floor_index: int

    @property
    def T_pixel_world(self) -> FloatArray:
        """3 x 3 homogeneous map from world (x, y, 1) to pixel (u, v, 1)."""
        h, w = self.image.shape[:2]
        c, s, k = np.cos(self.yaw), np.sin(self.yaw), 1.0 / self.resolution_m
        # u = w/2 - y_base / res, v = h/2 - x_base / res with base = R(yaw)^T (p - centre).
        A = np.array([[k * s, -k * c], [-k * c, -k * s]])
        T = np.eye(3)
        T[:2, :2] = A
        T[:2, 2] = np.array([w / 2.0, h / 2.0]) - A @ self.center_world
        return T

    def world_to_pixel(self, points_world: FloatArray) -> FloatArray:
        """World points (N, 2 or 3), m -> continuous pixel coordinates (N, 2) [u, v]."""
        p = np.asarray(points_world, dtype=np.float64).reshape(-1, np.shape(points_world)[-1])[:, :2]
        T = self.T_pixel_world
        return p @ T[:2, :2].T + T[:2, 2]

    def pixel_to_world(self, uv: FloatArray) -> FloatArray:
        """Pixel coordinates (N, 2) [u, v] -> world xy (N, 2), m."""
        Tinv = np.linalg.inv(self.T_pixel_world)
        return np.asarray(uv, dtype=np.float64).reshape(-1, 2) @ Tinv[:2, :2].T + Tinv[:2, 2]


def rasterize_bev(
    geo: GeometricLayer,
    sem: SemanticLayer | None = None,
    dec: DecisionLayer | None = None,
    config: BevConfig | None = None,
    pose: Pose | None = None,
) -> BevImage:
    """Render the BEV around `pose` (default: `dec.agent`), heading up.

    `geo` gives the floor (its points and the floor index); `sem` and `dec` may be
    None when not available. Raises ConfigError when no agent pose is known.
    """
    cfg = config or BevConfig()
    cfg.validate()
    pose = pose or (dec.agent if dec is not None else None)
    if pose is None:
        raise ConfigError("rasterize_bev needs the agent pose: pass pose= or a DecisionLayer with agent set.")
    n = cfg.size_px
    bev = BevImage(
        np.broadcast_to(np.zeros(3, np.uint8), (n, n, 3)),
        cfg.resolution_m,
        pose.position[:2].copy(),
        float(pose.yaw),
        geo.floor_index,
    )
    if cfg.channels.geometric:
        im = _colorize(_geometric_raster(geo, bev, n, cfg), cfg.style)
    else:
        im = Image.new("RGB", (n, n), cfg.style.unknown)
    draw = ImageDraw.Draw(im)
    if cfg.channels.geometric and cfg.scale_bar_m > 0:
        _draw_scale_bar(im, draw, n, cfg)
    show_dec = dec if cfg.channels.decision else None
    taken = _decision_boxes(bev, show_dec, cfg.style) if show_dec is not None else []
    if show_dec is not None:
        _draw_trajectory(draw, bev, show_dec, cfg)
    if cfg.channels.semantic and sem is not None:
        _draw_instances(im, draw, bev, sem, cfg, taken)
    if show_dec is not None:
        _draw_subtask_endpoints(im, bev, show_dec, cfg.style)
        _draw_agent(draw, n, cfg.style)
        _draw_waypoints(im, bev, show_dec, cfg.style)
    return replace(bev, image=np.asarray(im))


# --- geometric channel ----------------------------------------------------------------


def _geometric_raster(geo: GeometricLayer, bev: BevImage, n: int, cfg: BevConfig) -> Image.Image:
    """Raster classes (n x n 'L' image) by sampling a world-aligned voxel grid at pixel centres."""
    vs = float(geo.voxel_size)
    if vs <= 0:
        raise ConfigError(f"GeometricLayer.voxel_size={vs} must be positive (floor {geo.floor_index}).")
    sets = (
        (NAVIGABLE, geo.nav_points),
        (STAIRS, geo.stair_points),
        (OBSTACLE, geo.obstacle_points),
    )
    nonempty = [p for _, p in sets if len(p)]
    if not nonempty:
        return Image.new("L", (n, n), UNKNOWN)
    origin = np.asarray(nonempty[0][0, :2], dtype=np.float64)  # a voxel centre: anchors the lattice
    # The grid covers the crop's half-diagonal plus two cells; points beyond are clipped into
    # the border cells, which lie outside the crop and are never sampled.
    reach = cfg.size_m / np.sqrt(2.0) + 2.0 * vs
    lo = np.floor((bev.center_world - reach - origin) / vs + 0.5).astype(np.int64)
    m = int(np.ceil(2.0 * reach / vs)) + 2
    shift = 0.5 - origin / vs - lo  # grid index = floor(p / vs + shift)
    grid = np.zeros((m, m), np.uint8)  # [ix, iy] world-aligned, UNKNOWN everywhere
    flat = grid.ravel()
    for cls, pts in sets:
        if len(pts):
            ix = np.floor(pts[:, 0] * (1.0 / vs) + shift[0]).astype(np.intp)
            iy = np.floor(pts[:, 1] * (1.0 / vs) + shift[1]).astype(np.intp)
            np.clip(ix, 0, m - 1, out=ix)
            np.clip(iy, 0, m - 1, out=iy)
            ix *= m
            ix += iy
            flat[ix] = cls  # later sets win: obstacle > stairs > navigable
    return _warp_heading_up(grid, (bev.center_world - origin) / vs + 0.5 - lo, vs, bev, n)


def _warp_heading_up(
    grid: npt.NDArray[np.uint8], agent_cell: FloatArray, vs: float, bev: BevImage, n: int
) -> Image.Image:
    """Nearest-voxel lookup at every pixel centre: an inverse affine warp (Pillow, in C).

    `agent_cell` is the agent's continuous grid coordinate (cell i spans [i, i + 1)).
    Pixel centre (x, y) lies at base offset ((n/2 - y) res, (n/2 - x) res) from the agent;
    Pillow samples the input at floor(a (x + 0.5) + b (y + 0.5) + c), i.e. at pixel centres.
    """
    c, s, k, h = np.cos(bev.yaw), np.sin(bev.yaw), bev.resolution_m / vs, n / 2.0
    row = (k * s, -k * c, agent_cell[0] + k * (c * h - s * h))  # grid row: world x
    col = (-k * c, -k * s, agent_cell[1] + k * (s * h + c * h))  # grid column: world y
    return Image.fromarray(grid).transform(
        (n, n),
        Image.Transform.AFFINE,
        (*col, *row),
        resample=Image.Resampling.NEAREST,
        fillcolor=UNKNOWN,
    )


def _colorize(classes: Image.Image, style: PromptStyle) -> Image.Image:
    """A palette lookup of the raster classes, as an RGB Pillow image."""
    classes.putpalette([*style.unknown, *style.navigable, *style.stairs, *style.obstacle])
    return classes.convert("RGB")


def _draw_scale_bar(im: Image.Image, draw: ImageDraw.ImageDraw, n: int, cfg: BevConfig) -> None:
    """A `scale_bar_m` bar with its length written beside it, bottom left."""
    length = cfg.scale_bar_m / cfg.resolution_m
    x0, y = 12.0, n - 14.0
    draw.line([(x0, y), (x0 + length, y)], fill=cfg.style.ink, width=3)
    for x in (x0, x0 + length):
        draw.line([(x, y - 5), (x, y + 5)], fill=cfg.style.ink, width=2)
    text, size = f"{cfg.scale_bar_m:g} m", cfg.style.label_font_px
    box = place_label(text, x0 + length, y, 6, size, [], (n, n))
    draw_label(im, text, box, size, cfg.style)


# --- semantic channel -----------------------------------------------------------------


def _inside(uv: FloatArray, n: int) -> npt.NDArray[np.bool_]:
    return np.all((uv >= 0) & (uv < n), axis=-1)


def _draw_instances(
    im: Image.Image,
    draw: ImageDraw.ImageDraw,
    bev: BevImage,
    sem: SemanticLayer,
    cfg: BevConfig,
    taken: list[Box],
) -> None:
    """A class marker at each instance centre, then its label beside it."""
    shown = [
        i
        for i in sem.instances
        if i.n_points >= cfg.min_instance_points and (not cfg.same_floor_only or i.floor_index == bev.floor_index)
    ]
    if not shown:
        return
    uv = bev.world_to_pixel(np.stack([i.center for i in shown]))
    ok = _inside(uv, bev.image.shape[0])
    placed = [(inst, float(u), float(v)) for inst, k, (u, v) in zip(shown, ok, uv, strict=True) if k]
    r, size = cfg.style.marker_radius_px, cfg.style.label_font_px
    taken.extend((u - r, v - r, u + r, v + r) for _, u, v in placed)
    for inst, u, v in placed:
        draw_marker(draw, category_marker(inst.label), u, v, r)
    for inst, u, v in placed:
        text = inst.label.replace("_", " ")
        box = place_label(text, u, v, r + 3, size, taken, (im.width, im.height))
        draw_label(im, text, box, size, cfg.style)


# --- decision channel -----------------------------------------------------------------


def _draw_trajectory(draw: ImageDraw.ImageDraw, bev: BevImage, dec: DecisionLayer, cfg: BevConfig) -> None:
    """The last `trajectory_points` agent positions as a polyline."""
    n_keep = cfg.trajectory_points
    traj = np.asarray(dec.trajectory, dtype=np.float64).reshape(-1, 3)
    traj = traj[max(0, len(traj) - n_keep) :]
    traj = traj[np.all(np.isfinite(traj), axis=1)]
    if n_keep == 0 or len(traj) < 2:
        return
    uv = bev.world_to_pixel(traj)
    draw.line(
        [(float(u), float(v)) for u, v in uv],
        fill=cfg.style.history,
        width=cfg.style.trajectory_width_px,
        joint="curve",
    )


def _decision_boxes(bev: BevImage, dec: DecisionLayer, style: PromptStyle) -> list[Box]:
    """Pixel boxes the decision channel will cover, so object labels avoid them."""
    r = style.waypoint_radius_px
    boxes: list[Box] = [(u - r, v - r, u + r, v + r) for u, v in _pixels(bev, _waypoint_xyz(dec))]
    for k, (u, v) in enumerate(_pixels(bev, _endpoint_xyz(dec)), start=1):
        boxes.append(tag_box(f"P{k}", u, v, style.label_font_px))
    c, L = bev.image.shape[0] / 2.0, float(style.agent_length_px)
    boxes.append((c - 0.4 * L, c - 0.6 * L, c + 0.4 * L, c + 0.4 * L))
    return [b for b in boxes if not np.isnan(b[0])]


def _waypoint_xyz(dec: DecisionLayer) -> FloatArray:
    return np.array([w.position for w in dec.waypoints], dtype=np.float64).reshape(-1, 3)


def _endpoint_xyz(dec: DecisionLayer) -> FloatArray:
    pts = [np.asarray(p, dtype=np.float64).reshape(-1)[:3] for p in dec.subtask_endpoints]
    return np.array(pts, dtype=np.float64).reshape(-1, 3)


def _pixels(bev: BevImage, points_world: FloatArray) -> list[tuple[float, float]]:
    """Pixel coordinates of world points, NaN for those outside the image (keeps the order)."""
    uv = bev.world_to_pixel(points_world)
    uv[~_inside(uv, bev.image.shape[0])] = np.nan
    return [(float(u), float(v)) for u, v in uv]


def _draw_subtask_endpoints(im: Image.Image, bev: BevImage, dec: DecisionLayer, style: PromptStyle) -> None:
    """P1..Pk as white-on-blue tags at the subtask end points."""
    for k, (u, v) in enumerate(_pixels(bev, _endpoint_xyz(dec)), start=1):
        if not np.isnan(u):
            draw_tag(im, f"P{k}", u, v, style.label_font_px, style.history, style.halo)


def _draw_agent(draw: ImageDraw.ImageDraw, n: int, style: PromptStyle) -> None:
    """The agent: an arrow at the image centre pointing up (its heading)."""
    c, L = n / 2.0, float(style.agent_length_px)
    tri = [
        (c, c - 0.6 * L),
        (c + 0.4 * L, c + 0.4 * L),
        (c, c + 0.15 * L),
        (c - 0.4 * L, c + 0.4 * L),
    ]
    draw.polygon(tri, fill=style.history, outline=style.halo, width=2)


def _draw_waypoints(im: Image.Image, bev: BevImage, dec: DecisionLayer, style: PromptStyle) -> None:
    """Numbered waypoint circles: visited red, unvisited grey."""
    for wp, (u, v) in zip(dec.waypoints, _pixels(bev, _waypoint_xyz(dec)), strict=True):
        if not np.isnan(u):
            fill = style.visited if wp.visited else style.unvisited
            draw_badge(im, str(wp.id), u, v, style.waypoint_radius_px, fill, style)


# --- files ----------------------------------------------------------------------------


def encode_png(image: npt.NDArray[np.uint8], compress_level: int = 1) -> bytes:
    """PNG bytes of an H x W x 3 uint8 image (fast compression by default)."""
    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image)).save(buf, format="PNG", compress_level=compress_level)
    return buf.getvalue()


def save_png(image: npt.NDArray[np.uint8], path: str | Path) -> Path:
    """Write an H x W x 3 uint8 image as PNG (parent folders created); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(encode_png(image, compress_level=6))
    return path
