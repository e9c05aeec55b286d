"""The whole loop in MuJoCo: survey, map, plan with the operator, fly, report.

1. **Survey** (``survey.py``): the quadrotor flies a loop of viewpoints planned by coplan on the
   floor plan (uncertain objects blocked) and writes RGB-D frames with detections.
2. **Map**: ``coplan map build`` fuses them into the scene the planner uses (poses trusted with
   ideal sensors, estimated with errors on); the robot's radius, safety margin and grid come
   from the floor plan, since they are the vehicle's, not perceived.
3. **Plan**: ``coplan plan --answers`` on the built map, the instruction given. The scripted
   operator knows the site as the truth file says, in terms of the true objects; each map
   object is matched to a true object by ``coplan map eval`` (perception's ``eval.rs``: one to
   one, best footprint IoU first, at least 0.1), and the answers are carried
   over: the target is the map object matched to the true target, an uncertain map object is
   passable only when its true object is passable, and one that matches nothing (a phantom)
   is answered "no". A true target with no map object cannot be named: the dialogue then ends
   without a plan, and the report says which object is missing from the map.
4. **Fly**: the plan's legs on the **true** world (``flight.fly``), obeying its speed limits.
   With ``--ros`` the flight goes over ROS 2 instead (``fly_over_ros``): the MuJoCo world as
   the node ``/coplan/sim``, ``coplan ros planner`` on the built map, and a scripted rclpy
   operator (``operator.py``) that gives the instruction and answers the planner's questions
   as the scripted operator of step 3 did; the world's own report is the flight's.
5. **Report**: ``report.build``'s flight report (targets reached, contacts, clearances, tracking
   error, flight time) with the survey's summary, the map's match against the truth (IoU per
   object, missing and spurious ones) and the questions asked; JSON and a top-down SVG.

    python -m coplan_mujoco mission --scene S.json --answers A.json --out DIR "instruction"
"""

import json
import os
import subprocess
import sys

from . import InputError, flight, report
from .path import read_path
from .survey import survey
from .world import build_world, load_json

def evaluate(coplan, built_path, truth_path):
    """``coplan map eval`` of the built map against the true scene (perception's ``eval.rs``:
    one to one, best footprint IoU first, at least 0.1): (true id -> (map id, IoU) for the
    objects found, the map's summary for the report)."""
    text, err = _run([coplan, "map", "eval", built_path, truth_path], "coplan map eval")
    if err:
        raise InputError(err)
    e = json.loads(text)
    matches = {m["truth"]: (m["built"], m["iou"]) for m in e["matches"] if m["built"]}
    summary = {"objects": {m["truth"]: {"map_object": m["built"], "iou": round(m["iou"], 3)}
                           for m in e["matches"]},
               "missing": sorted(e["missed"]), "spurious": sorted(e["spurious"]),
               "mean_iou": round(e["mean_iou"], 3)}
    return matches, summary


def carry_answers(answers, true_objects, built_objects, matches):
    """The scripted operator's answers (a ``plan --answers`` document about true ids) about the
    built map's objects (see the module doc)."""
    to_built = {tid: bid for tid, (bid, _) in matches.items()}
    to_true = {bid: tid for tid, bid in to_built.items()}
    prior = {o["id"]: o.get("passable", 0.0) for o in true_objects}
    truth = answers.get("passable", {})
    passable = {}
    for b in built_objects:
        if not 0.0 < b.get("passable", 0.0) < 1.0:
            continue
        tid = to_true.get(b["id"])
        if tid is None:
            passable[b["id"]] = False  # nothing there the operator knows of: no
        elif tid in truth:
            passable[b["id"]] = bool(truth[tid])
        elif prior[tid] in (0.0, 1.0):
            passable[b["id"]] = prior[tid] == 1.0
    out = {"passable": passable}
    for key in ("items", "targets"):
        out[key] = {k: to_built[v] for k, v in answers.get(key, {}).items() if v in to_built}
    return out


