"""Writes the second held-out set's scenes (scenes/*.json). Kept so the layout can be read and
regenerated. Written by hand from plain geometry; see README.md for the drawings."""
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

# 1. farm: two buckets mirrored about the start (an exact tie), three hay bales (two yellow, one
# brown), a water trough and a red tractor in the near field; a fence across the farm with a
# wooden gate, a hedge gap and a bird net; two cows, a hen house, a farmer and a well beyond.
scenes["farm"] = {
  "arena": {"min": [0.0, 0.0], "max": [20.0, 12.0]},
  "resolution": 0.1,
  "robot": {"start": [10.0, 0.8], "radius": 0.25},
  "safety_margin": 0.15,
  "objects": [
    o("bucket-1", "bucket", [3.8, 1.2], [4.2, 1.6], 0.0, "red", 0.4),
    o("bucket-2", "bucket", [15.8, 1.2], [16.2, 1.6], 0.0, "blue", 0.4),
    o("bale-1", "hay bale", [2.0, 2.6], [3.0, 3.4], 0.0, "yellow", 1.0),
    o("bale-2", "hay bale", [5.0, 2.5], [6.6, 3.5], 0.0, "yellow", 1.2),
    o("trough", "trough", [8.2, 3.0], [9.6, 3.4], 0.0, "grey", 0.6),
    o("tractor", "tractor", [12.0, 2.5], [14.5, 4.5], 0.0, "red", 2.8),
    o("bale-3", "hay bale", [16.5, 2.2], [17.5, 3.0], 0.0, "brown", 1.0),
    o("fence-1", "fence", [0.0, 7.0], [3.0, 7.2], 0.0, "brown", 1.5),
    o("gate", "gate", [3.0, 7.0], [4.5, 7.2], 0.5, "brown", 1.5, 0.7),
    o("fence-2", "fence", [4.5, 7.0], [9.0, 7.2], 0.0, "brown", 1.5),
    o("hedge", "hedge", [9.0, 6.9], [11.0, 7.3], 0.3, "green", 2.0, 0.55),
    o("fence-3", "fence", [11.0, 7.0], [15.0, 7.2], 0.0, "brown", 1.5),
    o("net", "bird net", [15.0, 7.0], [16.5, 7.2], 0.5, "black", 2.5, 0.6),
    o("fence-4", "fence", [16.5, 7.0], [20.0, 7.2], 0.0, "brown", 1.5),
    o("cow-1", "cow", [2.0, 9.0], [3.5, 9.6], 0.0, "black", 1.5, 0.85),
    o("cow-2", "cow", [6.0, 8.8], [7.5, 9.4], 0.0, "brown", 1.5, 0.85),
    o("hen-house", "hen house", [9.0, 9.8], [10.6, 11.2], 0.0, "white", 1.8),
    o("farmer", "farmer", [12.6, 9.4], [13.2, 10.0], 0.0, "blue", 1.8, 0.8),
    o("well", "well", [17.0, 9.0], [18.0, 10.0], 0.0, "grey", 1.0),
  ],
}

