"""Where to stop beside the instruction's final landmark: the stand point that best covers the
ring round it where the goal may lie (a bed against a wall: at its foot, not at one side)."""

from __future__ import annotations

import numpy as np
from planning_builders import make_context, waypoints
from scipy.sparse.csgraph import dijkstra

from hsgm.mapping.layers import GeometricLayer, SemanticInstance
from hsgm.planning import STOP, DecisionContext, HeuristicPlanner, PlannerAction, decompose
from hsgm.planning.frontier import frontier_map, walking_graph

BED = SemanticInstance(4, "bed", np.array([2.5, 3.0, 0.3]), np.array([1.4, 2.0, 0.6]), (90, 90, 200), 900, 5, 0)
FAR_START = np.array([[-8.0, 0.0, 0.0], [1.3, 3.2, 0.0]])  # the episode began far off: the bed may be the goal


def bedroom() -> GeometricLayer:
    """A 5 x 4 m room (walls at its border) holding a 1.4 x 2 m bed whose head stands against
    the wall at y = 4; 0.1 m cells."""
    xs, ys = np.meshgrid(np.arange(0.0, 5.0, 0.1) + 0.05, np.arange(0.0, 4.0, 0.1) + 0.05, indexing="ij")
    on_bed = (np.abs(xs - 2.5) < 0.7) & (ys > 2.0)
    nav = np.c_[xs[~on_bed], ys[~on_bed], np.zeros(int((~on_bed).sum()))]
    bed = np.c_[xs[on_bed], ys[on_bed], np.full(int(on_bed.sum()), 0.5)]
    b = np.arange(-0.05, 5.1, 0.1)
    c = np.arange(-0.05, 4.1, 0.1)
    border = np.concatenate([np.c_[b, np.full_like(b, -0.05)], np.c_[b, np.full_like(b, 4.05)],
                             np.c_[np.full_like(c, -0.05), c], np.c_[np.full_like(c, 5.05), c]])  # fmt: skip
    obstacles = np.vstack([bed, np.c_[border, np.ones(len(border))]])
    return GeometricLayer(0.1, 0, 0.0, nav_points=nav, obstacle_points=obstacles)


def test_diagonal_walking_graph_measures_straight_diagonals() -> None:
    nav = np.ones((5, 5), dtype=bool)
    graph, index = walking_graph(nav, 0.25, diagonal=True)
    walk = dijkstra(graph, directed=False, indices=index[0, 0])
    assert walk[index[4, 4]] == np.float64(4 * 0.25 * np.sqrt(2.0))  # not the 2 m of a 4-connected walk
    nav[1, 0] = nav[0, 1] = False  # both cells beside the first diagonal are blocked: no corner cutting
    graph, index = walking_graph(nav, 0.25, diagonal=True)
    assert np.isinf(dijkstra(graph, directed=False, indices=index[0, 0])[index[1, 1]])


def test_the_stand_point_of_a_bed_against_a_wall_is_at_its_foot() -> None:
    fm = frontier_map(bedroom())
    assert fm is not None
    xy = fm.stand_point(BED.center, BED.extent, ring_m=1.6, cover_m=2.5, near_m=1.0)
    assert xy is not None
    assert abs(xy[0] - 2.5) < 0.5 and 1.0 <= xy[1] < 2.0, xy  # in front of the foot, within 1 m of it


def test_the_planner_walks_round_to_the_foot_before_stopping() -> None:
    text = "Walk into the bedroom and stop by the bed."
    last = len(decompose(text)) - 1

    def at(pose: tuple[float, float, float], points: list[tuple[float, float]], mapped: bool = True) -> DecisionContext:
        return make_context(text, subtask_index=last, pose=pose, geometric=bedroom() if mapped else None,
                            trajectory=FAR_START, wps=waypoints(points), objects=[BED])  # fmt: skip

    decision = HeuristicPlanner().decide(at((1.3, 3.2, 0.0), [(2.4, 1.4), (0.5, 3.0)]))
    assert decision.action == PlannerAction.to_waypoint(1), decision.thought  # 0.5 m from the bed's side: not there
    assert HeuristicPlanner().decide(at((2.5, 1.5, np.pi / 2), [(0.5, 3.0), (4.5, 3.0)])).action == STOP
    no_map = at((1.3, 3.2, 0.0), [(2.4, 1.4), (0.5, 3.0)], mapped=False)
    assert HeuristicPlanner().decide(no_map).action == STOP  # without a floor map: stop at the nearest side
