"""The heuristic planner in a closed toy loop (subtask tracker, waypoint ring, limited sight).

Each scenario is built so that the instruction is only satisfiable by following its directives
in order; the episode must end (two final STOPs) within 1 m of the goal landmark's box.
"""

from __future__ import annotations

import numpy as np
import pytest
from planning_builders import ToyWorld, instance

from hsgm.mapping.layers import SemanticInstance
from hsgm.planning import HeuristicPlanner
from hsgm.planning.grounding import box_distance
from hsgm.types import Pose

SCENARIOS = [
    ("Walk past the sofa, turn left and stop next to the table.",
     [instance(1, "sofa", (4, 1)), instance(2, "table", (6, 5))], 2, {}),
    ("Exit the bedroom and go to the kitchen. Stop at the fridge.",
     [instance(1, "bed", (0, 1.5)), instance(2, "appliances", (7, 0)), instance(3, "counter", (7, 2))], 2, {}),
    ("Turn around and walk to the gray sofa. Wait there.",
     [instance(1, "sofa", (3, 0.0), color=(176, 48, 44)), instance(2, "sofa", (-3, 0.5))], 2, {}),
    ("Walk forward, then turn left. Wait by the plant.",
     [instance(1, "plant", (-1, 6)), instance(2, "bed", (5, 0))], 1, {}),
    ("Go straight down the hallway and turn right, then stop in front of the television.",
     [instance(1, "tv_monitor", (9, -4))], 1, {"bounds": (-2, 12, -6, 2)}),
]  # fmt: skip


@pytest.mark.parametrize(("text", "objects", "goal_id", "world"), SCENARIOS)
def test_episode_ends_at_the_goal_landmark(
    text: str, objects: list[SemanticInstance], goal_id: int, world: dict[str, object]
) -> None:
    pose, decisions, labels = ToyWorld(objects, **world).run(HeuristicPlanner(), text, Pose(np.zeros(3), 0.0))  # type: ignore[arg-type]
    goal = next(o for o in objects if o.id == goal_id)
    assert labels[-2:] == ["STOP", "STOP"] and decisions < 40
    assert box_distance(pose.position, goal) <= 1.0


def test_objectnav_explores_until_the_target_is_seen_then_stops_close() -> None:
    toilet = instance(1, "toilet", (8, -6))
    world = ToyWorld([toilet], bounds=(-2, 10, -8, 4), sight_m=6.0)
    text = "Navigate to the target object toilet and get as close to it as possible."
    pose, decisions, labels = world.run(
        HeuristicPlanner(), text, Pose(np.zeros(3), 0.0), task="objectnav", object_goal="toilet"
    )
    assert labels[-1] == "STOP" and decisions < 40
    assert box_distance(pose.position, toilet) <= 1.0
    assert labels.count("STOP") == 2  # no early STOP before the toilet was in view
