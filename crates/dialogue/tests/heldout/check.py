"""Sanity check of the held-out set: the files parse, every id named exists in its scene, each
instruction names one target per navigate step and one duration per timed hover, and the
classes have at least five cases each. Run: python3 check.py (from this folder)."""
import collections, json, os, sys

HERE = os.path.dirname(os.path.abspath(__file__))
STEPS = {"navigate", "pick_up", "drop_off", "return_to_start", "hover", "land"}
PASS = {"passable", "readback", "blocked", "unknown", "ask_again"}
errs = []
scenes = {}
for f in sorted(os.listdir(os.path.join(HERE, "scenes"))):
    s = json.load(open(os.path.join(HERE, "scenes", f)))
    ids = [o["id"] for o in s["objects"]]
    if len(ids) != len(set(ids)):
        errs.append(f"{f}: duplicate ids")
    scenes[f[:-5]] = set(ids)

def known(scene, ids, where):
    for x in ids:
        if x not in scenes[scene] and x != "*" and x != "start":
            errs.append(f"{where}: {x!r} is not in scene {scene}")

ins = json.load(open(os.path.join(HERE, "instructions.json")))
for sc, t in ins["truths"].items():
    known(sc, list(t.get("items", {}).values()) + list(t.get("passable", {})), f"truth {sc}")
for c in ins["cases"]:
    w = c["instruction"]
    if c["scene"] not in scenes:
        errs.append(f"{w}: unknown scene"); continue
    if c.get("refuse"):
        continue
    known(c["scene"], c["targets"] + c.get("one_of", []), w)
    for steps in [c["steps"]] + c.get("also_ok", []):
        if not set(steps) <= STEPS:
            errs.append(f"{w}: unknown step in {steps}")
        if steps.count("navigate") != len(c["targets"]):
            errs.append(f"{w}: {steps.count('navigate')} navigate steps, {len(c['targets'])} targets")
    if len(c.get("seconds", [])) > c["steps"].count("hover"):
        errs.append(f"{w}: more durations than hovers")
    if ("*" in c["targets"]) != bool(c.get("ask")):
        errs.append(f"{w}: '*' and ask disagree")

ans = json.load(open(os.path.join(HERE, "answers.json")))
for c in ans["cases"]:
    w = c["answer"]
    if c["kind"] == "passability":
        known(c["scene"], c["objects"], w)
        if len(c["expect"]) != len(c["objects"]) or not set(c["expect"]) <= PASS:
            errs.append(f"{w}: bad expect {c['expect']}")
    elif c["kind"] == "choice":
        known(c["scene"], c["candidates"], w)
        if c["expect"] not in c["candidates"] + ["ask_again", "any", "none"]:
            errs.append(f"{w}: expect {c['expect']} is not a candidate")
    elif c["kind"] != "confirm":
        errs.append(f"{w}: unknown kind")

ic = collections.Counter(c["class"] for c in ins["cases"])
ac = collections.Counter(c["class"] for c in ans["cases"])
for k in ["control", "relation", "exclusion", "ordinal", "anaphora", "correction", "duration", "typo", "refuse"]:
    if ic[k] < 5: errs.append(f"instructions: only {ic[k]} of class {k}")
for k in ["several_clauses", "condition", "indirect_yes", "indirect_no", "other_object"]:
    if ac[k] < 5: errs.append(f"answers: only {ac[k]} of class {k}")
print(len(ins["cases"]), "instructions:", dict(sorted(ic.items())))
print(len(ans["cases"]), "answers:", dict(sorted(ac.items())))
print("\n".join(errs) or "ok")
sys.exit(1 if errs else 0)
