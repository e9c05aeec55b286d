"""Writes the held-out scenes (scenes/*.json). Kept so the layout can be read and regenerated."""
import json

def o(id, label, mn, mx, passable, color=None, height=None, confidence=None):
    d = {"id": id, "label": label}
    if color: d["color"] = color
    d["min"] = list(mn); d["max"] = list(mx)
    if height is not None: d["height"] = height
    if confidence is not None: d["confidence"] = confidence
    d["passable"] = passable
    return d

scenes = {}

# 1. loading yard: crates in a row, a van between two ladders, barrels in front of and behind
# the van, a fence with a gate, a net and a tarp, two workers, stairs and a driver beyond it.
scenes["yard"] = {
  "arena": {"min": [0.0, 0.0], "max": [16.0, 11.0]},
  "resolution": 0.1,
  "robot": {"start": [8.0, 0.8], "radius": 0.25},
  "safety_margin": 0.15,
  "objects": [
    o("crate-1", "crate", [2.0, 5.0], [2.6, 5.6], 0.0, "red", 0.6),
    o("crate-2", "crate", [4.0, 5.0], [4.8, 5.8], 0.0, "white", 0.8),
    o("crate-3", "crate", [6.0, 5.0], [7.2, 6.2], 0.0, "red", 1.2),
    o("crate-4", "crate", [8.2, 5.0], [9.0, 5.8], 0.0, "green", 0.8),
    o("ladder-1", "ladder", [10.0, 4.2], [10.3, 5.0], 0.0, "yellow", 2.5),
    o("van", "van", [11.0, 4.0], [13.0, 5.2], 0.0, "white", 2.2),
    o("ladder-2", "ladder", [13.8, 4.2], [14.1, 5.0], 0.0, "silver", 3.0),
    o("barrel-1", "barrel", [11.7, 2.4], [12.3, 3.0], 0.0, "blue", 1.0),
    o("barrel-2", "barrel", [11.7, 6.0], [12.3, 6.6], 0.0, "blue", 1.0),
    o("fence-1", "fence", [0.0, 7.5], [3.0, 7.7], 0.0, None, 2.0),
    o("gate", "gate", [3.0, 7.5], [4.2, 7.7], 0.4, "black", 2.0, 0.7),
    o("fence-2", "fence", [4.2, 7.5], [8.0, 7.7], 0.0, None, 2.0),
    o("net", "net", [8.0, 7.5], [9.2, 7.7], 0.5, "green", 2.0, 0.6),
    o("fence-3", "fence", [9.2, 7.5], [12.0, 7.7], 0.0, None, 2.0),
    o("tarp", "tarp", [12.0, 7.5], [13.2, 7.7], 0.6, "blue", 2.0, 0.65),
    o("fence-4", "fence", [13.2, 7.5], [16.0, 7.7], 0.0, None, 2.0),
    o("worker-1", "worker", [2.0, 8.8], [2.6, 9.4], 0.0, "orange", 1.8, 0.8),
    o("stairs", "stairs", [5.4, 8.2], [6.4, 9.8], 0.0, "grey", 1.5),
    o("worker-2", "worker", [6.8, 8.6], [7.4, 9.2], 0.0, "yellow", 1.8, 0.8),
    o("driver", "driver", [13.6, 8.8], [14.2, 9.4], 0.0, "blue", 1.8, 0.75),
  ],
}

