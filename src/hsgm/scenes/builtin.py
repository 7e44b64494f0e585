"""Built-in procedural houses: fixed lists of (seed, floors), generated once and cached.

`builtin_house(i)` (spine style) and `builtin_open_house(i)` (open style) generate
house i on first use and keep it as `data_dir()/scenes/<name>.glb` +
`<name>.semantic.json`; later calls load the file. Each style has its own generator
version, in the file names, so a change to one style rebuilds only its caches.
"""

from __future__ import annotations

import os
import threading
from pathlib import Path

from hsgm.errors import SceneError
from hsgm.paths import data_dir
from hsgm.scenes.house import generate_house
from hsgm.scenes.io import load_scene, save_scene
from hsgm.scenes.model import Scene

GENERATOR_VERSION = 2  # bump when the generator changes its output, so caches are rebuilt
BUILTIN_HOUSES: tuple[tuple[int, int], ...] = (
    (1, 2), (2, 1), (3, 1), (4, 2), (5, 1), (6, 1), (7, 2), (8, 1), (9, 2), (10, 1), (11, 1), (12, 2),
)  # (seed, floors); 5 of 12 have two floors

OPEN_GENERATOR_VERSION = 6  # the open style's version: bump when its output changes
BUILTIN_OPEN_HOUSES: tuple[tuple[int, int], ...] = (
    (101, 2), (102, 1), (103, 2), (104, 1), (105, 2), (106, 2), (107, 1), (108, 2), (109, 1), (110, 2),
    (111, 2), (112, 1),
    (113, 2), (114, 1), (115, 2), (116, 1), (117, 2), (118, 1), (119, 2), (120, 1),
)  # (seed, floors); indices 0-11 (7 two-floor) for validation splits, 12-19 (4 two-floor) for training


def builtin_name(index: int) -> str:
    seed, floors = _entry(index)
    return f"house_v{GENERATOR_VERSION}_s{seed}_{floors}f"


def builtin_path(index: int) -> Path:
    """Where built-in house `index` is cached (it may not exist yet)."""
    return data_dir() / "scenes" / f"{builtin_name(index)}.glb"


def builtin_house(index: int) -> Scene:
    """Built-in house `index` (0-based), generated and cached on first use."""
    seed, floors = _entry(index)
    return _cached(builtin_path(index), seed, floors, "spine")


def builtin_open_name(index: int) -> str:
    seed, floors = _entry(index, BUILTIN_OPEN_HOUSES, "open ")
    return f"house_open_v{OPEN_GENERATOR_VERSION}_s{seed}_{floors}f"


def builtin_open_path(index: int) -> Path:
    """Where built-in open-style house `index` is cached (it may not exist yet)."""
    return data_dir() / "scenes" / f"{builtin_open_name(index)}.glb"


def builtin_open_house(index: int) -> Scene:
    """Built-in open-style house `index` (0-based), generated and cached on first use."""
    seed, floors = _entry(index, BUILTIN_OPEN_HOUSES, "open ")
    return _cached(builtin_open_path(index), seed, floors, "open")


def _cached(path: Path, seed: int, floors: int, style: str) -> Scene:
    if path.is_file():
        return load_scene(path)
    scene = generate_house(seed, floors, style=style)
    # a temporary name of this process and thread: builders racing for one house each write their
    # own copy (the same bytes) and move it into place
    tmp = path.with_name(f"{path.stem}.partial-{os.getpid()}-{threading.get_ident()}.glb")
    save_scene(scene, tmp)
    tmp.with_name(tmp.stem + ".semantic.json").replace(path.with_name(path.stem + ".semantic.json"))
    tmp.replace(path)
    return scene


def _entry(index: int, houses: tuple[tuple[int, int], ...] = BUILTIN_HOUSES, kind: str = "") -> tuple[int, int]:
    if not 0 <= index < len(houses):
        raise SceneError(f"built-in {kind}house index {index} is out of range; there are {len(houses)} (0-{len(houses) - 1})")
    return houses[index]
