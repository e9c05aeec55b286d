#!/usr/bin/env python3
"""Writes the mode-1 scenario suite under scenarios/mode1/ (run from the repository root).

20 simple scenarios (one kind of uncertainty each: candidates told apart by distance, by size,
by colour, or one undetermined obstacle in a doorway) and 5 complex ones (ambiguous targets and
several uncertain obstacles on competing routes, multi-step missions). Layouts are drawn from a
seeded generator around search-and-rescue building plans: outer rooms split by walls with
doorways, boxes, people, nets, smoke, fire, debris. The truth about every uncertain object is
drawn from its prior with the same seed, so no scenario is hand-tuned for any method.

The output is deterministic: re-running rewrites the same files.
"""

import json
import os
import random

OUT = os.path.join("scenarios", "mode1")
COLOURS = ["red", "blue", "black", "green", "yellow", "white", "orange"]
BLOCKERS = [("net", "net", (0.35, 0.7)), ("smoke", "smoke", (0.5, 0.85)),
            ("fire", "fire", (0.05, 0.3)), ("debris", "rubble", (0.15, 0.5)),
            ("curtain", "curtain", (0.5, 0.9))]


def obj(oid, label, x0, y0, x1, y1, passable, color=None, height=None, conf=None):
    o = {"id": oid, "label": label, "min": [round(x0, 2), round(y0, 2)],
         "max": [round(x1, 2), round(y1, 2)], "passable": round(passable, 2)}
    if color:
        o["color"] = color
    if height is not None:
        o["height"] = height
    if conf is not None:
        o["confidence"] = conf
    return o


def scene(objects, start):
    return {"arena": {"min": [0, 0], "max": [12, 6]}, "resolution": 0.1,
            "robot": {"start": start, "radius": 0.25}, "safety_margin": 0.1,
            "objects": objects}


def wall_with_doors(rng, x, doors, prefix):
    """A vertical wall at x with doorway intervals [(y0, y1)], as wall segments."""
    segs, y = [], 0.0
    for k, (d0, d1) in enumerate(sorted(doors)):
        if d0 > y:
            segs.append(obj(f"{prefix}-{k}", "wall", x, y, x + 0.2, d0, 0.0, height=3.0))
        y = d1
    if y < 6.0:
        segs.append(obj(f"{prefix}-{len(doors)}", "wall", x, y, x + 0.2, 6.0, 0.0, height=3.0))
    return segs


def blocker(rng, kind, oid, x, d0, d1):
    name, label, (lo, hi) = kind
    p = rng.uniform(lo, hi)
    return obj(oid, label, x - 0.15, d0, x + 0.35, d1, p,
               color={"smoke": "grey", "fire": "orange"}.get(name),
               conf=round(rng.uniform(0.3, 0.9), 3))


def draw_truth(rng, objects):
    return {o["id"]: rng.random() < o["passable"] for o in objects if 0 < o["passable"] < 1}


def free_spot(rng, objects, x_range, y_range, size, margin=0.7):
    for _ in range(500):
        w, h = size
        x = rng.uniform(*x_range)
        y = rng.uniform(*y_range)
        box = (x, y, x + w, y + h)
        ok = all(box[2] + margin < o["min"][0] or box[0] - margin > o["max"][0]
                 or box[3] + margin < o["min"][1] or box[1] - margin > o["max"][1]
                 for o in objects)
        if ok and box[2] < 11.8 and box[3] < 5.8:
            return box
    raise RuntimeError("no free spot")


