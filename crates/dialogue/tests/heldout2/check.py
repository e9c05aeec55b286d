"""Sanity check of the second held-out set: the scenes are valid per docs/scene-format.md (known
fields, min <= max, priors in [0, 1], the start inside the arena and clear of every certain
obstacle), every named target can be reached from the start were every uncertain object passable
(a coarse grid search at the scene's resolution, robot radius + safety margin), the case files
parse, every id named exists in its scene, each instruction names one target per navigate step
and no more durations than hovers, ask / refuse / spoken / typo cases are not certain, and each
class has at least five cases. Run: python3 check.py (from this folder)."""
import collections, json, math, os, sys

HERE = os.path.dirname(os.path.abspath(__file__))
STEPS = {"navigate", "pick_up", "drop_off", "return_to_start", "hover", "land"}
PASS = {"passable", "readback", "blocked", "unknown", "ask_again"}
SCENE_FIELDS = {"arena", "resolution", "robot", "safety_margin", "objects"}
OBJECT_FIELDS = {"id", "label", "color", "min", "max", "height", "confidence", "passable"}
errs = []
scenes, raw = {}, {}
for f in sorted(os.listdir(os.path.join(HERE, "scenes"))):
    s = json.load(open(os.path.join(HERE, "scenes", f)))
    name = f[:-5]
    raw[name] = s
    if set(s) - SCENE_FIELDS: errs.append(f"{f}: unknown fields {set(s) - SCENE_FIELDS}")
    (ax0, ay0), (ax1, ay1) = s["arena"]["min"], s["arena"]["max"]
    if not (ax0 < ax1 and ay0 < ay1): errs.append(f"{f}: empty arena")
    sx, sy = s["robot"]["start"]
    if not (ax0 <= sx <= ax1 and ay0 <= sy <= ay1): errs.append(f"{f}: start outside the arena")
    g = s["robot"]["radius"] + s.get("safety_margin", 0)
    for o in s["objects"]:
        if set(o) - OBJECT_FIELDS: errs.append(f"{f} {o['id']}: unknown fields {set(o) - OBJECT_FIELDS}")
        if not all(o["min"][k] <= o["max"][k] for k in (0, 1)): errs.append(f"{f} {o['id']}: min > max")
        if not 0 <= o["passable"] <= 1: errs.append(f"{f} {o['id']}: passable out of [0, 1]")
        if o["passable"] == 0 and o["min"][0] - g <= sx <= o["max"][0] + g and o["min"][1] - g <= sy <= o["max"][1] + g:
            errs.append(f"{f}: start inside {o['id']}")
    ids = [o["id"] for o in s["objects"]]
    if len(ids) != len(set(ids)):
        errs.append(f"{f}: duplicate ids")
    scenes[name] = set(ids)

def reachable(name):
    """Ids of the objects whose surroundings (within the grown footprint plus 0.2 m) the robot can
    reach from its start, every uncertain object passable, every certain one blocking."""
    s = raw[name]; res = s["resolution"]; g = s["robot"]["radius"] + s.get("safety_margin", 0)
    (x0, y0), (x1, y1) = s["arena"]["min"], s["arena"]["max"]
    W, H = int(round((x1 - x0) / res)), int(round((y1 - y0) / res))
    hard = [o for o in s["objects"] if o["passable"] == 0]
    def free(i, j):
        x, y = x0 + (i + .5) * res, y0 + (j + .5) * res
        return not any(o["min"][0] - g <= x <= o["max"][0] + g and o["min"][1] - g <= y <= o["max"][1] + g for o in hard)
    start = (int((s["robot"]["start"][0] - x0) / res), int((s["robot"]["start"][1] - y0) / res))
    seen, q = {start}, collections.deque([start])
    while q:
        i, j = q.popleft()
        for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= a < W and 0 <= b < H and (a, b) not in seen and free(a, b):
                seen.add((a, b)); q.append((a, b))
    out = set()
    for o in s["objects"]:
        for i, j in seen:
            x, y = x0 + (i + .5) * res, y0 + (j + .5) * res
            dx = max(o["min"][0] - x, 0, x - o["max"][0]); dy = max(o["min"][1] - y, 0, y - o["max"][1])
            if math.hypot(dx, dy) <= g + 0.2:
                out.add(o["id"]); break
    return out

