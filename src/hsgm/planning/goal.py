"""The instruction's final landmark as the organising goal of a VLN episode (world frame, metres).

VLN-CE scores the stop position against a goal that lies next to the last landmark the
instruction names ("... stop beside the refrigerator"). Once an instance of that category
(and colour, when one is named) is in the semantic map, heading for it beats following the
intermediate directives. Structural categories (doors, stairs, windows) are too ambiguous to
stand for the goal; a category the instruction also names earlier only counts once the
subtask of its last earlier mention is done, and then not the instance met there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hsgm.mapping.layers import SemanticInstance, SemanticLayer
from hsgm.planning.grounding import box_distance, colour_matches
from hsgm.planning.subtasks import Directive, DirectiveKind, Subtask
from hsgm.scenes.categories import STRUCTURE
from hsgm.types import FloatArray

_STAIRS = frozenset({DirectiveKind.GO_UP_STAIRS, DirectiveKind.GO_DOWN_STAIRS})
# "stop at / near X", "walk to X": X marks the goal; a last "pass X" only says the goal lies beyond X
_GOAL_KINDS = frozenset({DirectiveKind.STOP_AT, DirectiveKind.STOP_NEAR, DirectiveKind.GO_TO})


@dataclass(frozen=True)
class FinalGoal:
    """The last landmark directive of an instruction and what constrains its grounding.

    `subtask_index`: the subtask holding it; `earlier_until`: the subtask of the last earlier
    mention of the same category (-1: none); `stairs_until`: the last subtask holding a stairs
    directive (-1: none), before whose end the goal may lie on another floor.
    """

    directive: Directive
    subtask_index: int
    earlier_until: int = -1
    stairs_until: int = -1


def final_goal(subtasks: tuple[Subtask, ...]) -> FinalGoal | None:
    """The final landmark of the instruction, or None when it ends on a room, a door, a landmark
    it only passes, or nothing."""
    flat = [(i, d) for i, s in enumerate(subtasks) for d in s.directives]
    targets = [(i, d) for i, d in flat if d.target is not None]
    if not targets:
        return None
    index, last = targets[-1]
    if last.kind not in _GOAL_KINDS or last.landmark is None or last.landmark in STRUCTURE:
        return None
    earlier = [i for i, d in targets[:-1] if d.landmark == last.landmark]
    stairs = [i for i, d in flat if d.kind in _STAIRS or d.landmark == "stairs"]
    return FinalGoal(last, index, max(earlier, default=-1), max(stairs, default=-1))


def ground_final(
    goal: FinalGoal,
    semantic: SemanticLayer,
    position: FloatArray,
    floor_index: int,
    subtask_index: int,
    exclude_near: tuple[FloatArray, ...] = (),
    exclude_m: float = 2.0,
) -> SemanticInstance | None:
    """The nearest instance that may stand for the final goal now, or None.

    None while a stairs directive or the earlier mention of the category is still ahead;
    instances on another floor, within `exclude_m` of a point of `exclude_near` (where an
    earlier mention was met) or of another colour than the one named are left out.
    """
    if subtask_index <= goal.stairs_until or subtask_index <= goal.earlier_until:
        return None
    d = goal.directive
    cands = [
        i
        for i in semantic.instances
        if i.label == d.landmark and i.floor_index == floor_index and colour_matches(i.color, d.qualifier)
    ]
    cands = [i for i in cands if all(box_distance(p, i) > exclude_m for p in exclude_near)]
    if not cands:
        return None
    pos = np.asarray(position, dtype=np.float64)
    return min(cands, key=lambda i: box_distance(pos, i))
