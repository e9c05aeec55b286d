"""Command line: ``python -m coplan_mujoco export|fly ...`` (see --help)."""

import argparse
import json
import os
import sys

from . import InputError
from .path import read_path
from .world import build_world, load_json, load_world, mjcf


def _args(argv):
    ap = argparse.ArgumentParser(prog="python -m coplan_mujoco",
                                 description="coplan scenes in MuJoCo: export a world, fly a path")
    sub = ap.add_subparsers(dest="cmd", required=True)
    ex = sub.add_parser("export", help="write a scene and its truth file as MJCF")
    ex.add_argument("--scene", required=True)
    ex.add_argument("--truth", help="truth file: which uncertain objects are really passable")
    ex.add_argument("--out", required=True, help="MJCF file to write ('-': standard output)")
    fl = sub.add_parser("fly", help="fly a coplan path with the quadrotor and report")
    fl.add_argument("--scene", required=True)
    fl.add_argument("--truth")
    fl.add_argument("--path", required=True,
                    help="coplan navigate / plan --json output, or {\"waypoints\": [...]}")
    fl.add_argument("--speed", type=float, default=1.0, help="cruise speed, m/s (1.0)")
    fl.add_argument("--height", type=float, default=1.0, help="flight height, m (1.0)")
    fl.add_argument("--accel", type=float, default=1.0,
                    help="the reference's acceleration and braking, m/s^2 (1.0)")
    fl.add_argument("--report", help="report JSON to write (default: standard output)")
    fl.add_argument("--plot", help="top-down SVG to write")
    fl.add_argument("--ignore-speed-limits", action="store_true",
                    help="fly the cruise speed even where the path carries speed_limits")
    sv = sub.add_parser("survey", help="fly a survey with a camera rig and write RGB-D frames")
    sv.add_argument("--scene", required=True, help="the floor plan (also the true geometry)")
    sv.add_argument("--truth", help="truth file: which uncertain objects are really passable")
    sv.add_argument("--out", required=True, help="frames folder to write")
    _survey_args(sv)
    mi = sub.add_parser("mission", help="survey, map, plan with a scripted operator, fly, report")
    mi.add_argument("instruction")
    mi.add_argument("--scene", required=True, help="the site: floor plan and true geometry")
    mi.add_argument("--answers", required=True,
                    help="the operator's truth, a `coplan plan --answers` file about the scene's ids")
    mi.add_argument("--out", required=True, help="folder for frames, map, plan and report")
    mi.add_argument("--speed", type=float, default=1.0, help="mission cruise speed, m/s (1.0)")
    mi.add_argument("--ros", action="store_true",
                    help="fly over ROS 2: the world as /coplan/sim, coplan ros planner on the "
                         "built map, a scripted rclpy operator (ROS_DOMAIN_ID from the "
                         "environment; RustDDS needs a non-loopback interface)")
    mi.add_argument("--operator", choices=["scripted", "terminal"], default="scripted",
                    help="who answers: the scripted operator (from --answers), or you at the "
                         "terminal (with --ros)")
    _survey_args(mi)
    rn = sub.add_parser("rosnode", help="the world as the ROS 2 node /coplan/sim")
    rn.add_argument("--scene", help="mode 1: the scene (the world's geometry)")
    rn.add_argument("--truth")
    rn.add_argument("--layout", help="mode 2: the layout (arena, obstacles, tasks)")
    rn.add_argument("--human-trajectory",
                    help="mode 2: the human's walk (coplan sim --trace CSV, or t,x,y)")
    rn.add_argument("--speed", type=float, default=1.0, help="cruise speed, m/s (1.0)")
    rn.add_argument("--height", type=float, default=1.0, help="flight height, m (1.0)")
    rn.add_argument("--accel", type=float, default=1.0, help="acceleration, m/s^2 (1.0)")
    rn.add_argument("--duration", type=float, help="stop after this many simulated seconds")
    rn.add_argument("--exit-when-done", action="store_true",
                    help="stop once the planner says mission_complete and the drone settled")
    rn.add_argument("--report", help="flight report JSON to write on exit")
    rn.add_argument("--plot", help="top-down SVG to write on exit")
    return ap.parse_args(argv)


def _survey_args(p):
    p.add_argument("--coplan", default="coplan", help="the coplan binary (coplan on PATH)")
    p.add_argument("--survey-speed", type=float, default=1.0, help="survey cruise speed (1.0)")
    p.add_argument("--height", type=float, default=1.0, help="flight height, m (1.0)")
    p.add_argument("--frame-dt", type=float, default=1.0,
                   help="seconds of flight between two renders of the rig (1.0)")
    p.add_argument("--width", type=int, default=640, help="image width, px (640)")
    p.add_argument("--height-px", type=int, default=480, help="image height, px (480)")
    p.add_argument("--errors", action="store_true",
                   help="sensor errors on (issue 33's realistic level); none by default")
    p.add_argument("--noise-seed", type=int, default=0)


