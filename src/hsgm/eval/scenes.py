"""Per-process cache of loaded scenes and their navmeshes (an evaluation reuses both)."""

from __future__ import annotations

import logging
import threading
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path

from hsgm.scenes.io import load_scene
from hsgm.scenes.model import Scene
from hsgm.sim.navmesh import NavMesh


@dataclass(frozen=True)
class LoadedScene:
    scene: Scene
    navmesh: NavMesh
    path: Path


class SceneCache:
    """Keeps the `capacity` most recently used scenes; thread-safe."""

    def __init__(self, capacity: int = 4) -> None:
        self.capacity = capacity
        self._items: OrderedDict[Path, LoadedScene] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, path: Path) -> LoadedScene:
        path = Path(path).resolve()
        with self._lock:
            if path in self._items:
                self._items.move_to_end(path)
                return self._items[path]
        loaded = _load(path)
        with self._lock:
            self._items[path] = loaded
            while len(self._items) > self.capacity:
                self._items.popitem(last=False)
        return loaded


def _load(path: Path) -> LoadedScene:
    scene = load_scene(path)
    baked = path.with_name(path.stem + ".navmesh")
    navmesh = None
    if baked.is_file() and baked.stat().st_mtime >= path.stat().st_mtime:
        try:
            navmesh = NavMesh.load(baked)
        except Exception as exc:  # a stale or broken bake is rebuilt below
            logging.getLogger("hsgm").warning("ignoring baked navmesh %s (%s); rebuilding it", baked, exc)
            navmesh = None
    if navmesh is None:
        navmesh = NavMesh.from_scene(scene)
        try:
            navmesh.save(baked)
        except OSError as exc:  # a read-only scenes directory: keep the navmesh in memory only
            logging.getLogger("hsgm").info("could not bake the navmesh next to %s: %s", path, exc)
    return LoadedScene(scene, navmesh, path)
