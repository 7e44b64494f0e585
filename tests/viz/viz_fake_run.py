"""A fake evaluation run built in code: records, tiny images, and a real sample scene."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image, ImageDraw

from hsgm.geometry.frames import internal_to_habitat
from hsgm.scenes.io import save_scene
from hsgm.scenes.samples import two_room_house

SCENE_ID = "test/two_room_house.glb"
HOSTILE = "<script>alert(1)</script> & \"quotes\""


@dataclass(frozen=True)
class FakeRun:
    run_dir: Path
    scenes_dir: Path
    records: list[dict[str, Any]]


def _hab(points_internal: list[list[float]]) -> list[list[float]]:
    return [[round(float(c), 4) for c in p] for p in internal_to_habitat(np.asarray(points_internal, dtype=float))]


def _front(path: Path, step: int, ids: int) -> None:
    """A 96 x 72 'front view': a floor gradient and numbered waypoint dots."""
    im = Image.new("RGB", (96, 72), (200, 210, 230))
    d = ImageDraw.Draw(im)
    d.rectangle([0, 40, 96, 72], fill=(150, 120, 90))
    for k in range(ids):
        x = 14 + 28 * k
        d.ellipse([x - 7, 48, x + 7, 62], fill=(230, 40, 40))
        d.text((x - 3, 49), str(k), fill=(255, 255, 255))
    d.text((4, 4), f"step {step}", fill=(0, 0, 0))
    path.parent.mkdir(parents=True, exist_ok=True)
    im.save(path, quality=85)


def _bev(path: Path) -> None:
    im = Image.new("RGB", (64, 64), (255, 255, 255))
    d = ImageDraw.Draw(im)
    d.rectangle([8, 8, 56, 56], outline=(0, 0, 0), width=2)
    d.polygon([(32, 24), (27, 38), (37, 38)], fill=(20, 120, 255))
    im.save(path)


def _decision(run_dir: Path, eid: str, step: int, action: str, **extra: Any) -> dict[str, Any]:
    front = f"episodes/{eid}/step_{step:03d}_front.jpg"
    bev = f"episodes/{eid}/step_{step:03d}_bev.png"
    _front(run_dir / front, step, 3)
    _bev(run_dir / bev)
    entry: dict[str, Any] = {
        "step": step, "subtask_index": 0, "subtask": "walk into the kitchen", "action": action,
        "movement": "I moved forward 1 m.", "observation": "A doorway ahead, a sofa on the left.",
        "thought": "The kitchen is through the doorway.", "plan": "Go through the doorway, then stop.",
        "raw_text": "Movement: ...\nAction: " + action, "fallback": False, "fallback_reason": None,
        "prompt_tokens": 1200, "completion_tokens": 80, "latency_s": 1.5,
        "waypoints": _hab([[2.0, 2.0, 0.0], [3.0, 2.0, 0.0], [3.0, 1.0, 0.0]]),
        "images": {"front": front, "bev": bev},
    }
    entry.update(extra)
    return entry


def _frames(run_dir: Path, eid: str, n: int) -> list[str]:
    out = []
    for k in range(n):
        rel = f"episodes/{eid}/frame_{k:03d}.jpg"
        _front(run_dir / rel, k, 1 + k % 3)
        out.append(rel)
    return out


def _base(eid: str, **extra: Any) -> dict[str, Any]:
    rec: dict[str, Any] = {
        "episode_id": eid, "scene_id": SCENE_ID, "dataset": "synth-r2r/val_unseen", "task": "vln",
        "planner": "heuristic", "instruction": "Walk through the doorway into the kitchen and stop by the fridge.",
        "instruction_tokens": 12, "language": "en", "multi_floor": False, "error": None, "stopped": True,
        "timed_out": False, "wall_s": 12.5, "cost_usd": 0.0, "backtrack": {"triggers": 0, "recoveries": 0},
        "timings_ms": {"ID": [40.0, 2], "PP": [3000.0, 2], "step": [900.0, 9]},
        "goals": [{"position": _hab([[6.8, 1.0, 0.0]])[0], "radius": 3.0}],
        "reference_path": _hab([[1.0, 2.0, 0.0], [4.0, 2.0, 0.0], [6.8, 1.0, 0.0]]),
    }
    rec.update(extra)
    return rec


def build_fake_run(root: Path) -> FakeRun:
    """Four episodes: a success, a failure with hostile text and a fallback, an error, a missing scene."""
    scenes_dir = root / "scenes"
    save_scene(two_room_house(), scenes_dir / SCENE_ID)
    run_dir = root / "run"
    run_dir.mkdir()
    ok_traj = _hab([[1.0, 2.0, 0.0], [2.0, 2.0, 0.0], [3.0, 2.0, 0.0], [4.0, 2.0, 0.0], [5.0, 1.8, 0.0], [6.0, 1.2, 0.0]])
    success = _base(
        "ep-1", metrics={"success": 1.0, "spl": 0.9, "ne": 0.85, "osr": 1.0, "ndtw": 0.8, "sdtw": 0.72,
                         "path_length": 5.2, "steps": 5, "collisions": 0, "oracle_ne": 0.8},
        steps=5, decisions=2, tokens={"prompt": 2400, "completion": 160}, trajectory=ok_traj,
        subtasks=[{"text": "walk into the kitchen", "status": "done", "end": ok_traj[-1], "directives": ["doorway"]},
                  {"text": "stop by the fridge", "status": "done", "end": ok_traj[-1]}],
        decision_log=[_decision(run_dir, "ep-1", 0, "2"), _decision(run_dir, "ep-1", 4, "STOP")],
        frames=_frames(run_dir, "ep-1", 6))
    fail_traj = _hab([[1.0, 2.0, 0.0], [1.0, 3.0, 0.0], [0.6, 2.5, 0.0]])
    hostile = _base(
        "ep-2", instruction=f"Find the {HOSTILE} room", metrics={
            "success": 0.0, "spl": 0.0, "ne": 6.4, "osr": 0.0, "ndtw": 0.21, "sdtw": 0.0, "path_length": 1.6,
            "steps": 2, "collisions": 1, "oracle_ne": 5.9},
        steps=2, decisions=1, tokens={"prompt": 1000, "completion": 50}, trajectory=fail_traj,
        subtasks=[{"text": f"look for {HOSTILE}", "status": "in_progress", "end": None}],
        decision_log=[_decision(run_dir, "ep-2", 0, "LEFT", thought=f"I think {HOSTILE}", fallback=True,
                                fallback_reason="unparseable reply <b>bold</b>")],
        frames=[])
    errored = _base("ep-3", error="PlannerError: the VLM server at localhost:9 refused the connection <x>",
                    steps=0, decisions=0, trajectory=[], subtasks=[], decision_log=[], frames=[])
    missing = _base("ep-4", scene_id="test/not_there.glb", metrics={
        "success": 0.0, "spl": 0.0, "ne": 3.5, "osr": 1.0, "ndtw": 0.5, "sdtw": 0.0, "path_length": 2.0,
        "steps": 2, "collisions": 0, "oracle_ne": 2.0},
        steps=2, decisions=0, tokens={"prompt": 0, "completion": 0}, trajectory=fail_traj, frames=[])
    records = [success, hostile, errored, missing]
    with open(run_dir / "episodes.jsonl", "w", encoding="utf-8") as fh:
        for rec in records:
            fh.write(json.dumps(rec) + "\n")
    return FakeRun(run_dir, scenes_dir, records)
