"""Shared pieces of the generator: rectangles, the plan-to-world transform and the part canvas.

The generator lays a house out in a *plan frame* (x along the house's spine, y
across it, z up, metres) and a `PlanTransform` (axis swap and mirrors) turns it
into the internal world frame, so layouts face every direction.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from hsgm.scenes.builder import SceneBuilder

EPS = 1e-6


class Rect(NamedTuple):
    """Axis-aligned rectangle [x0, x1] x [y0, y1] (m)."""

    x0: float
    y0: float
    x1: float
    y1: float

    @property
    def w(self) -> float:
        return self.x1 - self.x0

    @property
    def h(self) -> float:
        return self.y1 - self.y0

    @property
    def area(self) -> float:
        return self.w * self.h

    @property
    def center(self) -> tuple[float, float]:
        return (0.5 * (self.x0 + self.x1), 0.5 * (self.y0 + self.y1))

    def shrink(self, d: float) -> Rect:
        return Rect(self.x0 + d, self.y0 + d, self.x1 - d, self.y1 - d)

    def overlaps(self, other: Rect, tol: float = EPS) -> bool:
        """True when the interiors overlap by more than `tol` on both axes."""
        return (min(self.x1, other.x1) - max(self.x0, other.x0) > tol
                and min(self.y1, other.y1) - max(self.y0, other.y0) > tol)

    def inside(self, other: Rect, tol: float = EPS) -> bool:
        return (self.x0 >= other.x0 - tol and self.y0 >= other.y0 - tol
                and self.x1 <= other.x1 + tol and self.y1 <= other.y1 + tol)

    def minus(self, hole: Rect) -> list[Rect]:
        """This rectangle with `hole` cut out, as up to four rectangles."""
        if not self.overlaps(hole):
            return [self]
        hx0, hy0 = max(self.x0, hole.x0), max(self.y0, hole.y0)
        hx1, hy1 = min(self.x1, hole.x1), min(self.y1, hole.y1)
        pieces = [Rect(self.x0, self.y0, hx0, self.y1), Rect(hx1, self.y0, self.x1, self.y1),
                  Rect(hx0, self.y0, hx1, hy0), Rect(hx0, hy1, hx1, self.y1)]
        return [p for p in pieces if p.w > EPS and p.h > EPS]


@dataclass(frozen=True)
class PlanTransform:
    """World xy = swap?(mirror(plan xy)) + offset; preserves axis-aligned boxes."""

    swap: bool = False
    flip_x: bool = False
    flip_y: bool = False

    def point(self, x: float, y: float) -> tuple[float, float]:
        u = -x if self.flip_x else x
        v = -y if self.flip_y else y
        return (v, u) if self.swap else (u, v)

    def points(self, xy: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        out = np.asarray(xy, dtype=np.float64).copy()
        if self.flip_x:
            out[:, 0] *= -1
        if self.flip_y:
            out[:, 1] *= -1
        return out[:, ::-1].copy() if self.swap else out

    def axis(self, axis: str) -> str:
        """The world axis ("x" or "y") a plan axis maps to."""
        return {"x": "y", "y": "x"}[axis] if self.swap else axis

    @property
    def mirrors(self) -> bool:
        """True when the map reverses orientation (triangle winding must be flipped)."""
        return (self.flip_x ^ self.flip_y) ^ self.swap


@dataclass(frozen=True)
class Part:
    """One box (or the bounds of one mesh) of an instance, in the world frame (m)."""

    instance: int
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    role: str  # "structure", "furniture" or "mount" (hangs on a wall)


@dataclass
class Canvas:
    """Adds plan-frame boxes and meshes to a SceneBuilder in the world frame, recording parts."""

    builder: SceneBuilder
    transform: PlanTransform
    parts: list[Part] = field(default_factory=list)
    named: bool = False  # keep the fine-grained names pieces give (the spine style drops them)
    detail: int = 0  # 0: furniture of boxes (spine); n > 0: fabric parts rounded, slender posts round (n rings)

    def instance(self, category: str, room: int | None, color: str, texture: str = "plain",
                 name: str | None = None) -> int:
        return self.builder.new_instance(category, room, color, texture, name if self.named else None)

    def box(self, iid: int, lo: Sequence[float], hi: Sequence[float], role: str = "furniture",
            color: Sequence[int] | str | None = None) -> None:
        """An axis-aligned box given by plan-frame corners."""
        a = self.transform.point(lo[0], lo[1])
        b = self.transform.point(hi[0], hi[1])
        wlo = (min(a[0], b[0]), min(a[1], b[1]), float(lo[2]))
        whi = (max(a[0], b[0]), max(a[1], b[1]), float(hi[2]))
        shape = self._detailed_shape(iid, wlo, whi, role)
        if shape is None:
            self.builder.add_box(iid, wlo, whi, color)
        else:
            self.builder.add_mesh(iid, *shape, color)
        self.parts.append(Part(iid, wlo, whi, role))

    def _detailed_shape(self, iid: int, lo: tuple[float, float, float], hi: tuple[float, float, float],
                        role: str) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]] | None:
        """With `detail`, a soft part (fabric, foliage) becomes a rounded box and a slender post a cylinder,
        in the same bounds."""
        if self.detail <= 0 or role == "structure":
            return None
        size = np.subtract(hi, lo)
        inst = self.builder.instances[iid]
        if (inst.texture == "fabric" or inst.category == "plant") and size.min() >= 0.004:
            return rounded_box_mesh(lo, hi, self.detail)
        if size[2] >= 4 * max(size[0], size[1]) and max(size[0], size[1]) <= 0.08:
            return post_mesh(lo, hi, 2 * self.detail)
        return None

    def mesh(self, iid: int, vertices: npt.ArrayLike, faces: npt.ArrayLike, role: str = "furniture",
             color: Sequence[int] | str | None = None) -> None:
        """A triangle mesh given in plan-frame vertices (winding fixed under mirroring)."""
        v = np.asarray(vertices, dtype=np.float64).reshape(-1, 3).copy()
        f = np.asarray(faces, dtype=np.int32).reshape(-1, 3)
        v[:, :2] = self.transform.points(v[:, :2])
        if self.transform.mirrors:
            f = f[:, ::-1]
        self.builder.add_mesh(iid, v, f, color)
        lo, hi = v.min(axis=0), v.max(axis=0)
        self.parts.append(Part(iid, (lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2]), role))

    def world_rect(self, r: Rect) -> Rect:
        a = self.transform.point(r.x0, r.y0)
        b = self.transform.point(r.x1, r.y1)
        return Rect(min(a[0], b[0]), min(a[1], b[1]), max(a[0], b[0]), max(a[1], b[1]))


def rounded_box_mesh(lo: Sequence[float], hi: Sequence[float], rings: int
                     ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]:
    """A box with rounded edges filling [lo, hi] (m): a superellipsoid, `rings` x 2 `rings` quads."""
    c, h = 0.5 * (np.add(lo, hi)), 0.5 * np.subtract(hi, lo)
    th = np.linspace(0.0, np.pi, rings + 1)
    ph = np.linspace(0.0, 2 * np.pi, 2 * rings, endpoint=False)
    t, p = np.meshgrid(th, ph, indexing="ij")
    n = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1).reshape(-1, 3)
    v = c + h * np.sign(n) * np.abs(n) ** 0.25
    s = 2 * rings
    a, b = np.meshgrid(np.arange(rings), np.arange(s), indexing="ij")
    p0, p1 = (a * s + b).ravel(), (a * s + (b + 1) % s).ravel()
    faces = np.concatenate([np.stack([p0, p0 + s, p1 + s], 1), np.stack([p0, p1 + s, p1], 1)])
    return v, faces.astype(np.int32)


def post_mesh(lo: Sequence[float], hi: Sequence[float], sides: int
              ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]:
    """A vertical cylinder inscribed in the box [lo, hi] (m), capped, outward winding."""
    cx, cy = 0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])
    rx, ry = 0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1])
    a = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    ring = np.c_[cx + rx * np.cos(a), cy + ry * np.sin(a)]
    v = np.vstack([np.c_[ring, np.full(sides, lo[2])], np.c_[ring, np.full(sides, hi[2])],
                   [[cx, cy, lo[2]], [cx, cy, hi[2]]]])
    i = np.arange(sides)
    j = (i + 1) % sides
    faces = np.vstack([np.c_[i, j, sides + j], np.c_[i, sides + j, sides + i],
                       np.c_[np.full(sides, 2 * sides), j, i], np.c_[np.full(sides, 2 * sides + 1), sides + i, sides + j]])
    return v, faces.astype(np.int32)


def rect_union_outline(rects: Sequence[Rect]) -> npt.NDArray[np.float64]:
    """Counter-clockwise outline (N x 2) of a union of rectangles that forms one simple polygon."""
    xs = sorted({c for r in rects for c in (r.x0, r.x1)})
    ys = sorted({c for r in rects for c in (r.y0, r.y1)})
    occ = np.zeros((len(xs) + 1, len(ys) + 1), dtype=bool)  # padded grid of cells
    for r in rects:
        i0, i1 = xs.index(r.x0), xs.index(r.x1)
        j0, j1 = ys.index(r.y0), ys.index(r.y1)
        occ[i0 + 1:i1 + 1, j0 + 1:j1 + 1] = True
    # Directed boundary edges with the inside on the left, keyed by start grid node.
    nxt: dict[tuple[int, int], tuple[int, int]] = {}
    for i in range(len(xs) - 1):
        for j in range(len(ys)):
            below, above = occ[i + 1, j], occ[i + 1, j + 1]
            if above and not below:
                nxt[(i, j)] = (i + 1, j)
            elif below and not above:
                nxt[(i + 1, j)] = (i, j)
    for i in range(len(xs)):
        for j in range(len(ys) - 1):
            left, right = occ[i, j + 1], occ[i + 1, j + 1]
            if left and not right:
                nxt[(i, j)] = (i, j + 1)
            elif right and not left:
                nxt[(i, j + 1)] = (i, j)
    start = min(nxt)
    loop = [start]
    node = nxt[start]
    while node != start:
        loop.append(node)
        node = nxt[node]
    pts = np.array([[xs[i], ys[j]] for i, j in loop], dtype=np.float64)
    return _drop_collinear(pts)


def _drop_collinear(pts: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    prev, nxt = np.roll(pts, 1, axis=0), np.roll(pts, -1, axis=0)
    cross = (pts[:, 0] - prev[:, 0]) * (nxt[:, 1] - pts[:, 1]) - (pts[:, 1] - prev[:, 1]) * (nxt[:, 0] - pts[:, 0])
    return pts[np.abs(cross) > EPS]


def inset_orthogonal(poly: npt.NDArray[np.float64], d: float) -> npt.NDArray[np.float64]:
    """Move every edge of a counter-clockwise orthogonal polygon inward by d (m)."""
    edges = np.roll(poly, -1, axis=0) - poly
    lengths = np.linalg.norm(edges, axis=1, keepdims=True)
    inward = np.stack([-edges[:, 1], edges[:, 0]], axis=1) / lengths  # left normal of CCW edges
    return poly + d * (inward + np.roll(inward, 1, axis=0))