# 2. office floor: a corridor with three black chairs and two desks; a wall with a wooden door,
# a red curtain and a window; a partition with a glass door between the west and east rooms;
# a paper screen in the west room; a person in each room.
scenes["office"] = {
  "arena": {"min": [0.0, 0.0], "max": [14.0, 10.0]},
  "resolution": 0.1,
  "robot": {"start": [7.0, 0.8], "radius": 0.25},
  "safety_margin": 0.15,
  "objects": [
    o("desk-1", "desk", [0.8, 2.0], [1.8, 2.8], 0.0, "brown", 0.8),
    o("chair-1", "chair", [3.8, 2.2], [4.3, 2.7], 0.0, "black", 0.9),
    o("chair-2", "chair", [5.6, 2.2], [6.1, 2.7], 0.0, "black", 0.9),
    o("chair-3", "chair", [8.6, 2.2], [9.1, 2.7], 0.0, "black", 0.9),
    o("desk-2", "desk", [10.8, 1.8], [13.0, 3.0], 0.0, "brown", 0.8),
    o("wall-1", "wall", [0.0, 4.0], [1.5, 4.2], 0.0, None, 3.0),
    o("door-1", "door", [1.5, 4.0], [2.5, 4.2], 0.5, "brown", 2.1, 0.7),
    o("wall-2", "wall", [2.5, 4.0], [9.0, 4.2], 0.0, None, 3.0),
    o("curtain", "curtain", [9.0, 4.0], [10.0, 4.2], 0.7, "red", 2.5, 0.6),
    o("wall-3", "wall", [10.0, 4.0], [12.0, 4.2], 0.0, None, 3.0),
    o("window", "window", [12.0, 4.0], [13.0, 4.2], 0.2, None, 1.5, 0.5),
    o("wall-4", "wall", [13.0, 4.0], [14.0, 4.2], 0.0, None, 3.0),
    o("wall-5", "wall", [7.0, 4.2], [7.2, 6.0], 0.0, None, 3.0),
    o("door-2", "door", [7.0, 6.0], [7.2, 7.0], 0.5, "glass", 2.1, 0.6),
    o("wall-6", "wall", [7.0, 7.0], [7.2, 10.0], 0.0, None, 3.0),
    o("paper-screen", "paper screen", [0.0, 6.0], [3.5, 6.1], 0.8, "white", 1.8, 0.55),
    o("printer", "printer", [1.0, 8.5], [1.8, 9.3], 0.0, "grey", 1.0),
    o("person-1", "person", [4.5, 8.0], [5.1, 8.6], 0.0, "green", 1.7, 0.8),
    o("person-2", "person", [9.5, 7.8], [10.1, 8.4], 0.0, "red", 1.7, 0.8),
    o("plant", "plant", [12.8, 5.0], [13.4, 5.6], 0.0, "green", 1.2),
    o("cabinet", "cabinet", [12.5, 8.6], [13.3, 9.4], 0.0, "grey", 1.4),
  ],
}

# 3. burning house: four barrels in a row (three blue, one red), two stretchers, a wall with a
# smoky doorway, a window and a plastic sheet, fire, two casualties and a firefighter.
scenes["house"] = {
  "arena": {"min": [0.0, 0.0], "max": [12.0, 12.0]},
  "resolution": 0.1,
  "robot": {"start": [6.0, 0.8], "radius": 0.25},
  "safety_margin": 0.15,
  "objects": [
    o("stretcher-1", "stretcher", [0.5, 1.0], [1.7, 1.5], 0.0, "orange", 0.5),
    o("stretcher-2", "stretcher", [10.3, 1.0], [11.5, 1.5], 0.0, "grey", 0.5),
    o("barrel-1", "barrel", [2.0, 3.0], [2.6, 3.6], 0.0, "blue", 1.0),
    o("barrel-2", "barrel", [4.0, 3.0], [4.6, 3.6], 0.0, "blue", 1.0),
    o("barrel-3", "barrel", [7.4, 3.0], [8.0, 3.6], 0.0, "red", 1.0),
    o("barrel-4", "barrel", [9.4, 3.0], [10.0, 3.6], 0.0, "blue", 1.0),
    o("wall-1", "wall", [0.0, 6.0], [2.5, 6.2], 0.0, None, 3.0),
    o("smoke", "smoke", [2.5, 5.9], [3.5, 6.3], 0.7, "grey", None, 0.6),
    o("wall-2", "wall", [3.5, 6.0], [5.5, 6.2], 0.0, None, 3.0),
    o("window", "window", [5.5, 6.0], [6.5, 6.2], 0.2, None, 1.2, 0.5),
    o("wall-3", "wall", [6.5, 6.0], [8.5, 6.2], 0.0, None, 3.0),
    o("sheet", "plastic sheet", [8.5, 6.0], [9.5, 6.2], 0.6, "white", 2.2, 0.6),
    o("wall-4", "wall", [9.5, 6.0], [12.0, 6.2], 0.0, None, 3.0),
    o("fire", "fire", [6.8, 8.0], [7.6, 8.8], 0.1, "orange", None, 0.8),
    o("casualty-1", "person", [1.5, 9.0], [2.2, 9.6], 0.0, None, 0.4, 0.7),
    o("firefighter", "firefighter", [5.6, 10.4], [6.2, 11.0], 0.0, "red", 1.8, 0.8),
    o("casualty-2", "person", [9.5, 9.2], [10.2, 9.8], 0.0, None, 0.4, 0.7),
  ],
}

