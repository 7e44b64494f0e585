"""`hsgm report --rerun`: one `.rrd` log per episode for the rerun viewer.

World entities are in the internal z-up frame (m): the scene mesh (or a map point cloud
given by the caller), the reference path, the goals with their radius, and the agent's
path growing along the `step` timeline; the front frames, the planner's front view and BEV,
its text and the waypoints it was offered appear at their steps. `rerun-sdk` is imported
lazily (extra `viz`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from hsgm.errors import HsgmError, require
from hsgm.viz.run import load_run, page_stem
from hsgm.viz.trajectory_map import AGENT_RGB, GOAL_RGB, REFERENCE_RGB, episode_geometry, resolve_scene

RERUN_DIR = "rerun"
WAYPOINT_RGB = (230, 40, 40)


def _rerun() -> Any:
    return require("rerun", "viz", "the --rerun log")


def _set_step(rec: Any, step: int) -> None:
    """The `step` timeline, with the API of rerun >= 0.23 or the one before."""
    if hasattr(rec, "set_time"):
        rec.set_time("step", sequence=step)
    else:  # pragma: no cover - rerun < 0.23
        rec.set_time_sequence("step", step)


def _circle(center: npt.NDArray[np.float64], radius: float, n: int = 72) -> npt.NDArray[np.float64]:
    a = np.linspace(0.0, 2.0 * np.pi, n + 1)
    return np.stack([center[0] + radius * np.cos(a), center[1] + radius * np.sin(a), np.full(n + 1, center[2])], axis=1)


def _log_world(rr: Any, rec: Any, record: Mapping[str, Any], scenes_dir: Path | None,
               map_points: npt.NDArray[np.float64] | None, map_colors: npt.NDArray[np.uint8] | None) -> None:
    """Static entities: frame convention, map / scene, reference path, goals, instruction."""
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    if map_points is not None and len(map_points):
        rec.log("world/map", rr.Points3D(np.asarray(map_points, dtype=np.float32), colors=map_colors, radii=0.02),
                static=True)
    else:
        _log_scene_mesh(rr, rec, record, scenes_dir)
    geom = episode_geometry(record)
    if len(geom.reference) > 1:
        rec.log("world/reference_path", rr.LineStrips3D([geom.reference], colors=[REFERENCE_RGB], radii=0.04), static=True)
    if len(geom.goals):
        rec.log("world/goals", rr.Points3D(geom.goals, colors=[GOAL_RGB], radii=0.12, labels=["goal"] * len(geom.goals)),
                static=True)
        rec.log("world/goals/radius", rr.LineStrips3D([_circle(g, r) for g, r in zip(geom.goals, geom.radii, strict=True)],
                                                      colors=[GOAL_RGB], radii=0.02), static=True)
    text = f"**{record.get('episode_id')}**: {record.get('instruction', '')}"
    if record.get("error"):
        text += f"\n\n**error**: {record['error']}"
    rec.log("instruction", rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN), static=True)


def _log_scene_mesh(rr: Any, rec: Any, record: Mapping[str, Any], scenes_dir: Path | None) -> None:
    """The scene's triangles with per-face colours, when the scene file is there."""
    path, _ = resolve_scene(record, scenes_dir)
    if path is None:
        return
    from hsgm.scenes.io import load_scene

    try:
        scene = load_scene(path)
    except HsgmError:
        return
    tri = scene.vertices[scene.faces].reshape(-1, 3)
    colors = np.repeat(scene.face_colors, 3, axis=0)
    rec.log("world/scene", rr.Mesh3D(vertex_positions=tri, vertex_colors=colors,
                                     triangle_indices=np.arange(len(tri), dtype=np.uint32).reshape(-1, 3)), static=True)


def _log_path(rr: Any, rec: Any, record: Mapping[str, Any]) -> None:
    """The agent's position and path so far, one entry per step."""
    traj = episode_geometry(record).trajectory
    for step in range(len(traj)):  # one log call per agent step (hundreds at most)
        _set_step(rec, step)
        rec.log("world/agent", rr.Points3D(traj[step:step + 1], colors=[AGENT_RGB], radii=0.15))
        if step:
            rec.log("world/agent_path", rr.LineStrips3D([traj[: step + 1]], colors=[AGENT_RGB], radii=0.05))


def _log_frames(rr: Any, rec: Any, run_dir: Path, record: Mapping[str, Any]) -> None:
    for step, rel in enumerate(record.get("frames") or []):
        path = run_dir / str(rel)
        if path.is_file():
            _set_step(rec, step)
            rec.log("camera/front", rr.EncodedImage(path=path))


