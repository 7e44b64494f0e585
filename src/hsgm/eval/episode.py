"""Run one episode end to end and turn it into an `EpisodeRecord` (never raises).

An episode that raises (bad scene, planner failure after its retries, a bug) is
recorded with its error and counts as a failure; the run goes on.
"""

from __future__ import annotations

import hashlib
import math
import re
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from hsgm.agent import AgentConfig, AgentTask, HSGMAgent, StepRecord
from hsgm.agent.records import MODULES
from hsgm.datasets.dataset import Dataset
from hsgm.datasets.formats import object_goals
from hsgm.datasets.splits import scene_path
from hsgm.errors import ConfigError, HsgmError
from hsgm.eval.metrics import OBJECTNAV_SUCCESS_DISTANCE_M, SUCCESS_DISTANCE_M, episode_metrics, objectnav_metrics
from hsgm.eval.records import DecisionEntry, EpisodeRecord, SubtaskEntry
from hsgm.eval.scenes import LoadedScene, SceneCache
from hsgm.geometry.frames import internal_to_habitat
from hsgm.perception.factory import make_segmenter
from hsgm.planning.factory import make_planner, planner_spec
from hsgm.planning.oracle import PrivilegedInfo
from hsgm.planning.vlm import VLMConfig
from hsgm.sim.env import EnvConfig, NavEnv
from hsgm.types import Episode, FloatArray


@dataclass(frozen=True)
class EpisodeConfig:
    """How each episode is run (shared by every worker)."""

    planner: str = "heuristic"  # heuristic | oracle | vlm
    planner_config: Any = None  # the heuristic's or the oracle's own config (None: its defaults); the VLM's is `vlm`
    segmenter: str = "gt"  # gt | yoloe
    segmenter_kwargs: dict[str, Any] = field(default_factory=dict)
    agent: AgentConfig = field(default_factory=AgentConfig)
    env: EnvConfig = field(default_factory=EnvConfig)
    vlm: VLMConfig = field(default_factory=VLMConfig)
    scenes_dir: Path | None = None  # where scene_ids resolve (None: the built-in data directory)
    episode_time_limit_s: float = 1800.0  # wall-clock limit per episode
    objectnav_success_m: float = OBJECTNAV_SUCCESS_DISTANCE_M  # habitat's 0.1 m; the paper's 0.3 m
    save_images: bool = True  # write the decision images and video frames under RUN_DIR/episodes/<id>/
    run_dir: Path | None = None
    dataset_name: str = ""

    def __post_init__(self) -> None:
        if not self.episode_time_limit_s > 0:  # NaN too
            raise ConfigError(f"--episode-time-limit must be > 0 seconds, got {self.episode_time_limit_s}")
        if not (self.objectnav_success_m > 0 and math.isfinite(self.objectnav_success_m)):
            raise ConfigError(f"--objectnav-success must be a distance > 0 m, got {self.objectnav_success_m}")


