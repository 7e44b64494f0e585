"""Words for human-style instructions: short clauses, names people use, goal relations.

Targets come from the R2R-CE train facts (../shared/facts/r2r-train-language.md): a
mean of 26.6 words (median 25, 90th percentile 41) in about 2.5 sentences; the last
sentence opens with a stop / wait clause a little more often than with a last move
("turn left and ...", "walk into the ..."). No instruction text is copied from any
dataset: clauses are our own, built from the route's facts.

Placeholders: {room}, {obj}, {a}, {b}, {dir}, {side}, {nth}.
"""

from __future__ import annotations

# What people call an object, by mpcat40 category (used when an instance has no fine name).
CATEGORY_NAMES: dict[str, tuple[str, ...]] = {
    "chair": ("chair",),
    "table": ("table",),
    "sofa": ("couch", "sofa"),
    "bed": ("bed",),
    "cabinet": ("cabinet",),
    "cushion": ("pillow",),
    "picture": ("picture", "painting"),
    "chest_of_drawers": ("dresser",),
    "plant": ("plant", "potted plant"),
    "sink": ("sink",),
    "toilet": ("toilet",),
    "stool": ("stool",),
    "towel": ("towel",),
    "mirror": ("mirror",),
    "tv_monitor": ("tv", "television"),
    "shower": ("shower",),
    "bathtub": ("tub", "bathtub"),
    "counter": ("counter",),
    "fireplace": ("fireplace",),
    "shelving": ("shelf", "shelves", "bookshelf"),
    "gym_equipment": ("exercise equipment", "exercise machine"),
    "seating": ("bench",),
    "board_panel": ("board",),
    "furniture": ("furniture",),
    "appliances": ("fridge", "refrigerator"),
    "clothes": ("clothes",),
    "railing": ("railing", "banister"),
    "column": ("column", "pillar"),
}

# Fine-grained names and the other words people use for them (the scenes' names table, when
# it has one, takes precedence; see `human.name_words`).
NAME_SYNONYMS: dict[str, tuple[str, ...]] = {
    "sofa": ("couch",),
    "couch": ("sofa",),
    "television": ("tv",),
    "tv": ("television",),
    "refrigerator": ("fridge",),
    "fridge": ("refrigerator",),
    "bathtub": ("tub",),
    "nightstand": ("night stand", "bedside table"),
    "bookshelf": ("bookcase",),
    "bookcase": ("bookshelf",),
    "treadmill": ("exercise machine",),
    "exercise bike": ("exercise machine",),
    "kitchen island": ("island",),
    "pool table": ("billiards table",),
    "piano": ("grand piano",),
    "washing machine": ("washer",),
    "washer": ("washing machine",),
    "dryer": ("clothes dryer",),
    "armchair": ("arm chair",),
    "potted plant": ("plant",),
    "railing": ("banister",),
    "banister": ("railing",),
    "column": ("pillar",),
    "pillar": ("column",),
    "glass door": ("glass doors",),
    "sliding door": ("sliding doors",),
    "double door": ("double doors",),
}

ROOM_NAMES: dict[str, tuple[str, ...]] = {
    "bedroom": ("bedroom",),
    "bathroom": ("bathroom",),
    "kitchen": ("kitchen",),
    "living room": ("living room", "sitting room"),
    "dining room": ("dining room",),
    "hallway": ("hallway", "hall"),
    "office": ("office", "study"),
    "library": ("library",),
    "laundry room": ("laundry room",),
    "laundry": ("laundry room",),
    "closet": ("closet",),
    "landing": ("landing",),
    "gym": ("gym", "exercise room"),
    "game room": ("game room",),
    "pantry": ("pantry",),
    "patio": ("patio",),
    "balcony": ("balcony",),
    "entryway": ("entryway", "entrance", "foyer"),
}
# Zones of an open plan, named as areas ("the dining area").
AREA_NAMES: dict[str, tuple[str, ...]] = {
    "kitchen": ("kitchen area", "kitchen"),
    "dining room": ("dining area", "dining room"),
    "living room": ("living area", "sitting area", "living room"),
    "entryway": ("entryway", "entry area"),
    "office": ("office area", "study area"),
}
OUTSIDE_ROOMS = frozenset({"patio", "balcony"})
ON_ROOMS = frozenset({"landing", "patio", "balcony", "deck", "porch"})  # one is on these, not in them
ENTER_ON = ("walk onto the {room}", "go onto the {room}", "step onto the {room}")
GOAL_ON = ("stop on the {room}", "wait on the {room}", "stop once you are on the {room}")

NUMBER_WORDS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight")
ORDINALS = ("zeroth", "first", "second", "third", "fourth")

START = {
    "left": ("turn left", "go left", "make a left", "turn to your left"),
    "right": ("turn right", "go right", "make a right", "turn to your right"),
    "around": ("turn around", "turn to face the other way"),
    "straight": ("walk forward", "go straight", "walk straight ahead", "head forward"),
}
EXIT = ("exit the {room}", "walk out of the {room}", "leave the {room}", "go out of the {room}")
EXIT_START = ("exit the room", "walk out of the room", "leave the room")
ENTER = ("walk into the {room}", "go into the {room}", "enter the {room}", "head into the {room}")
ENTER_FROM = ("walk out of the {room2} into the {room}", "exit the {room2} and enter the {room}")
ENTER_DOOR = ("go through the door into the {room}", "walk through the doorway into the {room}")
ENTER_AREA = ("continue into the {room}", "head into the {room}", "go into the {room}")
ENTER_OUTSIDE = ("go outside onto the {room}", "step out onto the {room}", "walk out onto the {room}")
ENTER_NTH = ("enter the {nth} door on the {side}", "go through the {nth} door on the {side}",
             "take the {nth} door on the {side}")  # fmt: skip
