"""Frames and the pinhole camera: values known by construction."""

from __future__ import annotations

import numpy as np
import pytest

from hsgm.geometry.backproject import backproject_depth
from hsgm.geometry.camera import T_base_camera, T_world_camera, project_points
from hsgm.geometry.frames import (
    habitat_quaternion_to_yaw,
    habitat_to_internal,
    internal_to_habitat,
    yaw_to_habitat_quaternion,
)
from hsgm.types import CameraSpec, Pose


def test_habitat_internal_round_trip_and_axes() -> None:
    p = np.array([[1.0, 2.0, 3.0], [-4.0, 0.5, -6.0]])
    q = habitat_to_internal(p)
    np.testing.assert_allclose(q[0], [1.0, -3.0, 2.0])  # habitat y (up) becomes internal z
    np.testing.assert_allclose(internal_to_habitat(q), p)


def test_identity_quaternion_faces_habitat_minus_z() -> None:
    # habitat's identity faces -z_habitat = +y internal, i.e. internal yaw pi/2
    assert habitat_quaternion_to_yaw([0.0, 0.0, 0.0, 1.0]) == pytest.approx(np.pi / 2)


@pytest.mark.parametrize("yaw", [-3.0, -1.2, 0.0, 0.4, 2.9])
def test_yaw_quaternion_round_trip(yaw: float) -> None:
    q = yaw_to_habitat_quaternion(yaw)
    assert np.linalg.norm(q) == pytest.approx(1.0)
    assert habitat_quaternion_to_yaw(q) == pytest.approx(yaw, abs=1e-9)


def test_camera_axes_follow_yaw_and_pitch() -> None:
    front = T_base_camera(CameraSpec(pitch_deg=0.0))
    np.testing.assert_allclose(front[:3, 2], [1.0, 0.0, 0.0], atol=1e-12)  # optical z = base forward
    np.testing.assert_allclose(front[:3, 3], [0.0, 0.0, 1.2])
    left = T_base_camera(CameraSpec(yaw_deg=90.0, pitch_deg=0.0))
    np.testing.assert_allclose(left[:3, 2], [0.0, 1.0, 0.0], atol=1e-12)
    down = T_base_camera(CameraSpec(pitch_deg=-35.0))
    assert down[2, 2] == pytest.approx(-np.sin(np.deg2rad(35.0)))  # looks down


def test_backprojection_inverts_projection() -> None:
    spec = CameraSpec(width=64, height=48)
    T = T_world_camera(Pose([1.0, 2.0, 0.0], 0.7), spec)
    depth = np.full((48, 64), 2.5, dtype=np.float32)
    depth[:5] = 0.0  # no return
    points, valid = backproject_depth(depth, spec, T)
    assert valid.sum() == len(points) == 43 * 64
    uv, z = project_points(points, T, spec)
    vv, uu = np.nonzero(valid)
    np.testing.assert_allclose(uv[:, 0], uu + 0.5, atol=1e-6)
    np.testing.assert_allclose(uv[:, 1], vv + 0.5, atol=1e-6)
    np.testing.assert_allclose(z, 2.5, atol=1e-9)
