"""A voxel hash: integer voxel keys -> per-voxel count, mean colour and flag bits.

Voxel (i, j, k) holds the points with floor(p / voxel_size) == (i, j, k) (world
frame, metres); its centre is (ijk + 0.5) * voxel_size. Keys pack (i, j, k) into
one int64 (21 bits each, offset so keys are non-negative). The table is open
addressing with linear probing, fully vectorised: an insert costs O(points) and
never touches voxels the batch does not hit, so memory grows with the explored
volume only and nothing is re-voxelised.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from hsgm.errors import ConfigError
from hsgm.types import FloatArray

Int64Array = npt.NDArray[np.int64]
UInt8Array = npt.NDArray[np.uint8]
BoolArray = npt.NDArray[np.bool_]

_BITS = 21
_OFFSET = 1 << (_BITS - 1)
_FIELD = (1 << _BITS) - 1
_EMPTY = np.int64(-1)
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MAX_LOAD = 0.5
_COUNT_CAP = np.iinfo(np.uint32).max


def pack_keys(ijk: npt.NDArray[np.integer]) -> Int64Array:
    """Integer voxel coordinates (N, 3) -> packed int64 keys (N,). Raises beyond +-2^20 voxels."""
    ijk = np.asarray(ijk, dtype=np.int64).reshape(-1, 3)
    shifted = ijk + _OFFSET
    if shifted.size and (shifted.min() < 0 or shifted.max() > _FIELD):
        raise ConfigError(
            f"voxel coordinates out of range (|index| must stay below {_OFFSET}); "
            "check that poses and depth are in metres, or use a larger voxel size"
        )
    return np.asarray((shifted[:, 0] << (2 * _BITS)) | (shifted[:, 1] << _BITS) | shifted[:, 2])


def unpack_keys(keys: Int64Array) -> Int64Array:
    """Packed keys (N,) -> integer voxel coordinates (N, 3)."""
    keys = np.asarray(keys, dtype=np.int64)
    out = np.empty((len(keys), 3), dtype=np.int64)
    out[:, 0] = (keys >> (2 * _BITS)) & _FIELD
    out[:, 1] = (keys >> _BITS) & _FIELD
    out[:, 2] = keys & _FIELD
    return out - _OFFSET


def voxel_coords(points: npt.NDArray[np.floating], voxel_size: float) -> Int64Array:
    """World points (N, 3), metres (float32 or float64) -> integer voxel coordinates (N, 3)."""
    p = np.asarray(points)
    if p.dtype not in (np.float32, np.float64):
        p = p.astype(np.float64)
    return np.floor(p / p.dtype.type(voxel_size)).astype(np.int64)


@dataclass(frozen=True)
class VoxelUpdate:
    """What one `VoxelHash.insert` changed: one row per distinct voxel hit."""

    slots: Int64Array  # (U,) voxel slots (indices into the per-voxel arrays)
    is_new: BoolArray  # (U,) the voxel did not exist before
    count_before: npt.NDArray[np.uint32]  # (U,) hit count before the insert
    flags_before: UInt8Array  # (U,) flag bits before the insert


class VoxelHash:
    """Sparse voxel grid keyed by packed int64 keys; per-voxel arrays are indexed by slot."""

    def __init__(self, voxel_size: float, initial_capacity: int = 1 << 14) -> None:
        if voxel_size <= 0:
            raise ConfigError(f"voxel size must be positive, got {voxel_size}")
        self.voxel_size = float(voxel_size)
        cap = 1 << max(4, int(np.ceil(np.log2(max(initial_capacity, 16)))))
        self._table_keys = np.full(cap, _EMPTY, dtype=np.int64)
        self._table_slots = np.zeros(cap, dtype=np.int64)
        self._n = 0
        self._keys = np.empty(cap // 2, dtype=np.int64)
        self._count = np.zeros(cap // 2, dtype=np.uint32)
        self._color = np.zeros((cap // 2, 3), dtype=np.float32)
        self._flags = np.zeros(cap // 2, dtype=np.uint8)

    # ---- sizes -------------------------------------------------------------
    def __len__(self) -> int:
        return self._n

    @property
    def nbytes(self) -> int:
        """Bytes held by the table and the per-voxel arrays."""
        arrays = (self._table_keys, self._table_slots, self._keys, self._count, self._color, self._flags)
        return int(sum(a.nbytes for a in arrays))

    # ---- per-voxel views (read-only copies are the caller's business) --------
    @property
    def keys(self) -> Int64Array:
        return self._keys[: self._n]

    @property
    def counts(self) -> npt.NDArray[np.uint32]:
        return self._count[: self._n]

    @property
    def flags(self) -> UInt8Array:
        return self._flags[: self._n]

    def colors(self, slots: Int64Array | None = None) -> UInt8Array:
        """Mean sRGB (M, 3) of the given slots (all voxels when None)."""
        c = self._color[: self._n] if slots is None else self._color[slots]
        return np.clip(np.rint(c), 0, 255).astype(np.uint8)

    def centers(self, slots: Int64Array | None = None) -> FloatArray:
        """Voxel centres (M, 3), world frame, metres."""
        k = self.keys if slots is None else self._keys[slots]
        return (unpack_keys(k).astype(np.float64) + 0.5) * self.voxel_size

    # ---- queries -----------------------------------------------------------
    def lookup(self, keys: Int64Array) -> Int64Array:
        """Slots of packed keys (N,), -1 where the voxel does not exist."""
        return self._probe(np.asarray(keys, dtype=np.int64), insert=False)

    def lookup_points(self, points: npt.NDArray[np.floating]) -> Int64Array:
        """Slots of the voxels containing world points (N, 3), -1 where none."""
        return self.lookup(pack_keys(voxel_coords(points, self.voxel_size)))

    # ---- insertion ---------------------------------------------------------
    def insert(
        self,
        points: npt.NDArray[np.floating],
        colors: npt.NDArray[np.uint8] | None = None,
        flags: UInt8Array | None = None,
    ) -> VoxelUpdate:
        """Add world points (N, 3) with optional sRGB (N, 3) and flag bits (N,), OR-ed per voxel.

        Points in image order insert fastest: runs of consecutive points in one
        voxel are merged before the sort.
        """
        points = np.asarray(points).reshape(-1, 3)
        keys = pack_keys(voxel_coords(points, self.voxel_size))
        n = len(keys)
        rgb = _pack_rgb(colors) if colors is not None else np.zeros(n, dtype=np.int64)
        fl = np.asarray(flags, dtype=np.uint8) if flags is not None else np.zeros(n, dtype=np.uint8)
        ukeys, n_hits, csum, uflags = _merge_by_key(keys, rgb, fl)
        if colors is not None and n_hits.size and n_hits.max() > _RGB_MAX_POINTS:  # packed sums overflowed
            inverse = np.searchsorted(ukeys, keys)
            c = np.asarray(colors, dtype=np.float64).reshape(-1, 3)
            exact = np.stack([np.bincount(inverse, c[:, d], len(ukeys)) for d in range(3)], axis=-1).astype(np.float64)
            exact_sum: FloatArray | None = exact
        else:
            exact_sum = None

        n_before = self._n
        slots = self._probe(ukeys, insert=False)
        missing = slots < 0
        if missing.any():
            slots[missing] = self._probe(ukeys[missing], insert=True)
        is_new = slots >= n_before
        count_before = self._count[slots].copy()
        flags_before = self._flags[slots].copy()

        total = np.minimum(count_before.astype(np.uint64) + n_hits, _COUNT_CAP).astype(np.uint32)
        if colors is not None and n:
            w_old = (count_before / np.maximum(total, 1)).astype(np.float32)[:, None]
            sums = _unpack_rgb(csum) if exact_sum is None else exact_sum
            mean_new = sums / np.maximum(total, 1)[:, None]
            self._color[slots] = self._color[slots] * w_old + mean_new.astype(np.float32)
        self._count[slots] = total
        self._flags[slots] = flags_before | uflags
        return VoxelUpdate(slots, is_new, count_before, flags_before)

    # ---- internals ---------------------------------------------------------
    def _hash(self, keys: Int64Array) -> Int64Array:
        bits = int(np.log2(len(self._table_keys)))
        return ((keys.astype(np.uint64) * _GOLDEN) >> np.uint64(64 - bits)).astype(np.int64)

    def _probe(self, keys: Int64Array, insert: bool) -> Int64Array:
        """Find (and with `insert`, create) the slots of distinct keys; -1 for missing ones."""
        if insert:
            self._reserve(self._n + len(keys))
        mask = len(self._table_keys) - 1
        out = np.full(len(keys), -1, dtype=np.int64)
        pos = self._hash(keys)
        idx = np.arange(len(keys))
        while idx.size:
            p = pos[idx]
            tk = self._table_keys[p]
            hit = tk == keys[idx]
            out[idx[hit]] = self._table_slots[p[hit]]
            empty = tk == _EMPTY
            retry = np.zeros(0, dtype=np.int64)
            if insert and empty.any():
                retry = self._claim(keys, idx[empty], p[empty], out)
            moving = idx[~hit & ~empty]
            pos[moving] = (pos[moving] + 1) & mask
            idx = np.concatenate([moving, retry])
        return out

    def _claim(self, keys: Int64Array, cand: Int64Array, pos: Int64Array, out: Int64Array) -> Int64Array:
        """Write distinct keys into empty table positions; returns those that lost a race."""
        self._table_keys[pos] = keys[cand]
        won = self._table_keys[pos] == keys[cand]
        winners = cand[won]
        new = np.arange(self._n, self._n + len(winners), dtype=np.int64)
        self._table_slots[pos[won]] = new
        self._keys[new] = keys[winners]
        self._count[new] = 0
        self._color[new] = 0.0
        self._flags[new] = 0
        self._n += len(winners)
        out[winners] = new
        return np.asarray(cand[~won])

    def _reserve(self, n_voxels: int) -> None:
        """Grow the per-voxel arrays and the table (rehash) so n_voxels fit below the load factor."""
        if n_voxels > len(self._keys):
            size = max(n_voxels, 2 * len(self._keys))
            self._keys = _grow(self._keys, size)
            self._count = _grow(self._count, size)
            self._color = _grow(self._color, size)
            self._flags = _grow(self._flags, size)
        cap = len(self._table_keys)
        if n_voxels <= cap * _MAX_LOAD:
            return
        while n_voxels > cap * _MAX_LOAD:
            cap *= 2
        self._table_keys = np.full(cap, _EMPTY, dtype=np.int64)
        self._table_slots = np.zeros(cap, dtype=np.int64)
        self._place(self._keys[: self._n], np.arange(self._n, dtype=np.int64))

    def _place(self, keys: Int64Array, slots: Int64Array) -> None:
        """Insert distinct keys with known slots into an empty-enough table (rehash)."""
        mask = len(self._table_keys) - 1
        pos = self._hash(keys)
        idx = np.arange(len(keys))
        while idx.size:
            p = pos[idx]
            free = self._table_keys[p] == _EMPTY
            fi, fp = idx[free], p[free]
            self._table_keys[fp] = keys[fi]
            won = self._table_keys[fp] == keys[fi]
            self._table_slots[fp[won]] = slots[fi[won]]
            lost = fi[~won]
            moving = idx[~free]
            pos[moving] = (pos[moving] + 1) & mask
            idx = np.concatenate([moving, lost])


_RGB_BITS = 21  # per-channel field of a packed colour sum
_RGB_MAX_POINTS = ((1 << _RGB_BITS) - 1) // 255  # packed sums are exact up to this many points per voxel


def _pack_rgb(colors: npt.NDArray[np.uint8]) -> Int64Array:
    c = np.asarray(colors, dtype=np.uint8).reshape(-1, 3).astype(np.int64)
    return np.asarray(c[:, 0] | (c[:, 1] << _RGB_BITS) | (c[:, 2] << (2 * _RGB_BITS)))


def _unpack_rgb(packed: Int64Array) -> FloatArray:
    m = (1 << _RGB_BITS) - 1
    return np.stack([packed & m, (packed >> _RGB_BITS) & m, packed >> (2 * _RGB_BITS)], axis=-1).astype(np.float64)


def _merge_by_key(
    keys: Int64Array, rgb: Int64Array, flags: UInt8Array
) -> tuple[Int64Array, npt.NDArray[np.uint32], Int64Array, UInt8Array]:
    """Distinct keys (sorted) with their point counts, packed colour sums and OR-ed flags.

    Consecutive equal keys are merged first (cheap, no sort), then the runs are
    sorted and merged.
    """
    n = len(keys)
    if n == 0:
        return keys, np.zeros(0, np.uint32), rgb, flags
    rs = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])
    counts = np.diff(np.r_[rs, n])
    return _merge_runs(keys[rs], counts, np.add.reduceat(rgb, rs), np.bitwise_or.reduceat(flags, rs))


def _merge_runs(
    keys: Int64Array, counts: npt.NDArray[np.integer], rgb: Int64Array, flags: UInt8Array
) -> tuple[Int64Array, npt.NDArray[np.uint32], Int64Array, UInt8Array]:
    order = np.argsort(keys)
    sk = keys[order]
    us = np.flatnonzero(np.r_[True, sk[1:] != sk[:-1]])
    return (
        sk[us],
        np.add.reduceat(counts[order], us).astype(np.uint32),
        np.add.reduceat(rgb[order], us),
        np.bitwise_or.reduceat(flags[order], us),
    )


def _grow(a: np.ndarray, size: int) -> np.ndarray:
    out = np.zeros((size, *a.shape[1:]), dtype=a.dtype)
    out[: len(a)] = a
    return out
