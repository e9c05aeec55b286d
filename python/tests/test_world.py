"""The MJCF export: geoms named by object id, collision from the truth file, heights, shapes."""

import json
import os
import subprocess
import sys
import tempfile
import unittest

import mujoco
import numpy as np

from coplan_mujoco import InputError, quadrotor
from coplan_mujoco.world import KIND_HEIGHTS, build_world, load_world, mjcf
from tests.helpers import ROOT, corridor_scene, example


def model_of(world):
    return mujoco.MjModel.from_xml_string(mjcf(world))


class ExportTest(unittest.TestCase):
    def test_doorways_geoms_collide_as_the_truth_says(self):
        w = load_world(example("scenes/doorways.json"), example("truth/doorways.json"))
        m = model_of(w)
        with open(example("scenes/doorways.json"), encoding="utf-8") as f:
            scene = json.load(f)
        for o in scene["objects"]:
            g = m.geom(o["id"])  # every object is one geom named by its id
            self.assertEqual(g.name, o["id"])
        # smoke: truth true -> renders, never collides; net and fire: false -> collide.
        self.assertEqual((m.geom("smoke").contype[0], m.geom("smoke").conaffinity[0]), (0, 0))
        for oid in ("net", "fire", "wall-1a", "rubble", "person"):
            self.assertEqual(m.geom(oid).contype[0], 1, oid)
        # smoke has no height in the scene: its kind's height; the walls keep theirs.
        self.assertAlmostEqual(m.geom("smoke").size[2] * 2, KIND_HEIGHTS["smoke"])
        self.assertAlmostEqual(m.geom("wall-1a").size[2] * 2, 3.0)
        # the footprint is the scene's
        np.testing.assert_allclose(m.geom("rubble").pos[:2], [6.1, 2.9])
        np.testing.assert_allclose(m.geom("rubble").size[:2], [0.5, 0.5])

    def test_an_unmentioned_uncertain_object_collides(self):
        w = build_world(corridor_scene(), {})
        self.assertTrue(w.thing("net").collides)
        w = build_world(corridor_scene(), {"net": True})
        self.assertFalse(w.thing("net").collides)

    def test_person_is_a_capsule_standing_or_lying(self):
        standing = {"id": "p1", "label": "person", "min": [1.0, 0.5], "max": [1.5, 1.0],
                    "passable": 0.0}
        lying = {"id": "p2", "label": "injured person", "min": [1.0, 2.0], "max": [2.6, 2.6],
                 "height": 0.3, "passable": 0.0}
        m = model_of(build_world(corridor_scene([standing, lying]), None))
        self.assertEqual(m.geom("p1").type[0], mujoco.mjtGeom.mjGEOM_CAPSULE)
        self.assertEqual(m.geom("p2").type[0], mujoco.mjtGeom.mjGEOM_CAPSULE)
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        # standing: axis vertical, top at the kind's height
        self.assertAlmostEqual(d.geom("p1").xmat.reshape(3, 3)[2, 2], 1.0)
        top = d.geom("p1").xpos[2] + m.geom("p1").size[1] + m.geom("p1").size[0]
        self.assertAlmostEqual(top, KIND_HEIGHTS["person"], places=6)
        # lying: axis along x (the footprint's long side), 0.3 m high
        self.assertAlmostEqual(abs(d.geom("p2").xmat.reshape(3, 3)[0, 2]), 1.0, places=6)
        self.assertAlmostEqual(d.geom("p2").xpos[2] + m.geom("p2").size[0], 0.3)

    def test_segmentation_maps_back_to_object_ids(self):
        os.environ.setdefault("MUJOCO_GL", "egl")
        w = load_world(example("scenes/doorways.json"), example("truth/doorways.json"))
        xml = mjcf(w, '    <camera name="top" pos="6 3 14" xyaxes="1 0 0 0 1 0" fovy="40"/>')
        m = mujoco.MjModel.from_xml_string(xml)
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        r = mujoco.Renderer(m, 240, 320)
        r.enable_segmentation_rendering()
        r.update_scene(d, "top")
        seg = r.render()
        r.close()
        ids = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, int(g))
               for g, t in zip(seg[..., 0].ravel(), seg[..., 1].ravel())
               if t == mujoco.mjtObj.mjOBJ_GEOM}
        # every object seen from above is there by its id, passable smoke included
        for oid in ("smoke", "net", "rubble", "wall-2b", "person", "floor"):
            self.assertIn(oid, ids)

    def test_bad_input_names_the_field(self):
        with self.assertRaisesRegex(InputError, "unknown object 'nett'"):
            build_world(corridor_scene(), {"nett": True})
        with self.assertRaisesRegex(InputError, "'net' must be true or false"):
            build_world(corridor_scene(), {"net": "yes"})
        bad = corridor_scene()
        bad["objects"][0]["min"] = [3.5, 0.0]
        with self.assertRaisesRegex(InputError, r"objects\[0\] \(net\): min must not exceed max"):
            build_world(bad, None)
        bad = corridor_scene()
        del bad["objects"][1]["passable"]
        with self.assertRaisesRegex(InputError, r"objects\[1\]: missing field 'passable'"):
            build_world(bad, None)

    def test_command_line_export_and_errors(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "site.xml")
            env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python"))
            r = subprocess.run([sys.executable, "-m", "coplan_mujoco", "export", "--scene",
                                example("scenes/paper-arena.json"), "--truth",
                                example("truth/paper-arena.json"), "--out", out],
                               env=env, capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            m = mujoco.MjModel.from_xml_path(out)
            self.assertEqual(m.nu, 4)  # the drone's four rotors
            self.assertAlmostEqual(m.body("drone").mass[0], quadrotor.PARAMS["mass_kg"])
            r = subprocess.run([sys.executable, "-m", "coplan_mujoco", "export", "--scene",
                                example("scenes/paper-arena.json"), "--truth",
                                example("truth/doorways.json"), "--out", out],
                               env=env, capture_output=True, text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("unknown object 'smoke'", r.stderr)
            self.assertNotIn("Traceback", r.stderr)



class KindHeightsTest(unittest.TestCase):
    def test_the_world_uses_the_planners_heights(self):
        # The planner decides "over or beside" from crates/core/src/approach.rs's table; the
        # world must build its geoms from the same numbers.
        import re
        from coplan_mujoco import world
        with open(os.path.join(ROOT, "crates/core/src/approach.rs"), encoding="utf-8") as f:
            src = f.read()
        table = src[src.index("pub const KIND_HEIGHTS"):]
        table = table[: table.index("];")]
        rust = {k: float(v) for k, v in re.findall(r'\("([a-z]+)", ([0-9.]+)\)', table)}
        self.assertEqual(rust, world.KIND_HEIGHTS)
        unknown = re.search(r"pub const UNKNOWN_HEIGHT: f64 = ([0-9.]+);", src).group(1)
        self.assertEqual(float(unknown), world.UNKNOWN_HEIGHT)


if __name__ == "__main__":
    unittest.main()
