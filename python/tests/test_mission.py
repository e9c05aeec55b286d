"""The mission's bookkeeping: the operator's answers carried over to the map's objects, the
survey's viewpoints, the masks' run-length encoding (no MuJoCo needed for these)."""

import unittest

from coplan_mujoco import flight, mission, survey
from coplan_mujoco.world import build_world

from .helpers import corridor_scene


def obj(oid, lo, hi, passable=0.0, label="box"):
    return {"id": oid, "label": label, "min": list(lo), "max": list(hi), "passable": passable}


class CarriedAnswers(unittest.TestCase):
    def setUp(self):
        self.true = [obj("net", (3, 0), (3.2, 3), 0.5, "net"), obj("box", (5, 1), (5.5, 1.5)),
                     obj("smoke", (1, 1), (2, 2), 0.7, "smoke")]
        self.built = [obj("net-0", (3, 0), (3.2, 3), 0.5, "net"),
                      obj("box-0", (5, 1), (5.5, 1.5), 0.3),
                      obj("smoke-0", (1, 1), (2, 2), 0.7, "smoke"),
                      obj("net-1", (8, 0), (8.2, 1), 0.5, "net")]
        # What `coplan map eval` matches here (tests/map.rs checks the matching itself).
        self.m = {"net": ("net-0", 1.0), "box": ("box-0", 1.0), "smoke": ("smoke-0", 1.0)}

    def test_yes_only_where_the_true_object_is_passable(self):
        a = mission.carry_answers({"passable": {"net": True}, "targets": {"the box": "box"}},
                                  self.true, self.built, self.m)
        self.assertIs(a["passable"]["net-0"], True)
        # A box the map thinks may be passable is a box: no.
        self.assertIs(a["passable"]["box-0"], False)
        # A phantom net nobody knows of: no.
        self.assertIs(a["passable"]["net-1"], False)
        # An uncertain true object the truth does not mention: the operator does not know.
        self.assertNotIn("smoke-0", a["passable"])
        self.assertEqual(a["targets"], {"the box": "box-0"})

    def test_a_target_missing_from_the_map_cannot_be_named(self):
        a = mission.carry_answers({"targets": {"the person": "person"}}, self.true, self.built,
                                  self.m)
        self.assertEqual(a["targets"], {})


class Viewpoints(unittest.TestCase):
    def test_clear_of_every_object_and_inside_the_arena(self):
        w = build_world(corridor_scene(), None)
        pts = survey.viewpoints(w)
        self.assertTrue(pts)
        keep = w.radius + w.margin + survey.VIEW_CLEARANCE
        for p in pts:
            self.assertTrue(w.arena_min[0] < p[0] < w.arena_max[0])
            self.assertTrue(w.arena_min[1] < p[1] < w.arena_max[1])
            for t in w.things:
                self.assertGreaterEqual(flight.rect_distance(p, t.min, t.max), keep)
        # The first is the one nearest the start.
        d = [((p[0] - w.start[0]) ** 2 + (p[1] - w.start[1]) ** 2) for p in pts]
        self.assertEqual(d[0], min(d))


class RunLengths(unittest.TestCase):
    def test_coco_rle_decodes_back_to_the_mask(self):
        import numpy as np

        from coplan_mujoco.sites import rle

        rng = np.random.default_rng(5)
        for shape in [(4, 6), (7, 3), (1, 1)]:
            for _ in range(20):
                m = rng.random(shape) < 0.4
                enc = rle(m)
                self.assertEqual(enc["size"], list(shape))
                flat, v = [], False
                for c in enc["counts"]:
                    flat += [v] * c
                    v = not v
                back = np.array(flat, bool).reshape(shape[::-1]).T
                self.assertTrue((back == m).all())


if __name__ == "__main__":
    unittest.main()