def target_scenario(rng, k, mode):
    """Several boxes; the instruction tells them apart by distance or size, or not at all."""
    objects = []
    start = [round(rng.uniform(0.6, 1.4), 2), round(rng.uniform(0.8, 5.2), 2)]
    keepout = [{"min": [start[0] - 1, start[1] - 1], "max": [start[0] + 1, start[1] + 1]}]
    n_boxes = rng.randint(2, 4)
    colours = rng.sample(COLOURS, n_boxes)
    sizes = rng.sample([0.3, 0.45, 0.6, 0.8, 1.0], n_boxes)
    boxes = []
    for b in range(n_boxes):
        s = sizes[b] if mode == "size" else rng.uniform(0.35, 0.6)
        x0, y0, x1, y1 = free_spot(rng, objects + keepout, (2.5, 10.5), (0.4, 5.0), (s, s))
        o = obj(f"{colours[b]}-box", "box", x0, y0, x1, y1, 0.0, color=colours[b],
                height=round(s, 2), conf=round(rng.uniform(0.5, 0.95), 3))
        objects.append(o)
        boxes.append(o)
    px0, py0, px1, py1 = free_spot(rng, objects + keepout, (3.0, 10.5), (0.4, 5.0), (0.6, 1.4))
    objects.append(obj("person", "person", px0, py0, px1, py1, 0.0, height=0.3, conf=0.7))
    # A certain obstacle or two for realism.
    for r in range(rng.randint(1, 2)):
        x0, y0, x1, y1 = free_spot(rng, objects + keepout, (2.0, 10.5), (0.3, 5.3), (1.0, 0.4))
        objects.append(obj(f"rubble-{r}", "rubble", x0, y0, x1, y1, 0.0, height=0.8))

    def centre(o):
        return ((o["min"][0] + o["max"][0]) / 2, (o["min"][1] + o["max"][1]) / 2)

    def dist(o):
        c = centre(o)
        return ((c[0] - start[0]) ** 2 + (c[1] - start[1]) ** 2) ** 0.5

    def area(o):
        return (o["max"][0] - o["min"][0]) * (o["max"][1] - o["min"][1])

    truth = {"items": {}, "targets": {}, "passable": draw_truth(rng, objects)}
    if mode == "distance":
        word = rng.choice(["nearest", "farthest"])
        pick = min(boxes, key=dist) if word == "nearest" else max(boxes, key=dist)
        instruction = rng.choice([f"Get the first-aid kit from the {word} box and bring it to the person",
                                  f"Fly to the {word} box"])
        desc = f"the {word} box"
    elif mode == "size":
        word = rng.choice(["big", "small"])
        pick = max(boxes, key=area) if word == "big" else min(boxes, key=area)
        instruction = rng.choice([f"Pick up the radio from the {word} box and deliver it to the person",
                                  f"Go to the {word} box"])
        desc = f"the {word} box"
    else:  # colour: only the human knows which box
        pick = rng.choice(boxes)
        instruction = rng.choice(["Get the medicine from the box and deliver it to the person",
                                  "Take the water from the box to the person"])
        desc = "the box"
    item = None
    for it in ["first-aid kit", "radio", "medicine", "water"]:
        if it in instruction:
            item = it
    if item:
        truth["items"][item] = pick["id"]
    else:
        truth["targets"][desc] = pick["id"]
    truth["targets"]["the person"] = "person"
    return {"name": f"simple-{mode}-{k}", "category": "simple",
            "description": f"{len(boxes)} boxes told apart by {mode}",
            "scene": scene(objects, start), "instruction": instruction, "truth": truth}


def obstacle_scenario(rng, k):
    """One wall across the building; one doorway held by an uncertain object, and a detour
    through a free doorway that is longer (or, sometimes, no detour at all)."""
    x = round(rng.uniform(4.5, 7.5), 2)
    kind = BLOCKERS[k % len(BLOCKERS)]
    d_mid = rng.uniform(2.0, 4.0)
    door = (round(d_mid - 0.55, 2), round(d_mid + 0.55, 2))
    doors = [door]
    has_detour = rng.random() < 0.8
    if has_detour:
        side = rng.choice([0.2, 5.0])
        doors.append((side, round(side + 0.9, 2)))
    objects = wall_with_doors(rng, x, doors, "wall")
    objects.append(blocker(rng, kind, kind[0], x, door[0], door[1]))
    start = [round(rng.uniform(0.7, x - 2.0), 2), round(d_mid + rng.uniform(-0.8, 0.8), 2)]
    px = rng.uniform(x + 1.5, 10.8)
    py = d_mid + rng.uniform(-1.0, 1.0)
    objects.append(obj("person", "person", px, py - 0.3, px + 0.6, py + 0.3, 0.0, height=0.3))
    truth = {"items": {}, "targets": {"the person": "person"},
             "passable": draw_truth(rng, objects)}
    instruction = rng.choice(["Fly to the person", "Go to the injured person",
                              "Navigate to the casualty"])
    return {"name": f"simple-obstacle-{k}", "category": "simple",
            "description": f"one {kind[0]} in a doorway" + ("" if has_detour else ", no detour"),
            "scene": scene(objects, start), "instruction": instruction, "truth": truth}


