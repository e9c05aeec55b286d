#!/usr/bin/env python3
"""Seeds fuzz/corpus/<target>/ from the repository's examples and test fixtures, and writes
the dictionaries in fuzz/dict/. Run from the repository root: python3 fuzz/seed.py. Existing
corpus files are kept (libFuzzer names files by their SHA-1, so seeds are too)."""
import glob, hashlib, json, os, struct, wave, io, re

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
C = os.path.join(ROOT, "fuzz", "corpus")


def put(target, data):
    if isinstance(data, str):
        data = data.encode()
    d = os.path.join(C, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, hashlib.sha1(data).hexdigest()), "wb") as f:
        f.write(data)


def read(p, mode="r"):
    with open(os.path.join(ROOT, p), mode) as f:
        return f.read()


# Files.
scenes = sorted(glob.glob(os.path.join(ROOT, "examples/scenes/*.json"))) + sorted(
    glob.glob(os.path.join(ROOT, "crates/dialogue/tests/heldout/scenes/*.json")))
for p in scenes:
    put("scene", read(p))
for p in sorted(glob.glob(os.path.join(ROOT, "examples/layouts/*.json"))):
    put("layout", read(p))
traj = read("examples/trajectories/triangle-ambiguous.csv").splitlines()
put("trajectory", "\n".join(traj[:40]) + "\n")
put("trajectory", "\n".join(traj[:3] + traj[-3:]) + "\n")
trace = read("crates/server/tests/fixtures/triangle-trace.csv").splitlines()
put("trajectory", "\n".join(trace[:20]) + "\n")
for p in sorted(glob.glob(os.path.join(ROOT, "examples/frames/*/depth.png")))[:3]:
    put("depth_png", read(p, "rb"))
for p in sorted(glob.glob(os.path.join(ROOT, "examples/frames/*/mask_*.png")))[:6]:
    put("label_image", read(p, "rb"))
    put("depth_png", read(p, "rb"))
for p in sorted(glob.glob(os.path.join(ROOT, "examples/frames/*/rgb.png")))[:2]:
    put("label_image", read(p, "rb"))


def npy(descr, shape, payload, version=1):
    header = "{'descr': '%s', 'fortran_order': False, 'shape': %s, }" % (descr, shape)
    pre = 10 if version == 1 else 12
    header += " " * ((64 - (pre + len(header) + 1) % 64) % 64) + "\n"
    h = header.encode()
    size = struct.pack("<H", len(h)) if version == 1 else struct.pack("<I", len(h))
    return b"\x93NUMPY" + bytes([version, 0]) + size + h + payload


put("depth_npy", npy("<f4", "(2, 3)", struct.pack("<6f", 1.0, 2.5, 0.0, -1.0, 3.0, 0.5)))
put("depth_npy", npy("<f8", "(2, 2)", struct.pack("<4d", 1.0, 2.0, 3.0, 4.0), 2))
put("depth_npy", npy("<u2", "(3, 2)", struct.pack("<6H", 1000, 2000, 0, 65535, 5, 6), 3))
for case in json.loads(read("crates/perception/tests/fixtures/pycocotools-rle.json")):
    put("rle", json.dumps({"size": case["size"], "counts": case["counts"]}))
put("rle", json.dumps({"size": [4, 4], "counts": [5, 2, 2, 2, 5]}))
gs = json.loads(read("crates/perception/tests/fixtures/pycocotools-rle.json"))[1]
put("gsam2", json.dumps({"annotations": [{"class_name": "box", "score": [0.9],
    "segmentation": {"size": gs["size"], "counts": gs["counts"]}}],
    "img_width": gs["size"][1], "img_height": gs["size"][0]}))
put("gsam2", json.dumps({"annotations": [{"class_name": "chair", "score": 0.5,
    "segmentation": {"size": [48, 64], "counts": [100, 20, 2952]}}]}))
put("tum", "# depth maps\n1305031102.160407 depth/1305031102.160407.png\n"
    "1305031102.194330 depth/1305031102.194330.png\n")
put("tum", "# ground truth\n1305031102.1758 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\n"
    "1305031102.2158 1.3303 0.6256 1.6464 0.6579 0.6161 -0.2932 -0.3189\n")
put("scannet", "1 0 0 0.5\n0 1 0 1.5\n0 0 1 2\n0 0 0 1\n")
put("scannet", "-0.955421 0.119616 -0.269932 2.655830\n0.295248 0.388339 -0.872939 2.981598\n"
    "0.000408 -0.913720 -0.406343 1.368648\n0 0 0 1\n")
put("scannet", "-inf -inf -inf -inf\n-inf -inf -inf -inf\n-inf -inf -inf -inf\n-inf -inf -inf -inf\n")


