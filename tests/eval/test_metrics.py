"""VLN-CE metrics against values computed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hsgm.eval.metrics import (
    METRIC_KEYS,
    UNREACHABLE_DISTANCE_M,
    aggregate,
    drop_consecutive_duplicates,
    dtw_distance,
    episode_metrics,
    ndtw,
    objectnav_metrics,
    path_length,
    sdtw,
    spl,
)


def euclid(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(np.asarray(a) - np.asarray(b)))


def dtw_per_cell(q: np.ndarray, r: np.ndarray) -> float:
    """Textbook O(nm) DTW, the definition the vectorised one must match."""
    n, m = len(q), len(r)
    D = np.full((n + 1, m + 1), np.inf)
    D[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            c = np.linalg.norm(q[i - 1] - r[j - 1])
            D[i, j] = c + min(D[i - 1, j], D[i, j - 1], D[i - 1, j - 1])
    return float(D[n, m])


def test_path_length_sums_euclidean_steps() -> None:
    assert path_length([[0, 0, 0], [3, 4, 0], [3, 4, 2]]) == pytest.approx(7.0)
    assert path_length([[1, 1, 1]]) == 0.0


def test_dtw_of_identical_paths_is_zero_and_ndtw_one() -> None:
    r = [[0, 0, 0], [1, 0, 0], [2, 0, 0]]
    assert dtw_distance(r, r) == 0.0
    assert ndtw(r, r) == 1.0


def test_ndtw_by_hand() -> None:
    # Q = (0,0),(1,1),(2,1); R = (0,0),(1,0),(2,0). Best warping pairs each i with i:
    # costs 0 + 1 + 1 = 2. nDTW = exp(-2 / (3 * 3)).
    q = [[0, 0, 0], [1, 1, 0], [2, 1, 0]]
    r = [[0, 0, 0], [1, 0, 0], [2, 0, 0]]
    assert dtw_distance(q, r) == pytest.approx(2.0)
    assert ndtw(q, r) == pytest.approx(math.exp(-2.0 / 9.0))
    assert sdtw(q, r, success=True) == pytest.approx(math.exp(-2.0 / 9.0))
    assert sdtw(q, r, success=False) == 0.0


def test_ndtw_drops_consecutive_duplicates_of_the_agent_path() -> None:
    r = [[0, 0, 0], [1, 0, 0]]
    q = [[0, 0, 0], [0, 0, 0], [0, 0, 0], [1, 0, 0], [1, 0, 0]]
    assert len(drop_consecutive_duplicates(q)) == 2
    assert ndtw(q, r) == 1.0
    # a far repeated point would add cost for every repeat if it were kept
    q2 = [[0, 0, 0], [0, 3, 0], [0, 3, 0], [1, 0, 0]]
    assert dtw_distance(drop_consecutive_duplicates(q2), r) == pytest.approx(3.0)


def test_vectorised_dtw_matches_the_definition_on_random_paths() -> None:
    rng = np.random.default_rng(0)
    for n, m in [(1, 1), (1, 5), (5, 1), (7, 11), (13, 4)]:
        q, r = rng.normal(size=(n, 3)), rng.normal(size=(m, 3))
        assert dtw_distance(q, r) == pytest.approx(dtw_per_cell(q, r), rel=1e-12, abs=1e-12)


def test_spl_by_hand() -> None:
    assert spl(True, 6.0, 8.0) == pytest.approx(0.75)
    assert spl(True, 6.0, 5.0) == pytest.approx(1.0)  # shorter than d0 caps at 1
    assert spl(False, 6.0, 6.0) == 0.0


def test_episode_metrics_success_spl_osr_by_hand() -> None:
    goal = np.array([10.0, 0.0, 0.0])
    # 0 -> 4 -> 8 (2 m to goal), stops: success; d0 = 10, P = 8 -> SPL 1.
    path = [[0, 0, 0], [4, 0, 0], [8, 0, 0]]
    m = episode_metrics(path, goal, euclid, stopped=True, reference=path)
    assert set(m) == set(METRIC_KEYS)
    assert m["success"] == 1.0 and m["osr"] == 1.0
    assert m["ne"] == pytest.approx(2.0)
    assert m["spl"] == pytest.approx(1.0)
    assert m["path_length"] == pytest.approx(8.0)
    assert m["ndtw"] == 1.0 and m["sdtw"] == 1.0
    assert m["steps"] == 3.0  # two moves + STOP


def test_no_stop_fails_and_oracle_success_needs_no_stop() -> None:
    goal = np.array([10.0, 0.0, 0.0])
    path = [[0, 0, 0], [8, 0, 0], [4, 0, 0]]  # passes 2 m from the goal, ends 6 m away
    m = episode_metrics(path, goal, euclid, stopped=False, steps=500, collisions=3)
    assert m["success"] == 0.0 and m["spl"] == 0.0
    assert m["osr"] == 1.0
    assert m["ne"] == pytest.approx(6.0)
    assert m["steps"] == 500.0 and m["collisions"] == 3.0
    assert math.isnan(m["ndtw"])
    # stopping at exactly 3.0 m is not success (strictly less than)
    m = episode_metrics([[0, 0, 0], [7, 0, 0]], goal, euclid, stopped=True)
    assert m["success"] == 0.0


def test_spl_uses_the_given_shortest_distance_and_agent_path_length() -> None:
    goal = np.array([2.0, 0.0, 0.0])
    path = np.array([[0, 0, 0], [0, 2, 0], [2, 2, 0], [2, 0.5, 0]])  # P = 5.5, ends 0.5 m away
    m = episode_metrics(path, goal, euclid, stopped=True, shortest_distance=2.0)
    assert m["spl"] == pytest.approx(2.0 / 5.5)


def test_objectnav_measures_to_the_nearest_view_point() -> None:
    vps = np.array([[5.0, 0.0, 0.0], [0.0, 3.0, 0.0]])
    path = np.array([[0, 0, 0], [0, 1, 0], [0, 2.95, 0]])
    m = objectnav_metrics(path, vps, euclid, stopped=True)
    assert m["success"] == 1.0  # 0.05 m < 0.1 m from the nearest view point
    assert m["spl"] == pytest.approx(1.0)  # d0 = 3.0 to the nearest view point, P = 2.95
    m = objectnav_metrics(np.array([[0, 0, 0], [0, 2.8, 0]]), vps, euclid, stopped=True)
    assert m["success"] == 0.0  # 0.2 m: fails habitat's 0.1 m ...
    m = objectnav_metrics(np.array([[0, 0, 0], [0, 2.8, 0]]), vps, euclid, stopped=True, success_distance=0.3)
    assert m["success"] == 1.0  # ... passes the paper's 0.3 m


def test_aggregate_replaces_unreachable_distance_and_counts_it() -> None:
    goal = np.array([1.0, 0.0, 0.0])

    def geodesic(a: np.ndarray, b: np.ndarray) -> float:
        return math.inf if a[1] > 5 else euclid(a, b)

    good = episode_metrics([[0, 0, 0], [1, 0, 0]], goal, geodesic, stopped=True)
    lost = episode_metrics([[0, 0, 0], [0, 9, 0]], goal, geodesic, stopped=True)
    assert math.isinf(lost["ne"]) and lost["success"] == 0.0
    agg = aggregate([good, lost])
    assert agg["episodes"] == 2.0 and agg["unreachable"] == 1.0
    assert agg["ne"] == pytest.approx(UNREACHABLE_DISTANCE_M / 2)
    assert agg["success"] == 0.5 and math.isfinite(agg["ne"])
    assert math.isnan(agg["ndtw"])  # no episode defined a reference
    assert aggregate([])["episodes"] == 0.0
