"""The Scene: a triangle mesh with per-face colour and instance ids, plus semantics.

All geometry is in the internal z-up frame, metres.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from hsgm.errors import SceneError

TEXTURES: tuple[str, ...] = ("plain", "wood", "tiles", "fabric", "carpet", "stone")


@dataclass(frozen=True)
class Instance:
    """A semantic instance: every face carries one instance id."""

    id: int
    category: str
    room_id: int | None = None
    color_name: str | None = None
    texture: str = "plain"  # procedural pattern the renderer modulates colour with
    name: str | None = None  # fine-grained raw name ("floor lamp", "dumbbell rack"); None = the category

    @property
    def label(self) -> str:
        """The most specific name known: the fine-grained `name`, else the mpcat40 `category`."""
        return self.name or self.category


@dataclass(frozen=True)
class Room:
    """A room: type, floor index and footprint polygon (N x 2, internal xy, m)."""

    id: int
    type: str
    floor: int
    polygon: npt.NDArray[np.float64]

    @property
    def area(self) -> float:
        x, y = self.polygon[:, 0], self.polygon[:, 1]
        return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))

    def contains(self, xy: npt.ArrayLike) -> npt.NDArray[np.bool_]:
        """Points (N, 2) inside the footprint (even-odd rule, vectorised)."""
        pts = np.atleast_2d(np.asarray(xy, dtype=np.float64))
        px, py = pts[:, 0:1], pts[:, 1:2]
        x0, y0 = self.polygon[:, 0], self.polygon[:, 1]
        x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
        crosses = (y0 > py) != (y1 > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_at = x0 + (py - y0) * (x1 - x0) / (y1 - y0)
        return np.asarray(np.sum(crosses & (px < x_at), axis=1) % 2 == 1)


@dataclass(frozen=True)
class Floor:
    """A storey: index and the height (internal z, m) of its walkable floor surface."""

    index: int
    height: float
    ceiling_height: float = 2.7  # floor-to-ceiling (m)


@dataclass(frozen=True)
class Doorway:
    """An opening between two rooms (or a room and outside): centre xy, width (m)."""

    center: npt.NDArray[np.float64]
    width: float
    floor: int
    rooms: tuple[int, int]
    axis: str = "x"  # the wall runs along this axis


@dataclass(frozen=True)
class Scene:
    """A triangle-mesh scene with semantics. Arrays are not copied; treat them as read-only."""

    name: str
    vertices: npt.NDArray[np.float32]  # V x 3, internal frame, m
    faces: npt.NDArray[np.int32]  # F x 3
    face_colors: npt.NDArray[np.uint8]  # F x 3 sRGB
    face_instance: npt.NDArray[np.int32]  # F, an id in `instances`
    instances: Mapping[int, Instance]
    rooms: tuple[Room, ...] = ()
    floors: tuple[Floor, ...] = ()
    doorways: tuple[Doorway, ...] = ()
    metadata: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise `SceneError` when arrays disagree in shape or reference unknown ids."""
        n_faces = len(self.faces)
        if self.vertices.ndim != 2 or self.vertices.shape[1] != 3:
            raise SceneError(f"scene '{self.name}': vertices must be V x 3, got {self.vertices.shape}")
        if self.faces.ndim != 2 or self.faces.shape[1] != 3:
            raise SceneError(f"scene '{self.name}': faces must be F x 3, got {self.faces.shape}")
        if self.face_colors.shape != (n_faces, 3) or self.face_instance.shape != (n_faces,):
            raise SceneError(f"scene '{self.name}': per-face colour / instance arrays must have {n_faces} rows")
        if n_faces and (self.faces.min() < 0 or self.faces.max() >= len(self.vertices)):
            raise SceneError(f"scene '{self.name}': a face references a vertex that does not exist")
        if not np.all(np.isfinite(self.vertices)):
            raise SceneError(f"scene '{self.name}': vertices contain NaN or inf")
        unknown = set(np.unique(self.face_instance).tolist()) - set(self.instances)
        if unknown:
            raise SceneError(f"scene '{self.name}': faces use instance ids {sorted(unknown)[:5]} missing from the instance table")

    @property
    def bounds(self) -> npt.NDArray[np.float64]:
        """[[xmin, ymin, zmin], [xmax, ymax, zmax]] (m)."""
        return np.stack([self.vertices.min(axis=0), self.vertices.max(axis=0)]).astype(np.float64)

    def floor_of_height(self, z: float) -> int:
        """Index of the floor whose surface is the highest one at or below z + 0.5 m."""
        if not self.floors:
            return 0
        heights = np.array([f.height for f in self.floors])
        below = np.nonzero(heights <= z + 0.5)[0]
        pick = below[np.argmax(heights[below])] if len(below) else int(np.argmin(heights))
        return self.floors[int(pick)].index

    def instances_of(self, category: str) -> list[Instance]:
        return [i for i in self.instances.values() if i.category == category]

    def instance_bounds(self) -> dict[int, npt.NDArray[np.float64]]:
        """Axis-aligned bounds (2 x 3) of each instance's faces."""
        out: dict[int, npt.NDArray[np.float64]] = {}
        order = np.argsort(self.face_instance, kind="stable")
        ids, starts = np.unique(self.face_instance[order], return_index=True)
        ends = np.append(starts[1:], len(order))
        for iid, s, e in zip(ids.tolist(), starts, ends, strict=True):
            v = self.vertices[self.faces[order[s:e]].reshape(-1)]
            out[iid] = np.stack([v.min(axis=0), v.max(axis=0)]).astype(np.float64)
        return out

    def content_hash(self) -> str:
        """SHA-256 of the triangle soup grouped by instance, colours, ids and the tables.

        Independent of vertex sharing and of face order across instances, so a
        scene written to .glb and read back hashes equal.
        """
        h = hashlib.sha256()
        order = np.argsort(self.face_instance, kind="stable")
        tri = np.ascontiguousarray(self.vertices[self.faces[order]], dtype=np.float32)
        for arr in (tri, self.face_colors[order], self.face_instance[order]):
            h.update(np.ascontiguousarray(arr).tobytes())
        for iid in sorted(self.instances):
            inst = self.instances[iid]
            h.update(repr((iid, inst.category, inst.room_id, inst.color_name, inst.texture)).encode())
            if inst.name is not None:  # hashed only when set, so scenes without names hash as before
                h.update(repr(("name", inst.name)).encode())
        for r in self.rooms:
            h.update(repr((r.id, r.type, r.floor, np.round(r.polygon, 4).tolist())).encode())
        for f in self.floors:
            h.update(repr((f.index, round(f.height, 6), round(f.ceiling_height, 6))).encode())
        return h.hexdigest()
