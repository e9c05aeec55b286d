"""Shared by the tests: the repository's example files and small scenes."""

import os

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def example(p):
    return os.path.join(ROOT, "examples", p)


def corridor_scene(extra_objects=()):
    """A 6 m x 3 m arena with a tall net across the middle (x in [2.9, 3.1]) and a low box."""
    return {
        "arena": {"min": [0, 0], "max": [6, 3]},
        "resolution": 0.1,
        "robot": {"start": [0.5, 1.5], "radius": 0.25},
        "safety_margin": 0.15,
        "objects": [
            {"id": "net", "label": "net", "min": [2.9, 0.0], "max": [3.1, 3.0], "height": 2.5,
             "passable": 0.5},
            {"id": "low-box", "label": "box", "min": [4.5, 0.3], "max": [5.0, 0.8],
             "passable": 0.0},
            *extra_objects,
        ],
    }
