"""The per-step facade of the geometric and semantic levels (floors included).

`HSGMMap.update(observation, masks)` back-projects the views once, applies the
floor-switch rule, integrates the points into the active floor's geometric map
and the masks into the semantic map. The decision level (waypoint graph) reads
`geometric()` / `semantic()` snapshots; it is not part of this class.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

from hsgm.mapping.config import MapConfig
from hsgm.mapping.floors import FloorInfo, FloorManager
from hsgm.mapping.geometric import GeometricMap
from hsgm.mapping.layers import GeometricLayer, SemanticLayer
from hsgm.mapping.points import observation_points
from hsgm.mapping.semantic import SemanticMap
from hsgm.types import InstanceMask, Observation


class HSGMMap:
    """Geometric maps per floor, the floor manager and the semantic map."""

    def __init__(self, config: MapConfig | None = None) -> None:
        self.config = config or MapConfig()
        c = self.config
        self.floors = FloorManager(c.floors, c.geometric, c.stairs)
        self.semantic_map = SemanticMap(c.semantic)
        self.last_timings_ms: dict[str, float] = {}  # "geometric" (points + floors + voxels), "semantic"

    def update(self, observation: Observation, masks: Sequence[InstanceMask] = ()) -> None:
        """Integrate one step: all views' depth into the active floor, the masks into instances."""
        t0 = time.perf_counter()
        batch = observation_points(observation, self.config.geometric, self.config.stairs)
        self.floors.update(observation.pose, batch.points)
        self.floors.active_map.integrate(batch)
        t1 = time.perf_counter()
        self.semantic_map.update(observation, masks, self.floors.active_index)
        t2 = time.perf_counter()
        self.last_timings_ms = {"geometric": (t1 - t0) * 1e3, "semantic": (t2 - t1) * 1e3}

    def geometric(self, floor: int | None = None) -> GeometricLayer:
        """Snapshot of a floor's geometric map (the active floor by default)."""
        return self.geometric_map(floor).snapshot()

    def geometric_map(self, floor: int | None = None) -> GeometricMap:
        return self.floors.active_map if floor is None else self.floors.map(floor)

    def semantic(self, floor: int | None = None) -> SemanticLayer:
        """Snapshot of the semantic map: all instances, or those last seen on `floor`."""
        layer = self.semantic_map.snapshot()
        if floor is None:
            return layer
        return SemanticLayer(tuple(i for i in layer.instances if i.floor_index == floor))

    @property
    def active_floor(self) -> int:
        return self.floors.active_index

    @property
    def active_floor_height(self) -> float:
        """z of the active floor's surface (m)."""
        return self.floors.active_height

    @property
    def known_floors(self) -> tuple[FloorInfo, ...]:
        return self.floors.floors

    @property
    def floor_switched(self) -> bool:
        """Whether the last update changed the active floor (the BEV follows it)."""
        return self.floors.switched

    @property
    def nbytes(self) -> int:
        """Bytes held by all floors' geometric maps and the semantic instances."""
        return self.floors.nbytes + self.semantic_map.nbytes
