"""Scene files: `.glb` (habitat's y-up) + `<name>.semantic.json`, and any mesh via trimesh.

The `.glb` holds one node per instance, named `instance_<id>`, with per-face
colours as (unshared) vertex colours. The sidecar holds the instance, room,
floor and doorway tables in habitat's frame.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from hsgm.errors import SceneError
from hsgm.geometry.frames import habitat_to_internal, internal_to_habitat
from hsgm.scenes.model import Doorway, Floor, Instance, Room, Scene

SIDECAR_FORMAT = "hsgm-semantic/2"  # 2 adds each instance's fine-grained `name`
READABLE_SIDECAR_FORMATS = ("hsgm-semantic/1", SIDECAR_FORMAT)
MESH_SUFFIXES = (".glb", ".gltf", ".ply", ".obj")
_NODE = re.compile(r"instance_(\d+)")


def sidecar_path(mesh_path: Path) -> Path:
    """`dir/name.glb` -> `dir/name.semantic.json`."""
    return mesh_path.with_name(mesh_path.stem + ".semantic.json")


def save_scene(scene: Scene, path: str | Path) -> Path:
    """Write `scene` as `path` (.glb) and its sidecar next to it; returns the .glb path."""
    import trimesh

    path = Path(path)
    if path.suffix.lower() != ".glb":
        raise SceneError(f"{path}: scenes are written as .glb; give a path ending in .glb")
    path.parent.mkdir(parents=True, exist_ok=True)
    tm_scene = trimesh.Scene()
    order = np.argsort(scene.face_instance, kind="stable")
    ids, starts = np.unique(scene.face_instance[order], return_index=True)
    ends = np.append(starts[1:], len(order))
    for iid, s, e in zip(ids.tolist(), starts, ends, strict=True):
        face_idx = order[s:e]
        tri = scene.vertices[scene.faces[face_idx]].reshape(-1, 3)
        colors = np.repeat(scene.face_colors[face_idx], 3, axis=0)
        rgba = np.concatenate([colors, np.full((len(colors), 1), 255, np.uint8)], axis=1)
        mesh = trimesh.Trimesh(
            vertices=internal_to_habitat(tri),
            faces=np.arange(len(tri)).reshape(-1, 3),
            vertex_colors=rgba,
            process=False,
        )
        tm_scene.add_geometry(mesh, node_name=f"instance_{iid}", geom_name=f"instance_{iid}")
    tm_scene.export(path)
    sidecar_path(path).write_text(json.dumps(_sidecar(scene), indent=1))
    return path


def load_scene(path: str | Path, up_axis: str | None = None) -> Scene:
    """Load a scene file; semantics come from the sidecar when there is one.

    `up_axis`: the mesh's up axis, 'y' (glTF, habitat) or 'z' (most .ply scans);
    by default 'z' for .ply and 'y' for everything else.
    """
    path = Path(path)
    if not path.is_file():
        raise SceneError(f"{path}: scene file not found; check the path or the scenes directory")
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise SceneError(f"{path}: unsupported scene format '{path.suffix}'; use one of {', '.join(MESH_SUFFIXES)}")
    up = up_axis or ("z" if path.suffix.lower() == ".ply" else "y")
    if up not in ("y", "z"):
        raise SceneError(f"{path}: up axis must be 'y' or 'z', got '{up}'")
    parts = _read_mesh_parts(path)
    side = sidecar_path(path)
    meta = _read_sidecar(side) if side.is_file() else None
    return _assemble(path, parts, up, meta)


def _read_mesh_parts(path: Path) -> list[tuple[str, Any]]:
    import trimesh

    try:
        loaded: Any = trimesh.load(str(path), force="scene", process=False)
    except Exception as exc:  # trimesh raises many types for corrupt files
        raise SceneError(f"{path}: cannot read the mesh ({type(exc).__name__}: {exc}); is the file complete?") from exc
    parts: list[tuple[str, Any]] = []
    for node in loaded.graph.nodes_geometry:
        transform, geom_name = loaded.graph[node]
        geom = loaded.geometry.get(geom_name)
        if geom is None or not hasattr(geom, "faces") or len(geom.faces) == 0:
            continue
        mesh = geom.copy()
        mesh.apply_transform(transform)
        parts.append((str(node), mesh))
    if not parts:
        raise SceneError(f"{path}: the file holds no triangles")
    return parts


def _face_colors(mesh: Any) -> npt.NDArray[np.uint8]:
    visual = mesh.visual
    try:
        if visual.kind == "texture":
            visual = visual.to_color()
        if visual.kind == "vertex":
            vc = np.asarray(visual.vertex_colors)[:, :3].astype(np.float64)
            return np.asarray(vc[mesh.faces].mean(axis=1).round(), dtype=np.uint8)
        if visual.kind == "face":
            return np.asarray(visual.face_colors)[:, :3].astype(np.uint8)
    except Exception:  # a broken texture: fall back to grey rather than fail the load
        pass
    return np.full((len(mesh.faces), 3), 160, dtype=np.uint8)


def _assemble(path: Path, parts: list[tuple[str, Any]], up: str, meta: dict[str, Any] | None) -> Scene:
    verts, faces, colors, inst = [], [], [], []
    instances: dict[int, Instance] = {}
    offset = 0
    for k, (node, mesh) in enumerate(parts):
        match = _NODE.fullmatch(node)
        iid = int(match.group(1)) if (match and meta is not None) else k
        v = np.asarray(mesh.vertices, dtype=np.float64)
        v = habitat_to_internal(v) if up == "y" else v
        verts.append(v)
        faces.append(np.asarray(mesh.faces, dtype=np.int64) + offset)
        colors.append(_face_colors(mesh))
        inst.append(np.full(len(mesh.faces), iid, dtype=np.int32))
        offset += len(v)
        if meta is None:
            instances[iid] = Instance(iid, "object")
    if meta is not None:
        instances = meta["instances"]
    vertices = np.concatenate(verts).astype(np.float32)
    face_arr = np.concatenate(faces).astype(np.int32)
    face_colors = np.concatenate(colors)
    face_instance = np.concatenate(inst)
    if meta is not None:
        floors, rooms, doorways, metadata = meta["floors"], meta["rooms"], meta["doorways"], meta["metadata"]
    else:
        floors = detect_floors(vertices, face_arr)
        if not floors:
            raise SceneError(f"{path}: the mesh has no floor (no large upward-facing surface); "
                             "is the up axis right? try --up-axis z or --up-axis y")
        rooms, doorways, metadata = (), (), {"source": str(path)}
    try:
        return Scene(path.stem, vertices, face_arr, face_colors, face_instance, instances,
                     tuple(rooms), tuple(floors), tuple(doorways), metadata)
    except SceneError as exc:
        raise SceneError(f"{path}: {exc}") from exc


def detect_floors(vertices: npt.NDArray[np.float32], faces: npt.NDArray[np.int32],
                  min_area_m2: float = 2.0, min_separation_m: float = 1.5) -> list[Floor]:
    """Storeys of an unlabelled mesh: heights with large upward-facing area (z-up input)."""
    tri = vertices[faces].astype(np.float64)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area2 = np.linalg.norm(n, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        nz = n[:, 2] / area2
    up = (nz > 0.95) & (area2 > 0)
    if not np.any(up):
        return []
    z = tri[up, :, 2].mean(axis=1)
    area = 0.5 * area2[up]
    bins = np.arange(z.min() - 0.05, z.max() + 0.1, 0.05)
    hist, edges = np.histogram(z, bins=bins, weights=area)
    floors: list[float] = []
    for b in np.argsort(hist)[::-1]:
        if hist[b] < min_area_m2:
            break
        h = float(0.5 * (edges[b] + edges[b + 1]))
        if all(abs(h - f) >= min_separation_m for f in floors):
            floors.append(h)
    floors.sort()
    # A storey's "floor" is the lowest large surface; tables and beds lie within 1.5 m above.
    return [Floor(i, h) for i, h in enumerate(floors)]


def _sidecar(scene: Scene) -> dict[str, Any]:
    def hab(xyz: npt.ArrayLike) -> list[float]:
        return [round(float(c), 6) for c in internal_to_habitat(xyz)]

    return {
        "format": SIDECAR_FORMAT,
        "name": scene.name,
        "frame": "habitat (y up, metres)",
        "instances": [
            {"id": i.id, "category": i.category, "room_id": i.room_id, "color_name": i.color_name, "texture": i.texture,
             **({"name": i.name} if i.name is not None else {})}
            for i in sorted(scene.instances.values(), key=lambda i: i.id)
        ],
        "rooms": [
            {"id": r.id, "type": r.type, "floor": r.floor,
             "polygon": [hab([x, y, _floor_height(scene, r.floor)]) for x, y in r.polygon]}
            for r in scene.rooms
        ],
        "floors": [{"index": f.index, "height": f.height, "ceiling_height": f.ceiling_height} for f in scene.floors],
        "doorways": [
            {"center": hab([d.center[0], d.center[1], _floor_height(scene, d.floor)]), "width": d.width,
             "floor": d.floor, "rooms": list(d.rooms), "axis": d.axis}
            for d in scene.doorways
        ],
        "metadata": dict(scene.metadata),
    }


def _optional_str(value: Any) -> str | None:
    return None if value is None else str(value)


def _floor_height(scene: Scene, index: int) -> float:
    return next((f.height for f in scene.floors if f.index == index), 0.0)


def _read_sidecar(path: Path) -> dict[str, Any]:
    try:
        raw = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise SceneError(f"{path}: cannot read the semantic sidecar ({exc}); delete it to load the mesh without semantics") from exc
    field = "?"
    try:
        field = "format"
        if raw.get("format") not in READABLE_SIDECAR_FORMATS:
            raise SceneError(f"{path}: field 'format' must be one of {', '.join(READABLE_SIDECAR_FORMATS)}, "
                             f"got {raw.get('format')!r}")
        field = "instances"
        instances = {
            int(i["id"]): Instance(int(i["id"]), str(i["category"]), i.get("room_id"), i.get("color_name"),
                                   i.get("texture", "plain"), _optional_str(i.get("name")))
            for i in raw["instances"]
        }
        field = "rooms"
        rooms = [
            Room(int(r["id"]), str(r["type"]), int(r["floor"]), habitat_to_internal(np.asarray(r["polygon"], float))[:, :2])
            for r in raw["rooms"]
        ]
        field = "floors"
        floors = [Floor(int(f["index"]), float(f["height"]), float(f.get("ceiling_height", 2.7))) for f in raw["floors"]]
        field = "doorways"
        doorways = [
            Doorway(habitat_to_internal(np.asarray(d["center"], float))[:2], float(d["width"]), int(d["floor"]),
                    (int(d["rooms"][0]), int(d["rooms"][1])), str(d.get("axis", "x")))
            for d in raw.get("doorways", [])
        ]
    except SceneError:
        raise
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise SceneError(f"{path}: field '{field}' is malformed ({type(exc).__name__}: {exc})") from exc
    return {"instances": instances, "rooms": rooms, "floors": floors, "doorways": doorways,
            "metadata": raw.get("metadata", {})}
