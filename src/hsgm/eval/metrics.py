"""VLN-CE's episode metrics as pure functions (positions in metres, any one frame).

Definitions follow VLN-CE exactly:

- distance to goal: geodesic, through a callable `geodesic(a, b) -> float` (inf when
  unreachable); NE is its final value, oracle NE its minimum along the path.
- success: STOP was called AND the final distance < `success_distance` (3.0 m).
- SPL = success * d0 / max(d0, P), d0 the start-goal geodesic, P the path length.
- path length P: the sum of Euclidean steps between consecutive positions.
- OSR: some position along the path (the start included) within `success_distance`.
- nDTW = exp(-DTW(Q, R) / (|R| * 3.0)): exact DTW, Euclidean 3D point distance; Q the
  agent positions with consecutive duplicates dropped, R the dense ground truth.
- SDTW = success * nDTW.
- ObjectNav: distances go to the nearest view point; success distance 0.1 m by default.

`aggregate` is the plain mean over episodes; a non-finite distance (an unreachable
final position) is replaced by `UNREACHABLE_DISTANCE_M` and counted.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping

import numpy as np
import numpy.typing as npt

from hsgm.types import FloatArray

PathLike = npt.ArrayLike  # (N, 3) positions: array or nested sequences
Geodesic = Callable[[FloatArray, FloatArray], float]

SUCCESS_DISTANCE_M = 3.0  # VLN-CE's success radius and nDTW threshold
OBJECTNAV_SUCCESS_DISTANCE_M = 0.1  # habitat ObjectNav's rule; the paper used 0.3
UNREACHABLE_DISTANCE_M = 30.0
"""Stand-in (m) for an unreachable final / oracle distance in `aggregate`: beyond any
R2R-CE episode's start distance, so an unreachable end never scores better than a
reachable one, and finite, so means stay finite."""

METRIC_KEYS: tuple[str, ...] = (
    "success", "spl", "ne", "osr", "ndtw", "sdtw", "path_length", "steps", "collisions",
)  # fmt: skip
DISTANCE_KEYS = frozenset({"ne", "oracle_ne"})
_OPTIONAL_MEAN_KEYS = frozenset({"ndtw", "sdtw"})  # NaN where undefined (ObjectNav): skipped


def _points(path: PathLike) -> FloatArray:
    pts = np.asarray(path, dtype=np.float64)
    return pts.reshape(-1, 3) if pts.size else np.zeros((0, 3))


def path_length(path: PathLike) -> float:
    """Sum of the Euclidean distances between consecutive positions (m)."""
    pts = _points(path)
    if len(pts) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())


def drop_consecutive_duplicates(path: PathLike) -> FloatArray:
    """Positions with repeats of the previous one removed (turns and blocked moves)."""
    pts = _points(path)
    if len(pts) < 2:
        return pts
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.any(pts[1:] != pts[:-1], axis=1)
    return pts[keep]


def dtw_distance(query: PathLike, reference: PathLike) -> float:
    """Exact dynamic-time-warping cost with Euclidean point distance.

    Row by row over `query`; within a row the recurrence x_j = c_j + min(a_j, x_{j-1})
    is solved in closed form with prefix sums: x_j = S_j + min_{k<=j}(a_k - S_{k-1}).
    """
    q, r = _points(query), _points(reference)
    if len(q) == 0 or len(r) == 0:
        return math.inf
    cost = np.linalg.norm(q[:, None, :] - r[None, :, :], axis=2)
    row = np.cumsum(cost[0])
    for i in range(1, len(q)):
        above = np.empty_like(row)
        above[0] = row[0]
        above[1:] = np.minimum(row[1:], row[:-1])  # min(D[i-1, j], D[i-1, j-1])
        prefix = np.cumsum(cost[i])
        shifted = np.concatenate(([0.0], prefix[:-1]))
        row = prefix + np.minimum.accumulate(above - shifted)
    return float(row[-1])


def ndtw(path: PathLike, reference: PathLike, threshold: float = SUCCESS_DISTANCE_M) -> float:
    """Normalised DTW in [0, 1]: exp(-DTW(Q, R) / (|R| * threshold)), Q deduplicated."""
    ref = _points(reference)
    if len(ref) == 0:
        return math.nan
    q = drop_consecutive_duplicates(path)
    return float(np.exp(-dtw_distance(q, ref) / (len(ref) * threshold)))


def sdtw(path: PathLike, reference: PathLike, success: float | bool, threshold: float = SUCCESS_DISTANCE_M) -> float:
    """Success-weighted nDTW: success * nDTW."""
    return float(success) * ndtw(path, reference, threshold)


def spl(success: float | bool, shortest_distance: float, path_length: float) -> float:
    """Success weighted by path length: success * d0 / max(d0, P)."""
    if not success:
        return 0.0
    denom = max(shortest_distance, path_length)
    return float(success) * (shortest_distance / denom if denom > 0 else 1.0)


def distance_to_targets(position: FloatArray, targets: FloatArray, geodesic: Geodesic) -> float:
    """Geodesic distance (m) from `position` to the nearest of `targets` (K x 3); inf if none."""
    values = [float(geodesic(position, t)) for t in targets]
    return min(values, default=math.inf)


def episode_metrics(
    path: PathLike,
    goal: PathLike,
    geodesic: Geodesic,
    *,
    stopped: bool,
    reference: PathLike | None = None,
    shortest_distance: float | None = None,
    steps: int | None = None,
    collisions: int = 0,
    success_distance: float = SUCCESS_DISTANCE_M,
    ndtw_threshold: float = SUCCESS_DISTANCE_M,
) -> dict[str, float]:
    """VLN-CE metrics of one episode.

    path: agent positions (N x 3), the start first, one per step (repeats allowed).
    goal: one goal position (3,) or several targets (K x 3, e.g. ObjectNav view
    points; the nearest counts). geodesic: `(a, b) -> metres`, inf if unreachable.
    stopped: STOP was called. reference: dense ground-truth locations for nDTW (NaN
    without). shortest_distance: d0; computed from the start when None.
    steps: actions taken, STOP included (default: one per path step + STOP).
    """
    pts = _points(path)
    targets = _points(goal)
    if len(pts) == 0:
        raise ValueError("episode_metrics needs a path with at least the start position")
    d0 = distance_to_targets(pts[0], targets, geodesic) if shortest_distance is None else shortest_distance
    along = np.array([distance_to_targets(p, targets, geodesic) for p in pts])
    ne = float(along[-1])
    success = float(bool(stopped) and ne < success_distance)
    length = path_length(pts)
    nd = ndtw(pts, reference, ndtw_threshold) if reference is not None else math.nan
    return {
        "success": success,
        "spl": spl(success, d0, length),
        "ne": ne,
        "osr": float(np.any(along < success_distance)),
        "ndtw": nd,
        "sdtw": success * nd,
        "path_length": length,
        "steps": float(len(pts) - 1 + int(stopped) if steps is None else steps),
        "collisions": float(collisions),
    }


def objectnav_metrics(
    path: PathLike,
    view_points: PathLike,
    geodesic: Geodesic,
    *,
    stopped: bool,
    success_distance: float = OBJECTNAV_SUCCESS_DISTANCE_M,
    steps: int | None = None,
    collisions: int = 0,
) -> dict[str, float]:
    """ObjectNav metrics: success and SPL measured to the nearest view point (nDTW is NaN)."""
    return episode_metrics(
        path,
        view_points,
        geodesic,
        stopped=stopped,
        steps=steps,
        collisions=collisions,
        success_distance=success_distance,
    )


def aggregate(
    rows: Iterable[Mapping[str, float]], unreachable_distance: float = UNREACHABLE_DISTANCE_M
) -> dict[str, float]:
    """Plain mean of every metric over episodes.

    A non-finite `ne` / `oracle_ne` (unreachable final position) counts as
    `unreachable_distance`; `unreachable` reports how many episodes had one. nDTW and
    SDTW are averaged over the episodes that define them. `episodes` is the count.
    """
    rows = list(rows)
    out: dict[str, float] = {"episodes": float(len(rows)), "unreachable": 0.0}
    if not rows:
        return out
    keys = list(dict.fromkeys(k for row in rows for k in row))
    out["unreachable"] = float(sum(any(not math.isfinite(row.get(k, 0.0)) for k in DISTANCE_KEYS) for row in rows))
    for key in keys:
        values = np.array([float(row.get(key, math.nan)) for row in rows])
        if key in DISTANCE_KEYS:
            values = np.where(np.isfinite(values), values, unreachable_distance)
        finite = values[np.isfinite(values)]
        if key in _OPTIONAL_MEAN_KEYS:
            out[key] = float(finite.mean()) if len(finite) else math.nan
        else:
            out[key] = float(values.mean())
    return out
