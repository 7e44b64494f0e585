"""Object categories (Matterport3D's 40 category names) and colour names."""

from __future__ import annotations

# mpcat40 names, in their official order (index 0 is "void").
MPCAT40: tuple[str, ...] = (
    "void", "wall", "floor", "chair", "door", "table", "picture", "cabinet", "cushion",
    "window", "sofa", "bed", "curtain", "chest_of_drawers", "plant", "sink", "stairs",
    "ceiling", "toilet", "stool", "towel", "mirror", "tv_monitor", "shower", "column",
    "bathtub", "counter", "fireplace", "lighting", "beam", "railing", "shelving", "blinds",
    "gym_equipment", "seating", "board_panel", "furniture", "appliances", "clothes",
    "objects", "misc",
)

# Structural categories: part of the building, not objects an instruction points at.
STRUCTURE: frozenset[str] = frozenset(
    {"wall", "floor", "ceiling", "door", "stairs", "window", "column", "beam", "railing", "void"}
)

# The first ten are the spine style's; the rest come with the open style (and stay last, so
# an index into the first ten keeps its meaning). Patio and balcony are outdoors.
ROOM_TYPES: tuple[str, ...] = (
    "bedroom", "bathroom", "kitchen", "living room", "dining room", "hallway", "office",
    "laundry room", "closet", "landing",
    "gym", "game room", "library", "pantry", "patio", "balcony", "entryway",
)
OUTDOOR_ROOM_TYPES: frozenset[str] = frozenset({"patio", "balcony"})

# Colour names an instruction can use, with a representative sRGB value.
COLOR_NAMES: dict[str, tuple[int, int, int]] = {
    "white": (236, 236, 232),
    "gray": (128, 128, 130),
    "black": (38, 38, 40),
    "brown": (120, 80, 50),
    "beige": (214, 196, 160),
    "red": (176, 48, 44),
    "blue": (52, 88, 160),
    "green": (70, 128, 72),
    "yellow": (222, 190, 70),
    "orange": (214, 120, 50),
    "pink": (220, 150, 170),
    "purple": (110, 70, 140),
    "cream": (240, 228, 200),
    "tan": (190, 160, 120),
    "silver": (190, 192, 196),
}


def category_index(name: str) -> int:
    """mpcat40 index of a category name (40 'misc' for unknown names)."""
    try:
        return MPCAT40.index(name)
    except ValueError:
        return MPCAT40.index("misc")


def nearest_color_name(rgb: tuple[int, int, int] | list[int]) -> str:
    """The colour name whose reference sRGB is closest to `rgb`."""
    r, g, b = (int(c) for c in rgb)
    return min(
        COLOR_NAMES,
        key=lambda n: sum((a - c) ** 2 for a, c in zip(COLOR_NAMES[n], (r, g, b), strict=True)),
    )
