"""Front-view visual prompt: local waypoint ids projected into the front image, plus turn markers.

Waypoints are world points (internal z-up frame, m) projected with the camera's
optical frame (x right, y down, z forward; pixel centres at (u + 0.5, v + 0.5)).
Circles shrink with distance; waypoints behind the camera, off the image or hidden
behind nearer surfaces (projected z-depth beyond the depth image plus a tolerance)
are dropped. The turn actions LEFT / RIGHT / AROUND are drawn as L / R / B tags at
the left, right and bottom edges.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from PIL import Image

from hsgm.errors import ConfigError, PerceptionError
from hsgm.geometry.camera import project_points
from hsgm.mapping.layers import Waypoint
from hsgm.mapping.markers import PromptStyle, draw_badge, draw_tag
from hsgm.types import CameraSpec, FloatArray, View


@dataclass(frozen=True)
class OverlayConfig:
    """Front-view overlay settings (sizes in px, distances in m)."""

    radius_px_at_1m: float = 36.0  # circle radius of a waypoint 1 m from the camera (~ 1 / distance)
    min_radius_px: float = 11.0  # far waypoints are never smaller than this
    max_radius_px: float = 28.0  # near waypoints are never larger than this
    min_depth_m: float = 0.1  # waypoints nearer than this along the optical axis are dropped
    occlusion_tolerance_m: float = 0.3  # visible if z-depth <= depth image + this
    turn_markers: bool = True  # draw the L / R / B turn tags
    turn_labels: tuple[str, str, str] = ("L", "R", "B")  # LEFT, RIGHT, AROUND
    turn_font_px: int = 22  # text height of the turn tags
    style: PromptStyle = field(default_factory=PromptStyle)

    def validate(self) -> None:
        if not 0 < self.min_radius_px <= self.max_radius_px or self.radius_px_at_1m <= 0:
            raise ConfigError(
                "OverlayConfig: need 0 < min_radius_px <= max_radius_px and radius_px_at_1m > 0, "
                f"got {self.min_radius_px}, {self.max_radius_px}, {self.radius_px_at_1m}."
            )
        if self.occlusion_tolerance_m < 0 or self.min_depth_m <= 0:
            raise ConfigError("OverlayConfig: occlusion_tolerance_m >= 0 and min_depth_m > 0.")


@dataclass(frozen=True)
class ProjectedWaypoint:
    """A waypoint as drawn in the front view."""

    waypoint: Waypoint
    u: float  # pixel column (continuous)
    v: float  # pixel row (continuous)
    depth_m: float  # z-depth in the camera
    radius_px: float


def project_waypoints(
    waypoints: Sequence[Waypoint],
    T_world_camera: FloatArray,
    camera_spec: CameraSpec,
    depth: npt.NDArray[np.floating] | None = None,
    config: OverlayConfig | None = None,
) -> list[ProjectedWaypoint]:
    """The waypoints visible in the image, far to near (the drawing order)."""
    cfg = config or OverlayConfig()
    if not waypoints:
        return []
    pts = np.array([w.position for w in waypoints], dtype=np.float64).reshape(-1, 3)
    uv, z = project_points(pts, T_world_camera, camera_spec)
    h, w = camera_spec.height, camera_spec.width
    with np.errstate(invalid="ignore"):
        ok = (z >= cfg.min_depth_m) & np.all(np.isfinite(uv), axis=1)
        ok &= (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
    if depth is not None:
        ok &= _not_occluded(uv, z, ok, depth, cfg.occlusion_tolerance_m)
    dist = np.linalg.norm(pts - T_world_camera[:3, 3], axis=1)
    radius = np.clip(cfg.radius_px_at_1m / np.maximum(dist, 1e-6), cfg.min_radius_px, cfg.max_radius_px)
    idx = np.flatnonzero(ok)
    order: list[int] = idx[np.argsort(-z[idx], kind="stable")].tolist()
    return [
        ProjectedWaypoint(waypoints[i], float(uv[i, 0]), float(uv[i, 1]), float(z[i]), float(radius[i])) for i in order
    ]


def _not_occluded(
    uv: FloatArray,
    z: FloatArray,
    ok: npt.NDArray[np.bool_],
    depth: npt.NDArray[np.floating],
    tol: float,
) -> npt.NDArray[np.bool_]:
    """True where the depth at the projected pixel is 0 (no return) or not nearer than z - tol."""
    visible = np.zeros(len(z), dtype=bool)
    idx = np.flatnonzero(ok)
    cols = np.floor(uv[idx, 0]).astype(np.intp)
    rows = np.floor(uv[idx, 1]).astype(np.intp)
    d = np.asarray(depth)[rows, cols]
    visible[idx] = (d <= 0) | (z[idx] <= d + tol)
    return visible


def draw_front_overlay(
    rgb: npt.NDArray[np.uint8],
    view_T_world_camera: FloatArray,
    camera_spec: CameraSpec,
    waypoints: Sequence[Waypoint],
    depth: npt.NDArray[np.floating] | None = None,
    config: OverlayConfig | None = None,
) -> npt.NDArray[np.uint8]:
    """The front image (H x W x 3 uint8) with waypoint ids and L / R / B turn tags drawn on a copy.

    `view_T_world_camera` is the view's optical frame in the world (4 x 4); `depth`
    (H x W, z-depth m, 0 = no return) enables the occlusion test.
    """
    cfg = config or OverlayConfig()
    cfg.validate()
    _check_images(rgb, depth, camera_spec)
    im = Image.fromarray(np.ascontiguousarray(rgb))
    if cfg.turn_markers:
        _draw_turn_markers(im, cfg)
    style = cfg.style
    for p in project_waypoints(waypoints, view_T_world_camera, camera_spec, depth, cfg):
        fill = style.visited if p.waypoint.visited else style.unvisited
        draw_badge(im, str(p.waypoint.id), p.u, p.v, p.radius_px, fill, style)
    return np.asarray(im)


def overlay_view(
    view: View, waypoints: Sequence[Waypoint], config: OverlayConfig | None = None
) -> npt.NDArray[np.uint8]:
    """`draw_front_overlay` on a rendered / observed view (its rgb, depth, pose and camera)."""
    depth = view.depth if view.depth is not None and view.depth.size else None
    return draw_front_overlay(view.rgb, view.T_world_camera, view.camera, waypoints, depth, config)


def _check_images(rgb: npt.NDArray[np.uint8], depth: npt.NDArray[np.floating] | None, spec: CameraSpec) -> None:
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise PerceptionError(
            f"front overlay: camera '{spec.name}' image must be H x W x 3 uint8, "
            f"got shape {rgb.shape} dtype {rgb.dtype}."
        )
    if rgb.shape[:2] != (spec.height, spec.width):
        raise PerceptionError(
            f"front overlay: camera '{spec.name}' image is {rgb.shape[1]}x{rgb.shape[0]} but its "
            f"CameraSpec says {spec.width}x{spec.height}: pass the spec it was rendered with."
        )
    if depth is not None and depth.shape != rgb.shape[:2]:
        raise PerceptionError(f"front overlay: camera '{spec.name}' depth is {depth.shape}, rgb is {rgb.shape[:2]}.")


def _draw_turn_markers(im: Image.Image, cfg: OverlayConfig) -> None:
    """L at the left edge, R at the right edge (mid height), B at the bottom centre."""
    w, h = im.size
    half = cfg.turn_font_px * 0.75
    left, right, back = cfg.turn_labels
    spots = ((left, half + 2, h / 2.0), (right, w - half - 2, h / 2.0), (back, w / 2.0, h - half - 2))
    for text, u, v in spots:
        draw_tag(im, text, u, v, cfg.turn_font_px, cfg.style.turn_marker, cfg.style.halo)