ENTER_SIDE = (
    "enter the {room} on your {side}",
    "go into the {room} on the {side}",
    "take the door on your {side} into the {room}",
)
ENTER_WITH = ("go into the room with the {obj}", "enter the room with the {obj}")
HALL = (
    "walk down the hallway",
    "go down the hall",
    "continue down the hallway",
    "walk along the hallway",
    "walk straight down the hallway",
    "go all the way down the hall",
)
HALL_END = ("walk to the end of the hallway", "go to the end of the hall")
TURN = ("turn {dir}", "take a {dir}", "make a {dir}", "go {dir}")
TURN_SLIGHT = ("veer {dir}", "bear {dir}", "go slightly {dir}")
TURN_AROUND = ("turn around", "turn back")
TURN_AT = ("turn {dir} at the {obj}", "take a {dir} at the {obj}", "make a {dir} at the {obj}")
TURN_HALL_END = ("turn {dir} at the end of the hallway", "take a {dir} at the end of the hall")
TURN_TOP = ("turn {dir} at the top of the stairs", "take a {dir} at the top of the stairs")
TURN_BOTTOM = ("turn {dir} at the bottom of the stairs", "take a {dir} at the bottom of the stairs")
TURN_DOOR = ("turn {dir} at the door", "turn {dir} at the doorway")
PASS = ("walk past the {obj}", "go past the {obj}", "walk by the {obj}")
PASS_SIDE = ("pass the {obj} on your {side}", "keep the {obj} on your {side}", "walk past the {obj} on your {side}")
PASS_BETWEEN = ("walk between the {a} and the {b}", "go between the {a} and the {b}")
STAIRS = {
    "up": ("go up the stairs", "walk up the stairs", "take the stairs up", "climb the stairs", "walk up the steps",
           "go upstairs"),
    "down": ("go down the stairs", "walk down the stairs", "take the stairs down", "walk down the steps",
             "go downstairs"),
}  # fmt: skip
STRAIGHT = ("walk straight", "keep going straight", "continue forward", "go straight ahead", "walk straight ahead")
FLOOR_WORDS = ("first", "second", "third")
STAIRS_TO = {
    "up": ("go up the stairs to the {floor} floor", "walk up the stairs to the {floor} floor", "go upstairs"),
    "down": ("go down the stairs to the {floor} floor", "walk down the stairs to the {floor} floor", "go downstairs"),
}
TOWARD = ("walk towards the {obj}", "head towards the {obj}", "go towards the {obj}")
GOAL_SIDE = (" with the {obj} on your {side}", ", with the {obj} to your {side}")

# The goal: clauses by relation (each holds only where `human._goal_options` checks it).
GOAL: dict[str, tuple[str, ...]] = {
    "front": ("stop in front of the {obj}", "wait in front of the {obj}", "stand in front of the {obj}"),
    "next": ("stop next to the {obj}", "wait next to the {obj}", "stand next to the {obj}", "stop beside the {obj}",
             "wait by the {obj}", "stop by the {obj}"),
    "near": ("wait near the {obj}", "stop near the {obj}", "stop close to the {obj}"),
    "at": ("stop at the {obj}", "wait at the {obj}", "stop when you reach the {obj}"),
    "between": ("stop between the {a} and the {b}", "wait between the {a} and the {b}"),
    "inside": ("stop just inside the {room}", "stop once you are inside", "stop right inside the {room}",
               "wait just inside the door", "stop when you get inside"),
    "hall_end": ("stop at the end of the hallway", "wait at the end of the hall"),
    "top": ("stop at the top of the stairs", "wait at the top of the stairs"),
    "bottom": ("stop at the bottom of the stairs", "wait at the bottom of the stairs"),
    "room": ("stop in the {room}", "wait in the {room}", "stop inside the {room}"),
    "doorway": ("stop in the doorway", "wait in the doorway", "stop at the door"),
    "there": ("wait there", "stop there"),
}  # fmt: skip
# How often each relation is chosen when it holds (shaped on the train table's last-sentence openings).
GOAL_WEIGHT: dict[str, float] = {
    "front": 2.0, "next": 1.0, "near": 0.8, "at": 0.6, "between": 0.7, "inside": 0.6, "hall_end": 0.9,
    "top": 0.9, "bottom": 0.7, "room": 0.6, "doorway": 0.5, "there": 0.8,
}  # fmt: skip
# The move that leads to a bare "wait there".
THERE_BEFORE = {
    "obj": ("go to the {obj}", "walk to the {obj}", "walk towards the {obj}"),
    "hall_end": HALL_END,
    "top": ("walk up the stairs to the top", "go up to the top of the stairs"),
    "bottom": ("walk down to the bottom of the stairs", "go down to the bottom of the stairs"),
}
JOIN = (" and ", " and ", ", ", " and then ", ", then ")
