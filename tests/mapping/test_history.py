"""History: trajectory, the visited rule (within 0.8 m of the past path), subtask end points."""

from __future__ import annotations

import numpy as np
import pytest

from hsgm.errors import ConfigError
from hsgm.mapping.decision_config import HistoryConfig
from hsgm.mapping.history import History, distance_to_polyline
from hsgm.mapping.layers import Waypoint
from hsgm.types import Pose


def walked(*xy: tuple[float, float]) -> History:
    h = History()
    for x, y in xy:
        h.record(Pose(np.array([x, y, 0.0]), 0.0))
    return h


def test_distance_to_polyline_uses_segments_not_only_vertices() -> None:
    line = np.array([[0.0, 0, 0], [4, 0, 0], [4, 4, 0]])
    pts = np.array([[2.0, 0.7, 0], [5.0, 2.0, 0], [-3.0, 4.0, 0]])
    np.testing.assert_allclose(distance_to_polyline(pts, line), [0.7, 1.0, 5.0])
    assert np.isinf(distance_to_polyline(pts, np.zeros((0, 3)))).all()


def test_waypoints_within_08_m_of_the_past_path_are_visited() -> None:
    h = walked((0.0, 0.0), (4.0, 0.0))  # one 4 m segment: its middle is 2 m from both ends
    wps = (
        Waypoint(1, np.array([2.0, 0.75, 0.0]), node=0),
        Waypoint(2, np.array([2.0, 0.85, 0.0]), node=1),
        Waypoint(3, np.array([4.7, 0.0, 0.0]), node=2),
    )
    marked = h.mark_visited(wps)
    assert [w.visited for w in marked] == [True, False, True]
    assert [w.id for w in marked] == [1, 2, 3]


def test_snapshot_is_the_decision_layer() -> None:
    h = walked((0.0, 0.0), (1.0, 0.0), (2.0, 0.0))
    h.end_subtask(Pose(np.array([1.0, 0.0, 0.0]), 0.0))
    wp = Waypoint(1, np.array([9.0, 9.0, 0.0]), node=0)
    layer = h.snapshot((wp,))
    np.testing.assert_allclose(layer.trajectory[:, 0], [0.0, 1.0, 2.0])
    assert len(layer.subtask_endpoints) == 1
    np.testing.assert_allclose(layer.subtask_endpoints[0], [1.0, 0.0, 0.0])
    assert layer.waypoints[0].visited is False
    assert layer.agent is not None
    np.testing.assert_allclose(layer.agent.position, [2.0, 0.0, 0.0])
    h.reset()
    assert len(h.trajectory) == 0 and h.subtask_endpoints == ()


def test_trajectory_cap_and_minimum_step() -> None:
    h = History(HistoryConfig(max_trajectory_points=3, min_record_step_m=0.1))
    for x in [0.0, 0.05, 0.5, 1.0, 1.5, 2.0]:
        h.record(Pose(np.array([x, 0.0, 0.0]), 0.0))
    np.testing.assert_allclose(h.trajectory[:, 0], [1.0, 1.5, 2.0])


def test_history_config_is_checked() -> None:
    with pytest.raises(ConfigError):
        HistoryConfig(visited_radius_m=0.0)
    with pytest.raises(ConfigError):
        HistoryConfig(max_trajectory_points=1)