# CDR samples: little-endian plain CDR, the 4-byte header, body aligned from its start.
class Cdr:
    def __init__(self):
        self.b = bytearray()

    def align(self, n):
        while len(self.b) % n:
            self.b.append(0)

    def u32(self, v):
        self.align(4)
        self.b += struct.pack("<I", v)

    def i32(self, v):
        self.align(4)
        self.b += struct.pack("<i", v)

    def f64(self, v):
        self.align(8)
        self.b += struct.pack("<d", v)

    def string(self, s):
        d = s.encode() + b"\0"
        self.u32(len(d))
        self.b += d

    def sample(self):
        pad = (4 - len(self.b) % 4) % 4
        return bytes([0, 1, 0, pad]) + bytes(self.b) + b"\0" * pad


def pose_stamped(c, frame, x, y, sec=1, nsec=2):
    c.i32(sec); c.u32(nsec); c.string(frame)
    for v in (x, y, 1.0, 0.0, 0.0, 0.0, 1.0):
        c.f64(v)


for frame, x, y in [("map", 1.0, 2.0), ("", 0.0, 0.0), ("odom_frame", -3.5, 7.25)]:
    c = Cdr(); pose_stamped(c, frame, x, y); put("cdr_pose_stamped", c.sample())
for s in ["", "go to the person", "yes", json.dumps({"id": "net", "passable": True})]:
    c = Cdr(); c.string(s); put("cdr_string", c.sample())
c = Cdr(); c.i32(12); c.u32(500); put("cdr_clock", c.sample())
for n in [0, 1, 3]:
    c = Cdr(); c.i32(1); c.u32(2); c.string("map"); c.u32(n)
    for k in range(n):
        pose_stamped(c, "map", float(k), float(-k))
    put("cdr_path", c.sample())


# WAV uploads.
def wav(rate, channels, width, frames):
    out = io.BytesIO()
    w = wave.open(out, "wb")
    w.setnchannels(channels); w.setsampwidth(width); w.setframerate(rate)
    w.writeframes(bytes((i * 37) % 256 for i in range(frames * channels * width)))
    w.close()
    return out.getvalue()


put("wav", wav(8000, 1, 2, 400))
put("wav", wav(16000, 2, 1, 200))
put("wav", wav(48000, 1, 3, 100))
put("wav", wav(22050, 2, 4, 50))
fl = struct.pack("<4f", 0.0, 0.5, -0.5, 1.0)
put("wav", b"RIFF" + struct.pack("<I", 36 + len(fl)) + b"WAVEfmt " + struct.pack(
    "<IHHIIHH", 16, 3, 1, 16000, 64000, 4, 32) + b"data" + struct.pack("<I", len(fl)) + fl)

for p in sorted(glob.glob(os.path.join(ROOT, "examples/truth/*.json"))):
    put("truth", read(p))
put("candidates", json.dumps({"candidates": [{"cost": 12.5, "hypothesis": []},
    {"cost": 8.0, "hypothesis": ["net"]}, {"cost": 6.0, "hypothesis": ["net", "yellow-box"]}],
    "priors": {"net": 0.5, "yellow-box": 0.2}}))
put("candidates", json.dumps({"candidates": [{"cost": 3, "hypothesis": ["a"]}], "priors": {"a": 1},
    "start": "x", "goal": "y"}))

# People.
instr = json.loads(read("crates/dialogue/tests/corpus/instructions.json"))["cases"]
instr += json.loads(read("crates/dialogue/tests/heldout/instructions.json"))["cases"]
for c in instr:
    put("instruction", c["instruction"])
answers = json.loads(read("crates/dialogue/tests/corpus/answers.json"))["cases"]
answers += json.loads(read("crates/dialogue/tests/heldout/answers.json"))["cases"]
for i, c in enumerate(answers):
    put("answer", "%s\n%d" % (c["answer"], i % 31))
    put("safety", "%s\n%s\n%d" % (c["answer"], ["yes", "no", "that's right, yes", ""][i % 4], i % 3))

# Route bodies: the first byte picks the route (checks/http.rs ROUTES).
bodies = [
    (0, read("examples/scenes/doorways.json")),
    (1, json.dumps({"from": "start", "to": "person"})),
    (2, json.dumps({"instruction": "Go to the person", "strategy": "proposed", "query_cost": 10})),
    (2, json.dumps({"instruction": "fly to the net", "spoken": True, "exact_limit": 4})),
    (3, json.dumps({"text": "yes", "question_id": 1})),
    (4, json.dumps({"layout": "triangle", "human": "pattern", "policy": "proposed", "seed": 3})),
    (4, json.dumps({"layout": "line", "human": "omniscient", "policy": "baseline",
                    "alpha": 0.5, "ask": {"question_cost": 1.0, "answers": "simulated"}})),
    (5, json.dumps({"target": "A"})),
    (5, json.dumps({"point": [1.0, 2.0]})),
    (6, json.dumps({"text": "the left one", "question_id": 1})),
    (6, json.dumps({"task": "B", "question_id": 0})),
    (7, json.dumps({"text": "hello"})),
]
for r, b in bodies:
    put("http", bytes([r]) + b.encode())

