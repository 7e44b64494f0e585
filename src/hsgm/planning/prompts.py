"""Prompts of the VLM planner: instruction decomposition and the per-step decision.

Messages follow the OpenAI chat-completions format; images travel as PNG/JPEG data URLs.
"""

from __future__ import annotations

import base64
import io
from typing import Any

import numpy as np
import numpy.typing as npt

from hsgm.errors import PlannerError
from hsgm.planning.context import DecisionContext, PlannerAction

Message = dict[str, Any]

DECOMPOSE_SYSTEM = """You split a navigation instruction into ordered subtasks for a robot.
Rules:
1. Keep the order of the instruction.
2. Each subtask has a clear, verifiable end state (e.g. "out of the bedroom", "next to the sofa").
3. Each subtask has at most three motion directives (turn, go straight, go up/down stairs,
   enter/exit a room, pass something, stop at something).
4. The "text" of every subtask is an exact, contiguous span copied from the instruction
   (same words, same spelling), and together the subtasks leave no part of the instruction out.
Answer with JSON only: {"subtasks": [{"text": "...", "end_state": "..."}, ...]}"""

DECISION_SYSTEM = """You are the high-level planner of a robot that follows a navigation instruction
indoors. You see:
- FRONT: the robot's front camera view; numbered circles are candidate waypoints on the floor.
- LEFT / RIGHT: the side camera views (when given).
- BEV: a top-down map centred on the robot, heading up. Grey: navigable floor; black: obstacles;
  labelled markers: objects; blue line: the path so far; P1, P2, ...: where earlier subtasks ended;
  numbered circles: the same waypoints as in FRONT (red = already visited, grey = new).
Actions: a waypoint number (the robot drives there on a collision-free path), LEFT (turn 90 deg
left), RIGHT (turn 90 deg right), AROUND (turn 180 deg), or STOP when the CURRENT SUBTASK is
complete (on the last subtask STOP ends the episode, so only stop at the goal)."""

COT_FORMAT = """Think step by step and answer with JSON only, with these keys:
"movement": what your previous actions achieved so far,
"observation": what you see now that matters for the subtask,
"thought": what the next immediate sub-goal is and why,
"plan": the next navigation step in a few words,
"action": one of the legal actions, exactly as written there."""

ACTION_ONLY_FORMAT = """Answer with JSON only: {"action": "<one of the legal actions>"}."""

DECISION_FIELDS = ("movement", "observation", "thought", "plan", "action")


def image_data_url(image: npt.NDArray[np.uint8], fmt: str = "png") -> str:
    """An H x W x 3 uint8 image as a data URL (PNG lossless, or JPEG quality 90)."""
    from PIL import Image

    arr = np.asarray(image)
    if arr.ndim != 3 or arr.shape[2] not in (3, 4) or arr.dtype != np.uint8:
        raise PlannerError(f"a planner image must be H x W x 3 uint8, got shape {arr.shape} dtype {arr.dtype}")
    buf = io.BytesIO()
    kind = "jpeg" if fmt.lower() in ("jpg", "jpeg") else "png"
    Image.fromarray(arr[..., :3]).save(buf, format=kind.upper(), **({"quality": 90} if kind == "jpeg" else {}))
    return f"data:image/{kind};base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def legal_labels(ctx: DecisionContext) -> list[str]:
    return [a.label for a in ctx.legal_actions]


def _subtask_lines(ctx: DecisionContext) -> list[str]:
    lines = [f'Instruction: "{ctx.instruction}"']
    if ctx.task == "objectnav" and ctx.object_goal:
        lines.append(f"Target object category: {ctx.object_goal}")
    if ctx.subtasks:
        for i, s in enumerate(ctx.subtasks):
            state = "done" if i < ctx.subtask_index else ("in_progress" if i == ctx.subtask_index else "pending")
            lines.append(f"  subtask {i + 1} [{state}]: {s.text}")
    lines.append(f"CURRENT SUBTASK ({ctx.subtask_index + 1} of {ctx.subtask_count}): {ctx.subtask.text}")
    if ctx.stop_pending:
        lines.append("You said STOP once on the last subtask: say STOP again to confirm, or move on.")
    return lines


def _history_lines(ctx: DecisionContext, length: int) -> list[str]:
    recent = ctx.history[-length:] if length > 0 else ()
    if not recent:
        return ["History: none yet."]
    out = ["History (oldest first):"]
    for h in recent:
        out.append(f"  [subtask {h.subtask_index + 1}] {h.text} -> action {h.action.label}")
    return out


def decision_messages(
    ctx: DecisionContext,
    *,
    cot: bool = True,
    max_images: int = 4,
    history_length: int = 8,
    image_format: str = "png",
) -> list[Message]:
    """System + user messages of one decision: text parts then up to `max_images` images."""
    lines = _subtask_lines(ctx) + _history_lines(ctx, history_length)
    lines.append(f"Legal actions: {', '.join(legal_labels(ctx))}")
    lines.append(COT_FORMAT if cot else ACTION_ONLY_FORMAT)
    content: list[dict[str, Any]] = [{"type": "text", "text": "\n".join(lines)}]
    for name, image in ctx.images.named()[: max(0, max_images)]:
        content.append({"type": "text", "text": name.upper()})
        content.append({"type": "image_url", "image_url": {"url": image_data_url(image, image_format)}})
    return [{"role": "system", "content": DECISION_SYSTEM}, {"role": "user", "content": content}]


def decision_schema(ctx: DecisionContext, cot: bool) -> dict[str, Any]:
    """A `response_format` of type json_schema for the decision answer."""
    fields = DECISION_FIELDS if cot else ("action",)
    props: dict[str, Any] = {f: {"type": "string"} for f in fields}
    props["action"] = {"type": "string", "enum": legal_labels(ctx)}
    schema = {"type": "object", "properties": props, "required": list(fields), "additionalProperties": False}
    return {"type": "json_schema", "json_schema": {"name": "decision", "strict": True, "schema": schema}}


def decomposition_messages(instruction: str) -> list[Message]:
    return [
        {"role": "system", "content": DECOMPOSE_SYSTEM},
        {"role": "user", "content": f'Instruction: "{instruction}"'},
    ]


def decomposition_schema() -> dict[str, Any]:
    item = {
        "type": "object",
        "properties": {"text": {"type": "string"}, "end_state": {"type": "string"}},
        "required": ["text", "end_state"],
        "additionalProperties": False,
    }
    schema = {
        "type": "object",
        "properties": {"subtasks": {"type": "array", "items": item}},
        "required": ["subtasks"],
        "additionalProperties": False,
    }
    return {"type": "json_schema", "json_schema": {"name": "subtasks", "strict": True, "schema": schema}}


def correction_message(problem: str, legal: list[str] | None = None) -> Message:
    """The corrective re-ask after an unusable answer."""
    text = f"Your answer could not be used: {problem}. Answer again with JSON only"
    if legal:
        text += f'; "action" must be exactly one of: {", ".join(legal)}'
    return {"role": "user", "content": text + "."}


def action_of(value: object, ctx: DecisionContext) -> PlannerAction | None:
    """The legal action a parsed value names, or None."""
    action = PlannerAction.parse(value)
    return action if action is not None and action in ctx.legal_actions else None
