"""The Embree backend: equal to the Open3D path, one BVH per scene, safe from several threads."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from hsgm.errors import ConfigError
from hsgm.scenes import samples
from hsgm.scenes.model import Scene
from hsgm.sim.renderer import Renderer, SceneBVHCache
from hsgm.sim.rig import CameraRig
from hsgm.types import CameraSpec, Pose

# A ray that grazes a triangle edge may hit that triangle in one backend and the one behind it
# in the other (Open3D bundles Embree 4, we link Debian's Embree 3). At most this fraction of a
# view's pixels may differ in depth (beyond DEPTH_TOL_M), rgb or instance id; of the 36 views
# (2.8 million pixels) of the sample scenes' poses below, one pixel does.
EDGE_FRACTION = 1e-3
DEPTH_TOL_M = 1e-4


def _poses(scene: Scene, n: int, seed: int) -> list[Pose]:
    """`n` poses spread over the scene's first-floor footprint, 0.3 m inside its bounds."""
    rng = np.random.default_rng(seed)
    lo, hi = scene.bounds
    z = float(scene.floors[0].height) if scene.floors else 0.0
    return [Pose(np.array([rng.uniform(lo[0] + 0.3, hi[0] - 0.3), rng.uniform(lo[1] + 0.3, hi[1] - 0.3), z]),
                 float(rng.uniform(-np.pi, np.pi))) for _ in range(n)]


def _assert_views_match(a: dict, b: dict) -> None:
    assert list(a) == list(b)
    for name in a:
        va, vb = a[name], b[name]
        differ = ((np.abs(va.depth - vb.depth) > DEPTH_TOL_M) | np.any(va.rgb != vb.rgb, axis=-1)
                  | (va.instance != vb.instance))
        assert differ.sum() <= EDGE_FRACTION * differ.size, f"{name}: {differ.sum()} pixels differ"
        np.testing.assert_array_equal(va.T_world_camera, vb.T_world_camera)


@pytest.mark.parametrize("name", sorted(samples.SAMPLES))
def test_embree_images_equal_the_open3d_path_on_every_sample_scene(name: str) -> None:
    scene = samples.sample(name)
    embree = Renderer(scene, bvh_cache=SceneBVHCache())
    open3d = Renderer(scene, backend="open3d")
    hits = 0
    for pose in _poses(scene, 3, seed=7):
        a, b = embree.render(pose), open3d.render(pose)
        _assert_views_match(a, b)
        hits += sum(int((v.instance >= 0).sum()) for v in a.values())
    assert hits > 100_000  # the poses see the scene, not only sky


def test_odd_image_sizes_render_every_pixel_as_open3d() -> None:
    # 33 x 17 is no multiple of the 4 x 2 ray packets: the partial packets at the borders must be traced too
    rig = CameraRig((CameraSpec(name="front", width=33, height=17, pitch_deg=-20.0),
                     CameraSpec(name="left", width=7, height=5, yaw_deg=90.0)))
    scene = samples.two_room_house()
    pose = Pose([2.0, 2.0, 0.0], 0.3)
    a = Renderer(scene, rig, bvh_cache=SceneBVHCache()).render(pose)
    b = Renderer(scene, rig, backend="open3d").render(pose)
    for name in a:
        np.testing.assert_array_equal(a[name].instance, b[name].instance)
        np.testing.assert_array_equal(a[name].rgb, b[name].rgb)
        np.testing.assert_allclose(a[name].depth, b[name].depth, atol=DEPTH_TOL_M)
        assert (a[name].instance >= 0).all()  # inside a house every pixel hits something


def test_cast_gives_the_face_and_distance_of_a_known_wall_in_both_backends() -> None:
    scene = samples.box_room(4.0, 3.0)  # interior x in [0, 4]: a ray along +x from x = 1 meets the wall at t = 3
    rays = np.array([[1.0, 1.5, 1.0, 1.0, 0.0, 0.0], [1.0, 1.5, 1.0, 0.0, 0.0, 1.0]], dtype=np.float32)
    out = {b: Renderer(scene, backend=b, bvh_cache=SceneBVHCache()).cast(rays) for b in ("embree", "open3d")}
    for hits in out.values():
        np.testing.assert_allclose(hits["t_hit"], [3.0, 1.5], atol=1e-5)  # the wall, then the 2.5 m ceiling
        tri = scene.vertices[scene.faces[hits["face_ids"][0]]]
        np.testing.assert_allclose(tri[:, 0], 4.0)  # the face hit lies in the plane x = 4
    np.testing.assert_array_equal(out["embree"]["face_ids"], out["open3d"]["face_ids"])


