"""R2R-style and RxR-style episodes on our scenes (internal frame; written in VLN-CE's formats).

For each scene: sample a start on a floor surface and a goal whose geodesic
distance falls in [5, 20] m (drawn around a target mean of 9.5 m; on multi-floor
scenes a share of goals on another floor), take the navmesh's shortest path, keep
4-7 of its decision points as `reference_path`, describe the route in words, and
run the ground-truth follower for the `_gt` record. Deterministic for a seed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

import numpy as np

from hsgm.datasets.dataset import Dataset, GroundTruth
from hsgm.datasets.gt import GtFollowerConfig, follow
from hsgm.datasets.human import HumanConfig, Walk, describe_human
from hsgm.datasets.instructions import InstructionConfig, describe
from hsgm.datasets.r2r import build_vocab, encode, tokenize_words
from hsgm.datasets.relations import SceneFacts
from hsgm.datasets.route import RouteConfig, read_route
from hsgm.errors import ConfigError
from hsgm.scenes.model import Scene
from hsgm.types import Episode, FloatArray, Goal, Instruction, Pose

FLOOR_TOLERANCE_M = 0.25  # a start / goal lies within this of a floor surface (not on stairs)
STYLES = ("r2r", "rxr", "human")  # human: R2R-CE's format, worded as people write (hsgm.datasets.human)
_STREAM = {"r2r": 0, "rxr": 1, "human": 3}  # the third word of each scene's random seed, by style


class Surface(Protocol):
    """The navmesh queries episode generation uses (internal frame, metres)."""

    def geodesic_distance(self, a: FloatArray, b: FloatArray) -> float: ...

    def shortest_path(self, a: FloatArray, b: FloatArray) -> FloatArray: ...

    def try_step(self, a: FloatArray, b: FloatArray) -> tuple[FloatArray, bool]: ...

    def sample_navigable_point(self, rng: np.random.Generator, floor: int | None = None) -> FloatArray: ...


@dataclass(frozen=True)
class SceneSource:
    """A scene to generate on, the `scene_id` its episodes carry, and its navmesh."""

    scene: Scene
    scene_id: str
    navmesh: Any  # Surface; hsgm.sim.navmesh.NavMesh in practice


@dataclass(frozen=True)
class VlnGenConfig:
    """R2R / RxR episode sampling (defaults: R2R-CE's statistics)."""

    style: str = "r2r"  # "r2r" (15-60 words), "rxr" (60-150 words, en-US) or "human" (R2R-CE train's lengths)
    episodes_per_scene: int = 20
    instructions_per_path: int = 1  # R2R has 3 instructions per trajectory
    min_geodesic_m: float = 5.0
    max_geodesic_m: float = 20.0
    target_mean_m: float = 9.5  # mean of the drawn target distance (R2R-CE val unseen: 8.9)
    goal_radius_m: float = 3.0
    cross_floor_fraction: float = 0.3  # on multi-floor scenes (>= 0.2 required)
    min_reference_points: int = 4
    max_reference_points: int = 7
    goal_candidates: int = 24  # goals tried per start
    max_tries_factor: int = 12  # give up after this many starts per wanted episode
    seed: int = 0
    follower: GtFollowerConfig = field(default_factory=GtFollowerConfig)
    wording: InstructionConfig = field(default_factory=InstructionConfig)
    human: HumanConfig = field(default_factory=HumanConfig)  # the "human" style's wording

    def validate(self) -> None:
        if self.style not in STYLES:
            raise ConfigError(f"style must be one of {', '.join(STYLES)}; got '{self.style}'")
        if not 0 < self.min_geodesic_m < self.target_mean_m < self.max_geodesic_m:
            raise ConfigError("need 0 < min_geodesic_m < target_mean_m < max_geodesic_m")
        if not 2 <= self.min_reference_points <= self.max_reference_points:
            raise ConfigError("need 2 <= min_reference_points <= max_reference_points")


def floor_points(
    surface: Surface, scene: Scene, rng: np.random.Generator, floor: int | None, n: int
) -> list[FloatArray]:
    """Up to `n` navigable points on floor surfaces (not stairs or furniture tops)."""
    heights = {f.index: f.height for f in scene.floors} or {0: 0.0}
    out: list[FloatArray] = []
    for _ in range(4 * n):
        try:
            p = np.asarray(surface.sample_navigable_point(rng, floor), dtype=np.float64)
        except RuntimeError:  # Detour's findRandomPoint fails now and then; draw again
            continue
        if min(abs(p[2] - h) for h in heights.values()) < FLOOR_TOLERANCE_M:
            out.append(p)
            if len(out) == n:
                break
    return out


def floor_index(scene: Scene, p: FloatArray) -> int:
    return scene.floor_of_height(float(p[2]))


def draw_target_distance(rng: np.random.Generator, cfg: VlnGenConfig) -> float:
    """min + Gamma(shape 2) with the configured mean, redrawn until inside the range."""
    scale = (cfg.target_mean_m - cfg.min_geodesic_m) / 2.0
    for _ in range(100):
        d = cfg.min_geodesic_m + rng.gamma(2.0, scale)
        if d <= cfg.max_geodesic_m:
            return float(d)
    return cfg.target_mean_m


def pick_goal(
    src: SceneSource, start: FloatArray, rng: np.random.Generator, cfg: VlnGenConfig, cross: bool
) -> tuple[FloatArray, float] | None:
    """A goal whose geodesic distance from `start` is nearest a drawn target, in range."""
    floors = [f.index for f in src.scene.floors] or [0]
    here = floor_index(src.scene, start)
    others = [f for f in floors if f != here]
    floor = int(rng.choice(others)) if cross and others else (here if len(floors) > 1 else None)
    target = draw_target_distance(rng, cfg)
    best: tuple[float, FloatArray, float] | None = None
    for goal in floor_points(src.navmesh, src.scene, rng, floor, cfg.goal_candidates):
        d = float(src.navmesh.geodesic_distance(start, goal))
        if not (math.isfinite(d) and cfg.min_geodesic_m <= d <= cfg.max_geodesic_m):
            continue
        if best is None or abs(d - target) < best[0]:
            best = (abs(d - target), goal, d)
    return None if best is None else (best[1], best[2])


def reference_points(path: FloatArray, lo: int, hi: int) -> FloatArray:
    """`lo`..`hi` points of `path` at its decision points (largest heading changes).

    Start and goal are always kept; short paths get midpoints of their longest legs.
    """
    path = np.asarray(path, dtype=np.float64).reshape(-1, 3)
    keep = _dedupe(path)
    if len(keep) > hi:
        d = np.diff(keep[:, :2], axis=0)
        heading = np.arctan2(d[:, 1], d[:, 0])
        turn = np.abs((np.diff(heading) + np.pi) % (2 * np.pi) - np.pi)
        turn += np.abs(np.diff(keep[:, 2]))[1:] * 2.0  # stairs ends matter too
        inner = np.sort(np.argsort(-turn)[: hi - 2] + 1)
        keep = keep[np.concatenate(([0], inner, [len(keep) - 1]))]
    while len(keep) < lo:
        seg = np.linalg.norm(np.diff(keep, axis=0), axis=1)
        k = int(np.argmax(seg))
        keep = np.insert(keep, k + 1, (keep[k] + keep[k + 1]) / 2.0, axis=0)
    return keep


def _dedupe(path: FloatArray) -> FloatArray:
    keep = np.ones(len(path), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(path, axis=0), axis=1) > 1e-3
    return path[keep]


@dataclass(frozen=True)
class _Trajectory:
    start: Pose
    goal: FloatArray
    geodesic: float
    path: FloatArray
    gt: GroundTruth


def sample_trajectory(src: SceneSource, rng: np.random.Generator, cfg: VlnGenConfig, cross: bool) -> _Trajectory | None:
    """One start-goal pair, its path and its ground truth; None when this try failed."""
    starts = floor_points(src.navmesh, src.scene, rng, None, 1)
    if not starts:
        return None
    start = starts[0]
    picked = pick_goal(src, start, rng, cfg, cross)
    if picked is None:
        return None
    goal, geodesic = picked
    path = np.asarray(src.navmesh.shortest_path(start, goal), dtype=np.float64)
    pose = Pose(start, float(rng.uniform(-math.pi, math.pi)))
    gt = follow(src.navmesh, pose, goal, cfg.follower)
    if gt is None:
        return None
    return _Trajectory(pose, goal, geodesic, path, gt)


def generate_vln(sources: Sequence[SceneSource], cfg: VlnGenConfig = VlnGenConfig()) -> Dataset:
    """R2R-CE (`style='r2r'` or `'human'`) or RxR-CE (`'rxr'`) episodes over `sources`, with `_gt` records."""
    cfg.validate()
    episodes: list[Episode] = []
    gt: dict[str, GroundTruth] = {}
    trajectory = 0
    for index, src in enumerate(sources):
        rng = np.random.default_rng([cfg.seed, index, _STREAM[cfg.style]])
        facts = SceneFacts.from_scene(src.scene) if cfg.style == "human" else None
        multi = len({f.index for f in src.scene.floors}) > 1
        wanted = math.ceil(cfg.episodes_per_scene / cfg.instructions_per_path)
        made = tries = crossed = 0
        while made < wanted and tries < wanted * cfg.max_tries_factor:
            tries += 1
            cross = multi and crossed < math.ceil(cfg.cross_floor_fraction * (made + 1))
            traj = sample_trajectory(src, rng, cfg, cross)
            if traj is None:
                continue
            crossed += int(floor_index(src.scene, traj.start.position) != floor_index(src.scene, traj.goal))
            for _ in range(cfg.instructions_per_path):
                if sum(e.scene_id == src.scene_id for e in episodes) >= cfg.episodes_per_scene:
                    break
                ep = _episode(src, traj, trajectory, len(episodes), rng, cfg, facts)
                episodes.append(ep)
                gt[ep.episode_id] = traj.gt
            made += 1
            trajectory += 1
    return _with_tokens(cfg.style, episodes, gt)


def _episode(
    src: SceneSource,
    traj: _Trajectory,
    trajectory: int,
    number: int,
    rng: np.random.Generator,
    cfg: VlnGenConfig,
    facts: SceneFacts | None = None,
) -> Episode:
    if facts is not None:  # the human style
        cfg_route = RouteConfig(structure_landmarks=True)
        route = read_route(src.scene, traj.path, traj.start.yaw, cfg_route, (facts.items, facts.boxes))
        text = describe_human(route, Walk.of(traj.path), facts, rng, cfg.human)
    else:
        route = read_route(src.scene, traj.path, traj.start.yaw)
        text = describe(route, rng, cfg.style, cfg.wording)
    inst_id = str(number) if cfg.style == "rxr" else None
    extra: dict[str, Any] = {}
    if cfg.style == "rxr":
        extra["instruction"] = {"annotator_id": "hsgm-generator", "_instruction_id_type": "str"}
    return Episode(
        episode_id=str(number),
        scene_id=src.scene_id,
        start_position=traj.start.position,
        start_yaw=traj.start.yaw,
        instruction=Instruction(text, (), "en-US", inst_id),
        goals=(Goal(traj.goal, cfg.goal_radius_m),),
        reference_path=reference_points(traj.path, cfg.min_reference_points, cfg.max_reference_points),
        geodesic_distance=traj.geodesic,
        trajectory_id=trajectory,
        gt_locations=traj.gt.locations,
        extra=extra,
    )


def _with_tokens(style: str, episodes: list[Episode], gt: dict[str, GroundTruth]) -> Dataset:
    """R2R: integer tokens and a vocabulary; RxR: word tokens, no vocabulary."""
    if style == "rxr":
        eps = tuple(
            replace(
                e,
                instruction=replace(e.instruction, tokens=tuple(tokenize_words(e.instruction.text))),
            )
            for e in episodes
            if e.instruction is not None
        )
        return Dataset("rxr", eps, gt=gt)
    vocab = build_vocab(e.instruction.text for e in episodes if e.instruction is not None)
    eps = tuple(
        replace(e, instruction=replace(e.instruction, tokens=encode(e.instruction.text, vocab)))
        for e in episodes
        if e.instruction is not None
    )
    return Dataset("r2r", eps, vocab=vocab, gt=gt)
