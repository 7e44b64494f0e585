"""Which map points the current views see: projected into the image and not behind the depth."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from hsgm.geometry.camera import project_points
from hsgm.types import FloatArray, View


def points_seen_in_view(points: FloatArray, view: View, tolerance_m: float = 0.15, max_range_m: float = 6.0) -> FloatArray:
    """The points (N, 3) that project inside `view` in front of its depth (+ tolerance), within range.

    A pixel with no return (depth 0) sees anything in range along its ray.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(pts) == 0:
        return pts
    cam = view.camera
    uv, z = project_points(pts, view.T_world_camera, cam)
    ok = (z > 0.05) & (z < max_range_m)
    u = np.floor(uv[:, 0]).astype(np.int64)
    v = np.floor(uv[:, 1]).astype(np.int64)
    ok &= (u >= 0) & (u < cam.width) & (v >= 0) & (v < cam.height)
    idx = np.nonzero(ok)[0]
    d = view.depth[v[idx], u[idx]]
    visible = (d <= 0) | (z[idx] <= d + tolerance_m)
    return pts[idx[visible]]


def nav_points_in_views(nav_points: FloatArray, views: Iterable[View], agent_xyz: FloatArray,
                        radius_m: float = 3.5) -> FloatArray:
    """Navigable points within `radius_m` (xy) of the agent that any of `views` sees (N, 3).

    The crop comes first: local waypoints lie at most 3 m from the agent, and
    projecting the whole map into every view would cost more than the rest of WG.
    """
    pts = np.asarray(nav_points, dtype=np.float64).reshape(-1, 3)
    near = pts[np.sum((pts[:, :2] - np.asarray(agent_xyz)[:2]) ** 2, axis=1) <= radius_m**2]
    seen = [points_seen_in_view(near, v) for v in views]
    return np.concatenate(seen) if seen else np.zeros((0, 3))
