"""Settings of the procedural house generator (lengths in metres, areas in m2)."""

from __future__ import annotations

from dataclasses import dataclass

from hsgm.errors import ConfigError


@dataclass(frozen=True)
class HouseConfig:
    """Size and construction settings of a generated house; defaults are a typical family home."""

    rooms_min: int = 6  # fewest rooms per floor (hallway included)
    rooms_max: int = 12  # most rooms per floor
    area_min: float = 80.0  # smallest floor area per storey (m2, wall centre lines)
    area_max: float = 300.0  # largest floor area per storey (m2)
    ceiling_height: float = 2.6  # floor surface to ceiling (m)
    slab_thickness: float = 0.2  # ceiling-to-floor structure between storeys (m)
    wall_thickness: float = 0.12  # interior walls (m); exterior walls add an outer leaf
    exterior_leaf: float = 0.1  # outer leaf of the exterior walls (m)
    door_width: float = 0.95  # clear width of a door opening (m)
    door_height: float = 2.1  # clear height of a door opening (m)
    open_plan_height: float = 2.3  # clear height of the wide openings between open-plan rooms
    corridor_width: tuple[float, float] = (1.15, 1.5)  # hallway width range (m)
    band_depth: tuple[float, float] = (2.9, 4.2)  # depth of the room rows either side (m)
    stair_width: float = 1.0  # clear width of the flight (m)
    stair_max_rise: float = 0.175  # tallest riser allowed (m); the navmesh climbs 0.2
    stair_run: float = 0.27  # tread depth (m)
    furniture_density: float = 1.0  # 0 = empty rooms, 1 = fully furnished
    max_attempts: int = 200  # floor-plan resamplings before giving up

    def __post_init__(self) -> None:
        if not 2 <= self.rooms_min <= self.rooms_max:
            raise ConfigError(f"HouseConfig: need 2 <= rooms_min <= rooms_max, got {self.rooms_min}, {self.rooms_max}")
        if not 20.0 <= self.area_min < self.area_max:
            raise ConfigError(f"HouseConfig: need 20 <= area_min < area_max, got {self.area_min}, {self.area_max}")
        if self.ceiling_height < 2.2 or self.door_height > self.ceiling_height - 0.2:
            raise ConfigError("HouseConfig: ceiling_height must be >= 2.2 m and >= door_height + 0.2 m")
        if self.door_width < 0.8:
            raise ConfigError(f"HouseConfig: door_width {self.door_width} m is below the 0.8 m minimum")
        if self.stair_max_rise > 0.18 or self.stair_run < 0.25:
            raise ConfigError("HouseConfig: stairs need stair_max_rise <= 0.18 m and stair_run >= 0.25 m")
        if not 0.0 <= self.furniture_density <= 1.0:
            raise ConfigError(f"HouseConfig: furniture_density must be in [0, 1], got {self.furniture_density}")

    @property
    def storey_height(self) -> float:
        """Floor surface to the next floor surface (m)."""
        return self.ceiling_height + self.slab_thickness
