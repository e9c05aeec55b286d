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
import subprocess
import sys

from . import flight, report
from .path import read_path
from .sites import make_site
from .world import build_world


def _plan(coplan, scene_path, truth_path, route):
    args = [coplan, "navigate", "--scene", scene_path, "--truth", truth_path]
    for t in route:
        args += ["--to", t]
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        return None, r.stderr.strip()
    return json.loads(r.stdout), None


def run_seed(coplan, seed, speeds, out):
    """The flights of one seed: a list of result rows (dicts)."""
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
                     "flight_time": rep["flight_time"]})
    return rows


def _seeds(text):
    if "-" in text:
        a, b = text.split("-", 1)
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m coplan_mujoco.study")
    p.add_argument("--coplan", required=True, help="the coplan binary")
    p.add_argument("--seeds", default="0-9")
    p.add_argument("--speeds", default="1.0,2.0")
    p.add_argument("--out", required=True, help="folder for scenes, truths and reports")
    a = p.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    speeds = [float(s) for s in a.speeds.split(",")]
    rows = []
    for seed in _seeds(a.seeds):
        for row in run_seed(a.coplan, seed, speeds, a.out):
            print(json.dumps(row), flush=True)
            rows.append(row)
    print("| seed | start | uncertain passable | cruise | legs reached | goals inside | contacts "
          "| min planar clearance | tracking max | flight time |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        start = f"({r['start'][0]:g}, {r['start'][1]:g})"
        if "error" in r:
            print(f"| {r['seed']} | {start} | | | refused: {r['error']} | | | | | |")
            continue
        print(f"| {r['seed']} | {start} | {'yes' if all(r['passable'].values()) else 'no'} "
              f"| {r['speed']} m/s | {r['reached']} / {r['legs']} | {r['goals_inside']} "
              f"| {r['contacts']} | {r['min_planar']} m ({r['nearest']}) | {r['track_max']} m "
              f"| {r['flight_time']} s |")
    flights = [r for r in rows if "error" not in r]
    bad = [r for r in flights if r["contacts"] or r["goals_inside"] or r["reached"] != r["legs"]]
    seeds_flown = {r["seed"] for r in flights}
    bad += [s for s in _seeds(a.seeds) if s not in seeds_flown]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
