"""Fine-grained object names: each with its mpcat40 category and the words people use for it.

The open-style houses give every instance one of these names (`Instance.name`), as
real datasets carry raw names beside the coarse category (HM3D, MP3D `.house`).
An instruction writer can pick a name's synonyms ("couch" for a sofa); a room
type's words are in `ROOM_WORDS`. Names are lower case, singular.
"""

from __future__ import annotations

from dataclasses import dataclass

from hsgm.errors import SceneError
from hsgm.scenes.categories import MPCAT40, ROOM_TYPES


@dataclass(frozen=True)
class ObjectName:
    """A fine-grained name, its mpcat40 category and other words for the same thing."""

    name: str
    category: str
    synonyms: tuple[str, ...] = ()


def _n(category: str, names: dict[str, tuple[str, ...]]) -> dict[str, ObjectName]:
    return {n: ObjectName(n, category, syn) for n, syn in names.items()}


OBJECT_NAMES: dict[str, ObjectName] = {
    # building parts
    **_n("wall", {"wall": (), "low wall": ("half wall", "half-height wall", "pony wall")}),
    **_n("floor", {"floor": (), "patio floor": ("deck", "terrace"), "balcony floor": ()}),
    **_n("ceiling", {"ceiling": ()}),
    **_n("door", {"door frame": ("doorway", "door"), "glass door": ("sliding door", "patio door", "glass doors"),
                  "front door": ("entrance door", "entry door", "main door")}),
    **_n("stairs", {"stairs": ("staircase", "stairway", "steps", "flight of stairs")}),
    **_n("railing", {"railing": ("banister", "handrail", "balustrade"), "balcony railing": ("railing",)}),
    **_n("window", {"window": ()}),
    **_n("column", {"column": ("pillar",)}),
    # seating
    **_n("chair", {"chair": (), "dining chair": ("chair",), "office chair": ("desk chair", "chair"),
                   "armchair": ("arm chair", "easy chair", "lounge chair", "chair"),
                   "patio chair": ("outdoor chair", "chair"), "lounge chair": ("sun lounger", "deck chair")}),
    **_n("sofa", {"sofa": ("couch", "settee"), "sectional sofa": ("sectional", "couch", "sofa")}),
    **_n("stool", {"bar stool": ("stool", "counter stool"), "piano bench": ("bench", "stool")}),
    **_n("seating", {"bench": ("seat",), "weight bench": ("bench", "workout bench"),
                     "ottoman": ("footstool", "pouf")}),
    **_n("cushion", {"pillow": ("cushion",), "throw pillow": ("cushion", "pillow")}),
    # tables and storage
    **_n("table", {"table": (), "dining table": ("table", "kitchen table"), "coffee table": ("table", "low table"),
                   "desk": ("writing desk", "work desk", "table"), "console table": ("side table", "hall table"),
                   "side table": ("end table", "table"), "pool table": ("billiard table", "billiards table", "table"),
                   "ping pong table": ("table tennis table", "pong table", "table"),
                   "patio table": ("outdoor table", "table"), "card table": ("game table", "table")}),
    **_n("cabinet", {"cabinet": ("cupboard",), "nightstand": ("bedside table", "night stand", "side table"),
                     "wardrobe": ("closet", "armoire"), "sideboard": ("buffet", "credenza"),
                     "tv stand": ("tv cabinet", "media console"), "bathroom vanity": ("vanity", "sink cabinet"),
                     "filing cabinet": ("file cabinet",), "utility cabinet": ("cabinet",),
                     "wall cabinet": ("kitchen cabinet", "cupboard", "cabinets"),
                     "shoe cabinet": ("shoe cupboard",)}),
    **_n("chest_of_drawers", {"dresser": ("chest of drawers", "drawers")}),
    **_n("shelving", {"bookshelf": ("bookcase", "shelves", "shelf"), "shelf": ("shelves", "shelving"),
                      "wall shelf": ("shelf",), "closet shelves": ("shelves",),
                      "pantry shelves": ("shelves", "pantry shelf"), "shoe rack": ("shoe shelf", "rack"),
                      "coat rack": ("coat stand", "hat stand", "rack"), "wine rack": ("rack",),
                      "towel rack": ("rack",)}),
    **_n("counter", {"kitchen counter": ("counter", "countertop", "worktop"),
                     "kitchen island": ("island", "counter"), "bar counter": ("bar", "counter")}),
    # beds, bath, kitchen
    **_n("bed", {"bed": ()}),
    **_n("sink", {"sink": ("basin", "wash basin"), "kitchen sink": ("sink",), "laundry sink": ("utility sink", "sink")}),
    **_n("toilet", {"toilet": ("commode",)}),
    **_n("bathtub", {"bathtub": ("tub", "bath")}),
    **_n("shower", {"shower": ("shower stall",)}),
    **_n("towel", {"towel": ()}),
    **_n("mirror", {"mirror": ()}),
    **_n("appliances", {"refrigerator": ("fridge",), "stove": ("cooktop", "hob", "range"),
                        "washing machine": ("washer",), "dryer": ("clothes dryer", "tumble dryer"),
                        "microwave": (), "dishwasher": (), "grill": ("barbecue", "bbq")}),
    **_n("clothes", {"clothes": ("clothing", "coats"), "laundry basket": ("hamper", "basket")}),
    # living, light, decor
    **_n("tv_monitor", {"tv": ("television", "tv screen"), "computer monitor": ("monitor", "computer", "screen")}),
    **_n("fireplace", {"fireplace": ("hearth",)}),
    **_n("lighting", {"floor lamp": ("lamp", "standing lamp"), "table lamp": ("lamp", "bedside lamp"),
                      "ceiling light": ("light",), "pendant lamp": ("pendant light", "light", "lamp"),
                      "desk lamp": ("lamp",)}),
    **_n("plant", {"potted plant": ("plant", "houseplant", "pot plant"), "planter": ("plant", "flower box")}),
    **_n("picture", {"picture": ("painting", "art", "artwork", "frame", "photo")}),
    **_n("curtain", {"curtain": ("curtains", "drapes")}),
    **_n("board_panel", {"whiteboard": ("board",), "dartboard": ("dart board", "board")}),
    **_n("gym_equipment", {"treadmill": ("running machine", "exercise machine"),
                           "exercise bike": ("stationary bike", "spin bike", "bike"),
                           "dumbbell rack": ("weights", "dumbbells", "weight rack"),
                           "rowing machine": ("rower",), "yoga mat": ("exercise mat", "mat")}),
    **_n("furniture", {"piano": ("upright piano", "keyboard"), "ironing board": ()}),
    **_n("objects", {"rug": ("carpet", "mat", "area rug"), "doormat": ("mat", "door mat"),
                     "clock": ("wall clock",), "trash can": ("bin", "garbage can", "waste bin", "trash bin"),
                     "vase": ("flower vase",), "bowl": ("fruit bowl",), "books": ("book",),
                     "kettle": (), "box": ("storage box", "boxes"), "jar": ("jars", "container", "tin"),
                     "basket": (), "candle": ("candles",), "shoes": ("shoe",), "bottles": ("bottle", "wine bottles"),
                     "pool balls": ("billiard balls", "balls")}),
}