def _check(a):
    for name in ("speed", "height", "accel", "survey_speed", "frame_dt"):
        v = getattr(a, name, None)
        if v is not None and not (v > 0 and v < 100):
            flag = name.replace("_", "-")
            raise InputError(f"--{flag}: must be a positive number below 100, got {v}")
    for name in ("width", "height_px"):
        v = getattr(a, name, None)
        if v is not None and not 16 <= v <= 4096:
            flag = name.replace("_", "-")
            raise InputError(f"--{flag}: must be 16 to 4096 pixels, got {v}")


def main(argv=None):
    a = _args(argv)
    try:
        _check(a)
        if a.cmd == "mission":
            return _mission(a)
        if a.cmd == "rosnode":
            return _rosnode(a)
        world = load_world(a.scene, a.truth)
        if a.cmd == "survey":
            from .survey import survey
            s = survey(a.coplan, a.scene, world, a.out, a.survey_speed, a.height, a.frame_dt,
                       a.width, a.height_px, a.errors, a.noise_seed)
            print(json.dumps({k: v for k, v in s.items() if k != "contact_events"}))
            return 0 if s["contacts"] == 0 and s["legs_reached"] == s["legs"] else 1
        if a.cmd == "export":
            from . import quadrotor
            xml = mjcf(world, quadrotor.body_xml((*world.start, 1.0)), quadrotor.actuators_xml(),
                       quadrotor.sensors_xml())
            _write(a.out, xml)
            return 0
        legs = read_path(load_json(a.path, "path"), f"path {a.path}")
        if a.ignore_speed_limits:
            for leg in legs:
                leg.speed_limits = None
        from . import flight, report
        flown = flight.fly(world, legs, a.speed, a.height, a.accel)
        rep = report.build(world, legs, flown, a.speed, a.height, a.scene)
        text = json.dumps(rep, indent=2) + "\n"
        if a.report:
            _write(a.report, text)
        else:
            sys.stdout.write(text)
        if a.plot:
            _write(a.plot, report.svg(world, legs, flown, rep))
        clean = rep["contacts"]["count"] == 0 and rep["goals_inside_objects"] == 0
        return 0 if rep["all_reached"] and clean else 1
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


def _rosnode(a):
    from . import episode, report, rosnode
    human = None
    if a.layout:
        if a.scene or not a.human_trajectory:
            raise InputError("--layout (mode 2) takes --human-trajectory and no --scene")
        layout = load_json(a.layout, "layout")
        scene = episode.layout_scene(layout, f"layout {a.layout}")
        world = build_world(scene, None, f"layout {a.layout}")
        human = (episode.Replay(episode.read_trajectory(a.human_trajectory)),
                 episode.Tasks(layout))
    elif a.scene:
        world = load_world(a.scene, a.truth)
    else:
        raise InputError("give --scene (mode 1) or --layout with --human-trajectory (mode 2)")
    fl = rosnode.run(world, a.speed, a.height, a.accel, a.duration, a.exit_when_done, human)
    flown = fl.measurements()
    if not fl.legs:
        print("coplan_mujoco rosnode: no path or goal was received", file=sys.stderr)
        return 1
    rep = report.build(world, fl.legs, flown, a.speed, a.height, a.scene or a.layout)
    if human is not None:
        hc = human[0], human[1]
        rep["human"] = {"contacts": rep["contacts"]["by_object"].get("human", 0),
                        "min_planar_clearance": round(fl.human_clearance, 3),
                        "completions": hc[1].completions, "all_done": hc[1].all_done()}
    if a.report:
        _write(a.report, json.dumps(rep, indent=2) + "\n")
    if a.plot:
        _write(a.plot, report.svg(world, fl.legs, flown, rep))
    clean = rep["contacts"]["count"] == 0 and rep["goals_inside_objects"] == 0
    return 0 if clean else 1


def _mission(a):
    from . import mission
    if a.operator == "terminal" and not a.ros:
        raise InputError("--operator terminal needs --ros (the planner node asks the terminal)")
    rep, ok = mission.run(a.coplan, a.scene, a.answers, a.instruction, a.out, a.errors, a.speed,
                          a.height, a.survey_speed, a.frame_dt, a.width, a.height_px,
                          a.noise_seed, a.ros, a.operator == "terminal")
    _write(os.path.join(a.out, "report.json"), json.dumps(rep, indent=2) + "\n")
    print(mission.summary(rep))
    return 0 if ok else 1


def _write(path, text):
    if path == "-":
        sys.stdout.write(text)
        return
    try:
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
    except OSError as e:
        raise InputError(f"cannot write {path}: {e.strerror}") from e


if __name__ == "__main__":
    sys.exit(main())