def test_two_renderers_of_one_scene_share_one_bvh() -> None:
    cache = SceneBVHCache()
    first = Renderer(samples.two_room_house(), bvh_cache=cache)
    second = Renderer(samples.two_room_house(), bvh_cache=cache)  # another object, equal content
    assert cache.builds == 1 and len(cache) == 1
    assert first.geometry is second.geometry
    Renderer(samples.box_room(), bvh_cache=cache)
    assert cache.builds == 2 and len(cache) == 2


def test_the_cache_keeps_its_capacity_most_recent_scenes() -> None:
    cache = SceneBVHCache(capacity=1)
    room, corridor = samples.box_room(), samples.l_corridor()
    for scene in (room, corridor, room, room):
        Renderer(scene, bvh_cache=cache)
    assert cache.builds == 3 and len(cache) == 1  # the room was evicted by the corridor, then built again


def test_threads_asking_for_a_new_scene_at_once_build_it_once() -> None:
    cache = SceneBVHCache()
    scene = samples.two_room_house()
    start = threading.Barrier(4)
    got: list[object] = []

    def ask() -> None:
        start.wait()
        got.append(cache.get(scene))

    threads = [threading.Thread(target=ask) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert cache.builds == 1 and len(got) == 4 and all(g is got[0] for g in got)


def test_rendering_from_two_threads_at_once_equals_serial() -> None:
    scene = samples.two_room_house()
    renderer = Renderer(scene, n_threads=2, bvh_cache=SceneBVHCache())
    poses = _poses(scene, 6, seed=3)
    serial = [renderer.render(p) for p in poses]
    start = threading.Barrier(2)
    results: dict[int, list[dict]] = {}

    def work(k: int) -> None:
        order = poses if k == 0 else poses[::-1]
        start.wait()
        out = [renderer.render(p) for p in order]
        results[k] = out if k == 0 else out[::-1]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in (0, 1):
        for got, want in zip(results[k], serial, strict=True):
            for name in want:
                np.testing.assert_array_equal(got[name].rgb, want[name].rgb)
                np.testing.assert_array_equal(got[name].depth, want[name].depth)
                np.testing.assert_array_equal(got[name].instance, want[name].instance)


def test_the_thread_count_does_not_change_the_images() -> None:
    scene = samples.two_room_house()
    cache = SceneBVHCache()
    pose = Pose([2.0, 1.8, 0.0], 1.0)
    one = Renderer(scene, n_threads=1, bvh_cache=cache).render(pose)
    three = Renderer(scene, n_threads=3, bvh_cache=cache).render(pose)
    for name in one:
        np.testing.assert_array_equal(one[name].rgb, three[name].rgb)
        np.testing.assert_array_equal(one[name].depth, three[name].depth)
        np.testing.assert_array_equal(one[name].instance, three[name].instance)


def test_bad_settings_are_refused() -> None:
    with pytest.raises(ConfigError, match="backend"):
        Renderer(samples.box_room(), backend="mitsuba")  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="n_threads"):
        Renderer(samples.box_room(), n_threads=-1)
    with pytest.raises(ConfigError, match="quality"):
        SceneBVHCache(quality="ultra")  # type: ignore[arg-type]


def test_a_face_beyond_the_vertex_table_is_refused_by_the_bvh() -> None:
    from hsgm.sim import _embree

    vertices = np.zeros((3, 3), np.float32)
    with pytest.raises(ValueError, match="references vertex 3 of 3"):
        _embree.Bvh(vertices, np.array([[0, 1, 3]], np.uint32))


def test_renderers_given_no_cache_share_the_process_cache() -> None:
    from hsgm.sim.renderer import PROCESS_BVH_CACHE

    scene = samples.l_corridor(leg=5.0)
    first, second = Renderer(scene), Renderer(scene)
    assert first.geometry is second.geometry
    assert first.geometry is PROCESS_BVH_CACHE.get(scene)


def test_the_cache_counts_what_its_renderers_render() -> None:
    cache = SceneBVHCache()
    scene = samples.box_room()
    one, two = Renderer(scene, n_threads=1, bvh_cache=cache), Renderer(scene, n_threads=2, bvh_cache=cache)
    for r in (one, two, two):
        r.render(Pose([1.0, 1.5, 0.0], 0.0))
    stats = cache.stats.snapshot()
    assert stats["renders"] == 3
    assert stats["cpu_s"] > 0.0 and stats["wall_s"] > 0.0
