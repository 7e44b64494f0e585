"""Stairs: tilted surface normals, clustered, then added to the navigable set (paper Sec. 3.2).

Normals are estimated per pixel from the depth image (`normal_z_world`: the cross
product of the back-projected neighbours `normal_offset_px` strided pixels away).
Points with n_z in the paper's band [0.2, 0.7] -- the nosings and risers of steps,
but also any other crease -- are kept per voxel. `stair_cells` then turns them into
staircases: clustering on 0.2 m cells as the authors' code does (the paper uses
DBSCAN), plus the checks that tell a flight from furniture and wall edges: the
tilted voxels must sit under treads, follow an inclined plane of stair-like slope,
and the flight must start (or end) at the floor. A confirmed flight then grows over
its treads and onto the landing at its far end (another floor's surface), so that
the map of the floor the agent is on leads all the way down (or up) the flight.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from hsgm.mapping.columns import NO_MAX
from hsgm.mapping.config import StairConfig
from hsgm.types import FloatArray

BoolGrid = npt.NDArray[np.bool_]
_SQUARE = np.ones((3, 3), dtype=bool)
_HOLE_CLOSING = 2  # growth bridges holes of unseen columns up to ~2 x this wide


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
    confirmed: BoolGrid | None = None,
) -> BoolGrid:
    """Columns of the grid (shape of `up_top`, multiples of `block`) inside a staircase.

    `tilt_ijk` (N, 3) are the tilted-normal voxels: column indices relative to the
    grid origin and the height index relative to the floor voxel; `up_top` is the
    per-column height index of the highest up-facing voxel (NO_MAX: none).

    1. A tilted voxel counts only when an up-facing surface lies at most
       `max_riser_m` above it in its column (a nosing or riser under its tread,
       not the edge of a window frame).
    2. Clusters are connected components of `block`-voxel cubes holding them
       (cubes one empty cube apart are connected: a flight seen in parts); a
       plan cell belongs to the cluster holding most of its voxels.
    3. Per cluster a plane z = a x + b y + c is fitted robustly (trimmed least
       squares, final tolerance `plane_tolerance_m`): step edges along a flight lie
       near such an inclined plane.
    4. A cluster is a staircase when its inliers number at least `min_voxels` and
       `min_inlier_share` of it, the slope lies in [min_slope, max_slope], the
       inliers' heights span at least `min_height_span_m` with no gap above
       `max_step_gap_m` (a sofa's seat 0.45 m above its base is no step), and at
       least `min_tread_share` of the up-facing tops of its columns lie on the
       plane too (treads do), one of its treads within `max_riser_m` of the
       floor (a flight starts or ends at the floor; a bed's mattress at 0.55 m
       is no first step). Its treads are the on-plane tops of its cells, their
       one-cell border, and the on-plane tops connected to those within
       `tread_reach_m` (unseen columns bridged): looking down a flight one sees
       treads but not risers, so the treads next to the floor hold no tilted voxel.

    The staircase columns are those of the cells holding inliers, the flight's
    treads, and its landing: the columns level (within `max_riser_m`) with its
    far-end tread (the one farthest in height from this floor) reached from the
    flight within `landing_reach_m`. The landing lies on another floor, metres
    off this floor's surface, and is what lets the waypoint graph go down (or up)
    the whole flight and off it; the floor switch then happens there.

    Hysteresis (`confirmed`: the previous result, same shape): a flight seen from
    a new place can miss a nosing or two (a height gap) or show a tread off the
    plane for a step, and a staircase must not blink out of the map. A cluster
    holding a confirmed column needs only the plane tests (count, inlier share,
    slope) and the ladder test; confirmed columns stay stair unless their cluster
    fails those. The ladder test (`_ladder_reach`: tread levels climbing from the
    floor by at most a riser each, for `min_height_span_m`) holds for every flight
    and rejects what hysteresis alone would keep: a sofa's seat and back, a table
    and its chairs, once a view made them look like a flight.
    """
    shape = up_top.shape
    nothing_new = np.zeros(shape, dtype=bool) if confirmed is None else confirmed.copy()
    top = up_top[tilt_ijk[:, 0], tilt_ijk[:, 1]].astype(np.int64)
    below = top - tilt_ijk[:, 2]
    tilt_ijk = tilt_ijk[(top != NO_MAX) & (below >= -1) & (below <= round(cfg.max_riser_m / voxel_size))]
    if not len(tilt_ijk):
        return nothing_new
    ch, cw = shape[0] // block, shape[1] // block
    cell = (tilt_ijk[:, 0] // block) * cw + tilt_ijk[:, 1] // block
    lab, n, labels = _clusters(tilt_ijk, ch, cw, block)
    xyz = (tilt_ijk.astype(np.float64) + 0.5) * voxel_size
    inl = np.ones(len(lab), dtype=bool)
    for tol in (4 * cfg.plane_tolerance_m, 2 * cfg.plane_tolerance_m, cfg.plane_tolerance_m):
        coef = _fit_planes(xyz, lab, n + 1, inl)
        inl = np.abs(xyz[:, 2] - _plane_z(coef, lab, xyz)) <= tol
    n_in = np.bincount(lab, weights=inl, minlength=n + 1)
    keep = (n_in >= cfg.min_voxels) & (n_in >= cfg.min_inlier_share * np.bincount(lab, minlength=n + 1))
    slope = np.hypot(coef[:, 0], coef[:, 1])
    keep &= (slope >= cfg.min_slope) & (slope <= cfg.max_slope)
    plane_ok = keep.copy()
    span, gap = _span_and_gap(lab[inl], tilt_ijk[inl, 2], n + 1)
    keep &= (span * voxel_size >= cfg.min_height_span_m) & (gap * voxel_size <= cfg.max_step_gap_m)
    keep &= _tread_share(up_top, labels, block, coef, voxel_size, cfg) >= cfg.min_tread_share
    held = np.zeros(n + 1, dtype=bool)
    if confirmed is not None:
        old_cells = confirmed.reshape(ch, block, cw, block).any(axis=(1, 3))
        held = (np.bincount(labels[old_cells], minlength=n + 1) > 0) & plane_ok
    held[0] = keep[0] = False
    keep, climbs, win, part = _flights(up_top, tilt_ijk, labels, block, keep, held, coef, voxel_size, cfg, confirmed)
    cells = np.zeros(ch * cw, dtype=bool)
    cells[cell[inl & keep[lab]]] = True
    columns = _to_columns(cells.reshape(ch, cw), block)
    if win is not None:
        columns[win] |= part
    if confirmed is not None:  # hysteresis: only a failed plane or ladder test removes a confirmed column
        columns |= confirmed & _to_columns(_not_contradicted(labels, plane_ok & climbs), block)
    return columns


def _not_contradicted(labels: npt.NDArray[np.int64], plane_ok: npt.NDArray[np.bool_]) -> BoolGrid:
    """Cells whose cluster passes the plane tests; a cell without tilted voxels counts as its
    neighbours do (passing if one passes, or if none holds tilted voxels)."""
    held = labels > 0
    ok = held & plane_ok[labels]
    free = ndimage.binary_dilation(ok, _SQUARE) | ~ndimage.binary_dilation(held, _SQUARE)
    return np.where(held, ok, free)


def _clusters(
    tilt_ijk: npt.NDArray[np.int64], ch: int, cw: int, block: int
) -> tuple[npt.NDArray[np.int64], int, npt.NDArray[np.int64]]:
    """Connected components of the occupied `block`-voxel cubes (26-connected, one empty cube
    bridged): per voxel label, number of labels, and per 2D cell its most frequent label.

    Cubes, not columns: a railing 0.9 m above a flight's edge shares its cells in plan
    but not in height, and must not join (and spoil) the flight's plane fit. Voxels
    below the floor surface and above it are never joined either: a flight going down
    from this floor lies below it, the railing around its opening above it.
    """
    ci, cj, ck = tilt_ijk[:, 0] // block, tilt_ijk[:, 1] // block, tilt_ijk[:, 2] // block
    ck = ck - 3 * (tilt_ijk[:, 2] < 0)  # two empty layers: below-floor and above-floor never join
    lo = np.array([ci.min(), cj.min(), ck.min()]) - 1  # crop to the occupied box plus a margin
    ii, jj, kk = ci - lo[0], cj - lo[1], ck - lo[2]
    occupied = np.zeros((int(ii.max()) + 2, int(jj.max()) + 2, int(kk.max()) + 2), dtype=bool)
    occupied[ii, jj, kk] = True
    near = ndimage.binary_dilation(occupied, np.ones((3, 3, 3), bool))
    labels3, n = ndimage.label(near, np.ones((3, 3, 3), bool))
    lab = labels3[ii, jj, kk].astype(np.int64)
    pairs, counts = np.unique((ci * cw + cj) * (n + 1) + lab, return_counts=True)
    cells, labs = np.divmod(pairs, n + 1)
    order = np.lexsort((-counts, cells))
    first = order[np.r_[True, cells[order][1:] != cells[order][:-1]]]
    labels = np.zeros(ch * cw, dtype=np.int64)
    labels[cells[first]] = labs[first]
    return lab, int(n), labels.reshape(ch, cw)


def _to_columns(cells: np.ndarray, block: int) -> np.ndarray:
    """A per-cell array expanded to the columns of the cells (`block` x `block` each)."""
    return np.repeat(np.repeat(cells, block, axis=0), block, axis=1)


def _flights(
    up_top: npt.NDArray[np.int16],
    tilt_ijk: npt.NDArray[np.int64],
    labels: npt.NDArray[np.int64],
    block: int,
    keep: npt.NDArray[np.bool_],
    held: npt.NDArray[np.bool_],
    coef: FloatArray,
    voxel_size: float,
    cfg: StairConfig,
    confirmed: BoolGrid | None = None,
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_], tuple[slice, slice] | None, BoolGrid]:
    """The first-step and ladder tests on each candidate's treads, then its treads and landing.

    `keep`: clusters passing every other test; `held`: clusters kept by hysteresis.
    Returns the final keep per label, whether each label's treads climb from the floor
    (`_climbs`; True for non-candidates, which are not tested), and the columns of the
    kept flights' treads and landings as a mask over a window of the grid (None: no
    candidate). All of it works on the window around the candidates' cells, padded by
    both reaches.
    """
    cand = np.where((keep | held)[labels], labels, 0)
    if not cand.any():
        return np.zeros_like(keep), np.ones_like(keep), None, np.zeros((0, 0), dtype=bool)
    pad = int(np.ceil((cfg.tread_reach_m + cfg.landing_reach_m) / (block * voxel_size))) + 1
    rows, cols = np.flatnonzero(cand.any(axis=1)), np.flatnonzero(cand.any(axis=0))
    ch, cw = cand.shape
    cr = slice(max(int(rows[0]) - pad, 0), min(int(rows[-1]) + pad + 1, ch))
    cc = slice(max(int(cols[0]) - pad, 0), min(int(cols[-1]) + pad + 1, cw))
    win = (slice(cr.start * block, cr.stop * block), slice(cc.start * block, cc.stop * block))
    up = up_top[win]
    origin = (win[0].start, win[1].start)
    treads = _flight_treads(up, cand[cr, cc], block, coef, origin, voxel_size, cfg)
    keep = (keep & (_first_step(up, treads, len(keep), voxel_size, cfg) <= cfg.max_riser_m)) | held
    climbs = _climbs(up, treads, None if confirmed is None else confirmed[win], len(keep), voxel_size, cfg)
    climbs |= ~(keep | held)  # only candidates are tested
    keep &= climbs
    flight = np.where(keep[treads], treads, 0)
    risers = np.zeros(up.shape, dtype=bool)
    ti, tj = tilt_ijk[:, 0] - origin[0], tilt_ijk[:, 1] - origin[1]
    inside = (ti >= 0) & (ti < up.shape[0]) & (tj >= 0) & (tj < up.shape[1])
    risers[ti[inside], tj[inside]] = True
    return keep, climbs, win, (flight > 0) | _landings(up, flight, risers, voxel_size, cfg)


def _flight_treads(
    up_top: npt.NDArray[np.int16],
    cand: npt.NDArray[np.int64],
    block: int,
    coef: FloatArray,
    origin: tuple[int, int],
    voxel_size: float,
    cfg: StairConfig,
) -> npt.NDArray[np.int64]:
    """Per column, the label of the candidate flight whose plane its up-facing top lies on.

    `up_top` and `cand` (per cell: the candidate's label, 0 none) cover a window of the
    grid whose first column is `origin`. Seeds are the columns of a flight's cells and
    their one-cell border (the middle of a tread deeper than a cell has no tilted voxel,
    yet it is part of the flight); from there the flight grows over connected on-plane
    tops for `tread_reach_m`: seen from above, a flight going down shows its treads but
    hides its risers, so the treads nearest the floor hold no tilted voxel at all.
    """
    near = np.where(cand > 0, cand, ndimage.maximum_filter(cand, size=3, mode="constant"))
    seed = _to_columns(near, block)

    def on_plane(box: tuple[slice, slice], label: int) -> BoolGrid:
        top = up_top[box]
        ii, jj = np.ogrid[box[0], box[1]]
        a, b, c = coef[label]
        x, y = (ii + origin[0] + 0.5) * voxel_size, (jj + origin[1] + 0.5) * voxel_size
        plane = a * x + b * y + c
        return np.asarray((top != NO_MAX) & (np.abs((top + 0.5) * voxel_size - plane) <= cfg.plane_tolerance_m))

    return _grow(seed, on_plane, round(cfg.tread_reach_m / voxel_size), up_top == NO_MAX, seeds_must_pass=True)


def _on_plane(
    up_top: npt.NDArray[np.int16],
    i: npt.NDArray[np.int64],
    j: npt.NDArray[np.int64],
    lab: npt.NDArray[np.int64],
    coef: FloatArray,
    voxel_size: float,
    cfg: StairConfig,
) -> npt.NDArray[np.bool_]:
    """Whether the up-facing tops of columns (i, j) lie on the planes of flights `lab`."""
    top = up_top[i, j]
    z = (top.astype(np.float64) + 0.5) * voxel_size
    xy = (np.column_stack([i, j]).astype(np.float64) + 0.5) * voxel_size
    return np.asarray((top != NO_MAX) & (np.abs(z - _plane_z(coef, lab, xy)) <= cfg.plane_tolerance_m))


def _landings(
    up_top: npt.NDArray[np.int16],
    flight: npt.NDArray[np.int64],
    risers: BoolGrid,
    voxel_size: float,
    cfg: StairConfig,
) -> BoolGrid:
    """Columns level (within `max_riser_m`) with a flight's far-end tread, reached within
    `landing_reach_m` from its risers: the landing at its foot (or head) on another floor.

    `flight` labels each flight's columns, `risers` marks the columns holding its tilted
    voxels (the reach counts from the last riser, not from the floor the plane's tolerance
    already took in). The far end is the tread farthest (in height) from this floor; the
    floor there lies metres off this floor's surface, so without it the map would end at
    the last step.
    """
    steps = round(cfg.landing_reach_m / voxel_size)
    i, j = np.nonzero(flight)
    if steps <= 0 or not len(i):
        return np.zeros(up_top.shape, dtype=bool)
    lab = flight[i, j]
    z = up_top[i, j].astype(np.int64)
    n = int(lab.max()) + 1
    lo = np.full(n, np.iinfo(np.int64).max)
    hi = np.full(n, np.iinfo(np.int64).min)
    np.minimum.at(lo, lab, z)
    np.maximum.at(hi, lab, z)
    far = np.where(np.abs(lo) >= np.abs(hi), lo, hi)
    tol = round(cfg.max_riser_m / voxel_size)

    def level(box: tuple[slice, slice], label: int) -> BoolGrid:
        top = up_top[box]
        return np.asarray((top != NO_MAX) & (np.abs(top.astype(np.int64) - far[label]) <= tol))

    seed = np.where(risers, flight, 0)
    return (_grow(seed, level, steps, up_top == NO_MAX) > 0) & (flight == 0)


def _grow(
    seed: npt.NDArray[np.int64],
    accept: Callable[[tuple[slice, slice], int], BoolGrid],
    steps: int,
    unknown: BoolGrid,
    seeds_must_pass: bool = False,
) -> npt.NDArray[np.int64]:
    """Geodesic growth of each label of a label map (0: none) by up to `steps` 8-connected
    rings over the columns `accept(box, label)` admits (a mask over the label's box).

    Growth passes through small holes of `unknown` columns (a tread partly hidden behind a
    nosing: what a closing of the known columns fills) but the result holds none of them.
    With `seeds_must_pass`, seed columns the test rejects are dropped first. Each label
    works on its own bounding box plus the reach; a column taken by one label is kept.
    """
    out = seed.copy()
    if steps <= 0 and not seeds_must_pass:
        return out
    h, w = seed.shape
    for label, sl in enumerate(ndimage.find_objects(seed), start=1):
        if sl is None:
            continue
        box = (
            slice(max(sl[0].start - steps, 0), min(sl[0].stop + steps, h)),
            slice(max(sl[1].start - steps, 0), min(sl[1].stop + steps, w)),
        )
        ok = accept(box, label)
        mine = seed[box] == label
        if seeds_must_pass:
            mine &= ok
            out[box][(seed[box] == label) & ~ok] = 0
        if steps <= 0 or not mine.any():
            continue
        hidden = unknown[box]
        hidden = hidden & ndimage.binary_closing(~hidden, _SQUARE, iterations=_HOLE_CLOSING)
        grown = ndimage.binary_dilation(mine, _SQUARE, iterations=steps, mask=ok | hidden)
        target = out[box]
        target[grown & ~hidden & (target == 0)] = label
    return out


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


def _tread_share(
    up_top: npt.NDArray[np.int16],
    labels: npt.NDArray[np.int64],
    block: int,
    coef: FloatArray,
    voxel_size: float,
    cfg: StairConfig,
) -> FloatArray:
    """Per label: share of its columns' up-facing tops (off the floor) lying on its plane."""
    n = len(coef)
    col_lab = _to_columns(labels, block)
    i, j = np.nonzero((col_lab > 0) & (up_top != NO_MAX))
    z = (up_top[i, j].astype(np.float64) + 0.5) * voxel_size
    raised = np.abs(z) >= cfg.floor_junction_m
    i, j = i[raised], j[raised]
    lab = col_lab[i, j].astype(np.int64)
    on = _on_plane(up_top, i, j, lab, coef, voxel_size, cfg)
    return np.asarray(np.bincount(lab, weights=on, minlength=n) / np.maximum(np.bincount(lab, minlength=n), 1))


def _climbs(
    up_top: npt.NDArray[np.int16],
    treads: npt.NDArray[np.int64],
    confirmed: BoolGrid | None,
    n: int,
    voxel_size: float,
    cfg: StairConfig,
) -> npt.NDArray[np.bool_]:
    """Per label: its treads, joined with the confirmed stair columns they touch, climb from
    the floor for `min_height_span_m` (`_ladder_reach`). The confirmed columns carry the
    lower steps of a flight whose upper part a view saw apart; strips of unseen columns
    between treads are bridged as `_grow` bridges them."""
    region = treads > 0 if confirmed is None else (treads > 0) | confirmed
    bridged = ndimage.binary_dilation(region, _SQUARE, iterations=_HOLE_CLOSING)  # unseen strips between treads
    parts, m = ndimage.label(bridged, _SQUARE)
    parts[~region] = 0
    part_ok = _ladder_reach(up_top, parts, m + 1, voxel_size, cfg) >= cfg.min_height_span_m
    i, j = np.nonzero(treads)
    out = np.zeros(n, dtype=bool)
    np.logical_or.at(out, treads[i, j], part_ok[parts[i, j]])
    return out


def _ladder_reach(
    up_top: npt.NDArray[np.int16], treads: npt.NDArray[np.int64], n: int, voxel_size: float, cfg: StairConfig
) -> FloatArray:
    """Per label: the height (m, up or down) its treads climb from the floor, each tread level
    at most `max_riser_m` beyond the last. A flight is a ladder of evenly spaced treads; a
    sofa's seat (0.45 m), a table top and a backrest are not, however well they fit a plane.
    A level is a height held by at least `min_tread_columns` tread columns (stray tops are no tread).
    """
    reach = np.zeros(n)
    i, j = np.nonzero((treads > 0) & (up_top != NO_MAX))
    if not len(i):
        return reach
    lab = treads[i, j].astype(np.int64)
    z = np.abs(up_top[i, j].astype(np.int64))
    levels, counts = np.unique(lab * (int(z.max()) + 1) + z, return_counts=True)
    lab_u, z_u = np.divmod(levels[counts >= cfg.min_tread_columns], int(z.max()) + 1)
    riser = round(cfg.max_riser_m / voxel_size)
    for label in np.unique(lab_u):  # a few candidate flights, a few dozen levels each
        top = 0
        for level in z_u[lab_u == label]:  # ascending
            if level - top > riser:
                break
            top = int(level)
        reach[label] = top * voxel_size
    return reach


def _first_step(
    up_top: npt.NDArray[np.int16], treads: npt.NDArray[np.int64], n: int, voxel_size: float, cfg: StairConfig
) -> FloatArray:
    """Per label: height above (or below) the floor of its tread nearest the floor (off the
    floor itself): a flight starts or ends at the floor."""
    i, j = np.nonzero(treads)
    z = np.abs((up_top[i, j].astype(np.float64) + 0.5) * voxel_size)
    raised = z >= cfg.floor_junction_m
    nearest = np.full(n, np.inf)
    np.minimum.at(nearest, treads[i[raised], j[raised]], z[raised])
    return nearest
