"""The semantic map: 3D object instances from 2D instance masks (paper Sec. 3.2).

Each mask is back-projected with its view's depth (strided, depth-clipped) into
a set of 5 cm voxels (world frame). A new set merges into existing instances of
the same label when the voxel-set 3D IoU reaches `iou_threshold` (the paper);
failing that, when enabled, when at least `overlap_ratio` of the smaller set's
voxels lie within `overlap_distance_m` of the other set, for instances whose
bounding boxes are at most `fallback_max_gap_m` apart (the authors' code:
nearest-point overlap >= 25 % within 1 m) -- this catches partial views. Masks giving fewer than
`min_points` points are dropped. Instances keep their voxel keys (memory
bounded by the objects' surface area), label, mean colour, observation count
and floor.

A step's cost follows its masks, not the map: the candidates of a mask come from
per-id arrays of labels and voxel bounds in one array operation, and a snapshot
re-freezes only the instances that changed.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.spatial import cKDTree

from hsgm.errors import PerceptionError
from hsgm.geometry.camera import pixel_rays_optical
from hsgm.geometry.voxels import pack_keys, unpack_keys, voxel_coords
from hsgm.mapping.config import SemanticConfig
from hsgm.mapping.layers import SemanticInstance, SemanticLayer
from hsgm.types import FloatArray, InstanceMask, Observation, View

Int64Array = npt.NDArray[np.int64]


@dataclass
class _Instance:
    """Mutable bookkeeping of one instance (internal)."""

    id: int
    label: str
    keys: Int64Array  # sorted distinct packed voxel keys
    color_sum: FloatArray  # (3,) sum of sRGB over all points seen
    n_color: int
    n_observations: int
    floor_index: int

    def ijk_bounds(self) -> tuple[Int64Array, Int64Array]:
        ijk = unpack_keys(self.keys)
        return ijk.min(axis=0), ijk.max(axis=0)


class _Bounds:
    """Per instance id (dense, never reused): label code, voxel-index box and liveness."""

    def __init__(self) -> None:
        self.lo = np.zeros((0, 3), dtype=np.int64)
        self.hi = np.zeros((0, 3), dtype=np.int64)
        self.label = np.zeros(0, dtype=np.int64)
        self.alive = np.zeros(0, dtype=bool)
        self._codes: dict[str, int] = {}

    def code(self, label: str) -> int:
        return self._codes.setdefault(label, len(self._codes))

    def set(self, inst: _Instance) -> None:
        """Record (or refresh) the box of `inst` from its keys."""
        i = inst.id
        if i >= len(self.alive):
            n = max(64, 2 * len(self.alive), i + 1)
            self.lo, self.hi = _grown(self.lo, n), _grown(self.hi, n)
            self.label, self.alive = _grown(self.label, n), _grown(self.alive, n)
        self.lo[i], self.hi[i] = inst.ijk_bounds()
        self.label[i], self.alive[i] = self.code(inst.label), True

    def near(self, label: str, lo: Int64Array, hi: Int64Array, margin: int) -> Int64Array:
        """Ascending ids of live instances of `label` whose boxes come within `margin` voxels of [lo, hi]."""
        code = self._codes.get(label)
        if code is None:
            return np.zeros(0, dtype=np.int64)
        ok = self.alive & (self.label == code)
        ok &= np.all(lo <= self.hi + margin, axis=1) & np.all(self.lo <= hi + margin, axis=1)
        return np.flatnonzero(ok)


def _grown(a: np.ndarray, n: int) -> np.ndarray:
    out = np.zeros((n, *a.shape[1:]), dtype=a.dtype)
    out[: len(a)] = a
    return out


class _ViewPixels:
    """A view's strided depth, validity and colours, prepared once per update."""

    def __init__(self, view: View, cfg: SemanticConfig) -> None:
        s = cfg.pixel_stride
        d = np.asarray(view.depth)[::s, ::s]
        self.view = view
        self.stride = s
        self.valid = (d > cfg.min_depth_m) & (d <= cfg.max_depth_m)
        self.depth = d.reshape(-1)
        self.rays = pixel_rays_optical(view.camera, s).reshape(-1, 3)
        self.rgb = np.asarray(view.rgb)[::s, ::s].reshape(-1, 3)

    def select(self, mask: npt.NDArray[np.bool_]) -> tuple[FloatArray, FloatArray]:
        """World points (N, 3) and sRGB (N, 3) of the mask's strided pixels with valid depth."""
        if mask.shape != self.view.depth.shape:
            raise PerceptionError(
                f"mask of shape {mask.shape} does not match the '{self.view.camera.name}' depth image "
                f"{self.view.depth.shape}; segmenters must return one H x W mask per view"
            )
        idx = self._strided_pixels(np.asarray(mask, dtype=bool))
        T = self.view.T_world_camera
        p_cam = self.rays[idx] * self.depth[idx, None]
        return p_cam @ T[:3, :3].T + T[:3, 3], self.rgb[idx].astype(np.float64)

    def _strided_pixels(self, mask: npt.NDArray[np.bool_]) -> npt.NDArray[np.intp]:
        """Flat indices into the strided image of the mask's pixels with valid depth (ascending);
        only the strided rows between the mask's first and last row are read."""
        s = self.stride
        rows = np.flatnonzero(mask.any(axis=1))
        if not len(rows):
            return np.zeros(0, dtype=np.intp)
        r0, r1 = -(-int(rows[0]) // s), int(rows[-1]) // s + 1
        sub = mask[s * r0 : s * r1 : s, ::s] & self.valid[r0:r1]
        return np.flatnonzero(sub) + r0 * self.valid.shape[1]


def mask_points(view: View, mask: npt.NDArray[np.bool_], cfg: SemanticConfig) -> tuple[FloatArray, FloatArray]:
    """World points (N, 3) and sRGB (N, 3) of a mask's strided pixels with valid depth."""
    return _ViewPixels(view, cfg).select(mask)


class SemanticMap:
    """Object instances merged across frames; `snapshot()` gives the `SemanticLayer`."""

    def __init__(self, config: SemanticConfig | None = None) -> None:
        self.config = config or SemanticConfig()
        self._instances: dict[int, _Instance] = {}
        self._bounds = _Bounds()
        self._frozen_by_id: dict[int, SemanticInstance] = {}  # snapshot entries of unchanged instances
        self._next_id = 0
        self._version = 0
        self._cached: tuple[int, SemanticLayer] | None = None

    def __len__(self) -> int:
        return len(self._instances)

    def update(self, obs: Observation, masks: Sequence[InstanceMask], floor_index: int = 0) -> list[int]:
        """Integrate the masks of one observation; the instance id each mask went to (-1: dropped)."""
        out = []
        pixels: dict[str, _ViewPixels] = {}
        for m in masks:
            if m.view not in obs.views:
                raise PerceptionError(
                    f"a '{m.category}' mask names view '{m.view}', but the observation has "
                    f"{sorted(obs.views)}; set InstanceMask.view to the camera name"
                )
            if m.view not in pixels:
                pixels[m.view] = _ViewPixels(obs.views[m.view], self.config)
            out.append(self._add_mask(pixels[m.view], m, floor_index))
        return out

    def snapshot(self) -> SemanticLayer:
        if self._cached is None or self._cached[0] != self._version:
            frozen = self._frozen_by_id
            for iid in sorted(self._instances):
                if iid not in frozen:
                    frozen[iid] = self._frozen(self._instances[iid])
            layer = SemanticLayer(tuple(frozen[iid] for iid in sorted(self._instances)))
            self._cached = (self._version, layer)
        return self._cached[1]

    def instance_points(self, instance_id: int) -> FloatArray:
        """Voxel centres (N, 3) of an instance, world frame, metres."""
        inst = self._instances[instance_id]
        return (unpack_keys(inst.keys).astype(np.float64) + 0.5) * self.config.voxel_size_m

    @property
    def nbytes(self) -> int:
        return int(sum(i.keys.nbytes for i in self._instances.values()))

    # ---- internals -----------------------------------------------------------
    def _add_mask(self, pixels: _ViewPixels, mask: InstanceMask, floor_index: int) -> int:
        points, colors = pixels.select(mask.mask)
        if len(points) < self.config.min_points:
            return -1
        keys = np.unique(pack_keys(voxel_coords(points, self.config.voxel_size_m)))
        matches = self._matches(mask.category, keys)
        self._version += 1
        if not matches:
            iid = self._next_id
            self._next_id += 1
            inst = _Instance(iid, mask.category, keys, colors.sum(axis=0), len(colors), 1, floor_index)
            self._instances[iid] = inst
            self._bounds.set(inst)
            return iid
        target = self._instances[matches[0]]
        for other_id in matches[1:]:
            other = self._instances.pop(other_id)
            self._bounds.alive[other_id] = False
            self._frozen_by_id.pop(other_id, None)
            target.keys = _union(target.keys, other.keys)
            target.color_sum = target.color_sum + other.color_sum
            target.n_color += other.n_color
            target.n_observations = max(target.n_observations, other.n_observations)
        target.keys = _union(target.keys, keys)
        target.color_sum = target.color_sum + colors.sum(axis=0)
        target.n_color += len(colors)
        target.n_observations += 1
        target.floor_index = floor_index
        self._bounds.set(target)
        self._frozen_by_id.pop(target.id, None)
        return target.id

    def _matches(self, label: str, keys: Int64Array) -> list[int]:
        """Same-label instances to merge with, best first: by IoU, else by the overlap fallback."""
        cfg = self.config
        lo, hi = _bounds(keys)
        margin = int(np.ceil(cfg.fallback_max_gap_m / cfg.voxel_size_m))
        ids = self._bounds.near(label, lo, hi, margin)
        if not len(ids):
            return []
        iou = np.zeros(len(ids))
        touching = np.flatnonzero(np.isin(ids, self._bounds.near(label, lo, hi, 0)))  # disjoint boxes: IoU 0
        iou[touching] = [_iou(keys, self._instances[int(ids[k])].keys) for k in touching]
        hits = [int(ids[k]) for k in np.argsort(-iou) if iou[k] >= cfg.iou_threshold]
        if hits or not cfg.use_overlap_fallback:
            return hits
        reach = int(np.ceil(cfg.overlap_distance_m / cfg.voxel_size_m)) + 1  # farther boxes: ratio 0
        close = []
        for iid in ids[np.isin(ids, self._bounds.near(label, lo, hi, reach))].tolist():
            ratio = _overlap_ratio(keys, self._instances[iid].keys, cfg.voxel_size_m, cfg.overlap_distance_m)
            if ratio >= cfg.overlap_ratio:
                close.append((ratio, iid))
        return [cid for _, cid in sorted(close, reverse=True)]

    def _frozen(self, inst: _Instance) -> SemanticInstance:
        vs = self.config.voxel_size_m
        lo, hi = inst.ijk_bounds()
        color = np.clip(np.rint(inst.color_sum / max(inst.n_color, 1)), 0, 255).astype(int)
        return SemanticInstance(
            id=inst.id,
            label=inst.label,
            center=(lo + hi + 1).astype(np.float64) * 0.5 * vs,
            extent=(hi - lo + 1).astype(np.float64) * vs,
            color=(int(color[0]), int(color[1]), int(color[2])),
            n_points=len(inst.keys),
            n_observations=inst.n_observations,
            floor_index=inst.floor_index,
        )


def _bounds(keys: Int64Array) -> tuple[Int64Array, Int64Array]:
    ijk = unpack_keys(keys)
    return ijk.min(axis=0), ijk.max(axis=0)


def _iou(a: Int64Array, b: Int64Array) -> float:
    """3D IoU of two sorted distinct voxel-key sets."""
    inter = _n_shared(a, b)
    return inter / (len(a) + len(b) - inter)


def _n_shared(a: Int64Array, b: Int64Array) -> int:
    """Number of keys two sorted distinct key sets share (a sorted lookup of the smaller)."""
    small, large = (a, b) if len(a) <= len(b) else (b, a)
    if not len(small):
        return 0
    return int(np.count_nonzero(large[np.minimum(np.searchsorted(large, small), len(large) - 1)] == small))


def _union(a: Int64Array, b: Int64Array) -> Int64Array:
    """Sorted distinct union of two sorted distinct key sets (a stable sort merges the two runs)."""
    keys = np.sort(np.concatenate([a, b]), kind="stable")
    return keys[np.r_[True, keys[1:] != keys[:-1]]] if len(keys) else keys


def _overlap_ratio(a: Int64Array, b: Int64Array, voxel_size: float, distance: float) -> float:
    """Share of the smaller set's voxels within `distance` (m) of a voxel of the other set.

    Voxels the sets share are near without a query; of the others, only those inside the
    other set's box grown by `distance` can be near, and the KD-tree holds only the other
    set's voxels near them (same distances, so the same answer as a tree on all).
    """
    small, large = (a, b) if len(a) <= len(b) else (b, a)
    shared = large[np.minimum(np.searchsorted(large, small), len(large) - 1)] == small  # distance 0
    s_ijk, l_ijk = unpack_keys(small[~shared]), unpack_keys(large)
    reach = int(np.ceil(distance / voxel_size)) + 1
    q = s_ijk[_in_box(s_ijk, l_ijk.min(axis=0) - reach, l_ijk.max(axis=0) + reach)]
    near = l_ijk[_in_box(l_ijk, q.min(axis=0) - reach, q.max(axis=0) + reach)] if len(q) else q
    n_near = int(np.count_nonzero(shared))
    if len(near):
        tree = cKDTree(near.astype(np.float64) * voxel_size)
        d, _ = tree.query(q.astype(np.float64) * voxel_size, k=1, distance_upper_bound=distance + 1e-9)
        n_near += int(np.count_nonzero(np.isfinite(d)))
    return n_near / len(small)


def _in_box(ijk: Int64Array, lo: Int64Array, hi: Int64Array) -> npt.NDArray[np.bool_]:
    return np.asarray(np.all((ijk >= lo) & (ijk <= hi), axis=1))
