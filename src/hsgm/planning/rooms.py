"""Rooms of the mapped floor: its navigable grid cut at the doorways (world frame, metres).

An instruction names the room its goal lies in ("stop near the cabinet in the bedroom"),
and the semantic map knows objects, not rooms. The navigable cells of the frontier grid
(`frontier.py`) are eroded by half a doorway's width: what stays connected is the core of
one room (a doorway, narrower than the erosion, no longer joins two cores). Every
navigable cell then joins the core it walks to first, so the rooms never leak through
a wall. A room's types are those whose typical objects (`lexicon.ROOM_OBJECTS`) lie in it;
an object lies in the room of the navigable cell nearest its box centre (a picture: the
room it faces).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import ndimage
from scipy.sparse.csgraph import dijkstra

from hsgm.mapping.layers import SemanticInstance
from hsgm.planning.frontier import FrontierMap, walking_graph
from hsgm.planning.lexicon import ROOM_OBJECTS

IntGrid = npt.NDArray[np.int64]
# category -> the room types it is typical of ("appliances": kitchen, laundry room)
_TYPES_OF = {c: frozenset(r for r, objs in ROOM_OBJECTS.items() if c in objs) for o in ROOM_OBJECTS.values() for c in o}


@dataclass(frozen=True)
class RoomMap:
    """Room labels (W, H) over a frontier grid (0: not navigable or in no room)."""

    grid: FrontierMap
    labels: IntGrid

    def rooms_at(self, xy: npt.ArrayLike) -> IntGrid:
        """(N,) room label of the navigable cell nearest each (N, 2+) point (0: none)."""
        pts = np.atleast_2d(np.asarray(xy, dtype=np.float64))[:, :2]
        ij = np.floor(pts / self.grid.cell_m).astype(np.int64) - self.grid.origin
        ij = np.clip(ij, 0, np.array(self.labels.shape) - 1)
        idx = ndimage.distance_transform_edt(self.labels == 0, return_distances=False, return_indices=True)
        return np.asarray(self.labels[idx[0][ij[:, 0], ij[:, 1]], idx[1][ij[:, 0], ij[:, 1]]], dtype=np.int64)


def room_map(grid: FrontierMap, door_width_m: float = 1.0, min_core_cells: int = 4) -> RoomMap | None:
    """The rooms of `grid`: cores left by eroding the navigable cells by half `door_width_m`
    (at least `min_core_cells` each), every navigable cell joined to the core it walks to
    first. None when no core is left (a floor mapped only in strips)."""
    radius = max(1, int(np.ceil(0.5 * door_width_m / grid.cell_m)))
    yy, xx = np.mgrid[-radius : radius + 1, -radius : radius + 1]
    disk = xx * xx + yy * yy <= radius * radius
    cores, n = ndimage.label(ndimage.binary_erosion(grid.navigable, disk), np.ones((3, 3), bool))
    sizes = np.bincount(cores.ravel(), minlength=n + 1)
    cores[(sizes[cores] < min_core_cells) | ~grid.navigable] = 0
    if not cores.any():
        return None
    graph, index = walking_graph(grid.navigable, grid.cell_m)
    core_of_node = np.zeros(graph.shape[0], dtype=np.int64)
    core_of_node[index[cores > 0]] = cores[cores > 0]
    _, _, nearest = dijkstra(
        graph, directed=False, indices=index[cores > 0], min_only=True, return_predecessors=True
    )
    labels = np.zeros(grid.navigable.shape, dtype=np.int64)
    labels[grid.navigable] = np.where(nearest >= 0, core_of_node[np.maximum(nearest, 0)], 0)
    return RoomMap(grid, labels)


def instance_room_types(rooms: RoomMap, instances: Iterable[SemanticInstance]) -> Mapping[int, frozenset[str]]:
    """Per instance id: the room types whose typical objects share its room (empty: unknown)."""
    insts = list(instances)
    if not insts:
        return {}
    where = rooms.rooms_at(np.array([i.center[:2] for i in insts])).tolist()
    types: dict[int, set[str]] = {}
    for inst, room in zip(insts, where, strict=True):
        if room and inst.label in _TYPES_OF:
            types.setdefault(room, set()).update(_TYPES_OF[inst.label])
    return {inst.id: frozenset(types.get(room, ())) for inst, room in zip(insts, where, strict=True)}