def _run(args, what):
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        msg = (r.stderr.strip().splitlines() or ["no message"])[-1]
        return None, f"{what} exited {r.returncode}: {msg}"
    return r.stdout, None


def build_map(coplan, scene, frames, out_path, errors):
    (x0, y0), (x1, y1) = scene["arena"]["min"], scene["arena"]["max"]
    sx, sy = scene["robot"]["start"]
    args = [coplan, "map", "build", "--frames", frames, "--out", out_path,
            f"--arena={x0},{y0},{x1},{y1}", f"--start={sx},{sy}",
            f"--radius={scene['robot']['radius']}",
            f"--safety-margin={scene.get('safety_margin', 0.0)}",
            f"--resolution={scene.get('resolution', 0.1)}",
            "--poses", "estimated" if errors else "trusted"]
    _, err = _run(args, "coplan map build")
    return err


def fly_over_ros(coplan, scene_path, answers_path, map_path, plan, instruction, out, speed,
                 height, rep):
    """Step 4 over ROS 2: the MuJoCo world as the node ``/coplan/sim`` (the true world),
    ``coplan ros planner`` on the built map, and the scripted operator (``operator.py``)
    answering the planner's questions as the dialogue of ``plan`` did. Returns (the world's
    flight report, or None, and an error)."""
    from . import operator

    table = None if plan is None else {}
    turns = (plan or {}).get("transcript", [])[1:]
    for q, a in zip(turns, turns[1:]):
        if q.get("speaker") == "robot" and a.get("speaker") == "human":
            table[q["text"]] = a["text"]
    report_path = os.path.join(out, "flight-report.json")
    logs = {n: open(os.path.join(out, f"{n}.log"), "w", encoding="utf-8")
            for n in ("world", "planner")}
    world = subprocess.Popen(
        [sys.executable, "-m", "coplan_mujoco", "rosnode", "--scene", scene_path, "--truth",
         answers_path, "--speed", str(speed), "--height", str(height), "--exit-when-done",
         "--duration", "300", "--report", report_path, "--plot", os.path.join(out, "flight.svg")],
        stdout=logs["world"], stderr=subprocess.STDOUT)
    planner = subprocess.Popen([coplan, "ros", "planner", "--scene", map_path],
                               stdout=logs["planner"], stderr=subprocess.STDOUT)
    try:
        seen = operator.run(instruction, table)
        rep["ros"] = {"questions": seen["questions"], "answers": seen["answers"],
                      "events": seen["events"]}
        if not seen["done"]:
            world.terminate()
        world.wait(timeout=60)
    finally:
        for p in (world, planner):
            if p.poll() is None:
                p.terminate()
                p.wait(timeout=10)
        for f in logs.values():
            f.close()
    if not seen["done"]:
        return None, (f"the ROS mission did not complete (planner events: {seen['events']}; "
                      f"logs in {out})")
    return load_json(report_path, "the MuJoCo world's report"), None