# 2. hospital: a corridor running north from the start between two partitions; four side rooms,
# each entered through a curtain or a door; a privacy screen across the corridor's north end.
scenes["hospital"] = {
  "arena": {"min": [0.0, 0.0], "max": [10.0, 16.0]},
  "resolution": 0.1,
  "robot": {"start": [5.0, 0.8], "radius": 0.25},
  "safety_margin": 0.15,
  "objects": [
    o("wall-s1", "wall", [0.0, 1.9], [3.1, 2.1], 0.0, None, 3.0),
    o("wall-s2", "wall", [6.9, 1.9], [10.0, 2.1], 0.0, None, 3.0),
    o("wall-w1", "wall", [2.9, 2.1], [3.1, 4.0], 0.0, None, 3.0),
    o("curtain-1", "curtain", [2.9, 4.0], [3.1, 5.5], 0.7, "blue", 2.2, 0.6),
    o("wall-w2", "wall", [2.9, 5.5], [3.1, 9.0], 0.0, None, 3.0),
    o("door-1", "door", [2.9, 9.0], [3.1, 10.5], 0.5, "white", 2.1, 0.7),
    o("wall-w3", "wall", [2.9, 10.5], [3.1, 16.0], 0.0, None, 3.0),
    o("wall-w4", "wall", [0.0, 7.9], [2.9, 8.1], 0.0, None, 3.0),
    o("wall-e1", "wall", [6.9, 2.1], [7.1, 6.0], 0.0, None, 3.0),
    o("curtain-2", "curtain", [6.9, 6.0], [7.1, 7.5], 0.7, "green", 2.2, 0.6),
    o("wall-e2", "wall", [6.9, 7.5], [7.1, 11.0], 0.0, None, 3.0),
    o("door-2", "door", [6.9, 11.0], [7.1, 12.5], 0.4, "grey", 2.1, 0.7),
    o("wall-e3", "wall", [6.9, 12.5], [7.1, 16.0], 0.0, None, 3.0),
    o("wall-e4", "wall", [7.1, 8.9], [8.4, 9.1], 0.0, None, 3.0),
    o("trolley-1", "trolley", [3.3, 2.8], [3.9, 3.6], 0.0, "red", 1.0),
    o("trolley-2", "trolley", [6.1, 8.0], [6.7, 8.8], 0.0, "silver", 1.0),
    o("wheelchair", "wheelchair", [3.3, 10.8], [3.9, 11.4], 0.0, "blue", 1.0),
    o("screen", "privacy screen", [3.1, 13.0], [6.9, 13.1], 0.6, "yellow", 1.9, 0.6),
    o("nurse", "nurse", [4.7, 14.6], [5.3, 15.2], 0.0, "blue", 1.7, 0.8),
    o("bed-1", "bed", [0.4, 4.0], [1.4, 6.0], 0.0, "white", 0.7),
    o("bed-2", "bed", [0.4, 11.0], [1.4, 13.0], 0.0, "white", 0.7),
    o("bed-3", "bed", [8.6, 4.0], [9.6, 6.0], 0.0, "blue", 0.7),
    o("bed-4", "bed", [8.4, 12.0], [9.8, 14.4], 0.0, "white", 0.7),
    o("doctor", "doctor", [7.8, 7.0], [8.3, 7.5], 0.0, "green", 1.8, 0.8),
    o("patient", "patient", [1.8, 14.0], [2.3, 14.5], 0.0, None, 1.2, 0.75),
  ],
}

# 3. rooftop: two vents, two grey air-conditioning units, two white satellite dishes mirrored
# about the start (an exact tie), a chimney straight ahead, a short and a tall red mast; a line
# of stairwell, bird netting, an orange tarp and a plant room across the roof; a water tank, a
# technician, a solar panel, a pigeon coop and an inspector beyond.
scenes["rooftop"] = {
  "arena": {"min": [0.0, 0.0], "max": [14.0, 14.0]},
  "resolution": 0.1,
  "robot": {"start": [7.0, 0.8], "radius": 0.25},
  "safety_margin": 0.15,
  "objects": [
    o("vent-1", "vent", [2.0, 1.5], [2.5, 2.0], 0.0, "silver", 0.5),
    o("vent-2", "vent", [10.0, 1.5], [10.5, 2.0], 0.0, "silver", 0.5),
    o("ac-1", "air conditioning unit", [1.5, 3.0], [3.5, 4.5], 0.0, "grey", 1.5),
    o("dish-1", "satellite dish", [4.5, 3.3], [5.1, 3.9], 0.0, "white", 1.2),
    o("dish-2", "satellite dish", [8.6, 3.0], [9.8, 4.2], 0.0, "white", 2.0),
    o("ac-2", "air conditioning unit", [11.0, 3.0], [12.5, 4.0], 0.0, "grey", 1.5),
    o("chimney", "chimney", [6.5, 3.2], [7.5, 4.0], 0.0, "brown", 2.5),
    o("mast-1", "mast", [1.8, 5.6], [2.1, 5.9], 0.0, "red", 2.0),
    o("mast-2", "mast", [12.6, 6.6], [12.9, 6.9], 0.0, "red", 4.0),
    o("stairwell", "stairwell", [0.0, 7.5], [4.0, 9.5], 0.0, "grey", 2.5),
    o("netting", "bird netting", [4.0, 8.4], [7.0, 8.6], 0.5, "black", 2.5, 0.6),
    o("tarp", "tarp", [7.0, 8.4], [9.5, 8.6], 0.6, "orange", 2.5, 0.65),
    o("plant-room", "plant room", [9.5, 7.5], [14.0, 9.5], 0.0, "grey", 3.0),
    o("tank", "water tank", [1.5, 10.5], [3.5, 12.5], 0.0, "blue", 2.5),
    o("technician", "technician", [5.2, 11.0], [5.8, 11.6], 0.0, "orange", 1.8, 0.8),
    o("panel", "solar panel", [7.5, 12.5], [9.5, 13.2], 0.0, "black", 0.4),
    o("coop", "pigeon coop", [10.5, 10.5], [12.0, 11.5], 0.0, "brown", 1.5),
    o("inspector", "inspector", [12.5, 12.5], [13.1, 13.1], 0.0, "blue", 1.8, 0.8),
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
