"""The instruction's final landmark as the organising goal of a VLN episode (world frame, metres).

VLN-CE scores the stop position against a goal that lies next to the last landmark the
instruction names ("... stop beside the refrigerator"). Once the chain of the instruction's
landmarks is grounded (`chain.py`), heading for that landmark's instance beats following the
intermediate directives. Structural categories (doors, stairs, windows) are too ambiguous to
stand for the goal.
"""

from __future__ import annotations

from dataclasses import dataclass

from hsgm.planning.subtasks import Directive, DirectiveKind, Subtask
from hsgm.scenes.categories import STRUCTURE

_STAIRS = frozenset({DirectiveKind.GO_UP_STAIRS, DirectiveKind.GO_DOWN_STAIRS})
# "stop at / near X", "walk to X": X marks the goal; a last "pass X" only says the goal lies beyond X
_GOAL_KINDS = frozenset({DirectiveKind.STOP_AT, DirectiveKind.STOP_NEAR, DirectiveKind.GO_TO})
# directives after which the route may have left the room last entered
_LEAVING = frozenset({DirectiveKind.EXIT_ROOM, DirectiveKind.GO_THROUGH, *_STAIRS})


@dataclass(frozen=True)
class FinalGoal:
    """The last landmark directive of an instruction and what constrains its grounding.

    `subtask_index`: the subtask holding it; `stairs_until`: the last subtask holding a stairs
    directive (-1: none), before whose end the goal may lie on another floor; `room`: the room
    type it lies in (`goal_room`), None when the instruction does not say.
    """

    directive: Directive
    subtask_index: int
    stairs_until: int = -1
    room: str | None = None


def final_goal(subtasks: tuple[Subtask, ...]) -> FinalGoal | None:
    """The final landmark of the instruction, or None when it ends on a room, a door, a landmark
    it only passes, or nothing."""
    flat = [(i, d) for i, s in enumerate(subtasks) for d in s.directives]
    targets = [k for k, (_, d) in enumerate(flat) if d.target is not None]
    if not targets:
        return None
    index, last = flat[targets[-1]]
    if last.kind not in _GOAL_KINDS or last.landmark is None or last.landmark in STRUCTURE:
        return None
    stairs = [i for i, d in flat if d.kind in _STAIRS or d.landmark == "stairs"]
    return FinalGoal(last, index, max(stairs, default=-1), goal_room([d for _, d in flat[: targets[-1]]], last))


def goal_room(before: list[Directive], final: Directive) -> str | None:
    """The room type `final` lies in: the one it names ("the cabinet in the bedroom"), else the
    last room entered in the directives `before` it ("enter the bedroom and wait by the
    cupboard") when no exit, doorway or stairs comes between; None when the instruction does
    not say."""
    if final.room is not None:
        return final.room
    for d in reversed(before):
        if d.kind is DirectiveKind.ENTER_ROOM and d.landmark is None:
            return d.room
        if d.kind in _LEAVING or d.landmark in ("door", "stairs"):
            return None
    return None