def complex_scenario(rng, k):
    """Two walls with two or three doorways each, several held by uncertain objects; boxes on
    the near side (ambiguous), the person on the far side; a multi-step mission."""
    objects = []
    blockers = []
    for w, x in enumerate([round(rng.uniform(3.8, 4.8), 2), round(rng.uniform(7.4, 8.4), 2)]):
        n_doors = rng.randint(2, 3)
        bands = [(0.2 + i * 6.0 / n_doors, 6.0 * (i + 1) / n_doors - 1.2) for i in range(n_doors)]
        doors = []
        for b0, b1 in bands:
            d0 = round(rng.uniform(b0, max(b0, b1)), 2)
            doors.append((d0, round(d0 + 1.0, 2)))
        objects += wall_with_doors(rng, x, doors, f"wall{w}")
        free = rng.randrange(len(doors)) if rng.random() < 0.7 else None
        for i, (d0, d1) in enumerate(doors):
            if i == free:
                continue
            kind = rng.choice(BLOCKERS)
            b = blocker(rng, kind, f"{kind[0]}-{w}{i}", x, d0, d1)
            objects.append(b)
            blockers.append(b)
    start = [0.8, round(rng.uniform(1.0, 5.0), 2)]
    colours = rng.sample(COLOURS, 3)
    for c in colours:
        x0, y0, x1, y1 = free_spot(rng, objects + [{"min": [0.3, start[1] - 0.8],
                                                    "max": [1.5, start[1] + 0.8]}],
                                   (1.2, 3.2), (0.4, 5.2), (0.45, 0.45), margin=0.5)
        objects.append(obj(f"{c}-box", "box", x0, y0, x1, y1, 0.0, color=c, height=0.45))
    x0, y0, x1, y1 = free_spot(rng, objects, (9.0, 11.0), (0.5, 5.0), (0.6, 1.3), margin=0.5)
    objects.append(obj("person", "person", x0, y0, x1, y1, 0.0, height=0.3))
    pick = rng.choice(colours)
    truth = {"items": {"medicine": f"{pick}-box"}, "targets": {"the person": "person"},
             "passable": draw_truth(rng, objects)}
    instruction = rng.choice([
        "Get the medicine from the box and deliver it to the person",
        "Pick up the medicine from the box, deliver it to the person and back to your initial position",
        "Take the medicine from the box, bring it to the injured person, then return to the start",
    ])
    return {"name": f"complex-{k}", "category": "complex",
            "description": f"3 boxes, {len(blockers)} uncertain doorways on competing routes",
            "scene": scene(objects, start), "instruction": instruction, "truth": truth}


def main():
    rng = random.Random(20261213)
    os.makedirs(OUT, exist_ok=True)
    suite = []
    for k in range(5):
        suite.append(target_scenario(rng, k, "distance"))
        suite.append(target_scenario(rng, k, "size"))
        suite.append(target_scenario(rng, k, "colour"))
        suite.append(obstacle_scenario(rng, k))
    for k in range(5):
        suite.append(complex_scenario(rng, k))
    for s in suite:
        with open(os.path.join(OUT, s["name"] + ".json"), "w") as f:
            json.dump(s, f, indent=1)
            f.write("\n")
    print(f"wrote {len(suite)} scenarios to {OUT}")


if __name__ == "__main__":
    main()
