"""A labelled top-down plan of a scene (PNG): rooms by type, walls, doors, furniture, stairs.

One panel per floor, side by side; world +x to the right, +y up (internal frame, m).
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from PIL import Image, ImageDraw, ImageFont

from hsgm.errors import SceneError
from hsgm.scenes.categories import COLOR_NAMES, STRUCTURE
from hsgm.scenes.model import Scene

ROOM_FILL: dict[str, tuple[int, int, int]] = {
    "bedroom": (200, 220, 250), "bathroom": (190, 240, 240), "kitchen": (255, 225, 180),
    "living room": (215, 245, 200), "dining room": (250, 240, 190), "hallway": (230, 230, 230),
    "landing": (230, 230, 230), "office": (235, 215, 245), "laundry room": (215, 235, 225),
    "closet": (240, 225, 215), "gym": (250, 205, 205), "game room": (225, 205, 250),
    "library": (245, 225, 200), "pantry": (245, 235, 200), "patio": (215, 215, 195),
    "balcony": (215, 215, 195), "entryway": (220, 225, 235),
}
WALL_RGB = (45, 45, 50)
LOW_WALL_RGB = (140, 140, 150)
DOOR_RGB = (230, 110, 20)
STAIRS_RGB = (150, 90, 40)
NAV_RGBA = (40, 170, 80, 90)
TARGET_WIDTH = 1500  # px for the whole image
PAD = 30
TITLE = 34
MOUNTED = {"picture", "mirror", "towel"}


def render_topdown(scene: Scene, path: str | Path, navmesh: Any | None = None, floor: int | None = None) -> Path:
    """Write the plan PNG of every floor (or only `floor`) to `path`; returns the path.

    Floors are drawn side by side (one above the other for houses over 1.6 times wider than deep).

    `navmesh` (optional) is anything with `triangles()` -> (vertices (3T, 3), faces (T, 3))
    in the internal frame, e.g. `hsgm.sim.navmesh.NavMesh`; its surface is tinted green.
    """
    floors = sorted(scene.floors, key=lambda f: f.index) if scene.floors else []
    if floor is not None:
        floors = [f for f in floors if f.index == floor]
        if not floors:
            raise SceneError(f"render_topdown: scene '{scene.name}' has no floor {floor}; floors: {[f.index for f in scene.floors]}")
    heights = [(f.index, f.height, f.height + f.ceiling_height) for f in floors] or [
        (0, float(scene.bounds[0, 2]), float(scene.bounds[1, 2]))]
    lo, hi = scene.bounds[0, :2], scene.bounds[1, :2]
    span = np.maximum(hi - lo, 1.0)
    stacked = len(heights) > 1 and span[0] > 1.6 * span[1]  # very wide houses: floors one above the other
    across = 1 if stacked else len(heights)
    scale = max(20.0, min(90.0, (TARGET_WIDTH - PAD * (across + 1)) / (across * span[0])))
    pw, ph = int(span[0] * scale) + PAD, int(span[1] * scale) + TITLE + PAD
    size = (pw + PAD, ph * len(heights)) if stacked else (pw * len(heights) + PAD, ph)
    image = Image.new("RGB", size, (255, 255, 255))
    for k, (index, z0, z1) in enumerate(heights):
        origin = np.array([PAD, TITLE + k * ph]) if stacked else np.array([PAD + k * pw, TITLE])
        panel = _Panel(image, origin, lo, hi, scale)
        panel.draw_floor(scene, index, z0, z1, navmesh)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    image.save(out)
    return out


class _Panel:
    """Draws one floor into a region of the image."""

    def __init__(self, image: Image.Image, origin: npt.NDArray[np.int64], lo: npt.NDArray[np.float64],
                 hi: npt.NDArray[np.float64], scale: float) -> None:
        self.image, self.origin, self.lo, self.hi, self.scale = image, origin, lo, hi, scale
        self.draw = ImageDraw.Draw(image, "RGBA")
        self.font = ImageFont.load_default(size=max(11, int(scale * 0.22)))
        self.small = ImageFont.load_default(size=max(9, int(scale * 0.16)))
        self.title = ImageFont.load_default(size=20)

    def px(self, xy: npt.ArrayLike) -> npt.NDArray[np.float64]:
        p = np.atleast_2d(np.asarray(xy, dtype=np.float64))[:, :2]
        return np.stack([self.origin[0] + (p[:, 0] - self.lo[0]) * self.scale,
                         self.origin[1] + (self.hi[1] - p[:, 1]) * self.scale], axis=1)

    def poly(self, xy: npt.ArrayLike, fill: Any = None, outline: Any = None, width: int = 1) -> None:
        pts = [tuple(p) for p in self.px(xy).tolist()]
        self.draw.polygon(pts, fill=fill, outline=outline, width=width)

    def label(self, xy: npt.ArrayLike, text: str, font: Any, fill: Any = (0, 0, 0),
              taken: list[tuple[float, float, float, float]] | None = None, force: bool = False) -> None:
        """Centred text; skipped when it would cover an earlier label in `taken` (unless forced)."""
        p = self.px(xy)[0]
        at = (float(p[0]), float(p[1]))
        box = self.draw.textbbox(at, text, font=font, anchor="mm")
        if taken is not None:
            if not force and any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3] for b in taken):
                return
            taken.append((float(box[0]), float(box[1]), float(box[2]), float(box[3])))
        self.draw.text(at, text, fill=fill, font=font, anchor="mm", stroke_width=2, stroke_fill=(255, 255, 255))

    def _windows(self, scene: Scene, z0: float, z1: float) -> None:
        bounds = scene.instance_bounds()
        for iid, inst in scene.instances.items():
            b = bounds.get(iid)
            if inst.category == "window" and b is not None and z0 <= b[0, 2] < z1:
                rect = [[b[0, 0], b[0, 1]], [b[1, 0], b[0, 1]], [b[1, 0], b[1, 1]], [b[0, 0], b[1, 1]]]
                self.poly(rect, fill=(120, 190, 255), outline=(30, 90, 200), width=2)

    def draw_floor(self, scene: Scene, index: int, z0: float, z1: float, navmesh: Any | None) -> None:
        rooms = [r for r in scene.rooms if r.floor == index]
        for r in rooms:
            self.poly(r.polygon, fill=ROOM_FILL.get(r.type, (235, 235, 235)))
        if navmesh is not None:
            self._navmesh(navmesh, z0, z1)
        self._walls(scene, z0, z1)
        self._stairs(scene, index)
        boxes = self._furniture(scene, z0, z1)
        self._doors(scene, index)
        self._windows(scene, z0, z1)
        taken: list[tuple[float, float, float, float]] = []
        for r in rooms:
            self.label(_label_point(r.polygon), r.type.upper(), self.font, (60, 60, 60), taken, force=True)
        for text, xy in boxes:
            self.label(xy, text, self.small, (20, 20, 90), taken)
        self.draw.text((float(self.origin[0]), float(self.origin[1]) - TITLE + 8.0), f"floor {index}  (z = {z0:.2f} m)   1 grid = 1 m",
                       fill=(0, 0, 0), font=self.title)
        self._grid()

    def _grid(self) -> None:
        for x in np.arange(np.ceil(self.lo[0]), self.hi[0] + 1e-9):
            a, b = self.px([[x, self.lo[1]], [x, self.lo[1] - 0.15]])
            self.draw.line([tuple(a), tuple(b)], fill=(0, 0, 0), width=1)
        for y in np.arange(np.ceil(self.lo[1]), self.hi[1] + 1e-9):
            a, b = self.px([[self.lo[0], y], [self.lo[0] - 0.15, y]])
            self.draw.line([tuple(a), tuple(b)], fill=(0, 0, 0), width=1)

    def _navmesh(self, navmesh: Any, z0: float, z1: float) -> None:
        v, f = navmesh.triangles()
        tri = np.asarray(v)[np.asarray(f)]
        zc = tri[:, :, 2].mean(axis=1)
        for t in tri[(zc > z0 - 0.3) & (zc < z1 - 0.3)]:
            self.poly(t, fill=NAV_RGBA)

    def _walls(self, scene: Scene, z0: float, z1: float) -> None:
        """Wall pieces cut at 1.2 m above the floor, filled dark; low walls (under 1.2 m) lighter."""
        walls = [i for i, inst in scene.instances.items() if inst.category == "wall"]
        h = z0 + 1.2
        for lo, hi in _wall_boxes(scene, walls):
            rect = [[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]]
            if lo[2] < h < hi[2]:
                self.poly(rect, fill=WALL_RGB)
            elif lo[2] < z0 + 0.5 < hi[2] <= h:
                self.poly(rect, fill=LOW_WALL_RGB)

    def _stairs(self, scene: Scene, index: int) -> None:
        for st in scene.metadata.get("stairs", []) or []:
            if index not in st.get("floors", []):
                continue
            up = index == st["floors"][0]
            if "flights" not in st:  # one straight flight
                self._flight(st["footprint"], st["direction"], int(st.get("risers", 16)), up)
                continue
            if st.get("landing"):
                self.poly(st["landing"]["footprint"], fill=(205, 170, 130) if up else (250, 250, 250),
                          outline=STAIRS_RGB, width=2)
            for k, fl in enumerate(st["flights"]):
                self._flight(fl["footprint"], fl["direction"], int(fl["steps"]) + 1, up, label=k == 0)

    def _flight(self, footprint: Any, direction: Any, n: int, up: bool, label: bool = True) -> None:
        """One flight: its footprint, `n - 1` tread lines across it and an arrow pointing up it."""
        fp = np.asarray(footprint, dtype=np.float64)
        self.poly(fp, fill=(205, 170, 130) if up else (250, 250, 250), outline=STAIRS_RGB, width=2)
        d = np.asarray(direction, dtype=np.float64)
        (x0, y0), (x1, y1) = fp.min(axis=0), fp.max(axis=0)
        for k in range(1, n):
            s = k / n
            if abs(d[0]) > 0.5:
                x = x0 + s * (x1 - x0)
                seg = [[x, y0], [x, y1]]
            else:
                y = y0 + s * (y1 - y0)
                seg = [[x0, y], [x1, y]]
            a, b = self.px(seg)
            self.draw.line([tuple(a), tuple(b)], fill=STAIRS_RGB, width=1)
        c = fp.mean(axis=0)
        reach = min(1.2, 0.4 * float(np.dot(fp.max(axis=0) - fp.min(axis=0), np.abs(d))))
        a, b = self.px([c - d * reach, c + d * reach])
        self.draw.line([tuple(a), tuple(b)], fill=(120, 0, 0), width=3)
        self.draw.ellipse([b[0] - 5, b[1] - 5, b[0] + 5, b[1] + 5], fill=(120, 0, 0))
        if label:
            self.label(c + np.array([d[1], -d[0]]) * 0.3, "STAIRS UP" if up else "STAIRS DOWN", self.font, (120, 0, 0))

    def _furniture(self, scene: Scene, z0: float, z1: float) -> list[tuple[str, npt.NDArray[np.float64]]]:
        bounds = scene.instance_bounds()
        labels: list[tuple[str, npt.NDArray[np.float64]]] = []
        items = [(iid, b) for iid, b in bounds.items()
                 if scene.instances[iid].category not in STRUCTURE and z0 - 0.05 <= b[0, 2] < z0 + 2.0
                 and not (scene.instances[iid].category == "lighting" and b[0, 2] > z0 + 1.2)]
        # flat coverings (rugs) first, then tall first, small things on top
        items.sort(key=lambda ib: (bool(ib[1][1, 2] - ib[1][0, 2] > 0.02), -(ib[1][1, 2])))
        for iid, b in items:
            inst = scene.instances[iid]
            rgb = COLOR_NAMES.get(inst.color_name or "gray", (128, 128, 128))
            rect = [[b[0, 0], b[0, 1]], [b[1, 0], b[0, 1]], [b[1, 0], b[1, 1]], [b[0, 0], b[1, 1]]]
            self.poly(rect, fill=(*rgb, 200), outline=(0, 0, 0), width=1)
            if inst.category in ("cushion", "lighting", "curtain"):
                continue
            centre = 0.5 * (b[0, :2] + b[1, :2])
            labels.append((inst.label.replace("_", " "), centre))
        return labels

    def _doors(self, scene: Scene, index: int) -> None:
        for d in scene.doorways:
            if d.floor != index:
                continue
            along = np.array([1.0, 0.0]) if d.axis == "x" else np.array([0.0, 1.0])
            a, b = self.px([d.center - along * d.width / 2, d.center + along * d.width / 2])
            self.draw.line([tuple(a), tuple(b)], fill=DOOR_RGB, width=max(4, int(self.scale * 0.12)))


def _wall_boxes(scene: Scene, iids: list[int]) -> list[tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]:
    """Bounds of each 12-triangle box of the given instances (faces in build order), else of each face."""
    out: list[tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]] = []
    for iid in iids:
        tri = scene.vertices[scene.faces[scene.face_instance == iid]].astype(np.float64)
        if len(tri) % 12 == 0 and len(tri):
            groups = tri.reshape(-1, 36, 3)
            lo, hi = groups.min(axis=1), groups.max(axis=1)
            ok = np.all(np.isclose(groups[:, :, None, :], np.stack([lo, hi], axis=1)[:, None], atol=1e-5)
                        .any(axis=2), axis=(1, 2))
            if ok.all():
                out += list(zip(lo, hi, strict=True))
                continue
        out += list(zip(tri.min(axis=1), tri.max(axis=1), strict=True))
    return out


def _label_point(poly: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """A point well inside a polygon: the centre of its bounding box, else the best vertex mean."""
    from hsgm.scenes.model import Room

    room = Room(0, "", 0, poly)
    c = 0.5 * (poly.min(axis=0) + poly.max(axis=0))
    if room.contains(c)[0]:
        return np.asarray(c)
    xs, ys = np.unique(poly[:, 0]), np.unique(poly[:, 1])
    cand = np.array([[0.5 * (a + b), 0.5 * (c2 + d)] for a, b in itertools.pairwise(xs)
                     for c2, d in itertools.pairwise(ys)])
    inside = cand[room.contains(cand)]
    return np.asarray(inside[0] if len(inside) else c)
