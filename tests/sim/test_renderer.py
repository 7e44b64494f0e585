"""The ray-cast renderer: exact depth, instance ids, colour and the C++ kernels (both backends)."""

from __future__ import annotations

import numpy as np
import pytest

from hsgm.geometry.backproject import backproject_depth
from hsgm.scenes import samples
from hsgm.scenes.model import TEXTURES
from hsgm.sim import renderer as rmod
from hsgm.sim.renderer import BACKENDS, Backend, Renderer
from hsgm.sim.rig import CameraRig
from hsgm.types import CameraSpec, Pose


@pytest.fixture(params=BACKENDS)
def backend(request: pytest.FixtureRequest) -> Backend:
    return request.param  # type: ignore[no-any-return]


def test_depth_of_a_wall_at_known_distance_is_exact(backend: Backend) -> None:
    # Interior x in [0, 4]; the agent stands at x = 1 facing +x: the wall plane is 3 m ahead.
    rig = CameraRig((CameraSpec(name="front", pitch_deg=0.0, hfov_deg=60.0),))
    view = Renderer(samples.box_room(4.0, 3.0), rig, backend=backend).render(Pose([1.0, 1.5, 0.0], 0.0))["front"]
    # a plane perpendicular to the optical axis has constant z-depth: the central band is all wall
    band = view.depth[200:280, 200:440]
    np.testing.assert_allclose(band, 3.0, atol=1e-3)


def test_paper_rig_shapes_and_types(backend: Backend) -> None:
    views = Renderer(samples.two_room_house(), backend=backend).render(Pose([2.0, 2.0, 0.0], 0.0))
    assert list(views) == ["front", "left", "right"]
    for v in views.values():
        assert v.rgb.shape == (480, 640, 3) and v.rgb.dtype == np.uint8
        assert v.depth.shape == (480, 640) and v.depth.dtype == np.float32
        assert v.instance is not None and v.instance.dtype == np.int32


def test_instance_ids_match_the_object_hit(backend: Backend) -> None:
    scene = samples.two_room_house()
    bounds = scene.instance_bounds()
    view = Renderer(scene, backend=backend).render(Pose([2.0, 1.8, 0.0], np.pi / 2))["front"]  # facing the sofa
    points, valid = backproject_depth(view.depth, view.camera, view.T_world_camera)
    ids = view.instance[valid]
    sofa = next(i.id for i in scene.instances.values() if i.category == "sofa")
    assert (ids == sofa).sum() > 1000
    lo = np.stack([bounds[i][0] for i in ids]) - 0.01
    hi = np.stack([bounds[i][1] for i in ids]) + 0.01
    inside = np.all((points >= lo) & (points <= hi), axis=1)
    assert inside.mean() > 0.999  # every hit point lies in the box of the instance it reports


def test_nothing_hit_reads_zero_depth_and_minus_one(backend: Backend) -> None:
    scene = samples.staircase()  # no walls, no ceiling: the sky is visible
    rig = CameraRig((CameraSpec(name="front", pitch_deg=30.0),))
    view = Renderer(scene, rig, backend=backend).render(Pose([1.0, 1.5, 0.0], np.pi))["front"]
    sky = view.instance == -1
    assert sky.sum() > 1000
    assert np.all(view.depth[sky] == 0.0)


def test_max_depth_clips_to_zero(backend: Backend) -> None:
    rig = CameraRig((CameraSpec(name="front", pitch_deg=0.0, max_depth_m=2.0),))
    view = Renderer(samples.box_room(4.0, 3.0), rig, backend=backend).render(Pose([1.0, 1.5, 0.0], 0.0))["front"]
    assert view.depth[240, 320] == 0.0 and view.instance[240, 320] >= 0


def test_kernel_textures_match_the_numpy_reference() -> None:
    rng = np.random.default_rng(0)
    p = rng.uniform(-5, 5, (4000, 3)).astype(np.float32)
    tex = rng.integers(0, len(TEXTURES), 4000).astype(np.uint8)
    ref = rmod._texture_factor(tex, p)
    # render the same points through the kernel: rays of length 1 from p - d hitting at t = 1
    rays = np.concatenate([p - np.array([0, 0, 1], np.float32), np.tile([0, 0, 1], (4000, 1)).astype(np.float32)], 1)
    rgb = np.empty((4000, 3), np.uint8)
    depth = np.empty(4000, np.float32)
    inst = np.empty(4000, np.int32)
    white = np.full(len(TEXTURES), np.array([[200, 200, 200, 255]], np.uint8).view(np.uint32)[0, 0], np.uint32)
    rmod._raster.shade(rays, np.ones(4000, np.float32), np.arange(4000, dtype=np.uint32) % 1,
                       tex.astype(np.uint32), np.zeros(1, np.int64), np.zeros(1, np.int32),
                       white, np.arange(len(TEXTURES), dtype=np.uint8), 10.0, 0, rgb, depth, inst)
    np.testing.assert_allclose(rgb[:, 0], np.minimum(200 * ref, 255).astype(np.uint8), atol=2)


def test_non_finite_pose_is_refused(backend: Backend) -> None:
    from hsgm.errors import SimulatorError

    with pytest.raises(SimulatorError, match="non-finite"):
        Renderer(samples.box_room(), backend=backend).render(Pose([np.nan, 0.0, 0.0], 0.0))