# 4. hangar: two vans (white, black), a short and a tall ladder between them, a red toolbox,
# a mechanic; a tarp, a roller door and a net across the hangar; three pallets and a pilot beyond.
scenes["hangar"] = {
  "arena": {"min": [0.0, 0.0], "max": [18.0, 10.0]},
  "resolution": 0.1,
  "robot": {"start": [9.0, 0.8], "radius": 0.25},
  "safety_margin": 0.15,
  "objects": [
    o("van-1", "van", [2.0, 4.0], [4.5, 5.2], 0.0, "white", 2.2),
    o("ladder-1", "ladder", [6.0, 4.3], [6.3, 4.9], 0.0, "grey", 1.5),
    o("toolbox", "toolbox", [9.6, 2.5], [10.2, 3.0], 0.0, "red", 0.5),
    o("ladder-2", "ladder", [11.0, 4.0], [11.5, 5.2], 0.0, "grey", 3.0),
    o("van-2", "van", [13.0, 4.0], [15.5, 5.2], 0.0, "black", 2.2),
    o("mechanic", "mechanic", [16.0, 2.0], [16.6, 2.6], 0.0, "blue", 1.8, 0.8),
    o("tarp", "tarp", [0.0, 6.2], [6.0, 6.3], 0.6, "blue", 3.0, 0.6),
    o("roller-door", "door", [6.0, 6.2], [9.0, 6.3], 0.3, "grey", 3.0, 0.6),
    o("net", "net", [9.0, 6.2], [12.0, 6.3], 0.5, "green", 3.0, 0.6),
    o("wall", "wall", [12.0, 6.2], [18.0, 6.3], 0.0, None, 4.0),
    o("pallet-1", "pallet", [3.0, 7.0], [4.0, 7.8], 0.0, "brown", 0.3),
    o("pallet-2", "pallet", [7.0, 7.0], [8.0, 7.8], 0.0, "brown", 0.3),
    o("pallet-3", "pallet", [14.0, 7.0], [15.4, 8.0], 0.0, "brown", 0.3),
    o("pilot", "pilot", [1.0, 8.5], [1.6, 9.1], 0.0, "green", 1.8, 0.8),
  ],
}

def dump(name, s):
    lines = ["{", '  "arena": %s,' % json.dumps(s["arena"]), '  "resolution": %s,' % s["resolution"],
             '  "robot": %s,' % json.dumps(s["robot"]), '  "safety_margin": %s,' % s["safety_margin"],
             '  "objects": [']
    objs = [("    " + json.dumps(x)) for x in s["objects"]]
    lines.append(",\n".join(objs))
    lines.append("  ]\n}\n")
    open("scenes/%s.json" % name, "w").write("\n".join(lines))

if __name__ == "__main__":
    for n, s in scenes.items():
        dump(n, s)