def _log_decisions(rr: Any, rec: Any, run_dir: Path, record: Mapping[str, Any]) -> None:
    from hsgm.geometry.frames import habitat_to_internal
    from hsgm.viz.episode_page import COT_FIELDS, action_label

    for d in record.get("decision_log") or []:
        if not isinstance(d, Mapping):
            continue
        _set_step(rec, int(d.get("step", 0)))
        for name, rel in (d.get("images") or {}).items():
            path = run_dir / str(rel)
            if path.is_file():
                rec.log(f"planner/{name}", rr.EncodedImage(path=path))
        lines = [f"**{f}**: {d.get(f)}" for f in COT_FIELDS if d.get(f)]
        lines.append(f"**action**: {action_label(d.get('action'))}" + (" (fallback)" if d.get("fallback") else ""))
        rec.log("planner/text", rr.TextDocument("\n\n".join(lines), media_type=rr.MediaType.MARKDOWN))
        wps = np.asarray(d.get("waypoints") or [], dtype=np.float64).reshape(-1, 3)
        if len(wps):
            rec.log("world/waypoints", rr.Points3D(habitat_to_internal(wps), colors=[WAYPOINT_RGB], radii=0.1,
                                                   labels=[str(k) for k in range(len(wps))]))


def write_rrd(run_dir: Path, episode_id: str, scenes_dir: Path | None = None, out: Path | None = None,
              map_points: npt.NDArray[np.float64] | None = None, map_colors: npt.NDArray[np.uint8] | None = None) -> Path:
    """Write one episode's rerun log (default `RUN_DIR/rerun/<stem>.rrd`); returns its path.

    `map_points` (N, 3, internal frame, m) with `map_colors` (N, 3 uint8) replace the scene
    mesh, e.g. the agent's geometric map.
    """
    rr = _rerun()
    run_dir = Path(run_dir)
    run = load_run(run_dir)
    records = {str(r["episode_id"]): r for r in run.records}
    if str(episode_id) not in records:
        raise HsgmError(f"{run_dir / 'episodes.jsonl'}: no episode '{episode_id}'; ids include {sorted(records)[:5]}")
    return _write(rr, run_dir, records[str(episode_id)], scenes_dir or run.scenes_dir, out, map_points, map_colors)


def _write(rr: Any, run_dir: Path, record: Mapping[str, Any], scenes_dir: Path | None, out: Path | None,
           map_points: npt.NDArray[np.float64] | None, map_colors: npt.NDArray[np.uint8] | None) -> Path:
    path = out or run_dir / RERUN_DIR / f"{page_stem(record['episode_id'])}.rrd"
    path.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream("hsgm", recording_id=f"{run_dir.name}/{record['episode_id']}")
    rec.save(path)
    _log_world(rr, rec, record, scenes_dir, map_points, map_colors)
    _log_path(rr, rec, record)
    _log_frames(rr, rec, run_dir, record)
    _log_decisions(rr, rec, run_dir, record)
    rec.flush()
    rec.disconnect()
    return path


def write_run_rrds(run_dir: Path, scenes_dir: Path | None = None) -> list[Path]:
    """A rerun log for every episode of the run; returns their paths."""
    rr = _rerun()
    run = load_run(Path(run_dir))
    out = []
    for r in run.records:
        points, colors = saved_map(run.run_dir, r)
        out.append(_write(rr, run.run_dir, r, scenes_dir or run.scenes_dir, None, points, colors))
    return out


_MAP_COLORS = {"nav": (170, 170, 170), "obstacle": (40, 40, 40), "stair": (220, 180, 90)}


def saved_map(run_dir: Path, record: Mapping[str, Any]) -> tuple[npt.NDArray[np.float64] | None, npt.NDArray[np.uint8] | None]:
    """The agent's final map saved with the episode (`episodes/<id>/map.npz`), coloured by class."""
    from hsgm.eval.episode import MAP_FILE, safe_episode_dir

    path = Path(run_dir) / "episodes" / safe_episode_dir(str(record.get("episode_id", ""))) / MAP_FILE
    if not path.is_file():
        return None, None
    with np.load(path) as data:
        parts = [(np.asarray(data[k], dtype=np.float64), k) for k in _MAP_COLORS if k in data]
    if not parts:
        return None, None
    points = np.concatenate([p for p, _ in parts])
    colors = np.concatenate([np.tile(np.array(_MAP_COLORS[k], np.uint8), (len(p), 1)) for p, k in parts])
    return points, colors
