"""A tiny R2R-format dataset on the two-room sample house, written in code for runner tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hsgm.datasets.dataset import Dataset
from hsgm.datasets.formats import save_dataset
from hsgm.scenes import samples, save_scene
from hsgm.sim.navmesh import NavMesh
from hsgm.types import Episode, Goal, Instruction

SCENE_ID = "test/two_room_house/two_room_house.glb"
ROUTES = (
    ((2.5, 2.0), (6.5, 1.5), "Walk into the kitchen and stop at the fridge."),
    ((6.0, 2.0), (1.2, 2.6), "Leave the kitchen and stop next to the sofa."),
    ((3.0, 3.0), (6.5, 2.8), "Go through the doorway and stop by the counter."),
    ((5.0, 1.0), (2.5, 2.5), "Walk back into the living room and stop at the table."),
)


def write_tiny_dataset(root: Path, n: int = 2, bad_start: bool = False) -> tuple[Path, Path]:
    """Scenes dir and dataset file with `n` episodes; `bad_start` puts episode 0 under the table."""
    scenes = root / "scenes"
    scene = samples.two_room_house()
    save_scene(scene, scenes / SCENE_ID)
    nm = NavMesh.from_scene(scene)
    episodes = []
    for i, (a, b, text) in enumerate(ROUTES[:n]):
        start = np.array([*((1.3, 1.2) if bad_start and i == 0 else a), 0.0])
        goal = np.array([*b, 0.0])
        path = nm.shortest_path(nm.snap_point(start) if not (bad_start and i == 0) else start, goal)
        episodes.append(Episode(str(i), SCENE_ID, start, 0.0, Instruction(text, tuple(text.lower().split())),
                                (Goal(goal, 3.0),), path if len(path) else np.stack([start, goal]),
                                nm.geodesic_distance(start, goal) if not (bad_start and i == 0) else 5.0, i))
    data = save_dataset(Dataset("r2r", tuple(episodes), vocab={"word_list": []}), root / "data/val/val.json.gz",
                        with_gt=False)
    return scenes, data
