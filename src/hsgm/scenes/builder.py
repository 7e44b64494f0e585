"""Incremental construction of a `Scene` from boxes and meshes (used by generators and tests)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from hsgm.errors import SceneError
from hsgm.scenes.categories import COLOR_NAMES
from hsgm.scenes.model import Doorway, Floor, Instance, Room, Scene

# Unit cube corners and its 12 triangles, wound counter-clockwise seen from outside.
_CUBE_CORNERS = np.array(
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]],
    dtype=np.float64,
)
_CUBE_FACES = np.array(
    [
        [0, 2, 1], [0, 3, 2],  # bottom (-z)
        [4, 5, 6], [4, 6, 7],  # top (+z)
        [0, 1, 5], [0, 5, 4],  # -y
        [2, 3, 7], [2, 7, 6],  # +y
        [1, 2, 6], [1, 6, 5],  # +x
        [3, 0, 4], [3, 4, 7],  # -x
    ],
    dtype=np.int32,
)


def box_mesh(lo: Sequence[float], hi: Sequence[float]) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]:
    """Vertices (8, 3) and outward-wound faces (12, 3) of an axis-aligned box."""
    lo_a, hi_a = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    if np.any(hi_a <= lo_a):
        raise SceneError(f"box with non-positive size: lo={lo_a.tolist()} hi={hi_a.tolist()}")
    return lo_a + _CUBE_CORNERS * (hi_a - lo_a), _CUBE_FACES.copy()


class SceneBuilder:
    """Collects parts, instances, rooms, floors and doorways, then `build()`s a Scene."""

    def __init__(self, name: str) -> None:
        self.name = name
        self._vertices: list[npt.NDArray[np.float64]] = []
        self._faces: list[npt.NDArray[np.int32]] = []
        self._colors: list[npt.NDArray[np.uint8]] = []
        self._inst: list[npt.NDArray[np.int32]] = []
        self._n_vertices = 0
        self.instances: dict[int, Instance] = {}
        self.rooms: list[Room] = []
        self.floors: list[Floor] = []
        self.doorways: list[Doorway] = []
        self.metadata: dict[str, object] = {}

    def new_instance(
        self,
        category: str,
        room_id: int | None = None,
        color_name: str | None = None,
        texture: str = "plain",
        name: str | None = None,
    ) -> int:
        """Register an instance and return its id (ids are dense, from 0); `name` is its fine-grained name."""
        iid = len(self.instances)
        self.instances[iid] = Instance(iid, category, room_id, color_name, texture, name)
        return iid

    def add_mesh(
        self,
        instance_id: int,
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        color: Sequence[int] | str | None = None,
    ) -> None:
        """Add triangles to an instance; colour is sRGB, a colour name, or the instance's colour."""
        if instance_id not in self.instances:
            raise SceneError(f"scene '{self.name}': unknown instance id {instance_id}")
        v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        f = np.asarray(faces, dtype=np.int32).reshape(-1, 3)
        rgb = self._resolve_color(instance_id, color)
        self._vertices.append(v)
        self._faces.append(f + self._n_vertices)
        self._colors.append(np.tile(rgb, (len(f), 1)))
        self._inst.append(np.full(len(f), instance_id, dtype=np.int32))
        self._n_vertices += len(v)

    def add_box(
        self,
        instance_id: int,
        lo: Sequence[float],
        hi: Sequence[float],
        color: Sequence[int] | str | None = None,
    ) -> None:
        """Add an axis-aligned box part (internal frame, m) to an instance."""
        v, f = box_mesh(lo, hi)
        self.add_mesh(instance_id, v, f, color)

    def add_room(self, room_type: str, floor: int, polygon: npt.ArrayLike) -> int:
        rid = len(self.rooms)
        self.rooms.append(Room(rid, room_type, floor, np.asarray(polygon, dtype=np.float64).reshape(-1, 2)))
        return rid

    def add_floor(self, height: float, ceiling_height: float = 2.7) -> int:
        idx = len(self.floors)
        self.floors.append(Floor(idx, float(height), float(ceiling_height)))
        return idx

    def add_doorway(self, center_xy: Sequence[float], width: float, floor: int, rooms: tuple[int, int], axis: str = "x") -> None:
        self.doorways.append(Doorway(np.asarray(center_xy, dtype=np.float64), float(width), floor, rooms, axis))

    def build(self) -> Scene:
        if not self._faces:
            raise SceneError(f"scene '{self.name}' has no triangles")
        return Scene(
            name=self.name,
            vertices=np.concatenate(self._vertices).astype(np.float32),
            faces=np.concatenate(self._faces).astype(np.int32),
            face_colors=np.concatenate(self._colors).astype(np.uint8),
            face_instance=np.concatenate(self._inst).astype(np.int32),
            instances=dict(self.instances),
            rooms=tuple(self.rooms),
            floors=tuple(self.floors),
            doorways=tuple(self.doorways),
            metadata=dict(self.metadata),
        )

    def _resolve_color(self, instance_id: int, color: Sequence[int] | str | None) -> npt.NDArray[np.uint8]:
        if color is None:
            color = self.instances[instance_id].color_name or "gray"
        if isinstance(color, str):
            if color not in COLOR_NAMES:
                raise SceneError(f"unknown colour name '{color}'; known: {', '.join(COLOR_NAMES)}")
            return np.array(COLOR_NAMES[color], dtype=np.uint8)
        return np.clip(np.asarray(color, dtype=np.int64), 0, 255).astype(np.uint8).reshape(3)
