"""Furniture placement: room programmes by type, against walls or free-standing, keeping paths.

Plan frame, metres. Each room is furnished inside its interior rectangle (wall
faces). A piece is accepted only when its footprint avoids the door zones, the
other pieces and their clearance zones (>= 0.6 m in front of each piece), and the
room's free floor (less 0.3 m margin for the agent) still links every doorway and
the front of every piece.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from hsgm.scenes.house.parts import Canvas, Rect
from hsgm.scenes.house.pieces import Kit, LocalFrame

GRID = 0.05  # free-space check resolution (m)
MARGIN = 0.3  # free floor must be this far from walls and furniture (agent radius 0.2 + slack)
FRONT = 0.6  # clear depth in front of a piece (m)
SIDES = ("S", "E", "N", "W")


@dataclass
class RoomSpace:
    """A room interior being furnished (plan frame)."""

    interior: Rect
    keepouts: list[Rect]  # floor zones that stay empty (in front of doors, stairs, open sides)
    probes: list[Rect]  # zones the free floor must connect (just inside each way in)
    walls: tuple[str, ...] = SIDES  # sides with a real wall to stand or hang things on
    exterior: tuple[str, ...] = ()  # sides on the outside wall (windows go there)
    ceiling: float = 2.6  # ceiling height above the floor (m)
    placed: list[tuple[Rect, float]] = field(default_factory=list)  # footprint, top height
    fronts: list[Rect] = field(default_factory=list)
    mounts: list[tuple[Rect, float, float]] = field(default_factory=list)  # footprint, z range

    def side_frame(self, side: str, offset: float = 0.0, depth_in: float = 0.0) -> LocalFrame:
        r = self.interior
        base = {"S": LocalFrame(r.x0, r.y0, 0), "E": LocalFrame(r.x1, r.y0, 1),
                "N": LocalFrame(r.x1, r.y1, 2), "W": LocalFrame(r.x0, r.y1, 3)}[side]
        ox, oy = base.point(offset, depth_in)
        return LocalFrame(ox, oy, base.quarter)

    def side_length(self, side: str) -> float:
        return self.interior.w if side in ("S", "N") else self.interior.h


@dataclass
class Furnisher:
    """Places pieces into one RoomSpace and builds them through a Kit."""

    canvas: Canvas
    rng: np.random.Generator
    space: RoomSpace
    z0: float
    room: int
    density: float

    def kit(self, frame: LocalFrame) -> Kit:
        return Kit(self.canvas, frame, self.z0, self.room, self.rng)

    def kit_at(self, frame: LocalFrame, height: float) -> Kit:
        """A kit whose z = 0 is `height` above the floor (things standing on a table top)."""
        return Kit(self.canvas, frame, self.z0 + height, self.room, self.rng)

    def maybe(self, p: float) -> bool:
        return bool(self.rng.random() < p * self.density)

    def on_wall(self, w: float, d: float, top: float, front: float = FRONT, sides: tuple[str, ...] | None = None,
                corner: bool = False, tries: int = 30) -> LocalFrame | None:
        """A frame for a w x d piece backed onto a wall, or None when nothing fits."""
        choices = [s for s in (sides or self.space.walls) if s in self.space.walls]
        if not choices:
            return None
        for side, off in self._wall_spots(choices, w, corner, tries):
            frame = self.space.side_frame(side, off)
            if self._accept(frame.rect(0, 0, w, d), frame.rect(0, d, w, d + front) if front > 0 else None, top):
                return frame
        return None

    def first_fit(self, widths: list[float], d: float, top: float, front: float = FRONT
                  ) -> tuple[LocalFrame, float] | None:
        """The first of `widths` that fits against some wall (searched every 0.1 m)."""
        for w in widths:
            frame = self.on_wall(w, d, top, front=front, tries=0)
            if frame is not None:
                return frame, w
        return None

    def _wall_spots(self, sides: list[str], w: float, corner: bool, tries: int) -> list[tuple[str, float]]:
        """Candidate (side, offset) pairs: `tries` random ones, or every 0.1 m when tries is 0."""
        spots: list[tuple[str, float]] = []
        fitting = [s for s in sides if self.space.side_length(s) >= w]
        if not fitting:
            return spots
        if tries == 0:
            for side in fitting:
                length = self.space.side_length(side)
                offs = [0.0, length - w] if corner else list(np.arange(0.0, length - w + 1e-9, 0.1))
                spots += [(side, float(o)) for o in offs]
            order = self.rng.permutation(len(spots))
            return [spots[i] for i in order]
        for _ in range(tries):
            side = fitting[int(self.rng.integers(len(fitting)))]
            length = self.space.side_length(side)
            if corner:
                off = 0.0 if self.rng.random() < 0.5 else length - w
            else:
                off = float(self.rng.uniform(0.0, length - w))
            spots.append((side, off))
        return spots

    def free_standing(self, w: float, d: float, top: float, margin: float, tries: int = 30) -> LocalFrame | None:
        """A frame for a w x d piece with `margin` clear all round, turned 90 degrees if need be."""
        frame = self._free_standing(w, d, top, margin, tries)
        if frame is None:
            turned = self._free_standing(d, w, top, margin, tries)
            if turned is not None:  # local u now runs along plan +y, v along plan -x
                frame = LocalFrame(turned.ox + d, turned.oy, 1)
        return frame

    def _free_standing(self, w: float, d: float, top: float, margin: float, tries: int) -> LocalFrame | None:
        r = self.space.interior
        if r.w < w + 2 * margin or r.h < d + 2 * margin:
            return None
        if tries == 0:
            xs = np.arange(r.x0 + margin, r.x1 - margin - w + 1e-9, 0.1)
            ys = np.arange(r.y0 + margin, r.y1 - margin - d + 1e-9, 0.1)
            grid = [(float(x), float(y)) for x in xs for y in ys]
            spots = [grid[i] for i in self.rng.permutation(len(grid))]
        else:
            spots = [(float(self.rng.uniform(r.x0 + margin, r.x1 - margin - w)),
                      float(self.rng.uniform(r.y0 + margin, r.y1 - margin - d))) for _ in range(tries)]
        for x, y in spots:
            foot = Rect(x, y, x + w, y + d)
            if self._accept(foot, Rect(x - margin, y - margin, x + w + margin, y + d + margin), top):
                return LocalFrame(x, y, 0)
        return None

    def on_wall_mount(self, w: float, z0: float, z1: float, depth: float = 0.1, tries: int = 20) -> LocalFrame | None:
        """A frame for a wall-hung piece spanning z0..z1 above the floor."""
        for _ in range(tries):
            side = self.space.walls[int(self.rng.integers(len(self.space.walls)))]
            length = self.space.side_length(side)
            if length < w + 0.2:
                continue
            frame = self.space.side_frame(side, float(self.rng.uniform(0.1, length - w - 0.1)))
            foot = frame.rect(0, 0, w, depth)
            if any(foot.overlaps(k) for k in self.space.keepouts):
                continue
            if any(foot.overlaps(r) and top > z0 - 0.05 for r, top in self.space.placed):
                continue
            if any(foot.overlaps(r) and a < z1 and z0 < b for r, a, b in self.space.mounts):
                continue
            self.space.mounts.append((foot, z0, z1))
            return frame
        return None

    def mount_at(self, side: str, off: float, w: float, z0: float, z1: float, depth: float) -> LocalFrame | None:
        """The frame for a wall-hung piece at a given place, if that wall area is free."""
        frame = self.space.side_frame(side, off)
        foot = frame.rect(0, 0, w, depth)
        if any(foot.overlaps(k) for k in self.space.keepouts):
            return None
        if any(foot.overlaps(r) and top > z0 - 0.05 for r, top in self.space.placed):
            return None
        if any(foot.overlaps(r) and a < z1 and z0 < b for r, a, b in self.space.mounts):
            return None
        self.space.mounts.append((foot, z0, z1))
        return frame

    def _accept(self, foot: Rect, front: Rect | None, top: float) -> bool:
        s = self.space
        if not foot.inside(s.interior) or (front is not None and not front.inside(s.interior)):
            return False
        if any(foot.overlaps(k) for k in s.keepouts) or any(foot.overlaps(f) for f in s.fronts):
            return False
        if any(foot.overlaps(r.shrink(-0.02)) for r, _ in s.placed):
            return False
        if any(foot.overlaps(m) and z0 < top for m, z0, _ in s.mounts):
            return False
        if front is not None and any(front.overlaps(r) for r, _ in s.placed):
            return False
        if not self._still_connected(foot, front):
            return False
        s.placed.append((foot, top))
        if front is not None:
            s.fronts.append(front)
        return True

    def _still_connected(self, foot: Rect, front: Rect | None) -> bool:
        s = self.space
        r = s.interior
        nx, ny = max(1, round(r.w / GRID)), max(1, round(r.h / GRID))
        free = np.zeros((nx, ny), dtype=bool)
        m = round(MARGIN / GRID)
        free[m:nx - m, m:ny - m] = True
        for q in [foot, *(p for p, _ in s.placed)]:
            i0, j0, i1, j1 = _cells(r, q.shrink(-MARGIN), nx, ny)
            free[i0:i1, j0:j1] = False
        labels, _ = ndimage.label(free)
        targets = [*s.probes, *s.fronts, *([front] if front is not None else [])]
        return _single_component(labels, targets, r, nx, ny)


def _cells(r: Rect, q: Rect, nx: int, ny: int) -> tuple[int, int, int, int]:
    i0 = int(np.clip(np.floor((q.x0 - r.x0) / GRID), 0, nx))
    i1 = int(np.clip(np.ceil((q.x1 - r.x0) / GRID), 0, nx))
    j0 = int(np.clip(np.floor((q.y0 - r.y0) / GRID), 0, ny))
    j1 = int(np.clip(np.ceil((q.y1 - r.y0) / GRID), 0, ny))
    return i0, j0, i1, j1


def _single_component(labels: np.ndarray, targets: list[Rect], r: Rect, nx: int, ny: int) -> bool:
    """True when one free component touches every target zone."""
    common: set[int] | None = None
    for t in targets:
        i0, j0, i1, j1 = _cells(r, t, nx, ny)
        found = set(np.unique(labels[i0:i1, j0:j1]).tolist()) - {0}
        common = found if common is None else common & found
        if not common:
            return False
    return True
