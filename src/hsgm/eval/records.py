"""The episode record: one JSON object per line of `RUN_DIR/episodes.jsonl`.

Positions are in habitat's y-up world frame (files use habitat's frame), metres.
Image paths are relative to RUN_DIR. Timings are [sum_ms, count] pairs so runs
and workers add up exactly.
"""

from __future__ import annotations

from typing import TypedDict


class DecisionEntry(TypedDict, total=False):
    step: int  # agent step at which the decision was taken
    subtask_index: int
    subtask: str
    action: str  # "3", "LEFT", "RIGHT", "AROUND", "STOP"
    movement: str
    observation: str
    thought: str
    plan: str
    raw_text: str
    fallback: bool
    fallback_reason: str | None
    prompt_tokens: int
    completion_tokens: int
    latency_s: float
    waypoints: list[list[float]]  # local waypoint positions offered (habitat frame)
    images: dict[str, str]  # "front" / "bev" / "left" / "right" -> path relative to RUN_DIR


class SubtaskEntry(TypedDict, total=False):
    text: str
    status: str  # pending / in_progress / done
    end: list[float] | None  # P_k (habitat frame) when done
    directives: list[str]


class EpisodeRecord(TypedDict, total=False):
    episode_id: str
    scene_id: str
    dataset: str
    task: str  # "vln" | "objectnav"
    planner: str
    instruction: str
    instruction_tokens: int
    language: str
    multi_floor: bool
    metrics: dict[str, float]  # success, spl, ne, osr, ndtw, sdtw, path_length, steps, collisions, oracle_ne
    error: str | None  # why the episode failed to run (it then counts as a failure)
    stopped: bool
    timed_out: bool
    steps: int
    decisions: int
    wall_s: float
    timings_ms: dict[str, list[float]]  # ID IS PU WG BR VQ PP decision_step follow_step step -> [sum, n]
    tokens: dict[str, int]  # prompt, completion
    cost_usd: float
    backtrack: dict[str, int]  # triggers, recoveries
    trajectory: list[list[float]]  # agent positions, start first, one per step (habitat frame)
    reference_path: list[list[float]]
    goals: list[dict[str, object]]  # {"position": [x, y, z], "radius": r}
    subtasks: list[SubtaskEntry]
    decision_log: list[DecisionEntry]
    frames: list[str]  # front-view frames for the episode video, relative to RUN_DIR
    history: list[dict[str, object]]  # earlier failed attempts (--retry-failed), oldest first: error, wall_s
