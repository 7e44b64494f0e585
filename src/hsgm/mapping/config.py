"""Settings of the geometric map, stairs, floors and semantic map (paper values as defaults).

Heights are metres above the active floor's surface; the agent's feet are on it
and its cameras 1.2 m above (internal z-up frame).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from hsgm.errors import ConfigError


@dataclass(frozen=True)
class GeometricConfig:
    """Back-projection and per-floor classification of voxel columns."""

    voxel_size_m: float = 0.05  # voxel edge (m)
    pixel_stride: int = 2  # use every n-th pixel of each depth image in both directions
    min_depth_m: float = 0.1  # depth readings at or below this are ignored (authors: 0.1)
    max_depth_m: float = 4.9  # depth readings beyond this are ignored (authors: 4.9)
    near_depth_m: float = 1.0  # nearer pixels use twice the stride (oversampled); 0 = uniform stride
    agent_radius_m: float = 0.2  # cylinder radius of the agent (paper)
    agent_height_m: float = 1.2  # cylinder height of the agent (paper)
    floor_band_below_m: float = 0.25  # floor-level surfaces may lie this far below the floor
    obstacle_min_m: float = 0.2  # above this a point is an obstacle (authors: floor + 0.2)
    obstacle_top_margin_m: float = 0.1  # obstacles end at agent height + this
    window_below_m: float = 3.0  # points farther below the floor are not kept in this floor's map
    window_above_m: float = 3.5  # points farther above the floor are not kept in this floor's map
    min_hits: int = 1  # a voxel counts once it holds this many points
    remove_isolated: bool = True  # drop single-voxel columns with no occupied neighbour column

    def __post_init__(self) -> None:
        if self.voxel_size_m <= 0 or self.pixel_stride < 1 or self.min_hits < 1:
            raise ConfigError("GeometricConfig: voxel_size_m > 0, pixel_stride >= 1 and min_hits >= 1 are required")
        if not 0 <= self.min_depth_m < self.max_depth_m:
            raise ConfigError(
                f"GeometricConfig: need 0 <= min_depth_m < max_depth_m, got {self.min_depth_m}, {self.max_depth_m}"
            )
        if not self.obstacle_min_m < self.agent_height_m + self.obstacle_top_margin_m:
            raise ConfigError("GeometricConfig: obstacle_min_m must lie below agent_height_m + obstacle_top_margin_m")

    @property
    def obstacle_max_m(self) -> float:
        """Top of the obstacle band above the floor (m)."""
        return self.agent_height_m + self.obstacle_top_margin_m


@dataclass(frozen=True)
class StairConfig:
    """Stair detection: tilted surface normals, clustered on a coarse grid (paper + authors' code)."""

    enabled: bool = True  # detect stairs at all
    normal_nz_min: float = 0.2  # n_z of a stair point, lower bound (paper; |n_z| without upward_only)
    normal_nz_max: float = 0.7  # n_z of a stair point, upper bound (paper)
    up_facing_nz: float = 0.9  # n_z (towards the camera) of a walkable horizontal surface
    normal_offset_px: int = 2  # image normals use neighbours this many strided pixels away
    max_depth_jump: float = 0.1  # neighbours whose depth differs by more (relative) give no normal
    cell_m: float = 0.2  # clustering cell (authors: 0.2 m voxel components)
    min_voxels: int = 40  # a stair cluster needs this many tilted-normal voxels on its plane
    min_height_span_m: float = 0.3  # ... must rise at least this much (rejects wall bases, table edges)
    max_step_gap_m: float = 0.25  # ... have no larger height gap between its tilted voxels
    min_slope: float = 0.27  # ... and lie near an inclined plane rising at least tan(15 deg)
    max_slope: float = 1.2  # ... and at most tan(50 deg)
    plane_tolerance_m: float = 0.15  # inliers of that plane lie this close to it (vertically)
    min_inlier_share: float = 0.6  # share of a cluster's tilted voxels that must be plane inliers
    min_tread_share: float = 0.7  # share of a cluster's up-facing column tops that must lie on the plane
    floor_junction_m: float = 0.1  # tilted voxels this close to the floor surface are ignored
    max_riser_m: float = 0.25  # a tilted voxel counts when a tread (up-facing) lies at most this far above it
    min_tread_columns: int = 4  # a tread level of a flight holds at least this many columns (5 cm: 0.01 m2)
    tread_reach_m: float = 1.0  # a flight grows over connected on-plane treads this far (treads seen without risers)
    landing_reach_m: float = 0.0  # ... and over the floor level with its far-end tread this far beyond it (0 = off:
    # stair nodes skip the obstacle check, so a landing strip can carry edges into walls there)
    upward_only: bool = True  # signed n_z (normals face the camera): ceiling edges tilt down, not stairs

    def __post_init__(self) -> None:
        if not 0 <= self.normal_nz_min < self.normal_nz_max <= 1:
            raise ConfigError("StairConfig: need 0 <= normal_nz_min < normal_nz_max <= 1")
        if self.normal_offset_px < 1:
            raise ConfigError("StairConfig: normal_offset_px must be >= 1")


@dataclass(frozen=True)
class FloorConfig:
    """Platform detection and the floor switch rule (paper supplementary)."""

    platform_radius_m: float = 1.5  # points within this xy distance of the agent are fitted (paper)
    platform_min_nz: float = 0.95  # a platform's normal has |n_z| at least this (paper)
    platform_min_area_m2: float = 1.0  # a platform's inliers cover at least this area
    platform_inlier_m: float = 0.03  # inlier distance to the plane
    platform_max_offset_m: float = 0.15  # the plane may lie this far above the agent's feet ...
    platform_max_below_m: float = 0.7  # ... and this far below them (a few risers: going down a flight)
    switch_alpha: float = 0.75  # switch when |dH| >= alpha * floor-to-ceiling height (paper)
    floor_to_ceiling_m: float = 2.5  # H_floor, the floor-to-ceiling height used by the rule
    same_floor_tolerance_m: float = 0.5  # a platform this close to a known floor's height is that floor

    def __post_init__(self) -> None:
        if self.platform_radius_m <= 0 or self.floor_to_ceiling_m <= 0 or not self.switch_alpha > 0:
            raise ConfigError("FloorConfig: platform_radius_m, floor_to_ceiling_m and switch_alpha must be positive")


@dataclass(frozen=True)
class SemanticConfig:
    """Instance back-projection and cross-frame merging (paper + authors' fallback)."""

    voxel_size_m: float = 0.05  # voxel of the instance point sets (m)
    pixel_stride: int = 2  # use every n-th mask pixel in both directions
    min_depth_m: float = 0.1  # mask pixels at or below this depth are ignored
    max_depth_m: float = 4.9  # mask pixels beyond this depth are ignored
    min_points: int = 20  # masks giving fewer voxels are dropped (paper: "insufficient points")
    iou_threshold: float = 0.5  # merge when the voxel-set 3D IoU reaches this and labels agree (paper)
    use_overlap_fallback: bool = True  # also merge partial views by overlap ratio (authors' code)
    overlap_ratio: float = 0.25  # share of the smaller set lying near the other set (authors: 25 %)
    overlap_distance_m: float = 0.1  # "near": within this distance of a voxel of the other set
    fallback_max_gap_m: float = 1.0  # candidates' bounding boxes lie at most this far apart (m)

    def __post_init__(self) -> None:
        if self.voxel_size_m <= 0 or self.pixel_stride < 1 or self.min_points < 1:
            raise ConfigError("SemanticConfig: voxel_size_m > 0, pixel_stride >= 1 and min_points >= 1 are required")
        if not (0 < self.iou_threshold <= 1 and 0 < self.overlap_ratio <= 1):
            raise ConfigError("SemanticConfig: iou_threshold and overlap_ratio must lie in (0, 1]")


@dataclass(frozen=True)
class MapConfig:
    """All settings of the geometric, stair, floor and semantic maps."""

    geometric: GeometricConfig = field(default_factory=GeometricConfig)
    stairs: StairConfig = field(default_factory=StairConfig)
    floors: FloorConfig = field(default_factory=FloorConfig)
    semantic: SemanticConfig = field(default_factory=SemanticConfig)
