"""Word lists: synonyms grounding instruction words to mpcat40 categories and room types.

Plain data, no logic beyond normalisation. Keys are lower-case singular phrases.
"""

from __future__ import annotations

from hsgm.scenes.categories import COLOR_NAMES

# phrase -> mpcat40 category
OBJECT_SYNONYMS: dict[str, str] = {
    **dict.fromkeys(["sofa", "couch", "loveseat", "love seat", "sectional", "settee", "futon"], "sofa"),
    **dict.fromkeys(
        [
            "fridge",
            "refrigerator",
            "freezer",
            "oven",
            "stove",
            "microwave",
            "washer",
            "dryer",
            "washing machine",
            "dishwasher",
            "cooktop",
            "appliance",
        ],
        "appliances",
    ),
    **dict.fromkeys(["tv", "television", "monitor", "tv screen", "flat screen", "screen"], "tv_monitor"),
    **dict.fromkeys(
        ["dresser", "chest of drawers", "drawers", "bureau", "nightstand", "night stand"], "chest_of_drawers"
    ),
    **dict.fromkeys(["bookshelf", "bookshelves", "bookcase", "shelf", "shelves", "shelving"], "shelving"),
    **dict.fromkeys(
        ["table", "dining table", "coffee table", "kitchen table", "desk", "end table", "side table", "dinner table"],
        "table",
    ),
    **dict.fromkeys(["chair", "chairs", "armchair", "arm chair", "office chair", "dining chair", "recliner"], "chair"),
    **dict.fromkeys(["bed", "double bed", "bunk bed"], "bed"),
    **dict.fromkeys(
        ["painting", "picture", "artwork", "portrait", "photo", "photograph", "poster", "framed picture"], "picture"
    ),
    **dict.fromkeys(["plant", "potted plant", "flower", "flower pot", "houseplant", "vase"], "plant"),
    **dict.fromkeys(["sink", "basin", "washbasin", "wash basin"], "sink"),
    **dict.fromkeys(["toilet", "commode"], "toilet"),
    **dict.fromkeys(["bathtub", "tub", "bath tub"], "bathtub"),
    **dict.fromkeys(["shower", "shower stall"], "shower"),
    **dict.fromkeys(["counter", "countertop", "kitchen counter", "island", "kitchen island", "bar"], "counter"),
    **dict.fromkeys(["fireplace", "hearth", "mantle", "mantel"], "fireplace"),
    **dict.fromkeys(["mirror"], "mirror"),
    **dict.fromkeys(["cabinet", "cupboard", "wardrobe", "cabinets"], "cabinet"),
    **dict.fromkeys(["cushion", "pillow"], "cushion"),
    **dict.fromkeys(["curtain", "drape"], "curtain"),
    **dict.fromkeys(["towel"], "towel"),
    **dict.fromkeys(["stool", "bar stool", "ottoman", "footstool"], "stool"),
    **dict.fromkeys(["lamp", "chandelier", "floor lamp", "ceiling light"], "lighting"),
    **dict.fromkeys(["clothes", "clothing"], "clothes"),
    **dict.fromkeys(["bench", "seat"], "seating"),
    **dict.fromkeys(["treadmill", "exercise bike", "gym equipment", "exercise machine"], "gym_equipment"),
    **dict.fromkeys(["whiteboard", "blackboard", "board"], "board_panel"),
    **dict.fromkeys(["blind"], "blinds"),
    **dict.fromkeys(["railing", "banister", "handrail", "bannister"], "railing"),
    **dict.fromkeys(["stairs", "staircase", "stairway", "stairwell", "stair"], "stairs"),
    **dict.fromkeys(
        ["door", "doorway", "entrance", "archway", "door frame", "french door", "sliding door", "glass door"], "door"
    ),
    **dict.fromkeys(["window"], "window"),
    **dict.fromkeys(["column", "pillar"], "column"),
    # rugs and carpets have no mpcat40 category of their own; "objects" is the catch-all
    **dict.fromkeys(["rug", "carpet", "mat"], "objects"),
}

GENERIC_ROOM = "room"  # "exit the room": a room of unknown type

# phrase -> room type (hsgm.scenes.categories.ROOM_TYPES) or GENERIC_ROOM
ROOM_SYNONYMS: dict[str, str] = {
    **dict.fromkeys(
        ["bedroom", "bed room", "master bedroom", "guest room", "guest bedroom", "nursery", "kids room"], "bedroom"
    ),
    **dict.fromkeys(
        [
            "bathroom",
            "bath room",
            "restroom",
            "washroom",
            "powder room",
            "half bath",
            "bath",
            "toilet room",
            "lavatory",
        ],
        "bathroom",
    ),
    **dict.fromkeys(["kitchen", "kitchenette"], "kitchen"),
    **dict.fromkeys(
        ["living room", "lounge", "family room", "den", "sitting room", "tv room", "living area", "lounge area"],
        "living room",
    ),
    **dict.fromkeys(["dining room", "dining area", "dinning room"], "dining room"),
    **dict.fromkeys(
        ["hallway", "hall", "corridor", "passage", "passageway", "foyer", "entryway", "hall way"], "hallway"
    ),
    **dict.fromkeys(["office", "study", "home office"], "office"),
    **dict.fromkeys(["laundry room", "laundry", "utility room"], "laundry room"),
    **dict.fromkeys(["closet", "walk-in closet", "walk in closet"], "closet"),
    **dict.fromkeys(["landing"], "landing"),
    **dict.fromkeys(["room", "area", "space"], GENERIC_ROOM),
}

# room type -> object categories whose presence suggests it (to ground rooms in the semantic map)
ROOM_OBJECTS: dict[str, tuple[str, ...]] = {
    "bedroom": ("bed", "chest_of_drawers"),
    "bathroom": ("toilet", "bathtub", "shower", "towel"),
    "kitchen": ("appliances", "counter"),
    "living room": ("sofa", "tv_monitor", "fireplace"),
    "dining room": ("table",),
    "hallway": (),
    "office": ("shelving", "board_panel"),
    "laundry room": ("appliances",),
    "closet": ("clothes",),
    "landing": ("stairs", "railing"),
}

COLOR_WORDS: dict[str, str] = {
    **{c: c for c in COLOR_NAMES},
    "grey": "gray", "dark": "black", "light": "white", "wooden": "brown", "wood": "brown",
    "golden": "yellow", "gold": "yellow", "maroon": "red", "navy": "blue", "violet": "purple",
}  # fmt: skip

CONNECTIVES: frozenset[str] = frozenset(
    {"and", "then", "after", "that", "afterwards", "afterward", "next", "finally", "now", "once", "there"}
)
