"""ObjectNav view points: navigable points near an object from which it is visible.

Candidates lie on a grid around the object's box (within `max_distance_m`
horizontally) and must be navigable on the object's storey. Visibility is a ray
test against the scene mesh (Open3D's Embree `RaycastingScene`): rays from eye
height to a few points inside the box; a view point sees the object when the first
hit of some ray is one of its faces, and its `iou` is the fraction of such rays.
Internal frame, metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from hsgm.datasets.dataset import ViewPoint
from hsgm.errors import NavMeshError
from hsgm.scenes.model import Scene
from hsgm.types import FloatArray


@dataclass(frozen=True)
class ViewPointConfig:
    """Where view points are looked for and how visibility is tested."""

    max_distance_m: float = 1.0  # horizontal distance from the object's box
    grid_m: float = 0.1  # candidate spacing (dense, as habitat's: success is within 0.1 m of one)
    eye_height_m: float = 1.2  # camera height above the floor (paper)
    snap_tolerance_m: float = 0.05  # a candidate must snap onto the navmesh within this (xy)
    max_view_points: int = 1000  # per object: every visible candidate, so that any spot in reach counts


class Visibility:
    """Ray tests against one scene's triangles (built once per scene)."""

    def __init__(self, scene: Scene) -> None:
        import open3d as o3d

        self._face_instance = np.asarray(scene.face_instance)
        self._rc: Any = o3d.t.geometry.RaycastingScene()
        self._rc.add_triangles(
            o3d.core.Tensor.from_numpy(np.ascontiguousarray(scene.vertices, dtype=np.float32)),
            o3d.core.Tensor.from_numpy(np.ascontiguousarray(scene.faces, dtype=np.uint32)),
        )

    def first_hit_instance(self, origins: FloatArray, targets: FloatArray) -> np.ndarray:
        """Instance id of the first surface along each origin -> target ray (-1 for none)."""
        import open3d as o3d

        d = targets - origins
        rays = np.concatenate([origins, d / np.linalg.norm(d, axis=1, keepdims=True)], axis=1)
        hit = self._rc.cast_rays(o3d.core.Tensor.from_numpy(rays.astype(np.float32)))
        prim = hit["primitive_ids"].numpy().astype(np.int64)
        ok = prim != int(self._rc.INVALID_ID)
        out = np.full(len(rays), -1, dtype=np.int64)
        out[ok] = self._face_instance[prim[ok]]
        return out


def box_targets(box: FloatArray) -> FloatArray:
    """Five points inside a box (2 x 3): its centre and four around it at mid height."""
    lo, hi = box[0], box[1]
    c = (lo + hi) / 2
    q = (hi - lo) / 4
    offsets = np.array([[0, 0, 0], [1, 1, 0], [1, -1, 0], [-1, 1, 0], [-1, -1, 0]], dtype=np.float64)
    return np.asarray(c + offsets * q)


def candidates(box: FloatArray, floor_z: float, cfg: ViewPointConfig) -> FloatArray:
    """Grid points (M x 3, at `floor_z`) within `max_distance_m` of the box but outside it."""
    lo, hi = box[0, :2] - cfg.max_distance_m, box[1, :2] + cfg.max_distance_m
    xs = np.arange(lo[0], hi[0] + 1e-9, cfg.grid_m)
    ys = np.arange(lo[1], hi[1] + 1e-9, cfg.grid_m)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    gap = np.maximum(np.maximum(box[0, :2] - pts, pts - box[1, :2]), 0.0)
    dist = np.linalg.norm(gap, axis=1)
    keep = (dist > 0) & (dist <= cfg.max_distance_m)
    return np.column_stack([pts[keep], np.full(int(keep.sum()), floor_z)])


def view_points(
    navmesh: Any,
    vis: Visibility,
    instance_id: int,
    box: FloatArray,
    floor_z: float,
    cfg: ViewPointConfig = ViewPointConfig(),
) -> tuple[ViewPoint, ...]:
    """View points of one object (box 2 x 3) standing on the floor at height `floor_z`."""
    navigable = _navigable(navmesh, candidates(box, floor_z, cfg), floor_z, cfg)
    if len(navigable):
        gap = np.maximum(np.maximum(box[0, :2] - navigable[:, :2], navigable[:, :2] - box[1, :2]), 0.0)
        navigable = navigable[np.linalg.norm(gap, axis=1) <= cfg.max_distance_m]
    if len(navigable) == 0:
        return ()
    targets = box_targets(box)
    eyes = navigable + np.array([0.0, 0.0, cfg.eye_height_m])
    origins = np.repeat(eyes, len(targets), axis=0)
    ends = np.tile(targets, (len(eyes), 1))
    seen = (vis.first_hit_instance(origins, ends) == instance_id).reshape(len(eyes), len(targets))
    iou = seen.mean(axis=1)
    order = [k for k in np.argsort(-iou, kind="stable") if iou[k] > 0][: cfg.max_view_points]
    centre = (box[0] + box[1]) / 2
    out = []
    for k in sorted(order):
        p = navigable[k]
        yaw = math.atan2(centre[1] - p[1], centre[0] - p[0])
        out.append(ViewPoint(p, yaw, float(iou[k])))
    return tuple(out)


def _navigable(navmesh: Any, pts: FloatArray, floor_z: float, cfg: ViewPointConfig) -> FloatArray:
    """Candidates that snap onto the navmesh in place, on this storey; snapped positions."""
    out = []
    for p in pts:
        try:
            s = np.asarray(navmesh.snap_point(p), dtype=np.float64)
        except NavMeshError:
            continue
        if np.linalg.norm(s[:2] - p[:2]) <= cfg.snap_tolerance_m and abs(s[2] - floor_z) < 0.3:
            out.append(s)
    return np.array(out).reshape(-1, 3)
