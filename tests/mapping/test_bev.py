"""BEV raster and front-view overlay: pixels known by construction."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from hsgm.errors import ConfigError, PerceptionError
from hsgm.geometry.camera import T_world_camera
from hsgm.mapping.bev import (
    BevChannels,
    BevConfig,
    encode_png,
    rasterize_bev,
    save_png,
)
from hsgm.mapping.layers import (
    DecisionLayer,
    GeometricLayer,
    SemanticInstance,
    SemanticLayer,
    Waypoint,
)
from hsgm.mapping.markers import MARKER_COLORS, MARKER_SHAPES, PromptStyle, category_marker
from hsgm.mapping.overlay import OverlayConfig, draw_front_overlay, project_waypoints
from hsgm.scenes.categories import MPCAT40
from hsgm.types import CameraSpec, Pose

VS = 0.05  # voxel size (m); 2.5 cm pixels: each voxel covers 2 x 2 pixels
STYLE = PromptStyle()
N = 640  # default BEV size (px)
C = N // 2  # the agent's pixel (image centre)


def _pts(*xy: tuple[float, float]) -> np.ndarray:
    return np.array([[x, y, 0.0] for x, y in xy], dtype=np.float64).reshape(-1, 3)


def _geo(nav=(), obstacle=(), stairs=(), floor: int = 0) -> GeometricLayer:
    return GeometricLayer(VS, floor, 0.0, _pts(*nav), _pts(*obstacle), _pts(*stairs))


def _pixel(img: np.ndarray, row: int, col: int) -> tuple[int, ...]:
    return tuple(int(c) for c in img[row, col])


def _count(img: np.ndarray, color: tuple[int, int, int]) -> int:
    return int(np.all(img == np.array(color, dtype=np.uint8), axis=-1).sum())


def _floor_patch(x0: float, x1: float, y0: float, y1: float) -> list[tuple[float, float]]:
    xs = (np.arange(round(x0 / VS), round(x1 / VS)) + 0.5) * VS
    ys = (np.arange(round(y0 / VS), round(y1 / VS)) + 0.5) * VS
    return [(float(x), float(y)) for x in xs for y in ys]


AGENT = Pose(np.array([0.025, 0.025, 0.0]), 0.0)  # on a voxel centre, facing world +x
NOBAR = BevConfig(scale_bar_m=0.0)  # no scale bar: only obstacles are black


# --- geometric channel ----------------------------------------------------------------


def test_obstacle_ahead_is_black_2x2_block_above_centre() -> None:
    bev = rasterize_bev(_geo(obstacle=[(2.025, 0.025)]), pose=AGENT, config=NOBAR)
    img = bev.image
    assert img.shape == (N, N, 3) and img.dtype == np.uint8
    # 2 m ahead = 80 px up: rows 239-240, columns 319-320 (the voxel spans 2 x 2 pixels).
    block = img[239:241, 319:321]
    assert np.all(block == 0)
    assert _count(img, STYLE.obstacle) == 4
    assert _pixel(img, 238, 320) == STYLE.unknown and _pixel(img, 241, 320) == STYLE.unknown
    assert _pixel(img, 5, 5) == STYLE.unknown


@pytest.mark.parametrize("yaw", [0.0, 0.7, np.pi / 2, np.pi, -2.0])
@pytest.mark.parametrize(
    ("fwd", "left", "row", "col"),
    [(2.0, 0.0, 240, 320), (0.0, -1.0, 320, 360), (0.0, 1.5, 320, 260), (-3.0, 0.0, 440, 320)],
)
def test_heading_up_puts_base_offsets_at_fixed_pixels(yaw: float, fwd: float, left: float, row: int, col: int) -> None:
    """A point at base offset (fwd, left) lands at the same pixel whatever the yaw."""
    point = np.array([3.025, -1.975])  # a voxel centre
    c, s = np.cos(yaw), np.sin(yaw)
    offset_world = np.array([c * fwd - s * left, s * fwd + c * left])
    agent = Pose(np.array([*(point - offset_world), 0.3]), yaw)
    bev = rasterize_bev(_geo(obstacle=[tuple(point)]), pose=agent, config=NOBAR)
    assert _pixel(bev.image, row, col) == STYLE.obstacle
    assert _count(bev.image, STYLE.obstacle) in (3, 4, 5, 6)  # a rotated 5 cm square
    np.testing.assert_allclose(bev.world_to_pixel(point[None]), [[col, row]], atol=1e-9)


def test_world_pixel_transform_round_trip_and_centre() -> None:
    bev = rasterize_bev(_geo(), pose=Pose(np.array([1.0, -2.0, 0.0]), 0.4))
    np.testing.assert_allclose(bev.world_to_pixel(np.array([[1.0, -2.0, 5.0]])), [[C, C]])
    uv = np.array([[0.0, 0.0], [639.5, 12.25], [100.0, 500.0]])
    np.testing.assert_allclose(bev.world_to_pixel(bev.pixel_to_world(uv)), uv, atol=1e-9)
    # One metre is 40 px.
    d = bev.world_to_pixel(np.array([[1.0, -2.0], [1.0 + np.cos(0.4), -2.0 + np.sin(0.4)]]))
    np.testing.assert_allclose(d[1] - d[0], [0.0, -40.0], atol=1e-9)


def test_navigable_grey_stairs_tinted_obstacle_wins_over_floor() -> None:
    floor = _floor_patch(0.0, 1.0, -0.5, 0.5)  # 1 m x 1 m ahead of the agent
    geo = _geo(nav=floor, obstacle=[(0.525, 0.025)], stairs=[(0.925, 0.025)])
    img = rasterize_bev(geo, pose=AGENT, config=NOBAR).image
    assert _pixel(img, C - 10, C) == STYLE.navigable  # 0.25 m ahead
    assert _pixel(img, C - 21, C) == STYLE.obstacle  # 0.525 m ahead: on top of the floor
    assert _pixel(img, C - 37, C) == STYLE.stairs  # 0.925 m ahead
    assert _pixel(img, C - 50, C) == STYLE.unknown  # beyond the floor patch
    assert _pixel(img, C + 10, C) == STYLE.unknown  # behind the agent
    assert _count(img, STYLE.navigable) == 40 * 40 - 8  # 1 m^2 at 2.5 cm/px, minus 2 voxels


def test_points_outside_the_crop_are_ignored_and_lattice_offset_is_free() -> None:
    # Voxel centres on a lattice anchored at integer multiples (not half-voxels).
    geo = _geo(obstacle=[(100.0, 0.0), (2.0, 0.0)])
    img = rasterize_bev(geo, pose=Pose(np.zeros(3), 0.0), config=NOBAR).image
    assert _count(img, STYLE.obstacle) == 4
    assert np.all(img[239:241, 319:321] == 0)


def test_scale_bar_is_drawn_bottom_left_with_the_geometric_channel() -> None:
    img = rasterize_bev(_geo(), pose=AGENT).image
    assert np.all(img[N - 14, 14:50] == 0)  # a 1 m bar = 40 px from column 12
    none = rasterize_bev(_geo(), pose=AGENT, config=BevConfig(channels=BevChannels(False, True, True)))
    assert np.all(none.image == 255)


def test_resolution_and_size_are_configurable() -> None:
    cfg = BevConfig(size_m=8.0, resolution_m=0.05, scale_bar_m=0.0)
    bev = rasterize_bev(_geo(obstacle=[(2.025, 0.025)]), pose=AGENT, config=cfg)
    assert bev.image.shape == (160, 160, 3)
    assert _pixel(bev.image, 80 - 40, 80) == STYLE.obstacle  # 2 m = 40 px of 5 cm
    assert _count(bev.image, STYLE.obstacle) == 1


# --- channels -------------------------------------------------------------------------


def _scene() -> tuple[GeometricLayer, SemanticLayer, DecisionLayer]:
    floor = _floor_patch(-2.0, 3.0, -2.0, 2.0)
    walls = [(x, y) for x, y in _floor_patch(-2.0, 3.0, 2.0, 2.1)]
    geo = _geo(nav=floor, obstacle=walls)
    chair = SemanticInstance(1, "chair", np.array([1.525, 1.025, 0.4]), np.ones(3) * 0.5, (0, 0, 0), 400, 3)
    speck = SemanticInstance(2, "plant", np.array([-1.0, -1.0, 0.4]), np.ones(3), (0, 0, 0), 20, 1)
    upstairs = SemanticInstance(3, "bed", np.array([1.0, -1.5, 3.0]), np.ones(3), (0, 0, 0), 900, 2, floor_index=1)
    sem = SemanticLayer((chair, speck, upstairs))
    wps = (
        Waypoint(1, np.array([1.025, -1.025, 0.0]), 0, visited=True),  # 1 m ahead, 1 m right
        Waypoint(2, np.array([2.025, 0.025, 0.0]), 1, visited=False),  # 2 m ahead
    )
    traj = np.array([[-1.5, 0.025, 0.0], [-0.5, 0.025, 0.0], [0.025, 0.025, 0.0]])
    dec = DecisionLayer(wps, traj, (np.array([-1.0, 0.025, 0.0]),), AGENT)
    return geo, sem, dec


def test_ablation_names_map_to_channels() -> None:
    assert BevChannels.from_ablation("none") == BevChannels(False, False, False)
    assert BevChannels.from_ablation("geo") == BevChannels(True, False, False)
    assert BevChannels.from_ablation("geo+sem") == BevChannels(True, True, False)
    assert BevChannels.from_ablation("geo+sem+dec") == BevChannels(True, True, True)
    with pytest.raises(ConfigError, match="geo\\+sem\\+dec"):
        BevChannels.from_ablation("sem")


def test_geometric_off_leaves_no_map_pixels() -> None:
    geo, sem, dec = _scene()
    img = rasterize_bev(geo, sem, dec, BevConfig(channels=BevChannels(False, True, True))).image
    assert _count(img, STYLE.navigable) == 0
    assert _pixel(img, C - 40, C - 82) == STYLE.unknown  # a wall pixel when geo is on
    on = rasterize_bev(geo, sem, dec, BevConfig(channels=BevChannels(True, True, True))).image
    assert _pixel(on, C - 40, C - 82) == STYLE.obstacle  # 1 m ahead, 2.04 m left: the wall
    assert _pixel(on, C - 40, C + 80) == STYLE.navigable  # 1 m ahead, 2 m right: floor
    assert _count(on, STYLE.obstacle) > 1000  # the wall: 5 m x 10 cm


def test_all_channels_off_is_a_blank_image() -> None:
    geo, sem, dec = _scene()
    img = rasterize_bev(geo, sem, dec, BevConfig(channels=BevChannels.from_ablation("none"))).image
    assert np.all(img == 255)


def _marker_pixels(img: np.ndarray, label: str) -> int:
    return _count(img, category_marker(label).color)


def test_semantic_markers_only_for_big_instances_on_this_floor() -> None:
    geo, sem, dec = _scene()
    img = rasterize_bev(geo, sem, dec, BevConfig(channels=BevChannels(True, True, False))).image
    # chair centre: 1.525 m ahead, 1.025 m left -> row 320 - 61 = 259, column 320 - 41 = 279.
    assert _pixel(img, 259, 279) == category_marker("chair").color
    assert _marker_pixels(img, "chair") > 40
    assert _marker_pixels(img, "plant") == 0  # 20 points < 100
    assert _marker_pixels(img, "bed") == 0  # on floor 1
    few = rasterize_bev(geo, sem, dec, BevConfig(min_instance_points=10)).image
    assert _marker_pixels(few, "plant") > 40
    off = rasterize_bev(geo, sem, dec, BevConfig(channels=BevChannels(True, False, False))).image
    assert _marker_pixels(off, "chair") == 0


def test_semantic_label_text_is_drawn_beside_the_marker() -> None:
    geo, sem, _ = _scene()
    only_sem = BevConfig(channels=BevChannels(False, True, False))
    img = rasterize_bev(geo, sem, None, pose=AGENT, config=only_sem).image
    # The label "chair" (black ink with a white halo) sits beside the marker at (259, 279).
    row = img[249:270]
    assert _count(row[:, 200:272], STYLE.ink) + _count(row[:, 287:360], STYLE.ink) > 30
    assert _count(img, STYLE.ink) < 400  # one short label, nothing else in ink


def test_waypoints_visited_red_unvisited_grey_at_expected_pixels() -> None:
    geo, sem, dec = _scene()
    img = rasterize_bev(geo, sem, dec).image
    r = STYLE.waypoint_radius_px
    # Waypoint 1: 1.025 m ahead and right -> (row 279, col 361); 2: 2 m ahead -> (240, 320).
    for (row, col), color in (((279, 361), STYLE.visited), ((240, 320), STYLE.unvisited)):
        assert _pixel(img, row - r + 4, col) == color  # inside the disc, above the digit
        assert _pixel(img, row, col - r + 3) == color
        disc = img[row - r : row + r, col - r : col + r]
        assert _count(disc, color) > 200
        assert _count(disc, STYLE.halo) > 20  # white ring and digit
    assert _count(img, STYLE.visited) < 500  # only one red waypoint
    off = rasterize_bev(geo, sem, dec, BevConfig(channels=BevChannels(True, True, False))).image
    assert _count(off, STYLE.visited) == 0 and _count(off, STYLE.unvisited) == 0


def test_decision_channel_draws_agent_trajectory_and_subtask_tag() -> None:
    geo, sem, dec = _scene()
    img = rasterize_bev(geo, sem, dec).image
    assert _pixel(img, C - 6, C) == STYLE.history  # agent arrow just above the centre
    assert _pixel(img, C + 30, C) == STYLE.history  # trajectory 0.75 m behind the agent
    # P1 tag at 1.025 m behind -> row 361: blue box with white text.
    tag = img[352:371, 305:336]
    assert _count(tag, STYLE.history) > 150 and _count(tag, STYLE.halo) > 10
    short = rasterize_bev(geo, sem, dec, BevConfig(trajectory_points=2)).image
    assert _pixel(short, C + 55, C) == STYLE.navigable  # 1.4 m back: only the last segment drawn
    assert _pixel(img, C + 55, C) == STYLE.history


def test_missing_pose_and_bad_config_raise() -> None:
    with pytest.raises(ConfigError, match="pose"):
        rasterize_bev(_geo(), None, DecisionLayer())
    with pytest.raises(ConfigError, match="size_m"):
        rasterize_bev(_geo(), pose=AGENT, config=BevConfig(resolution_m=0.0))
    with pytest.raises(ConfigError, match="voxel_size"):
        rasterize_bev(GeometricLayer(0.0, 0, 0.0, _pts((1.0, 1.0))), pose=AGENT)


def test_category_markers_are_deterministic_and_distinct() -> None:
    pairs = {(category_marker(n).shape, category_marker(n).color) for n in MPCAT40}
    assert len(pairs) == len(MPCAT40)
    assert category_marker("chair") == category_marker("chair")
    assert category_marker("some new thing").shape in MARKER_SHAPES
    assert all(c not in MARKER_COLORS for c in (STYLE.visited, STYLE.unvisited, STYLE.history))


def test_png_helpers_round_trip(tmp_path) -> None:
    img = rasterize_bev(*_scene()).image
    back = np.asarray(Image.open(io.BytesIO(encode_png(img))))
    np.testing.assert_array_equal(back, img)
    path = save_png(img, tmp_path / "sub" / "bev.png")
    np.testing.assert_array_equal(np.asarray(Image.open(path)), img)


# --- front-view overlay ---------------------------------------------------------------

CAM = CameraSpec(width=160, height=120, hfov_deg=90.0, pitch_deg=0.0, height_m=1.2)
POSE0 = Pose(np.zeros(3), 0.0)  # camera at (0, 0, 1.2) looking along world +x, fx = 80


def _rgb() -> np.ndarray:
    return np.full((CAM.height, CAM.width, 3), 40, dtype=np.uint8)


def test_overlay_draws_waypoint_at_projected_pixel() -> None:
    wp = Waypoint(7, np.array([3.0, 0.0, 0.0]), 0, visited=True)
    T = T_world_camera(POSE0, CAM)
    (p,) = project_waypoints([wp], T, CAM)
    # Straight ahead on the floor: u = cx = 80, v = cy + fx * 1.2 / 3 = 92.
    assert (p.u, p.v, p.depth_m) == pytest.approx((80.0, 92.0, 3.0))
    rgb = _rgb()
    out = draw_front_overlay(rgb, T, CAM, [wp], config=OverlayConfig(turn_markers=False))
    assert _pixel(out, 92 - 7, 80) == STYLE.visited
    assert _count(out, STYLE.visited) > 100
    assert np.all(rgb == 40)  # the input is not modified


def test_overlay_drops_occluded_behind_and_off_image_waypoints() -> None:
    T = T_world_camera(POSE0, CAM)
    ahead = Waypoint(1, np.array([3.0, 0.0, 0.0]), 0)
    behind = Waypoint(2, np.array([-2.0, 0.0, 0.0]), 0)
    aside = Waypoint(3, np.array([1.0, 5.0, 0.0]), 0)
    wall_depth = np.full((CAM.height, CAM.width), 1.5, dtype=np.float32)  # a wall 1.5 m ahead
    assert project_waypoints([ahead, behind, aside], T, CAM, wall_depth) == []
    floor_depth = np.full((CAM.height, CAM.width), 3.05, dtype=np.float32)
    seen = project_waypoints([ahead, behind, aside], T, CAM, floor_depth)
    assert [p.waypoint.id for p in seen] == [1]
    no_return = np.zeros((CAM.height, CAM.width), dtype=np.float32)
    assert [p.waypoint.id for p in project_waypoints([ahead], T, CAM, no_return)] == [1]
    out = draw_front_overlay(_rgb(), T, CAM, [ahead], wall_depth, OverlayConfig(turn_markers=False))
    assert np.all(out == 40)


def test_overlay_circles_shrink_with_distance_and_draw_far_first() -> None:
    T = T_world_camera(POSE0, CAM)
    near = Waypoint(1, np.array([2.0, 0.0, 0.0]), 0)  # v = 60 + 80 * 1.2 / 2 = 108
    far = Waypoint(2, np.array([4.0, 0.5, 0.0]), 0)
    got = project_waypoints([near, far], T, CAM)
    assert [p.waypoint.id for p in got] == [2, 1]
    assert got[1].radius_px > got[0].radius_px


def test_overlay_turn_markers_at_edges() -> None:
    T = T_world_camera(POSE0, CAM)
    out = draw_front_overlay(_rgb(), T, CAM, [])
    for patch in (out[45:75, 0:30], out[45:75, 130:160], out[95:120, 65:95]):  # L, R, B
        assert _count(patch, STYLE.turn_marker) > 100 and _count(patch, STYLE.halo) > 20
    assert np.all(out[30, 40:120] == 40)


def test_overlay_rejects_mismatched_images() -> None:
    T = T_world_camera(POSE0, CAM)
    with pytest.raises(PerceptionError, match="CameraSpec"):
        draw_front_overlay(np.zeros((10, 10, 3), np.uint8), T, CAM, [])
    with pytest.raises(PerceptionError, match="depth"):
        draw_front_overlay(_rgb(), T, CAM, [], depth=np.zeros((5, 5), np.float32))


def test_overlay_on_a_rendered_view_drops_the_waypoint_behind_the_wall() -> None:
    """two_room_house from the kitchen: one waypoint through the doorway, one behind the wall."""
    from hsgm.mapping.overlay import overlay_view
    from hsgm.scenes.samples import two_room_house
    from hsgm.sim.renderer import Renderer
    from hsgm.sim.rig import CameraRig

    rig = CameraRig((CameraSpec(name="front", width=160, height=120),))
    view = Renderer(two_room_house(), rig).render(Pose(np.array([6.0, 2.5, 0.0]), np.pi))["front"]
    through_door = Waypoint(1, np.array([3.0, 2.0, 0.0]), 0)  # sight line crosses x=3.95 at y=2.16
    behind_wall = Waypoint(2, np.array([2.5, 3.3, 0.0]), 0)  # crosses x=3.95 at y=2.97: wall
    both = [through_door, behind_wall]
    assert [p.waypoint.id for p in project_waypoints(both, view.T_world_camera, view.camera)] == [
        2,
        1,
    ]
    seen = project_waypoints(both, view.T_world_camera, view.camera, view.depth)
    assert [p.waypoint.id for p in seen] == [1]
    out = overlay_view(view, both, OverlayConfig(turn_markers=False))
    u, v = round(seen[0].u), round(seen[0].v)
    assert _pixel(out, v - round(seen[0].radius_px) + 3, u) == STYLE.unvisited
    assert np.array_equal(out[:20], view.rgb[:20])  # nothing drawn at the top
