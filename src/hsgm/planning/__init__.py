"""hsgm.planning: high-level planners (VLM over OpenAI-compatible servers, heuristic, oracle).

Protocol: `decompose(instruction) -> list[Subtask]` once per episode, then
`decide(DecisionContext) -> Decision` at each decision step.
"""

from hsgm.planning.context import (
    AROUND,
    LEFT,
    RIGHT,
    STOP,
    ActionKind,
    Decision,
    DecisionContext,
    DecisionImages,
    HistoryEntry,
    Planner,
    PlannerAction,
    TaskKind,
)
from hsgm.planning.decompose import decompose
from hsgm.planning.factory import PLANNER_FACTORIES, make_planner
from hsgm.planning.heuristic import HeuristicConfig, HeuristicPlanner
from hsgm.planning.oracle import OracleConfig, OraclePlanner
from hsgm.planning.subtasks import (
    BacktrackRequest,
    Directive,
    DirectiveKind,
    StopOutcome,
    Subtask,
    SubtaskStatus,
    SubtaskTracker,
    TrackerConfig,
)
from hsgm.planning.vlm import Usage, VLMConfig, VLMPlanner

__all__ = [
    "AROUND",
    "LEFT",
    "PLANNER_FACTORIES",
    "RIGHT",
    "STOP",
    "ActionKind",
    "BacktrackRequest",
    "Decision",
    "DecisionContext",
    "DecisionImages",
    "Directive",
    "DirectiveKind",
    "HeuristicConfig",
    "HeuristicPlanner",
    "HistoryEntry",
    "OracleConfig",
    "OraclePlanner",
    "Planner",
    "PlannerAction",
    "StopOutcome",
    "Subtask",
    "SubtaskStatus",
    "SubtaskTracker",
    "TaskKind",
    "TrackerConfig",
    "Usage",
    "VLMConfig",
    "VLMPlanner",
    "decompose",
    "make_planner",
]  # fmt: skip
