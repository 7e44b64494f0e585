"""Open-vocabulary prompts for indoor objects and their mapping to mpcat40 categories.

A detector speaks in its own class names ("couch", "tv", "potted plant"); the map
speaks mpcat40 ("sofa", "tv_monitor", "plant"). `CategoryMapper` turns the former
into the latter.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from hsgm.scenes.categories import MPCAT40, STRUCTURE

# Text prompts given to YOLO-E (one class each) -> the mpcat40 category they stand for.
# Objects only: structure (walls, floors, doors, ...) is left to the geometric map.
DEFAULT_PROMPTS: tuple[tuple[str, str], ...] = (
    ("chair", "chair"),
    ("armchair", "chair"),
    ("table", "table"),
    ("dining table", "table"),
    ("coffee table", "table"),
    ("desk", "table"),
    ("picture", "picture"),
    ("painting", "picture"),
    ("cabinet", "cabinet"),
    ("cushion", "cushion"),
    ("pillow", "cushion"),
    ("sofa", "sofa"),
    ("couch", "sofa"),
    ("bed", "bed"),
    ("curtain", "curtain"),
    ("chest of drawers", "chest_of_drawers"),
    ("dresser", "chest_of_drawers"),
    ("potted plant", "plant"),
    ("sink", "sink"),
    ("toilet", "toilet"),
    ("stool", "stool"),
    ("towel", "towel"),
    ("mirror", "mirror"),
    ("tv", "tv_monitor"),
    ("monitor", "tv_monitor"),
    ("shower", "shower"),
    ("bathtub", "bathtub"),
    ("kitchen counter", "counter"),
    ("fireplace", "fireplace"),
    ("lamp", "lighting"),
    ("chandelier", "lighting"),
    ("shelf", "shelving"),
    ("bookshelf", "shelving"),
    ("window blinds", "blinds"),
    ("exercise machine", "gym_equipment"),
    ("bench", "seating"),
    ("whiteboard", "board_panel"),
    ("refrigerator", "appliances"),
    ("oven", "appliances"),
    ("microwave", "appliances"),
    ("washing machine", "appliances"),
    ("clothes", "clothes"),
)

# Class names of other detectors (COCO, LVIS, YOLO-E's prompt-free vocabulary) -> mpcat40.
DETECTOR_ALIASES: Mapping[str, str] = {
    "couch": "sofa",
    "tv": "tv_monitor",
    "television": "tv_monitor",
    "tv monitor": "tv_monitor",
    "computer monitor": "tv_monitor",
    "dining table": "table",
    "potted plant": "plant",
    "houseplant": "plant",
    "refrigerator": "appliances",
    "fridge": "appliances",
    "oven": "appliances",
    "microwave": "appliances",
    "toaster": "appliances",
    "dishwasher": "appliances",
    "washer": "appliances",
    "pillow": "cushion",
    "drawer": "chest_of_drawers",
    "dresser": "chest_of_drawers",
    "bookcase": "shelving",
    "bookshelf": "shelving",
    "shelf": "shelving",
    "lamp": "lighting",
    "light": "lighting",
    "ceiling light": "lighting",
    "bath": "bathtub",
    "tub": "bathtub",
    "painting": "picture",
    "poster": "picture",
    "photo frame": "picture",
    "armchair": "chair",
    "office chair": "chair",
    "desk": "table",
    "countertop": "counter",
    "blind": "blinds",
    "bench": "seating",
}


def normalize_name(name: str) -> str:
    """Lower case; "_", "-" and blank runs become one space ("Tv_Monitor" -> "tv monitor")."""
    return " ".join(name.lower().replace("_", " ").replace("-", " ").split())


class CategoryMapper:
    """Maps detector class names to mpcat40 names; unmapped names go to `unknown` (None drops)."""

    def __init__(
        self,
        prompts: Iterable[tuple[str, str]] = DEFAULT_PROMPTS,
        aliases: Mapping[str, str] = DETECTOR_ALIASES,
        unknown: str | None = None,
    ) -> None:
        table = {normalize_name(c): c for c in MPCAT40 if c not in STRUCTURE}
        table.update({normalize_name(k): v for k, v in aliases.items()})
        table.update({normalize_name(k): v for k, v in prompts})
        self._table = table
        self.unknown = unknown

    def __call__(self, class_name: str) -> str | None:
        """The mpcat40 category of a detector class name, or `unknown`."""
        return self._table.get(normalize_name(class_name), self.unknown)
