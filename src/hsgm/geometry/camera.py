"""Pinhole camera model: intrinsics, camera poses on the agent, pixel rays.

Pixel (u, v) has its centre at (u + 0.5, v + 0.5); the principal point is the
image centre; depth is z-depth along the optical axis (as habitat renders it).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from hsgm.types import CameraSpec, FloatArray, Pose

# Optical frame (x right, y down, z forward) expressed in the base frame (x fwd, y left, z up).
R_BASE_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics in pixels."""

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    @staticmethod
    def from_spec(spec: CameraSpec) -> Intrinsics:
        fx = (spec.width / 2.0) / np.tan(np.deg2rad(spec.hfov_deg) / 2.0)
        return Intrinsics(fx, fx, spec.width / 2.0, spec.height / 2.0, spec.width, spec.height)

    def matrix(self) -> FloatArray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


def rot_z(angle: float) -> FloatArray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(angle: float) -> FloatArray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def T_base_camera(spec: CameraSpec) -> FloatArray:
    """Optical camera frame in the base frame: yaw about z, then pitch (negative looks down)."""
    T = np.eye(4)
    T[:3, :3] = rot_z(np.deg2rad(spec.yaw_deg)) @ rot_y(-np.deg2rad(spec.pitch_deg)) @ R_BASE_OPTICAL
    T[:3, 3] = [0.0, 0.0, spec.height_m]
    return T


def T_world_camera(pose: Pose, spec: CameraSpec) -> FloatArray:
    """Optical camera frame in the world for an agent at `pose`."""
    return pose.matrix() @ T_base_camera(spec)


@lru_cache(maxsize=32)
def pixel_rays_optical(spec: CameraSpec, stride: int = 1) -> FloatArray:
    """Rays (H/stride, W/stride, 3) in the optical frame with z = 1 (scale by depth to get points).

    Cached per camera; the returned array is read-only.
    """
    K = Intrinsics.from_spec(spec)
    u = np.arange(0, spec.width, stride, dtype=np.float64) + 0.5
    v = np.arange(0, spec.height, stride, dtype=np.float64) + 0.5
    uu, vv = np.meshgrid(u, v)
    rays = np.stack([(uu - K.cx) / K.fx, (vv - K.cy) / K.fy, np.ones_like(uu)], axis=-1)
    rays.setflags(write=False)
    return rays


def project_points(points_world: FloatArray, T_world_cam: FloatArray, spec: CameraSpec) -> tuple[FloatArray, FloatArray]:
    """World points (N, 3) -> pixel coordinates (N, 2) [u, v] and z-depth (N,)."""
    K = Intrinsics.from_spec(spec)
    T_cam_world = np.linalg.inv(T_world_cam)
    p = points_world @ T_cam_world[:3, :3].T + T_cam_world[:3, 3]
    z = p[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = K.fx * p[:, 0] / z + K.cx
        v = K.fy * p[:, 1] / z + K.cy
    return np.stack([u, v], axis=-1), z
