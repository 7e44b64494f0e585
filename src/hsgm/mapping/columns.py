"""Dense per-column arrays over one floor's explored xy bounding box (grows as needed).

Column (i, j) is the vertical stack of voxels with floor(x / s) == i and
floor(y / s) == j (s = voxel size, world frame). The box is kept aligned to
`block` columns so coarse cells (stair clustering) tile it exactly; it grows
by at least `pad` columns per side when a point falls outside, so growth is rare
and memory follows the explored area.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

IntArray = npt.NDArray[np.int64]

NO_MAX = np.iinfo(np.int16).min  # "no voxel" for max-type height fields
NO_MIN = np.iinfo(np.int16).max  # "no voxel" for min-type height fields

# name -> (dtype, fill value)
FIELDS: dict[str, tuple[Any, Any]] = {
    "floor_top": (np.int16, NO_MAX),  # highest floor-level voxel (index relative to the floor voxel)
    "obst_n": (np.int32, 0),  # voxels in the obstacle band
    "obst_lo": (np.int16, NO_MIN),  # lowest obstacle-band voxel
    "up_top": (np.int16, NO_MAX),  # highest up-facing voxel (any height in the floor's window)
    "tilt_n": (np.int32, 0),  # voxels with a tilted (stair-band) normal
    "tilt_hi": (np.int16, NO_MAX),  # highest tilted-normal voxel
    "cls": (np.uint8, 0),  # CellClass of the column
    "stair": (np.bool_, False),  # inside a staircase cluster
}


class ColumnGrid:
    """Named 2D arrays indexed by (i - i0, j - j0); see FIELDS."""

    def __init__(self, block: int = 4, pad: int = 64) -> None:
        self.block = block
        self.pad = pad
        self.i0 = 0
        self.j0 = 0
        self.arrays: dict[str, np.ndarray] = {n: np.zeros((0, 0), dt) for n, (dt, _) in FIELDS.items()}

    @property
    def shape(self) -> tuple[int, int]:
        h, w = self.arrays["cls"].shape
        return int(h), int(w)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]

    @property
    def nbytes(self) -> int:
        return int(sum(a.nbytes for a in self.arrays.values()))

    def ensure(self, i: IntArray, j: IntArray) -> None:
        """Grow so that columns (i, j) (world column indices) lie inside."""
        if not len(i):
            return
        h, w = self.shape
        lo_i, hi_i, lo_j, hi_j = int(i.min()), int(i.max()), int(j.min()), int(j.max())
        if h and lo_i >= self.i0 and hi_i < self.i0 + h and lo_j >= self.j0 and hi_j < self.j0 + w:
            return
        if h:
            lo_i, hi_i = min(lo_i, self.i0), max(hi_i, self.i0 + h - 1)
            lo_j, hi_j = min(lo_j, self.j0), max(hi_j, self.j0 + w - 1)
        b = self.block
        ni0 = (lo_i - self.pad) // b * b
        nj0 = (lo_j - self.pad) // b * b
        nh = -(-(hi_i + self.pad + 1 - ni0) // b) * b
        nw = -(-(hi_j + self.pad + 1 - nj0) // b) * b
        for name, (dt, fill) in FIELDS.items():
            new = np.full((nh, nw), fill, dtype=dt)
            if h:
                oi, oj = self.i0 - ni0, self.j0 - nj0
                new[oi : oi + h, oj : oj + w] = self.arrays[name]
            self.arrays[name] = new
        self.i0, self.j0 = ni0, nj0

    def flat(self, i: IntArray, j: IntArray) -> IntArray:
        """Flat indices into the arrays of world columns (i, j), which must lie inside."""
        return (i - self.i0) * self.shape[1] + (j - self.j0)

    def inside(self, i: IntArray, j: IntArray) -> npt.NDArray[np.bool_]:
        h, w = self.shape
        return (i >= self.i0) & (i < self.i0 + h) & (j >= self.j0) & (j < self.j0 + w)

    def centers_xy(self, flat: IntArray, voxel_size: float) -> npt.NDArray[np.float64]:
        """World xy (N, 2) of column centres given flat indices."""
        w = self.shape[1]
        i = flat // w + self.i0
        j = flat % w + self.j0
        return (np.stack([i, j], axis=-1).astype(np.float64) + 0.5) * voxel_size
