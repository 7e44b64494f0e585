"""Ground-truth segmentation from the simulator's instance image (the default in simulation)."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping

import numpy as np
import numpy.typing as npt

from hsgm.errors import PerceptionError
from hsgm.scenes.categories import STRUCTURE
from hsgm.scenes.model import Instance
from hsgm.types import InstanceMask, View

DEFAULT_MIN_PIXELS = 50  # instances covering fewer pixels of a view are dropped

# Above this many ids per image pixel a bincount table is wasteful: sort instead.
_MAX_ID_PER_PIXEL = 4

IntIds = npt.NDArray[np.int64]
BoolTable = npt.NDArray[np.bool_]


class GroundTruthSegmenter:
    """Turns `View.instance` (int32 ids, -1 = none) into one mask per visible object instance.

    `instance_table` maps every id the simulator can render to an `Instance` or a
    category name (mpcat40), e.g. `scene.instances`. Instances whose category is in
    `ignore` (walls, floors, ... by default) and instances covering fewer than
    `min_pixels` pixels are dropped. Masks come out ordered by instance id, with
    score 1.0 and `source_id` set to the simulator id.
    """

    def __init__(
        self,
        instance_table: Mapping[int, Instance | str],
        ignore: Iterable[str] = STRUCTURE,
        min_pixels: int = DEFAULT_MIN_PIXELS,
    ) -> None:
        if min_pixels < 1:
            raise PerceptionError(f"GroundTruthSegmenter: min_pixels must be >= 1: {min_pixels}")
        self._categories = {int(i): _category_of(v) for i, v in instance_table.items()}
        if any(i < 0 for i in self._categories):
            raise PerceptionError(
                "GroundTruthSegmenter: instance ids must be >= 0 (-1 means 'no instance')"
            )
        self.ignore = frozenset(ignore)
        self.min_pixels = int(min_pixels)
        self._known = _id_table(self._categories, lambda _: True)
        self._kept = _id_table(self._categories, lambda c: c not in self.ignore)

    def segment(self, view: View) -> list[InstanceMask]:
        """One mask per instance of `view.instance` that is an object and large enough."""
        ids = _instance_image(view)
        present, counts = _count_ids(ids, view.camera.name)
        unknown = present[~_lookup(self._known, present)]
        if len(unknown):
            raise PerceptionError(
                f"GroundTruthSegmenter: view '{view.camera.name}' shows instance ids "
                f"{unknown[:5].tolist()} missing from the instance table: build the segmenter "
                "from the table of the scene being rendered (scene.instances)"
            )
        keep = _lookup(self._kept, present) & (counts >= self.min_pixels)
        name = view.camera.name
        return [
            InstanceMask(self._categories[i], ids == i, score=1.0, view=name, source_id=i)
            for i in present[keep].tolist()
        ]


def _category_of(entry: Instance | str) -> str:
    return entry if isinstance(entry, str) else entry.category


def _id_table(categories: Mapping[int, str], accept: Callable[[str], bool]) -> BoolTable:
    """Bool table indexed by instance id: True where the id exists and `accept(category)`."""
    table = np.zeros(max(categories, default=-1) + 1, dtype=bool)
    table[[i for i, c in categories.items() if accept(c)]] = True
    return table


def _lookup(table: BoolTable, ids: IntIds) -> BoolTable:
    """`table[ids]`, False for ids past the end of the table."""
    inside = ids < len(table)
    out = np.zeros(len(ids), dtype=bool)
    out[inside] = table[ids[inside]]
    return out


def _instance_image(view: View) -> npt.NDArray[np.integer]:
    name, inst = view.camera.name, view.instance
    if inst is None:
        raise PerceptionError(
            f"GroundTruthSegmenter: view '{name}' has no instance image; the ground-truth "
            "segmenter needs the simulator's instance ids (on real data use 'yoloe')"
        )
    if inst.ndim != 2 or inst.shape != view.rgb.shape[:2]:
        raise PerceptionError(
            f"GroundTruthSegmenter: view '{name}' has an instance image of shape "
            f"{inst.shape}, expected {view.rgb.shape[:2]} (H x W, like its RGB image)"
        )
    return np.asarray(inst)


def _count_ids(ids: npt.NDArray[np.integer], view_name: str) -> tuple[IntIds, IntIds]:
    """Ids >= 0 present in the image (ascending) and their pixel counts."""
    flat = ids.ravel()
    if flat.size == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    lo, hi = int(flat.min()), int(flat.max())
    if lo < -1:
        raise PerceptionError(
            f"GroundTruthSegmenter: view '{view_name}' has instance id {lo}; ids are >= 0, "
            "-1 for pixels without an instance"
        )
    if hi > _MAX_ID_PER_PIXEL * flat.size:
        present, counts = np.unique(flat[flat >= 0], return_counts=True)
        return present.astype(np.int64), counts.astype(np.int64)
    counts = np.bincount(flat + 1)[1:]  # slot 0 counts the -1 pixels
    present = np.flatnonzero(counts)
    return present.astype(np.int64), counts[present].astype(np.int64)
