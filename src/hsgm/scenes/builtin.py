"""Built-in procedural houses: a fixed list of (seed, floors), generated once and cached.

`builtin_house(i)` generates house i on first use and keeps it as
`data_dir()/scenes/<name>.glb` + `<name>.semantic.json`; later calls load the file.
"""

from __future__ import annotations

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


def builtin_name(index: int) -> str:
    seed, floors = _entry(index)
    return f"house_v{GENERATOR_VERSION}_s{seed}_{floors}f"


def builtin_path(index: int) -> Path:
    """Where built-in house `index` is cached (it may not exist yet)."""
    return data_dir() / "scenes" / f"{builtin_name(index)}.glb"


def builtin_house(index: int) -> Scene:
    """Built-in house `index` (0-based), generated and cached on first use."""
    path = builtin_path(index)
    if path.is_file():
        return load_scene(path)
    seed, floors = _entry(index)
    scene = generate_house(seed, floors)
    tmp = path.with_name(path.stem + ".partial.glb")
    save_scene(scene, tmp)
    tmp.with_name(tmp.stem + ".semantic.json").replace(path.with_name(path.stem + ".semantic.json"))
    tmp.replace(path)
    return scene


def _entry(index: int) -> tuple[int, int]:
    if not 0 <= index < len(BUILTIN_HOUSES):
        raise SceneError(f"built-in house index {index} is out of range; there are {len(BUILTIN_HOUSES)} (0-{len(BUILTIN_HOUSES) - 1})")
    return BUILTIN_HOUSES[index]
