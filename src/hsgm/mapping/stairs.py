"""Stairs: tilted surface normals, clustered, then added to the navigable set (paper Sec. 3.2).

Normals are estimated per pixel from the depth image (`normal_z_world`: the cross
product of the back-projected neighbours `normal_offset_px` strided pixels away).
Points with n_z in the paper's band [0.2, 0.7] -- the nosings and risers of steps,
but also any other crease -- are kept per voxel. `stair_cells` then turns them into
staircases: clustering on 0.2 m cells as the authors' code does (the paper uses
DBSCAN), plus the checks that tell a flight from furniture and wall edges: the
tilted voxels must sit under treads, follow an inclined plane of stair-like slope,
and the flight must start (or end) at the floor.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from hsgm.mapping.columns import NO_MAX
from hsgm.mapping.config import StairConfig
from hsgm.types import FloatArray

BoolGrid = npt.NDArray[np.bool_]


def normal_z_world(
    points_cam: npt.NDArray[np.float32],
    depth: npt.NDArray[np.float32],
    R_world_cam: npt.NDArray[np.floating],
    cfg: StairConfig,
) -> npt.NDArray[np.float32]:
    """World n_z (H, W) of the unit surface normal facing the camera; NaN where unknown.

    `points_cam` (3, H, W) are the back-projected pixels in the optical frame as
    x / y / z planes and `depth` (H, W) their z-depth (0 = none). The normal at a
    pixel is the cross product of the differences of its horizontal and vertical
    neighbours `normal_offset_px` away; pixels with a neighbour missing or across a
    relative depth jump above `max_depth_jump` (an occlusion edge) get NaN.
    """
    o = cfg.normal_offset_px
    out = np.full(depth.shape, np.nan, dtype=np.float32)
    if depth.shape[0] <= 2 * o or depth.shape[1] <= 2 * o:
        return out
    p = points_cam
    ax, ay, az = p[:, o:-o, 2 * o :] - p[:, o:-o, : -2 * o]
    bx, by, bz = p[:, 2 * o :, o:-o] - p[:, : -2 * o, o:-o]
    cx = ay * bz - az * by
    cy = az * bx - ax * bz
    cz = ax * by - ay * bx
    px, py, pz = p[:, o:-o, o:-o]
    r = np.asarray(R_world_cam, dtype=np.float32)[2]
    nz = r[0] * cx + r[1] * cy + r[2] * cz
    facing_away = cx * px + cy * py + cz * pz > 0
    np.negative(nz, out=nz, where=facing_away)
    norm = np.sqrt(cx * cx + cy * cy + cz * cz)
    dc = depth[o:-o, o:-o]
    tol = cfg.max_depth_jump * dc
    ok = (dc > 0) & (norm > 0)
    for nb in (depth[o:-o, 2 * o :], depth[o:-o, : -2 * o], depth[2 * o :, o:-o], depth[: -2 * o, o:-o]):
        ok &= (nb > 0) & (np.abs(nb - dc) <= tol)
    with np.errstate(invalid="ignore", divide="ignore"):
        out[o:-o, o:-o] = np.where(ok, nz / norm, np.nan)
    return out


def stair_cells(
    tilt_ijk: npt.NDArray[np.int64],
    up_top: npt.NDArray[np.int16],
    block: int,
    voxel_size: float,
    cfg: StairConfig,
) -> BoolGrid:
    """Columns of the grid (shape of `up_top`, multiples of `block`) inside a staircase.

    `tilt_ijk` (N, 3) are the tilted-normal voxels: column indices relative to the
    grid origin and the height index relative to the floor voxel; `up_top` is the
    per-column height index of the highest up-facing voxel (NO_MAX: none).

    1. A tilted voxel counts only when an up-facing surface lies at most
       `max_riser_m` above it in its column (a nosing or riser under its tread,
       not the edge of a window frame).
    2. Clusters are connected components of `block`-column cells holding them
       (cells one empty cell apart are connected: a flight seen in parts).
    3. Per cluster a plane z = a x + b y + c is fitted robustly (trimmed least
       squares, final tolerance `plane_tolerance_m`): step edges along a flight lie
       near such an inclined plane.
    4. A cluster is a staircase when its inliers number at least `min_voxels` and
       `min_inlier_share` of it, the slope lies in [min_slope, max_slope], the
       inliers' heights span at least `min_height_span_m` with no gap above
       `max_step_gap_m` (a sofa's seat 0.45 m above its base is no step), and at
       least `min_tread_share` of the up-facing tops of its columns lie on the
       plane too (treads do), one of those treads within `max_riser_m` of the
       floor (a flight starts or ends at the floor; a bed's mattress at 0.55 m
       is no first step).

    The staircase columns are those of the cells holding inliers.
    """
    shape = up_top.shape
    empty = np.zeros(shape, dtype=bool)
    top = up_top[tilt_ijk[:, 0], tilt_ijk[:, 1]].astype(np.int64)
    below = top - tilt_ijk[:, 2]
    tilt_ijk = tilt_ijk[(top != NO_MAX) & (below >= -1) & (below <= round(cfg.max_riser_m / voxel_size))]
    if not len(tilt_ijk):
        return empty
    ch, cw = shape[0] // block, shape[1] // block
    cell = (tilt_ijk[:, 0] // block) * cw + tilt_ijk[:, 1] // block
    occupied = np.bincount(cell, minlength=ch * cw).reshape(ch, cw) > 0
    near = ndimage.binary_dilation(occupied, np.ones((3, 3), bool))  # bridge one empty cell
    labels, n = ndimage.label(near, np.ones((3, 3), bool))
    labels *= occupied
    lab = labels.reshape(-1)[cell]
    xyz = (tilt_ijk.astype(np.float64) + 0.5) * voxel_size
    inl = np.ones(len(lab), dtype=bool)
    for tol in (4 * cfg.plane_tolerance_m, 2 * cfg.plane_tolerance_m, cfg.plane_tolerance_m):
        coef = _fit_planes(xyz, lab, n + 1, inl)
        inl = np.abs(xyz[:, 2] - _plane_z(coef, lab, xyz)) <= tol
    n_in = np.bincount(lab, weights=inl, minlength=n + 1)
    keep = (n_in >= cfg.min_voxels) & (n_in >= cfg.min_inlier_share * np.bincount(lab, minlength=n + 1))
    slope = np.hypot(coef[:, 0], coef[:, 1])
    keep &= (slope >= cfg.min_slope) & (slope <= cfg.max_slope)
    span, gap = _span_and_gap(lab[inl], tilt_ijk[inl, 2], n + 1)
    keep &= (span * voxel_size >= cfg.min_height_span_m) & (gap * voxel_size <= cfg.max_step_gap_m)
    share, first_step = _treads(up_top, labels, block, coef, voxel_size, cfg)
    keep &= (share >= cfg.min_tread_share) & (first_step <= cfg.max_riser_m)
    keep[0] = False
    cells = np.zeros(ch * cw, dtype=bool)
    cells[cell[inl & keep[lab]]] = True
    return np.repeat(np.repeat(cells.reshape(ch, cw), block, axis=0), block, axis=1)


def _fit_planes(
    xyz: npt.NDArray[np.float64], lab: npt.NDArray[np.int64], n: int, use: npt.NDArray[np.bool_]
) -> FloatArray:
    """Per label, least-squares plane z = a x + b y + c over the used points: (n, 3) [a, b, c]."""
    w = use.astype(np.float64)
    cnt = np.maximum(np.bincount(lab, weights=w, minlength=n), 1e-9)
    mean = np.stack([np.bincount(lab, weights=w * xyz[:, d], minlength=n) / cnt for d in range(3)], axis=-1)
    c = xyz - mean[lab]

    def s(v: FloatArray) -> FloatArray:
        return np.bincount(lab, weights=w * v, minlength=n).astype(np.float64)

    x, y, z = c[:, 0], c[:, 1], c[:, 2]
    A = np.stack([np.stack([s(x * x), s(x * y)], -1), np.stack([s(x * y), s(y * y)], -1)], -2)
    A += np.eye(2) * 1e-9
    ab = np.linalg.solve(A, np.stack([s(x * z), s(y * z)], -1)[..., None])[..., 0]
    return np.column_stack([ab, mean[:, 2] - ab[:, 0] * mean[:, 0] - ab[:, 1] * mean[:, 1]])


def _plane_z(coef: FloatArray, lab: npt.NDArray[np.int64], xy: FloatArray) -> FloatArray:
    return np.asarray(coef[lab, 0] * xy[:, 0] + coef[lab, 1] * xy[:, 1] + coef[lab, 2])


def _span_and_gap(
    lab: npt.NDArray[np.int64], k: npt.NDArray[np.int64], n: int
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Per label: height span and largest gap between occupied heights (voxel units)."""
    span = np.zeros(n, dtype=np.int64)
    gap = np.zeros(n, dtype=np.int64)
    if not len(k):
        return span, gap
    k = k - k.min()
    levels = np.unique(lab * (int(k.max()) + 1) + k)
    lab_u, k_u = np.divmod(levels, int(k.max()) + 1)
    first = np.r_[True, lab_u[1:] != lab_u[:-1]]
    last = np.r_[lab_u[1:] != lab_u[:-1], True]
    span[lab_u[last]] = k_u[last] - k_u[first]
    step = np.diff(k_u, prepend=0)
    np.maximum.at(gap, lab_u[~first], step[~first])
    return span, gap


def _treads(
    up_top: npt.NDArray[np.int16],
    labels: npt.NDArray[np.int32],
    block: int,
    coef: FloatArray,
    voxel_size: float,
    cfg: StairConfig,
) -> tuple[FloatArray, FloatArray]:
    """Per label: share of its columns' up-facing tops (off the floor) lying on its plane, and
    the height above (or below) the floor of the lowest (highest) such tread: the first step."""
    n = len(coef)
    col_lab = np.repeat(np.repeat(labels, block, axis=0), block, axis=1)
    i, j = np.nonzero((col_lab > 0) & (up_top != NO_MAX))
    lab = col_lab[i, j].astype(np.int64)
    z = (up_top[i, j].astype(np.float64) + 0.5) * voxel_size
    raised = np.abs(z) >= cfg.floor_junction_m
    lab, z = lab[raised], z[raised]
    xy = (np.column_stack([i[raised], j[raised]]).astype(np.float64) + 0.5) * voxel_size
    on = np.abs(z - _plane_z(coef, lab, xy)) <= cfg.plane_tolerance_m
    share = np.bincount(lab, weights=on, minlength=n) / np.maximum(np.bincount(lab, minlength=n), 1)
    nearest = np.full(n, np.inf)
    np.minimum.at(nearest, lab[on], np.abs(z[on]))
    return share, nearest
