"""Mode 2 in MuJoCo without ROS: the completion rule, the human's replay, the goal reference,
and the layout defaults against coplan's."""

import os
import re
import tempfile
import unittest

from coplan_mujoco import episode
from coplan_mujoco.rosnode import Carrot

from .helpers import ROOT

LAYOUT = {"tasks": [{"id": "a", "kind": "independent", "pos": [1, 1]},
                    {"id": "c", "kind": "cooperative", "pos": [5, 1]}]}


class CompletionRule(unittest.TestCase):
    def run_steps(self, tasks, robot, human, seconds, dt=0.01):
        out = []
        for k in range(int(round(seconds / dt))):
            out += tasks.step(k * dt, dt, robot, human)
        return out

    def test_independent_by_whoever_dwells(self):
        t = episode.Tasks(LAYOUT)
        self.assertEqual(self.run_steps(t, (1.2, 1.0), (9, 9), 0.45), [])
        done = self.run_steps(t, (1.2, 1.0), (9, 9), 0.2)
        self.assertEqual([(c["task"], c["by"]) for c in done], [("a", "robot")])

    def test_cooperative_needs_both_inside(self):
        t = episode.Tasks(LAYOUT)
        self.assertEqual(self.run_steps(t, (5.3, 1.0), (9, 9), 2.0), [])
        done = self.run_steps(t, (5.3, 1.0), (5.0, 1.4), 0.6)
        self.assertEqual([(c["task"], c["by"]) for c in done], [("c", "both")])
        self.assertFalse(t.all_done())

    def test_the_layout_defaults_are_coplans(self):
        with open(os.path.join(ROOT, "crates/sim/src/layout.rs"), encoding="utf-8") as f:
            src = f.read()
        for name in ("completion_radius", "dwell"):
            v = re.search(rf"fn default_{name}\(\) -> f64 \{{\s*([0-9.]+)", src).group(1)
            self.assertEqual(float(v), episode.DEFAULTS[name], name)


class Replay(unittest.TestCase):
    def test_linear_between_samples_and_held_after(self):
        with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
            f.write("t,robot_x,robot_y,human_x,human_y,completed\n0.0,0,0,1,1,\n1.0,0,0,3,1,\n")
        r = episode.Replay(episode.read_trajectory(f.name))
        self.assertEqual(r.at(0.5), (2.0, 1.0))
        self.assertEqual(r.at(7.0), (3.0, 1.0))
        os.unlink(f.name)

    def test_bad_rows_name_the_line(self):
        with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
            f.write("t,x,y\n0,1,1\n0,2,2\n")
        with self.assertRaisesRegex(episode.InputError, "line 3"):
            episode.read_trajectory(f.name)
        os.unlink(f.name)


class GoalReference(unittest.TestCase):
    def test_comes_to_rest_on_the_goal_within_its_limits(self):
        c = Carrot((0, 0), (3, 0), speed=1.0, accel=2.0)
        prev = (0.0, 0.0)
        for k in range(1, 600):
            p, v, a = c.at(k * 0.01)
            speed = (v[0] ** 2 + v[1] ** 2) ** 0.5
            self.assertLessEqual(speed, 1.0 + 1e-9)
            dv = ((v[0] - prev[0]) ** 2 + (v[1] - prev[1]) ** 2) ** 0.5
            self.assertLessEqual(dv, 2.0 * 0.01 + 1e-9)
            prev = v
        self.assertTrue(c.arrived(), c.p)

    def test_a_moved_goal_re_aims_without_stopping(self):
        c = Carrot((0, 0), (3, 0), speed=1.0, accel=2.0)
        for k in range(1, 150):
            c.at(k * 0.01)
        v0 = c.v.copy()
        c.retarget((3, 0.3))
        c.at(1.5)
        self.assertGreater(float((c.v * v0).sum()), 0.5)


if __name__ == "__main__":
    unittest.main()
