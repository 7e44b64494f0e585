"""The phrase bank instructions are drawn from: many phrasings per route event.

Placeholders: {room}, {room2}, {obj}, {side}, {dir}. Every list is picked from at
random (seeded) so no single template dominates.
"""

from __future__ import annotations

CATEGORY_WORDS: dict[str, tuple[str, ...]] = {
    "chair": ("chair",),
    "table": ("table",),
    "sofa": ("sofa", "couch"),
    "bed": ("bed",),
    "cabinet": ("cabinet", "cupboard"),
    "cushion": ("cushion", "pillow"),
    "picture": ("picture", "painting"),
    "chest_of_drawers": ("dresser", "chest of drawers"),
    "plant": ("plant", "potted plant"),
    "sink": ("sink",),
    "toilet": ("toilet",),
    "stool": ("stool",),
    "towel": ("towel",),
    "mirror": ("mirror",),
    "tv_monitor": ("tv", "television", "tv screen"),
    "shower": ("shower",),
    "bathtub": ("bathtub", "tub"),
    "counter": ("counter", "kitchen counter"),
    "fireplace": ("fireplace",),
    "shelving": ("shelf", "bookshelf", "shelving unit"),
    "gym_equipment": ("exercise machine", "treadmill"),
    "seating": ("bench",),
    "board_panel": ("board",),
    "furniture": ("piece of furniture",),
    "appliances": ("fridge", "refrigerator"),
    "clothes": ("pile of clothes",),
    "stairs": ("stairs", "staircase"),
}
ROOM_WORDS: dict[str, tuple[str, ...]] = {
    "bedroom": ("bedroom",),
    "bathroom": ("bathroom", "restroom"),
    "kitchen": ("kitchen",),
    "living room": ("living room", "lounge"),
    "dining room": ("dining room", "dining area"),
    "hallway": ("hallway", "hall", "corridor"),
    "office": ("office", "study"),
    "laundry room": ("laundry room",),
    "closet": ("closet",),
    "landing": ("landing",),
}

START_TURN = {
    "around": (
        "turn around",
        "turn all the way around",
        "face the opposite direction",
        "spin around",
        "turn to face the other way",
    ),
    "left": (
        "turn left",
        "turn to your left",
        "face left",
        "turn towards your left",
        "make a left",
        "head to your left",
        "turn to the left",
    ),
    "right": (
        "turn right",
        "turn to your right",
        "face right",
        "turn towards your right",
        "make a right",
        "head to your right",
        "turn to the right",
    ),
    "straight": (
        "walk forward",
        "go straight ahead",
        "walk straight",
        "head forward",
        "move ahead",
    ),
}
START_ROOM_LEAD = (
    "starting in the {room}",
    "from the {room}",
    "beginning in the {room}",
    "while in the {room}",
    "standing in the {room}",
)
EXIT = (
    "exit the {room}",
    "leave the {room}",
    "walk out of the {room}",
    "go out of the {room}",
    "step out of the {room}",
    "head out of the {room}",
    "get out of the {room}",
)
ENTER = (
    "walk into the {room}",
    "enter the {room}",
    "go into the {room}",
    "head into the {room}",
    "continue into the {room}",
    "step into the {room}",
    "make your way into the {room}",
)
EXIT_ENTER = (
    "go from the {room} into the {room2}",
    "leave the {room} and enter the {room2}",
    "exit the {room} into the {room2}",
    "walk through the doorway into the {room2}",
    "go through the door to the {room2}",
    "pass through the doorway into the {room2}",
    "walk out of the {room} and into the {room2}",
)
ENTER_LEAD = (
    "once you are in the {room}",
    "when you enter the {room}",
    "once inside the {room}",
    "after entering the {room}",
    "when you get into the {room}",
    "inside the {room}",
)
EXIT_LEAD = (
    "after leaving the {room}",
    "once you are out of the {room}",
    "once outside the {room}",
    "as you leave the {room}",
)
TURN = (
    "turn {dir}",
    "take a {dir}",
    "make a {dir}",
    "go {dir}",
    "take a {dir} turn",
    "turn to the {dir}",
    "hang a {dir}",
    "make a {dir} turn",
)
TURN_SLIGHT = (
    "bear {dir}",
    "veer {dir}",
    "turn slightly {dir}",
    "take a slight {dir}",
    "curve to the {dir}",
    "go slightly {dir}",
)
TURN_DOOR = (
    "turn {dir} at the doorway",
    "turn {dir} through the door",
    "take a {dir} at the door",
    "go {dir} at the doorway",
    "turn {dir} after the door",
    "make a {dir} at the door",
)
TURN_AROUND = ("turn around", "turn back", "double back", "make a u-turn")
TURN_AT = (
    "turn {dir} at the {obj}",
    "take a {dir} by the {obj}",
    "turn {dir} when you reach the {obj}",
    "go {dir} at the {obj}",
)
PASS = (
    "walk past the {obj}",
    "go past the {obj}",
    "pass the {obj}",
    "continue past the {obj}",
    "walk by the {obj}",
    "go by the {obj}",
    "head past the {obj}",
    "move past the {obj}",
)
PASS_SIDE = (
    "pass the {obj} on your {side}",
    "keep the {obj} on your {side}",
    "walk past the {obj} on your {side}",
    "go past the {obj}, keeping it on your {side}",
    "walk with the {obj} on your {side}",
)
PASS_LEAD = (
    "after passing the {obj}",
    "once you pass the {obj}",
    "past the {obj}",
    "when you get past the {obj}",
    "after the {obj}",
)
STAIRS = {
    "up": (
        "go up the stairs",
        "walk up the stairs",
        "climb the stairs",
        "take the stairs up",
        "head upstairs",
        "go upstairs",
        "walk up the staircase",
    ),
    "down": (
        "go down the stairs",
        "walk down the stairs",
        "descend the stairs",
        "take the stairs down",
        "head downstairs",
        "go downstairs",
        "walk down the staircase",
    ),
}
STAIRS_LEAD = {
    "up": (
        "at the top of the stairs",
        "once upstairs",
        "when you reach the top of the stairs",
        "after climbing the stairs",
    ),
    "down": (
        "at the bottom of the stairs",
        "once downstairs",
        "when you reach the bottom of the stairs",
        "after going down the stairs",
    ),
}
STRAIGHT = (
    "walk straight",
    "go forward",
    "continue straight",
    "keep going",
    "walk ahead",
    "keep walking forward",
    "continue ahead",
)
GOAL_OBJ = (
    "stop next to the {obj}",
    "stop by the {obj}",
    "wait near the {obj}",
    "stop in front of the {obj}",
    "stand next to the {obj}",
    "stop when you reach the {obj}",
    "wait by the {obj}",
    "stop beside the {obj}",
    "stop near the {obj}",
    "stop once you get to the {obj}",
)
GOAL_OBJ_ROOM = (
    "stop next to the {obj} in the {room}",
    "wait by the {obj} in the {room}",
    "stop near the {obj} in the {room}",
)
GOAL_ROOM = (
    "stop in the {room}",
    "wait in the {room}",
    "stop once you are in the {room}",
    "stop just inside the {room}",
    "wait inside the {room}",
)
GOAL_JUST_INSIDE = (
    "stop just inside",
    "stop there",
    "wait there",
    "stop once you are inside",
    "stop right after the doorway",
    "wait just past the door",
)
GOAL_NONE = ("stop there", "wait there", "stop", "stop and wait")
GOAL_SENTENCE = (
    "That is your goal.",
    "You're done.",
    "That's where you stop.",
    "Wait there.",
    "You have arrived.",
    "This is your destination.",
)