# Room type -> words people use for it (the type itself first).
ROOM_WORDS: dict[str, tuple[str, ...]] = {
    "bedroom": ("bedroom", "bed room", "guest room", "master bedroom"),
    "bathroom": ("bathroom", "restroom", "washroom", "powder room"),
    "kitchen": ("kitchen", "kitchen area"),
    "living room": ("living room", "lounge", "family room", "sitting area", "living area"),
    "dining room": ("dining room", "dining area"),
    "hallway": ("hallway", "hall", "corridor"),
    "office": ("office", "study", "home office"),
    "laundry room": ("laundry room", "laundry", "utility room"),
    "closet": ("closet", "walk-in closet"),
    "landing": ("landing", "top of the stairs"),
    "gym": ("gym", "exercise room", "workout room", "fitness room"),
    "game room": ("game room", "billiard room", "games room", "rec room"),
    "library": ("library", "reading room", "study"),
    "pantry": ("pantry", "larder"),
    "patio": ("patio", "deck", "terrace", "outside"),
    "balcony": ("balcony", "terrace", "deck"),
    "entryway": ("entryway", "entry", "foyer", "entrance hall", "entrance"),
}

# The name an instance of a category gets when its maker gives none.
DEFAULT_NAMES: dict[str, str] = {
    "wall": "wall", "floor": "floor", "ceiling": "ceiling", "door": "door frame", "stairs": "stairs",
    "railing": "railing", "window": "window", "column": "column", "chair": "chair", "table": "table",
    "cabinet": "cabinet", "cushion": "pillow", "sofa": "sofa", "bed": "bed", "curtain": "curtain",
    "chest_of_drawers": "dresser", "plant": "potted plant", "sink": "sink", "toilet": "toilet",
    "stool": "bar stool", "towel": "towel", "mirror": "mirror", "tv_monitor": "tv", "shower": "shower",
    "bathtub": "bathtub", "counter": "kitchen counter", "fireplace": "fireplace", "lighting": "ceiling light",
    "shelving": "shelf", "gym_equipment": "treadmill", "seating": "bench", "board_panel": "whiteboard",
    "furniture": "piano", "appliances": "refrigerator", "clothes": "clothes", "objects": "box",
    "picture": "picture",
}


def category_of(name: str) -> str:
    """The mpcat40 category of a fine-grained name; `SceneError` for a name not in the table."""
    entry = OBJECT_NAMES.get(name)
    if entry is None:
        raise SceneError(f"unknown object name '{name}'; add it to hsgm.scenes.names.OBJECT_NAMES")
    return entry.category


def words_for(name: str) -> tuple[str, ...]:
    """The name and its synonyms, the name first."""
    entry = OBJECT_NAMES.get(name)
    return (name,) if entry is None else (name, *entry.synonyms)


def _check_tables() -> None:
    bad = [o.name for o in OBJECT_NAMES.values() if o.category not in MPCAT40]
    missing = [t for t in ROOM_TYPES if t not in ROOM_WORDS]
    unnamed = [c for c, n in DEFAULT_NAMES.items() if OBJECT_NAMES.get(n, ObjectName("", "")).category != c]
    if bad or missing or unnamed:
        raise SceneError(f"hsgm.scenes.names: bad categories {bad}, rooms without words {missing}, "
                         f"defaults of another category {unnamed}")


_check_tables()