def run(coplan, scene_path, answers_path, instruction, out, errors=False, speed=1.0,
        height=1.0, survey_speed=1.0, frame_dt=1.0, width=640, height_px=480, noise_seed=0,
        ros=False, terminal=False):
    """The whole mission; returns (report dict, ok). With `ros`, the flight is flown over
    ROS 2 (``fly_over_ros``) instead of by the offline follower; with `terminal` too, the
    person at the terminal is the operator (the answers file then says only what is really
    passable, for the world)."""
    scene = load_json(scene_path, "scene")
    answers = load_json(answers_path, "answers file")
    if not isinstance(answers, dict):
        raise InputError(f"answers file {answers_path}: expected a JSON object")
    world = build_world(scene, answers, f"scene {scene_path}", f"answers file {answers_path}")
    os.makedirs(out, exist_ok=True)
    frames = os.path.join(out, "frames")
    rep = {"instruction": instruction, "scene": scene_path, "errors": errors}
    rep["survey"] = survey(coplan, scene_path, world, frames, survey_speed, height, frame_dt,
                           width, height_px, errors, noise_seed)
    map_path = os.path.join(out, "map.json")
    err = build_map(coplan, scene, frames, map_path, errors)
    if err:
        rep["failure"] = err
        return rep, False
    built = load_json(map_path, "built map")["objects"]
    matches, rep["map"] = evaluate(coplan, map_path, scene_path)
    carried = carry_answers(answers, scene["objects"], built, matches)
    carried_path = os.path.join(out, "operator-answers.json")
    with open(carried_path, "w", encoding="utf-8") as f:
        json.dump(carried, f, indent=1)
    if terminal:
        plan = None  # the person answers over ROS; nothing to script
    else:
        text, err = _run([coplan, "plan", "--scene", map_path, "--answers", carried_path,
                          "--json", instruction], "coplan plan")
        if err:
            rep["failure"] = err
            return rep, False
        plan = json.loads(text)
        with open(os.path.join(out, "plan.json"), "w", encoding="utf-8") as f:
            f.write(text)
    transcript = (plan or {}).get("transcript", [])
    rep["questions"] = [t["text"] for t in transcript if t.get("speaker") == "robot"]
    rep["answers"] = [t["text"] for t in transcript[1:] if t.get("speaker") == "human"]
    if ros:
        rep["flight"], err = fly_over_ros(coplan, scene_path, answers_path, map_path, plan,
                                          instruction, out, speed, height, rep)
        if err:
            rep["failure"] = err
            return rep, False
    else:
        legs = read_path(plan, "plan")
        to_true = {bid: tid for tid, (bid, _) in matches.items()}
        for leg in legs:  # the report names the true objects the legs go to
            leg.to = to_true.get(leg.to, leg.to)
        flown = flight.fly(world, legs, speed, height)
        rep["flight"] = report.build(world, legs, flown, speed, height, scene_path)
        with open(os.path.join(out, "flight.svg"), "w", encoding="utf-8") as f:
            f.write(report.svg(world, legs, flown, rep["flight"]))
    fl = rep["flight"]
    ok = fl["all_reached"] and fl["contacts"]["count"] == 0 and fl["goals_inside_objects"] == 0
    return rep, ok


def summary(rep):
    """The report in a few lines, for the terminal."""
    s = rep["survey"]
    lines = [f"survey: {len(s['viewpoints'])} viewpoints ({len(s['skipped'])} skipped), "
             f"{s['frames']} frames, {s['contacts']} contacts, {s['flight_time']} s"]
    if "map" in rep:
        m = rep["map"]
        lines.append(f"map: {len(m['objects']) - len(m['missing'])}/{len(m['objects'])} objects "
                     f"found, mean IoU {m['mean_iou']}, missing {m['missing'] or 'none'}, "
                     f"spurious {m['spurious'] or 'none'}")
    said = rep.get("ros", rep)  # over ROS: what was asked and answered there
    for q, a in zip(said.get("questions", []), said.get("answers", [])):
        lines.append(f"robot: {q}\n  operator: {a}")
    if "failure" in rep:
        lines.append(f"no flight: {rep['failure']}")
        return "\n".join(lines)
    if "ros" in rep:
        lines.append(f"flown over ROS 2: {len(rep['ros']['questions'])} questions asked by "
                     f"coplan ros planner, events {', '.join(rep['ros']['events'])}")
    f = rep["flight"]
    for leg in f["legs"]:
        lines.append(f"leg to {leg['to']}: {'reached' if leg['reached'] else 'MISSED'}"
                     f" (closest {leg['closest']} m){' GOAL INSIDE ' + ','.join(leg['goal_inside']) if leg['goal_inside'] else ''}")
    mc = f["min_planar_clearance"] or {}
    lines.append(f"contacts: {f['contacts']['count']} {f['contacts']['by_object'] or ''}; "
                 f"min planar clearance {mc.get('planar')} m ({mc.get('object')}); tracking "
                 f"error mean {f['tracking_error']['mean']} max {f['tracking_error']['max']} m; "
                 f"flight {f['flight_time']} s")
    return "\n".join(lines)