JOIN = (", ", " and ", ", then ", " and then ", ", and then ", ". Then ", ". ", ", and ")
OPENER = ("Now ", "Next, ", "Then ", "From there, ", "After that, ", "", "", "", "")

# RxR-style: longer, more landmarks and orientation phrases.
RXR_START = (
    "You are standing in the {room}.",
    "You're starting out in a {room}.",
    "Right now you are in the {room}.",
    "You begin in a {room}.",
    "You should be in a {room} at the start.",
    "Okay, you are in the {room}.",
    "So you're in a {room} right now.",
    "We start in the {room}.",
    "You're in a {room}.",
    "Your starting point is the {room}.",
    "At the moment you're standing inside a {room}.",
)
RXR_START_OBJ = (
    "There is a {obj} close to you.",
    "You can see a {obj} nearby.",
    "Near you there is a {obj}.",
    "A {obj} is right next to you.",
    "Look around and you'll notice a {obj} near you.",
)
RXR_SEE = (
    "on your {side} you'll see a {obj}",
    "you will notice a {obj} to your {side}",
    "there should be a {obj} on your {side}",
    "you'll pass a {obj} on your {side}",
    "to your {side} there is a {obj}",
    "you will see a {obj} on the {side}",
)
RXR_ENTER = (
    "you'll now be in a {room}",
    "this is the {room}",
    "you are now in the {room}",
    "now you're in a {room}",
)
RXR_GOAL = (
    "You should now be standing next to the {obj}; that is your destination.",
    "Stop right there, next to the {obj}. That's the end.",
    "The {obj} will be right beside you, and that is where you stop.",
    "Stop when the {obj} is right in front of you. You have reached your destination.",
    "Once you are next to the {obj}, stop. You're done.",
)
RXR_GOAL_ROOM = (
    "Stop once you are inside the {room}. You have reached the end.",
    "You are now in the {room}, and that is where you stop.",
    "Stop in the middle of the {room}. That's your destination.",
)
RXR_ROOM_HAS = (
    "This room has a {obj} in it.",
    "In this room there is a {obj}.",
    "You'll see a {obj} in this room.",
    "There's a {obj} in here.",
)
RXR_CHATTER = (
    "Take your time, there is no hurry.",
    "Don't go too far.",
    "Make sure you don't miss the turn.",
    "Watch where you are going.",
    "It's not very far from here.",
    "Keep an eye out for the next doorway.",
    "You're almost there.",
    "Just a little further.",
)
RXR_DISTANCE = (
    "All in all you will walk about {n} meters.",
    "The whole walk is roughly {n} meters.",
    "It's about {n} meters in total.",
    "Altogether it's a walk of around {n} meters.",
)
RXR_STRAIGHT = (
    "Keep walking straight for a few steps.",
    "Continue forward a little more.",
    "Walk forward slowly.",
    "Keep going in the same direction.",
    "Go straight for a bit.",
)
RXR_TURN_EXTRA = ("so that you are facing the {obj}", "towards the {obj}", "and face the {obj}")
