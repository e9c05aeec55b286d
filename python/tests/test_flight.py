"""The quadrotor and the flight report: hover, tracking, and contacts that are real."""

import json
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

from coplan_mujoco import flight, report
from coplan_mujoco.path import Reference, read_path
from coplan_mujoco.world import build_world
from tests.helpers import ROOT, corridor_scene

# Straight through the net (x = 2.9 .. 3.1), at flight height, 1.5 m from the sides.
THROUGH_NET = {"waypoints": [[1.0, 1.5], [5.0, 1.5]]}


def fly(world, path, speed=1.0):
    legs = read_path(path)
    flown = flight.fly(world, legs, speed, 1.0, 1.0, settle=4.0)
    return report.build(world, legs, flown, speed, 1.0, "corridor"), flown


class FlightTest(unittest.TestCase):
    def test_hover_holds_position_and_height(self):
        w = build_world(corridor_scene(), None)
        rep, flown = fly(w, {"waypoints": [[1.0, 1.5], [1.0, 1.5]]})
        self.assertTrue(rep["all_reached"])
        z = [s[3] for s in flown["recorder"].samples]
        self.assertLess(max(abs(v - 1.0) for v in z), 0.02)
        self.assertEqual(rep["contacts"]["count"], 0)

    def test_c_a_path_through_a_blocked_object_makes_contact(self):
        # (c): the truth says the net is blocked, so it collides, and the report says so.
        w = build_world(corridor_scene(), {"net": False})
        rep, _ = fly(w, THROUGH_NET)
        self.assertGreater(rep["contacts"]["count"], 0)
        self.assertIn("net", rep["contacts"]["by_object"])
        first = rep["contacts"]["events"][0]
        self.assertEqual(first["object"], "net")
        # the drone (0.241 m from centre to rotor tip) meets the net's face at x = 2.9
        self.assertAlmostEqual(first["position"][0], 2.9, delta=0.05)
        self.assertGreater(first["time"], 1.0)
        self.assertFalse(rep["all_reached"])
        self.assertLessEqual(rep["clearance"][0]["surface"], 0.0)  # negative: penetration

    def test_the_same_path_through_a_passable_net_is_clear(self):
        w = build_world(corridor_scene(), {"net": True})
        rep, _ = fly(w, THROUGH_NET)
        self.assertEqual(rep["contacts"]["count"], 0, rep["contacts"])
        self.assertTrue(rep["all_reached"])
        self.assertLess(rep["tracking_error"]["max"], 0.05)  # a straight line
        # it flew through the net's volume: centre distance 0 to the (non-colliding) geom
        self.assertLess(rep["clearance"][0]["centre"], 0.0)  # negative: inside the geom

    def test_a_corner_at_cruise_and_the_report_numbers(self):
        w = build_world(corridor_scene(), {"net": True})
        path = {"legs": [{"to": {"object": "low-box"}, "waypoints": [[1.0, 1.5], [4.0, 1.5],
                                                                   [4.75, 0.55]]}]}
        rep, flown = fly(w, path)
        leg = rep["legs"][0]
        self.assertTrue(leg["reached"])
        self.assertEqual(leg["to"], "low-box")
        # flying over the 0.5 m box at 1.0 m: no contact, 0.5 m below the drone's centre
        self.assertEqual(rep["contacts"]["count"], 0)
        box = next(c for c in rep["clearance"] if c["object"] == "low-box")
        self.assertAlmostEqual(box["centre"], 0.5, delta=0.05)
        self.assertEqual(box["planar"], 0.0)
        self.assertTrue(box["target"])
        # flight time: the reference's time (length / speed plus ramps) plus settling
        ref = Reference(path["legs"][0]["waypoints"], 1.0, 1.0)
        self.assertGreaterEqual(rep["flight_time"], ref.duration - 0.01)
        self.assertLess(rep["flight_time"], ref.duration + 2.0)
        self.assertLess(rep["max_speed"], 1.2)
        errs = [s[6] for s in flown["recorder"].samples]
        self.assertAlmostEqual(rep["tracking_error"]["max"], max(errs), places=3)

    def test_command_line_fly_writes_report_and_plot(self):
        with tempfile.TemporaryDirectory() as tmp:
            scene, truth, path = (os.path.join(tmp, n) for n in ("s.json", "t.json", "p.json"))
            for f, v in ((scene, corridor_scene()), (truth, {"net": False}), (path, THROUGH_NET)):
                with open(f, "w", encoding="utf-8") as fh:
                    json.dump(v, fh)
            rep, svg = os.path.join(tmp, "r.json"), os.path.join(tmp, "r.svg")
            env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python"))
            r = subprocess.run([sys.executable, "-m", "coplan_mujoco", "fly", "--scene", scene,
                                "--truth", truth, "--path", path, "--report", rep, "--plot", svg],
                               env=env, capture_output=True, text=True)
            self.assertEqual(r.returncode, 1, r.stderr)  # contacts: exit 1
            with open(rep, encoding="utf-8") as f:
                self.assertIn("net", json.load(f)["contacts"]["by_object"])
            with open(svg, encoding="utf-8") as f:
                text = f.read()
            self.assertTrue(text.startswith("<svg") and "polyline" in text and "net" in text)
            with open(path, "w", encoding="utf-8") as fh:
                json.dump({"waypoints": [[1.0, 1.5], [1.0]]}, fh)
            r = subprocess.run([sys.executable, "-m", "coplan_mujoco", "fly", "--scene", scene,
                                "--path", path], env=env, capture_output=True, text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("waypoints[1]: expected [x, y]", r.stderr)

    def test_a_goal_inside_an_object_is_reported(self):
        # A standing person (1.75 m, a vertical capsule): a leg ending at its centre ends inside
        # it at flight height; one ending beside it does not.
        person = {"id": "person", "label": "person", "min": [1.2, 2.2], "max": [1.6, 2.6],
                  "passable": 0.0}
        w = build_world(corridor_scene([person]), None)
        rep, _ = fly(w, {"legs": [{"to": "person", "waypoints": [[0.5, 1.5], [1.4, 2.4]]},
                                  {"waypoints": [[1.4, 2.4], [0.8, 1.5]]}]})
        self.assertEqual(rep["legs"][0]["goal_inside"], ["person"])
        self.assertEqual(rep["legs"][1]["goal_inside"], [])
        self.assertEqual(rep["goals_inside_objects"], 1)
        rep, _ = fly(w, {"waypoints": [[0.5, 1.5], [0.75, 1.75]]})
        self.assertEqual(rep["goals_inside_objects"], 0)

    def test_reference_obeys_speed_limits(self):
        pts = [[0.0, 0.0], [3.0, 0.0], [3.0, 3.0]]
        ref = Reference(pts, 2.0, 1.0, [2.0, 0.5, 2.0])
        s_corner = 3.0
        self.assertAlmostEqual(ref.speed_at(s_corner), 0.5)
        self.assertAlmostEqual(ref.speed_at(0.0), 0.0)
        self.assertLessEqual(max(ref.speed_at(s) for s in np.linspace(0, 6, 200)), 2.0)


if __name__ == "__main__":
    unittest.main()