REACH = {n: reachable(n) for n in raw}

def known(scene, ids, where, targets=False):
    for x in ids:
        if x not in scenes[scene] and x != "*" and x != "start":
            errs.append(f"{where}: {x!r} is not in scene {scene}")
        elif targets and x in scenes[scene] and x not in REACH[scene]:
            errs.append(f"{where}: {x!r} cannot be reached from the start in {scene}")

ins = json.load(open(os.path.join(HERE, "instructions.json")))
for sc, t in ins["truths"].items():
    known(sc, list(t.get("items", {}).values()) + list(t.get("passable", {})), f"truth {sc}")
texts = collections.Counter(c["instruction"] for c in ins["cases"])
for w, n in texts.items():
    if n > 1: errs.append(f"{w}: written {n} times")
for c in ins["cases"]:
    w = c["instruction"]
    if c["scene"] not in scenes:
        errs.append(f"{w}: unknown scene"); continue
    if (c.get("ask") or c.get("refuse") or c.get("spoken") or c["class"] == "typo") and c["certain"]:
        errs.append(f"{w}: must not be certain")
    if c.get("refuse"):
        continue
    known(c["scene"], c["targets"] + c.get("one_of", []), w, targets=True)
    for steps in [c["steps"]] + c.get("also_ok", []):
        if not set(steps) <= STEPS:
            errs.append(f"{w}: unknown step in {steps}")
        if steps.count("navigate") != len(c["targets"]):
            errs.append(f"{w}: {steps.count('navigate')} navigate steps, {len(c['targets'])} targets")
    if len(c.get("seconds", [])) > c["steps"].count("hover"):
        errs.append(f"{w}: more durations than hovers")
    if ("*" in c["targets"]) != bool(c.get("ask")):
        errs.append(f"{w}: '*' and ask disagree")
    if c.get("ask") and len(c.get("one_of", [])) < 2:
        errs.append(f"{w}: an ask needs at least two objects")

ans = json.load(open(os.path.join(HERE, "answers.json")))
for c in ans["cases"]:
    w = c["answer"]
    if c["kind"] == "passability":
        known(c["scene"], c["objects"], w)
        if len(c["expect"]) != len(c["objects"]) or not set(c["expect"]) <= PASS:
            errs.append(f"{w}: bad expect {c['expect']}")
        if c.get("spoken") and "passable" in c["expect"]:
            errs.append(f"{w}: a spoken answer is never passable without a read-back")
        for x in c["objects"]:
            if x in scenes[c["scene"]]:
                p = next(o for o in raw[c["scene"]]["objects"] if o["id"] == x)["passable"]
                if not 0 < p < 1: errs.append(f"{w}: {x} is not an uncertain object")
    elif c["kind"] == "choice":
        known(c["scene"], c["candidates"], w)
        if c["expect"] not in c["candidates"] + ["ask_again", "any", "none"]:
            errs.append(f"{w}: expect {c['expect']} is not a candidate")
        if c.get("spoken") and c["certain"]:
            errs.append(f"{w}: a spoken choice must be read back")
    elif c["kind"] == "confirm":
        if c["expect"] not in (True, False, None):
            errs.append(f"{w}: bad confirm expect")
    else:
        errs.append(f"{w}: unknown kind")

ic = collections.Counter(c["class"] for c in ins["cases"])
ac = collections.Counter(c["class"] for c in ans["cases"])
for k in ["control", "relation", "superlative", "exclusion", "ordinal", "anaphora", "correction",
          "duration", "typo", "ambiguous", "refuse", "spoken"]:
    if ic[k] < 5: errs.append(f"instructions: only {ic[k]} of class {k}")
for k in ["plain_yes", "plain_no", "several_clauses", "condition", "indirect_yes", "indirect_no",
          "other_object", "choice_plain", "choice_ordinal", "choice_relation", "choice_exclusion", "confirm"]:
    if ac[k] < 5: errs.append(f"answers: only {ac[k]} of class {k}")
print(len(ins["cases"]), "instructions:", dict(sorted(ic.items())))
print(len(ans["cases"]), "answers:", dict(sorted(ac.items())))
print("\n".join(errs) or "ok")
sys.exit(1 if errs else 0)