def run_episode(episode: Episode, dataset: Dataset, settings: EpisodeConfig, scenes: SceneCache) -> EpisodeRecord:
    """Run `episode` and return its record; errors become a record with `error` set."""
    t0 = time.perf_counter()
    base = _base_record(episode, settings)
    try:
        loaded = scenes.get(scene_path(episode.scene_id, settings.scenes_dir,
                                       _where(dataset, episode)))
        record = _run(episode, dataset, settings, loaded, base)
    except HsgmError as exc:
        record = {**base, "error": str(exc)}
    except Exception as exc:  # a bug must cost one episode, not the run
        record = {**base, "error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc(limit=8)}
    record["wall_s"] = round(time.perf_counter() - t0, 3)
    return record  # type: ignore[return-value]


def _where(dataset: Dataset, episode: Episode) -> Any:
    from hsgm.datasets.validate import Where

    return Where(str(dataset.path), episode.episode_id)


def _check_start(episode: Episode, dataset: Dataset, settings: EpisodeConfig, loaded: LoadedScene) -> None:
    """Refuse a start off the navmesh, naming it as the file gives it (habitat frame)."""
    from hsgm.datasets.validate import file_point

    tolerance = settings.env.start_tolerance_m
    if not loaded.navmesh.is_navigable(episode.start_position, tolerance):
        raise _where(dataset, episode).fail(
            "start_position", f"{file_point(episode.start_position)} is off the navigable surface of scene "
            f"'{loaded.scene.name}' (none right under or over it within {tolerance} m; hsgm scene info shows it)")


def _base_record(episode: Episode, settings: EpisodeConfig) -> dict[str, Any]:
    text = episode.instruction.text if episode.instruction else ""
    if episode.object_category and not text:
        text = AgentTask.objectnav(episode.object_category).instruction
    tokens = _token_count(episode, text)
    return {
        "episode_id": episode.episode_id, "scene_id": episode.scene_id, "dataset": settings.dataset_name,
        "task": "objectnav" if episode.object_category else "vln", "planner": settings.planner,
        "instruction": text, "instruction_tokens": tokens,
        "language": episode.instruction.language if episode.instruction else "en-US",
        "error": None, "metrics": {}, "steps": 0, "decisions": 0,
    }


def _token_count(episode: Episode, text: str) -> int:
    """Instruction length in tokens: R2R pads its token ids with 0, so only non-zero ids count."""
    toks = episode.instruction.tokens if episode.instruction else ()
    if not toks:
        return len(text.split())
    return sum(1 for t in toks if not (isinstance(t, int) and t == 0))


def _task(episode: Episode, settings: EpisodeConfig) -> AgentTask:
    """What the episode asks: its instruction (or ObjectNav target), success radius and step cap."""
    extra: dict[str, Any] = {"episode_id": episode.episode_id, "max_steps": settings.env.max_steps}
    if episode.object_category:
        return AgentTask.objectnav(episode.object_category, goal_radius=settings.objectnav_success_m, **extra)
    text = episode.instruction.text if episode.instruction else ""
    language = episode.instruction.language if episode.instruction else "en-US"
    radius = episode.goals[0].radius if episode.goals else SUCCESS_DISTANCE_M
    return AgentTask(text, kind="vln", language=language, goal_radius=radius, **extra)


def _privileged(episode: Episode, goal_targets: FloatArray, loaded: LoadedScene) -> PrivilegedInfo:
    """What only the simulator knows of the episode (the goal, a path to it, the geodesic), for a
    planner built with it (the oracle); the ObjectNav goal is the view point `_objectnav_oracle_goal` picks."""
    if episode.object_category:
        if not len(goal_targets):
            return PrivilegedInfo(episode.episode_id)
        best = _objectnav_oracle_goal(loaded, episode, goal_targets)
        return PrivilegedInfo(episode.episode_id, best, loaded.navmesh.shortest_path(episode.start_position, best),
                              _geodesic_to(loaded, best))
    reference = episode.gt_locations if episode.gt_locations is not None else episode.reference_path
    goal = goal_targets[0] if len(goal_targets) else None
    return PrivilegedInfo(episode.episode_id, goal, reference, None if goal is None else _geodesic_to(loaded, goal))


def _geodesic_to(loaded: LoadedScene, goal: FloatArray) -> Callable[[FloatArray], FloatArray]:
    """The navmesh's geodesic distance (m) from each of (N, 3) internal points to `goal`; inf where none."""
    target = np.asarray(goal, dtype=np.float64).copy()

    def distance(points: FloatArray) -> FloatArray:
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        return np.array([loaded.navmesh.geodesic_distance(p, target) for p in pts], dtype=np.float64)

    return distance


def _objectnav_oracle_goal(loaded: LoadedScene, episode: Episode, view_points: FloatArray) -> FloatArray:
    """The oracle's ObjectNav target: of the view points 0.5 m or less from the nearest of the
    closest few, the one nearest that view point's object side, so that stopping near it stays
    inside the view-point area (success is within 0.1 m of a view point)."""
    geo = np.array([loaded.navmesh.geodesic_distance(episode.start_position, v) for v in view_points])
    finite = np.isfinite(geo)
    if not finite.any():
        return np.asarray(view_points[0], dtype=np.float64)
    first = view_points[int(np.argmin(np.where(finite, geo, np.inf)))]
    near = view_points[np.linalg.norm(view_points[:, :2] - first[:2], axis=1) <= 1.5]
    # the view point of that group with the most neighbours: the middle of the covered area
    crowd = (np.linalg.norm(near[:, None, :2] - near[None, :, :2], axis=2) < 0.5).sum(axis=1)
    return np.asarray(near[int(np.argmax(crowd))], dtype=np.float64)


def _goal_targets(episode: Episode, dataset: Dataset) -> FloatArray:
    """VLN: the goal position(s); ObjectNav: every view point of every goal object of the category."""
    if episode.object_category:
        goals = object_goals(dataset, episode) or ()
        vps = [v.position for g in goals for v in g.view_points] or [g.position for g in goals]
        if not vps:
            vps = [vp for g in episode.goals if g.view_points is not None for vp in g.view_points]
        return np.array(vps, dtype=np.float64).reshape(-1, 3)
    return np.array([g.position for g in episode.goals], dtype=np.float64).reshape(-1, 3)


def _build_agent(scene_loaded: LoadedScene, settings: EpisodeConfig,
                 privileged: Callable[[], PrivilegedInfo]) -> HSGMAgent:
    """The agent of one episode; `privileged` is called only for a planner built with it (the oracle)."""
    seg_kwargs = dict(settings.segmenter_kwargs)
    if settings.segmenter == "gt":
        seg_kwargs.setdefault("instance_table", scene_loaded.scene.instances)
    segmenter = make_segmenter(settings.segmenter, **seg_kwargs)
    spec = planner_spec(settings.planner)
    vlm = replace(settings.vlm, cot=settings.agent.cot)
    own = next((c for c in (settings.planner_config, vlm) if isinstance(c, spec.config)), None)
    kwargs: dict[str, Any] = {} if own is None else {"config": own}
    planner = make_planner(settings.planner, privileged=privileged() if spec.privileged else None, **kwargs)
    config = replace(settings.agent, tracker=spec.tracker(settings.agent.tracker))
    return HSGMAgent(config, planner, segmenter)


def _run(episode: Episode, dataset: Dataset, settings: EpisodeConfig, loaded: LoadedScene,
         base: dict[str, Any]) -> dict[str, Any]:
    _check_start(episode, dataset, settings, loaded)
    env = NavEnv(loaded.scene, loaded.navmesh, settings.env)
    targets = _goal_targets(episode, dataset)
    agent = _build_agent(loaded, settings, lambda: _privileged(episode, targets, loaded))
    agent.reset(_task(episode, settings))
    env.reset(options={"episode": episode})
    positions = [env.pose.position.copy()]
    frames: list[str] = []
    deadline = time.perf_counter() + settings.episode_time_limit_s
    terminated = truncated = timed_out = False
    images_dir = _images_dir(settings, episode)
    while not (terminated or truncated or timed_out):  # the limit is checked after a step: at least one runs
        obs = env.typed_observation()
        if images_dir is not None:
            frames.append(_save_frame(images_dir, settings, len(positions) - 1, obs.views["front"].rgb))
        action = agent.act(obs)
        _, _, terminated, truncated, _ = env.step(action)
        positions.append(env.pose.position.copy())
        timed_out = time.perf_counter() > deadline and not (terminated or truncated)
    path = np.array(positions)
    if images_dir is not None:
        _save_map(images_dir, agent)
    metrics = _metrics(episode, dataset, settings, loaded, path, targets, env, stopped=terminated)
    return {
        **base, "metrics": metrics, "stopped": bool(terminated), "timed_out": timed_out,
        "multi_floor": _multi_floor(loaded, episode, targets),
        "steps": env.steps, "decisions": sum(len(r.decisions) for r in agent.records),
        "timings_ms": _timings(agent.records),
        "tokens": {"prompt": sum(d.decision.prompt_tokens for r in agent.records for d in r.decisions),
                   "completion": sum(d.decision.completion_tokens for r in agent.records for d in r.decisions)},
        "cost_usd": float(sum(d.decision.cost_usd for r in agent.records for d in r.decisions)),
        "backtrack": {"triggers": agent.backtrack_triggers, "recoveries": agent.backtrack_recoveries},
        "trajectory": _hab(path), "reference_path": _hab(episode.reference_path),
        "goals": [{"position": _hab(t[None])[0], "radius": (episode.goals[0].radius if episode.goals else 0.1)}
                  for t in targets[:50]],
        "subtasks": _subtasks(agent),
        "decision_log": _decision_log(agent.records, images_dir, settings),
        "frames": frames,
    }


def _subtasks(agent: HSGMAgent) -> list[SubtaskEntry]:
    ends = agent.subtask_ends()
    return [{"text": s.text, "status": status, "directives": [d.kind.value for d in s.directives],
             "end": _hab(ends[k][None])[0] if k < len(ends) else None}
            for k, (s, status) in enumerate(zip(agent.subtasks, agent.subtask_statuses(), strict=True))]


def _metrics(episode: Episode, dataset: Dataset, settings: EpisodeConfig, loaded: LoadedScene, path: FloatArray,
             targets: FloatArray, env: NavEnv, stopped: bool) -> dict[str, float]:
    geodesic = loaded.navmesh.geodesic_distance
    if len(targets) == 0:
        raise HsgmError(f"episode {episode.episode_id}: it has no goal (a test split?): it cannot be scored")
    if episode.object_category:
        m = objectnav_metrics(path, targets, geodesic, stopped=stopped, steps=env.steps, collisions=env.collisions,
                              success_distance=settings.objectnav_success_m)
    else:
        gt = dataset.gt.get(episode.episode_id)
        reference = gt.locations if gt is not None else episode.gt_locations
        m = episode_metrics(path, targets[0], geodesic, stopped=stopped, reference=reference,
                            shortest_distance=episode.geodesic_distance, steps=env.steps,
                            collisions=env.collisions, success_distance=episode.goals[0].radius)
    along = [min(geodesic(p, t) for t in targets[:64]) for p in path[:: max(1, len(path) // 200)]]
    m["oracle_ne"] = float(min([*along, m["ne"]]))
    return m


def _multi_floor(loaded: LoadedScene, episode: Episode, targets: FloatArray) -> bool:
    if len(targets) == 0:
        return False
    return loaded.navmesh.floor_of(episode.start_position) != loaded.navmesh.floor_of(targets[0])


def _timings(records: list[StepRecord]) -> dict[str, list[float]]:
    out: dict[str, list[float]] = {}
    for key in (*MODULES, "decision_step", "follow_step"):
        values = [r.timings_ms[key] for r in records if key in r.timings_ms]
        out[key] = [round(float(sum(values)), 3), len(values)]
    steps = [r.timings_ms.get("decision_step", r.timings_ms.get("follow_step", 0.0)) for r in records]
    out["step"] = [round(float(sum(steps)), 3), len(steps)]
    return out


def _hab(points: FloatArray | None) -> list[list[float]]:
    if points is None or len(points) == 0:
        return []
    return [[round(float(c), 4) for c in p] for p in internal_to_habitat(np.asarray(points))]


def _images_dir(settings: EpisodeConfig, episode: Episode) -> Path | None:
    if not settings.save_images or settings.run_dir is None:
        return None
    d = settings.run_dir / "episodes" / safe_episode_dir(episode.episode_id)
    d.mkdir(parents=True, exist_ok=True)
    return d


_UNSAFE_NAME = re.compile(r"[^A-Za-z0-9_.-]")


def safe_episode_dir(episode_id: str) -> str:
    """The folder name of an episode's images under RUN_DIR/episodes/: the id itself when it is a
    plain name, else its safe characters plus a hash of the id (never '.', '..' or a path; distinct
    ids stay apart). The records keep the id unchanged."""
    text = str(episode_id)
    safe = _UNSAFE_NAME.sub("_", text).strip(".")
    if safe == text and safe:
        return text
    return f"{safe[:80] or 'episode'}-{hashlib.sha256(text.encode('utf-8')).hexdigest()[:10]}"


MAP_FILE = "map.npz"  # per episode: the agent's final geometric map, for the rerun log


def _save_map(images_dir: Path, agent: HSGMAgent) -> None:
    """The active floor's map (voxel centres, internal frame, m) as `episodes/<id>/map.npz`."""
    layer = agent.map.geometric()
    np.savez_compressed(images_dir / MAP_FILE, nav=layer.nav_points.astype(np.float32),
                        obstacle=layer.obstacle_points.astype(np.float32), stair=layer.stair_points.astype(np.float32))


def _save_frame(images_dir: Path, settings: EpisodeConfig, step: int, rgb: np.ndarray) -> str:
    from PIL import Image

    path = images_dir / f"frame_{step:04d}.jpg"
    Image.fromarray(rgb).resize((320, 240)).save(path, quality=80)
    assert settings.run_dir is not None
    return str(path.relative_to(settings.run_dir))


def _decision_log(records: list[StepRecord], images_dir: Path | None, settings: EpisodeConfig) -> list[DecisionEntry]:
    from PIL import Image

    log: list[DecisionEntry] = []
    for rec in records:
        for k, d in enumerate(rec.decisions):
            entry: DecisionEntry = {
                "step": rec.step, "subtask_index": d.subtask_index, "subtask": d.subtask_text,
                "action": d.decision.action.label, "movement": d.decision.movement,
                "observation": d.decision.observation, "thought": d.decision.thought, "plan": d.decision.plan,
                "raw_text": d.decision.raw_text[:4000], "fallback": d.decision.fallback,
                "fallback_reason": d.decision.fallback_reason, "prompt_tokens": d.decision.prompt_tokens,
                "completion_tokens": d.decision.completion_tokens, "latency_s": round(d.decision.latency_s, 4),
                "waypoints": _hab(d.waypoints), "images": {},
            }
            if images_dir is not None and settings.run_dir is not None and k == 0:
                for name, image in d.images.named():
                    if name in ("front", "bev"):
                        path = images_dir / f"step_{rec.step:04d}_{name}.jpg"
                        Image.fromarray(image).save(path, quality=85)
                        entry["images"][name] = str(path.relative_to(settings.run_dir))
            log.append(entry)
    return log
