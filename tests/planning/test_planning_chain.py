"""The landmark chain: the shortest ordered assignment of an instruction's landmarks."""

from __future__ import annotations

import numpy as np
from planning_builders import instance

from hsgm.planning import decompose
from hsgm.planning.chain import chain_links, match_chain
from hsgm.planning.goal import final_goal

GREEN = (40, 150, 40)
TEXT = "Move past the cabinet. Go past the cabinet. Once you pass the green plant, stop near the cabinet."


def _links(text: str = TEXT):  # type: ignore[no-untyped-def]
    subs = tuple(decompose(text))
    goal = final_goal(subs)
    assert goal is not None
    return chain_links(subs, goal.directive)


def test_links_are_the_object_landmarks_in_order() -> None:
    links = _links()
    assert [(k.category, k.colour) for k in links] == [
        ("cabinet", None), ("cabinet", None), ("plant", "green"), ("cabinet", None)
    ]  # fmt: skip
    assert [k.subtask_index for k in links] == [0, 1, 2, 3]
    stairs = _links("Pass the sofa. Go up the stairs. Stop next to the bed.")
    assert [(k.category, k.after_stairs) for k in stairs] == [("sofa", False), ("bed", True)]


def test_the_repeated_category_resolves_by_order() -> None:
    # along x: cabinets at 2 and 4, the plant at 6, the goal cabinet at 7; a decoy cabinet behind the start
    objs = (
        instance(1, "cabinet", (2, 0)), instance(2, "cabinet", (4, 0)), instance(3, "plant", (6, 0), color=GREEN),
        instance(4, "cabinet", (7, 0)), instance(5, "cabinet", (-3, 0)),
    )  # fmt: skip
    match = match_chain(_links(), objs, np.zeros(3), 0)
    assert match is not None and match.skips == 0
    assert [i.id for i in match.instances if i is not None] == [1, 2, 3, 4]
    assert match.cost == 7.0  # 2 + 2 + 2 + 1


def test_an_unseen_landmark_is_skipped_for_its_cost() -> None:
    objs = (instance(1, "cabinet", (2, 0)), instance(2, "cabinet", (4, 0)), instance(4, "cabinet", (7, 0)))
    match = match_chain(_links(), objs, np.zeros(3), 0, skip_cost_m=6.0)
    assert match is not None and match.skips == 1 and match.instances[2] is None
    assert match.final is not None and match.final.id == 4
    assert match.cost == 13.0  # 2 + 2 + 3 + one skip


def test_the_final_link_is_never_skipped_and_honours_the_exclusions() -> None:
    objs = (instance(1, "cabinet", (2, 0)), instance(3, "plant", (6, 0), color=GREEN))
    assert match_chain(_links(), objs, np.zeros(3), 0, final_exclude=frozenset({1})) is None
    match = match_chain(_links(), objs, np.zeros(3), 0)
    assert match is not None and match.final is not None and match.final.id == 1
    assert match_chain(_links(), (), np.zeros(3), 0) is None


def test_a_wrong_colour_or_floor_is_not_a_candidate() -> None:
    red_plant = instance(3, "plant", (6, 0), color=(176, 48, 44))
    objs = (instance(1, "cabinet", (2, 0)), instance(2, "cabinet", (4, 0)), red_plant, instance(4, "cabinet", (7, 0)))
    match = match_chain(_links(), objs, np.zeros(3), 0)
    assert match is not None and match.instances[2] is None  # red is not green
    links = _links("Pass the sofa. Go up the stairs. Stop next to the bed.")
    beds = (instance(1, "sofa", (1, 0)), instance(2, "bed", (2, 0)), instance(3, "bed", (5, 0), floor=1))
    match = match_chain(links, beds, np.zeros(3), 0)
    assert match is not None and match.final is not None and match.final.id == 3  # upstairs
