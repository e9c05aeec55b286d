"""Flights over seeded sites on their true maps: does coplan's plan, flown with dynamics, keep
clear and end every leg at a reachable goal?

For each seed, `sites.make_site(seed)` gives the true scene (walls with a doorway, a net or a
curtain, a standing person, boxes). The truth file says the net or curtain is passable on even
seeds and blocked on odd ones. `coplan navigate` plans start → first box → person → start on
that scene with that truth, and the plan is flown at each cruise speed obeying its speed
limits (a start the site's walls shut in is refused by coplan, naming them, and the flights
start from another arena corner: see `run_seed`). No survey and no mapping: the planner sees the true geometry (the perception side of
issue 34 is not done), so this measures planning and flight only.

    python -m coplan_mujoco.study --coplan target/release/coplan --seeds 0-9 --speeds 1.0,2.0 \\
        --out DIR

prints one JSON line per flight and a Markdown table (docs/mujoco.md).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys

from . import flight, mission, report
from .path import read_path
from .sites import make_site
from .survey import survey
from .world import build_world


def _plan(coplan, scene_path, truth_path, route):
    args = [coplan, "navigate", "--scene", scene_path, "--truth", truth_path]
    for t in route:
        args += ["--to", t]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        return None, r.stderr.strip()
    return json.loads(r.stdout), None


def _surveyed_plan(coplan, seed, scene, scene_path, truth, out, route, opts):
    """Survey the site, build its map, and plan `route` (true ids) on the map with the truth
    carried over (``mission.carry_answers``): (plan or None, info dict with the map's summary,
    the survey's, and an "error" naming what is missing when there is no plan)."""
    world = build_world(scene, truth, scene_path, "truth")
    frames = os.path.join(out, f"site-{seed}-survey")
    if os.path.isfile(os.path.join(frames, "survey.json")):
        shutil.rmtree(frames)  # this study's own frames from an earlier run
    sv = survey(coplan, scene_path, world, frames, 1.0, 1.0, opts["frame_dt"], opts["width"],
                opts["height_px"], opts["errors"], seed)
    info = {"survey": {k: sv[k] for k in ("frames", "contacts", "flight_time")}}
    map_path = os.path.join(out, f"site-{seed}-map.json")
    err = mission.build_map(coplan, scene, frames, map_path, opts["errors"])
    if err:
        return None, {**info, "error": err}
    with open(map_path, encoding="utf-8") as f:
        built = json.load(f)["objects"]
    matches, info["map"] = mission.evaluate(coplan, map_path, scene_path)
    missing = [t for t in route if t != "start" and t not in matches]
    if missing:
        return None, {**info, "error": f"missing from the map: {', '.join(missing)}"}
    carried = mission.carry_answers({"passable": truth}, scene["objects"], built, matches)
    carried_path = os.path.join(out, f"site-{seed}-map-truth.json")
    with open(carried_path, "w", encoding="utf-8") as f:
        json.dump(carried["passable"], f)
    plan, err = _plan(coplan, map_path, carried_path,
                      [t if t == "start" else matches[t][0] for t in route])
    if plan is None:
        return None, {**info, "error": err}
    to_true = {bid: tid for tid, (bid, _) in matches.items()}
    for leg in plan["legs"]:  # the report names the true objects the legs go to
        to = leg.get("to")
        if isinstance(to, dict) and isinstance(to.get("object"), str):
            leg["to"] = {**to, "object": to_true.get(to["object"], to["object"])}
    return plan, info


def run_seed(coplan, seed, speeds, out, opts=None):
    """The flights of one seed: a list of result rows (dicts). With `opts` (the survey's
    settings) the plan is made on the map built from a survey instead of the true scene."""
    site = make_site(seed, frames=1)
    scene = site["truth"]
    uncertain = [o["id"] for o in scene["objects"] if 0.0 < o["passable"] < 1.0]
    truth = {oid: seed % 2 == 0 for oid in uncertain}
    box = next(o["id"] for o in scene["objects"] if o["label"].endswith("box"))
    person = next(o["id"] for o in scene["objects"] if o["label"] == "person")
    scene_path = os.path.join(out, f"site-{seed}.json")
    truth_path = os.path.join(out, f"site-{seed}-truth.json")
    with open(truth_path, "w", encoding="utf-8") as f:
        json.dump(truth, f)
    # The generator's start (0.5, 0.5) can lie in a corner room its walls close; coplan then
    # refuses (exit 3, naming the walls). That refusal is a row; the flights then start from
    # the first other arena corner, 0.5 m in, from which coplan plans the mission.
    (x0, y0), (x1, y1) = scene["arena"]["min"], scene["arena"]["max"]
    starts = [scene["robot"]["start"], [x1 - 0.5, y0 + 0.5], [x0 + 0.5, y1 - 0.5],
              [x1 - 0.5, y1 - 0.5]]
    rows, plan = [], None
    for start in starts:
        scene["robot"]["start"] = start
        with open(scene_path, "w", encoding="utf-8") as f:
            json.dump(scene, f)
        plan, err = _plan(coplan, scene_path, truth_path, [box, person, "start"])
        if plan is not None:
            break
        rows.append({"seed": seed, "start": start, "error": err})
    if plan is None:
        return rows
    world = build_world(scene, truth, scene_path, truth_path)
    info = {}
    if opts is not None:
        plan, info = _surveyed_plan(coplan, seed, scene, scene_path, truth, out,
                                    [box, person, "start"], opts)
        if plan is None:
            rows.append({"seed": seed, "start": scene["robot"]["start"], **info})
            return rows
    for v in speeds:
        legs = read_path(plan, "plan")
        flown = flight.fly(world, legs, v, 1.0, 1.0)
        rep = report.build(world, legs, flown, v, 1.0, scene_path)
        with open(os.path.join(out, f"site-{seed}-{v}.json"), "w", encoding="utf-8") as f:
            json.dump(rep, f, indent=1)
        mp = rep["min_planar_clearance"] or {}
        rows.append({"seed": seed, "start": scene["robot"]["start"], "speed": v,
                     "passable": truth,
                     "reached": sum(1 for lg in rep["legs"] if lg["reached"]),
                     "legs": len(rep["legs"]), "goals_inside": rep["goals_inside_objects"],
                     "contacts": rep["contacts"]["count"],
                     "by_object": rep["contacts"]["by_object"],
                     "min_planar": mp.get("planar"), "nearest": mp.get("object"),
                     "guarantee": mp.get("planner_guarantee"),
                     "track_max": rep["tracking_error"]["max"],
                     "flight_time": rep["flight_time"], **info})
    return rows


def _seeds(text):
    if "-" in text:
        a, b = text.split("-", 1)
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def _map_cells(r):
    m = r.get("map")
    if not m:
        return " | | |"
    found = len(m["objects"]) - len(m["missing"])
    return f" {found} / {len(m['objects'])} | {len(m['spurious'])} | {m['mean_iou']} |"


def _table(rows, surveyed):
    head = ("| seed | start | uncertain passable | cruise | legs reached | goals inside | contacts "
            "| min planar clearance | tracking max | flight time |")
    print(head + (" map found | spurious | map IoU |" if surveyed else ""))
    print("| --- " * (10 + 3 * surveyed) + "|")
    for r in rows:
        start = f"({r['start'][0]:g}, {r['start'][1]:g})"
        cells = _map_cells(r) if surveyed else ""
        if "error" in r:
            print(f"| {r['seed']} | {start} | | | refused: {r['error']} | | | | | |{cells}")
            continue
        print(f"| {r['seed']} | {start} | {'yes' if all(r['passable'].values()) else 'no'} "
              f"| {r['speed']} m/s | {r['reached']} / {r['legs']} | {r['goals_inside']} "
              f"| {r['contacts']} | {r['min_planar']} m ({r['nearest']}) | {r['track_max']} m "
              f"| {r['flight_time']} s |{cells}")


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m coplan_mujoco.study")
    p.add_argument("--coplan", required=True, help="the coplan binary")
    p.add_argument("--seeds", default="0-9")
    p.add_argument("--speeds", default="1.0,2.0")
    p.add_argument("--out", required=True, help="folder for scenes, truths and reports")
    p.add_argument("--survey", choices=["ideal", "errors"],
                   help="plan on the map built from a survey flight (ideal sensors, or issue 33's "
                        "realistic errors) instead of on the true scene")
    p.add_argument("--frame-dt", type=float, default=1.0)
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height-px", type=int, default=480)
    a = p.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    speeds = [float(s) for s in a.speeds.split(",")]
    opts = None if a.survey is None else {"errors": a.survey == "errors", "frame_dt": a.frame_dt,
                                          "width": a.width, "height_px": a.height_px}
    rows = []
    for seed in _seeds(a.seeds):
        for row in run_seed(a.coplan, seed, speeds, a.out, opts):
            print(json.dumps(row), flush=True)
            rows.append(row)
    _table(rows, opts is not None)
    flights = [r for r in rows if "error" not in r]
    bad = [r for r in flights if r["contacts"] or r["goals_inside"] or r["reached"] != r["legs"]]
    seeds_flown = {r["seed"] for r in flights}
    bad += [s for s in _seeds(a.seeds) if s not in seeds_flown]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