# RustDDS's decoder: the cdr_* corpora, each sample after the byte that picks its type
# (checks/cdr_rustdds.rs).
for k, t in enumerate(["cdr_pose_stamped", "cdr_string", "cdr_clock", "cdr_path"]):
    for p in sorted(glob.glob(os.path.join(C, t, "*"))):
        put("cdr_rustdds", bytes([k]) + read(p, "rb"))

# ROS 2 parameter files and `plan --record` recordings.
params = read("examples/ros/params.yaml")
put("params_yaml", params)
put("params_yaml", read("ros/coplan/config/params.yaml"))
put("params_yaml", "/coplan/planner:\n  ros__parameters:\n    topics: {goal: {name: /g, depth: 1}}\n    "
    "query_cost: 10.0\n    flags: [1, 2]\nother:\n  ros__parameters: {x: y}\n")
put("params_yaml", "planner:\n  ros__parameters:\n    a: &v 1\n    b: *v\n    c: !tag 3\n    d: ~\n")
rec = read("crates/server/tests/fixtures/paper-mission.jsonl")
lines = rec.splitlines()
put("replay", rec)
put("replay", "\n".join(lines[:4]) + "\n")
put("replay", rec + rec)
put("replay", "\n".join(l for l in lines if '"turn"' in l) + "\n")

# Dictionaries.
D = os.path.join(ROOT, "fuzz", "dict")
os.makedirs(D, exist_ok=True)


def keys(o, out):
    if isinstance(o, dict):
        for k, v in o.items():
            out.add(k); keys(v, out)
    elif isinstance(o, list):
        for v in o:
            keys(v, out)


ks = set()
for p in scenes + sorted(glob.glob(os.path.join(ROOT, "examples/layouts/*.json"))):
    keys(json.loads(read(p)), ks)
ks |= {"annotations", "class_name", "segmentation", "size", "counts", "score", "img_width",
       "img_height", "instruction", "strategy", "spoken", "query_cost", "verify_cost",
       "distance_cost", "exact_limit", "question_id", "text", "from", "to", "layout", "task"}
with open(os.path.join(D, "json.dict"), "w") as f:
    for k in sorted(ks):
        f.write('"\\"%s\\""\n' % k)
    for t in ["{", "}", "[", "]", ":", ",", "true", "false", "null", "-1e308", "1e-308", "0.5"]:
        f.write('"%s"\n' % t.replace('"', '\\"'))
lex = read("crates/core/src/lexicon.rs")
words = sorted(set(w for w in re.findall(r'"([a-z][a-z\' -]{0,30})"', lex)))
with open(os.path.join(D, "lexicon.dict"), "w") as f:
    for w in words:
        f.write('"%s"\n' % w.replace("\\", "\\\\").replace('"', '\\"'))
    for t in ["?", ",", ".", "!", "\\x0a", "\\x20\\xe2\\x80\\x94\\x20"]:
        f.write('"%s"\n' % t)


def esc(b):
    return "".join("\\x%02x" % x for x in b)


with open(os.path.join(D, "cdr.dict"), "w") as f:
    for b in [b"\x00\x01\x00\x00", b"\x00\x01\x00\x03", b"\x00\x00\x00\x00", b"\x00\x03\x00\x00",
              b"\xff\xff\xff\xff", b"\x00\x00\x00\x80", b"\x04\x00\x00\x00map\x00",
              b"\x00\x00\x00\x00\x00\x00\xf0\x3f", b"\x00\x00\x00\x00\x00\x00\xf8\x7f"]:
        f.write('"%s"\n' % esc(b))
with open(os.path.join(D, "wav.dict"), "w") as f:
    for t in [b"RIFF", b"WAVE", b"fmt ", b"data", b"LIST", b"\x01\x00", b"\x03\x00", b"\xfe\xff",
              b"\x40\x1f\x00\x00", b"\x80\xbb\x00\x00", b"\xff\xff\xff\xff"]:
        f.write('"%s"\n' % esc(t))
with open(os.path.join(D, "png.dict"), "w") as f:
    for t in [b"\x89PNG\r\n\x1a\n", b"IHDR", b"IDAT", b"PLTE", b"tRNS", b"IEND", b"\x93NUMPY",
              b"'descr'", b"'<f4'", b"'<f8'", b"'<u2'", b"'shape'", b"'fortran_order'", b"True"]:
        f.write('"%s"\n' % esc(t))
with open(os.path.join(D, "yaml.dict"), "w") as f:
    for t in ["ros__parameters", "/**", "**", "/coplan/planner", "planner", "topics", "name",
              "depth", "reliability", "durability", ":", ": ", "- ", "{", "}", "[", "]", "&a",
              "*a", "!tag", "~", "null", "true", "false", ".nan", ".inf", "'", "\\x22", "\\x0a  ",
              "query_cost", "frame", "domain", "---", "<<"]:
        f.write('"%s"\n' % t)
with open(os.path.join(D, "text.dict"), "w") as f:
    for t in ["#", " ", "\\x0a", "nan", "inf", "-inf", "1e308", "0", "1", "-1", ",", "t,x,y,completed",
              "human_x", "human_y", "completed"]:
        f.write('"%s"\n' % t)
