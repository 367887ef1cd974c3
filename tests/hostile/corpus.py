#!/usr/bin/env python3
"""The bad-input corpus (issue 13): what a hostile or careless user gives `sketchbone`.

Each case builds a small world in a fresh folder (the inputs, the --out folder, a folder
beside it that nothing may touch, the working directory), runs the real program on it,
bounded in time and memory, and checks:

- the exit status, and the error code in the report and on stderr;
- the report, when there is one: whole, valid UTF-8, valid JSON, in the contract's format;
- that nothing was written outside --out (every other file and link of the world is
  compared before and after), that no input changed, and that no temporary was left;
- that no run crashed (a signal), hung (past the time limit) or tripped a sanitizer.

    corpus.py --binary build/viewer/sketchbone [--sanitized] [--jobs N] [--only NAME]

It prints one line per failing case and a summary; the exit status is 0 when every case
held.
"""

import argparse
import concurrent.futures
import copy
import hashlib
import json
import math
import random
import os
import resource
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time

# -------------------------------------------------------------------------------------
# A session that works: the bundled cylinder (radius 0.25, y from 0 to 2) seen from the
# front, two strokes across it, a target that bends it.

CAMERA = {"eye": [0, 1, 5], "target": [0, 1, 0], "up": [0, 1, 0], "fov_y_deg": 40,
          "width": 1024, "height": 768}
LOW = [[459.3, 484.7], [471.6, 487.7], [484.8, 488.8], [498.9, 489.3], [512.0, 489.5],
       [525.1, 489.3], [539.3, 488.8], [552.5, 487.7], [564.7, 484.7]]
HIGH = [[459.3, 283.3], [471.5, 280.3], [484.7, 279.2], [498.9, 278.7], [512.0, 278.5],
        [525.1, 278.7], [537.4, 279.1], [551.0, 280.1], [564.7, 283.3]]
ALONG = [[512, 480], [512, 440], [512, 400], [512, 360], [512, 320], [512, 290]]
TARGET = [[512, 489], [540, 420], [580, 350], [630, 300]]
SELECT = {"select": {"strokes": [LOW, HIGH]}}
DEFORM = {"deform": {"target": TARGET}}


def session(steps=(), mesh=None, camera=None, **top):
    s = {"format": "sketchbone-session/1",
         "mesh": mesh if mesh is not None else {"builtin": "cylinder", "faces": 2000},
         "camera": copy.deepcopy(camera if camera is not None else CAMERA),
         "steps": list(steps)}
    s.update(top)
    return s


def with_camera(**changes):
    c = copy.deepcopy(CAMERA)
    for k, v in changes.items():
        if v is None:
            c.pop(k, None)
        else:
            c[k] = v
    return c


# A closed tetrahedron in every format (its faces outward).
TET_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TET_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def tet_obj():
    return ("".join("v %g %g %g\n" % v for v in TET_V) +
            "".join("f %d %d %d\n" % tuple(i + 1 for i in f) for f in TET_F)).encode()


def tet_off():
    return ("OFF\n4 4 0\n" + "".join("%g %g %g\n" % v for v in TET_V) +
            "".join("3 %d %d %d\n" % f for f in TET_F)).encode()


def tet_ply_binary(big=False):
    e = ">" if big else "<"
    head = ("ply\nformat %s 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
            "property float z\nelement face 4\nproperty list uchar int vertex_indices\n"
            "end_header\n" % ("binary_big_endian" if big else "binary_little_endian")).encode()
    body = b"".join(struct.pack(e + "fff", *v) for v in TET_V)
    body += b"".join(struct.pack(e + "Biii", 3, *f) for f in TET_F)
    return head + body


def stl_binary(triangles, count=None):
    out = b" " * 80 + struct.pack("<I", len(triangles) if count is None else count)
    for t in triangles:
        out += struct.pack("<3f", 0, 0, 0)
        for v in t:
            out += struct.pack("<3f", *v)
        out += b"\0\0"
    return out


TET_TRIANGLES = [[TET_V[i] for i in f] for f in TET_F]

# -------------------------------------------------------------------------------------
# The world a case runs in.


class World:
    def __init__(self, root):
        self.root = root
        self.inputs = os.path.join(root, "in")
        self.out = os.path.join(root, "out")
        self.outside = os.path.join(root, "outside")
        self.cwd = os.path.join(root, "cwd")
        for d in (self.inputs, self.outside, self.cwd):
            os.makedirs(d)
        self.file("outside/keep.txt", b"must stay as it is\n")
        self.protected = []  # files anywhere (in --out too) that must stay as they are

    def path(self, rel):
        return os.path.join(self.root, rel)

    def file(self, rel, data, protect=False):
        p = self.path(rel) if isinstance(rel, str) else os.path.join(os.fsencode(self.root), rel)
        os.makedirs(os.path.dirname(p), exist_ok=True)
        with open(p, "wb") as f:
            f.write(data if isinstance(data, bytes) else data.encode())
        if protect:
            self.protected.append(p)
        return p

    def session(self, s=None, name="in/session.json", raw=None, **kwargs):
        data = raw if raw is not None else json.dumps(s if s is not None else session(**kwargs))
        return self.file(name, data, protect=True)

    def run(self, session_path, *extra):
        return ["run", session_path, "--out", self.out, "--quiet", *extra]


def snapshot(root):
    """Every file, link and folder under root: what it is and what it holds."""
    seen = {}
    for dirpath, dirnames, filenames in os.walk(os.fsencode(root)):
        for name in dirnames + filenames:
            p = os.path.join(dirpath, name)
            st = os.lstat(p)
            if os.path.islink(p):
                seen[p] = ("link", os.readlink(p))
            elif os.path.isdir(p):
                seen[p] = ("dir", None)
            elif os.path.isfile(p):
                with open(p, "rb") as f:
                    seen[p] = ("file", hashlib.sha256(f.read()).hexdigest(), st.st_ino)
            else:
                seen[p] = ("special", st.st_mode)
    return seen


class Case:
    def __init__(self, name, build, exit, code=None, report=True, says=None, check=None,
                 seconds=60, signal_after=None):
        self.name, self.build, self.exit, self.code = name, build, exit, code
        self.report, self.says, self.check, self.seconds = report, says, check, seconds
        self.signal_after = signal_after  # seconds after which the run gets a SIGTERM


CASES = []
BINARY = None  # the program under test, for cases that make their inputs with it


def case(name, exit, code=None, **kw):
    def register(build):
        CASES.append(Case(name, build, exit, code, **kw))
        return build
    return register


def cases(prefix, items, exit, code=None, **kw):
    """Many cases of one kind: items is a list of (suffix, build)."""
    for suffix, build in items:
        CASES.append(Case(prefix + "/" + suffix, build, exit, code, **kw))


def session_case(s, **kw):
    return lambda w: w.run(w.session(s, **kw))


# -------------------------------------------------------------------------------------
# Arguments

case("args/none", 1, report=False)(lambda w: [])
case("args/unknown_command", 1, report=False, says="no command 'frob'")(lambda w: ["frob"])
case("args/unknown_command_latin1", 1, report=False, says="no command")(
    lambda w: [b"caf\xe9"])
case("args/version", 0, report=False, says="sketchbone ")(lambda w: ["--version"])
case("args/help", 0, report=False)(lambda w: ["--help"])
case("args/run_without_session", 1, report=False)(lambda w: ["run", "--out", w.out])
case("args/run_without_out", 1, report=False)(lambda w: ["run", w.session()])
case("args/unknown_flag", 1, report=False)(lambda w: ["run", w.session(), "--out", w.out, "--frob"])
case("args/extra_positional", 1, report=False)(
    lambda w: ["run", w.session(), "extra", "--out", w.out])
case("args/out_empty", 1, "invalid_path", report=False, says="no output folder")(
    lambda w: ["run", w.session(), "--out", ""])
case("args/out_is_a_file", 1, "invalid_path", report=False, says="is a file")(
    lambda w: ["run", w.session(), "--out", w.file("outside/afile", b"x")])
case("args/out_under_a_file", 1, "write_failed", report=False)(
    lambda w: ["run", w.session(), "--out", w.file("outside/f", b"x") + "/sub"])
case("args/session_empty_name", 1, "unreadable_session")(lambda w: w.run(""))
case("args/render_outside", 2, "invalid_path")(
    lambda w: w.run(w.session(steps=[SELECT]), "--render", "../outside/x.png"))
case("args/render_not_png", 2, "invalid_path")(
    lambda w: w.run(w.session(steps=[SELECT]), "--render", "/tmp/x.png"))


@case("args/out_latin1", 0)
def _(w):
    w.out = os.path.join(os.fsencode(w.root), b"out-caf\xe9")
    return ["run", w.session(steps=[SELECT]), "--out", w.out, "--quiet"]


@case("args/session_latin1_path", 2, "unreadable_mesh")
def _(w):
    p = w.file(b"in/caf\xe9/s.json", json.dumps(session(mesh="missing.obj")))
    w.protected.append(p)
    return ["run", p, "--out", w.out, "--quiet"]


@case("args/out_is_a_symlink_to_a_folder", 0)
def _(w):
    os.makedirs(w.path("real_out"))
    os.symlink(w.path("real_out"), w.path("out_link"))
    w.out = w.path("out_link")
    return w.run(w.session(steps=[SELECT, {"save_mesh": "m.obj"}]))


# -------------------------------------------------------------------------------------
# Session files that cannot be read or are not JSON


case("session/missing", 1, "unreadable_session", says="no such file")(
    lambda w: w.run(w.path("in/none.json")))
case("session/a_folder", 1, "unreadable_session", says="folder")(lambda w: w.run(w.inputs))


@case("session/a_fifo", 1, "unreadable_session", says="not a regular file", seconds=20)
def _(w):
    p = w.path("in/pipe.json")
    os.mkfifo(p)
    return w.run(p)


case("session/dev_zero", 1, "unreadable_session", says="not a regular file", seconds=20)(
    lambda w: w.run("/dev/zero"))
case("session/dev_null", 1, "unreadable_session")(lambda w: w.run("/dev/null"))


@case("session/symlink_loop", 1, "unreadable_session")
def _(w):
    os.symlink(w.path("in/b.json"), w.path("in/a.json"))
    os.symlink(w.path("in/a.json"), w.path("in/b.json"))
    return w.run(w.path("in/a.json"))


@case("session/sparse_2gb", 1, "unreadable_session", says="more than")
def _(w):
    p = w.path("in/big.json")
    with open(p, "wb") as f:
        f.truncate(2 << 30)
    return w.run(p)


@case("session/through_a_symlink", 0)
def _(w):
    p = w.session(session(steps=[SELECT]))
    os.symlink(p, w.path("in/link.json"))
    return w.run(w.path("in/link.json"))


for suffix, raw in [
        ("empty", ""), ("whitespace", " \n\t "), ("number", "42"), ("array", "[]"),
        ("string", '"sketchbone"'), ("null", "null"), ("truncated", json.dumps(session())[:-7]),
        ("trailing_garbage", json.dumps(session()) + " }{"),
        ("comment", "// a session\n" + json.dumps(session())),
        ("nan_literal", json.dumps(session()).replace('"fov_y_deg": 40', '"fov_y_deg": NaN')),
        ("nul_byte", json.dumps(session()).replace('"steps"', '"st\0eps"')),
        ("single_quotes", json.dumps(session()).replace('"', "'")),
        ("deep_nesting", "[" * 100000 + "]" * 100000),
        ("deep_nesting_in_steps",
         json.dumps(session()).replace('"steps": []', '"steps": ' + "[" * 5000 + "]" * 5000)),
        ("unterminated_string", '{"format": "sketchbone-session/1'),
        ("bad_escape", '{"format": "\\q"}'),
        ("lone_surrogate", '{"format": "\\ud800"}'),
]:
    cases("session/not_json", [(suffix, (lambda raw: lambda w: w.run(w.session(raw=raw)))(raw))],
          1, "malformed_session")

for suffix, data, says in [
        ("latin1_description", json.dumps(session(description="X")).encode().replace(
            b'"X"', b'"caf\xe9"'), "UTF-8"),
        ("bad_utf8_key", json.dumps(session()).encode().replace(b'"steps"', b'"st\xffeps"'),
         "UTF-8"),
        ("overlong_utf8", json.dumps(session(description="X")).encode().replace(
            b'"X"', b'"\xc0\xaf"'), "UTF-8"),
        ("number_1e400", json.dumps(session()).replace('"fov_y_deg": 40',
                                                       '"fov_y_deg": 1e400').encode(),
         "/camera/fov_y_deg"),
        ("number_minus_1e400_in_stroke",
         json.dumps(session(steps=[SELECT])).replace("459.3", "-1e400", 1).encode(),
         "/steps/0/select/strokes/0/0/0"),
]:
    cases("session/bytes", [(suffix, (lambda d: lambda w: w.run(w.session(raw=d)))(data))],
          1, "malformed_session", says=says)

case("session/bom", 0)(
    lambda w: w.run(w.session(raw=b"\xef\xbb\xbf" + json.dumps(session()).encode())))
case("session/duplicate_keys", 0)(
    lambda w: w.run(w.session(raw=json.dumps(session())[:-1] + ', "steps": []}')))
case("session/long_string", 0)(lambda w: w.run(w.session(session(description="x" * 5_000_000))))

# -------------------------------------------------------------------------------------
# Session files that are JSON but not sessions

bad_sessions = [
    ("no_format", {k: v for k, v in session().items() if k != "format"}),
    ("wrong_format", dict(session(), format="sketchbone-session/2")),
    ("format_number", dict(session(), format=1)),
    ("no_mesh", {k: v for k, v in session().items() if k != "mesh"}),
    ("mesh_number", session(mesh=3)),
    ("mesh_null", session(mesh=None) | {"mesh": None}),
    ("mesh_object_without_builtin", session(mesh={"file": "x.obj"})),
    ("builtin_number", session(mesh={"builtin": 7})),
    ("faces_wraps_past_2_32", session(mesh={"builtin": "cylinder", "faces": 2**32 + 500})),
    ("faces_past_2_64", session(mesh={"builtin": "cylinder", "faces": 2**64 + 5})),
    ("faces_negative", session(mesh={"builtin": "cylinder", "faces": -1})),
    ("faces_fraction", session(mesh={"builtin": "cylinder", "faces": 1500.5})),
    ("faces_too_few", session(mesh={"builtin": "cylinder", "faces": 99})),
    ("faces_too_many", session(mesh={"builtin": "cylinder", "faces": 20_000_001})),
    ("faces_string", session(mesh={"builtin": "cylinder", "faces": "many"})),
    ("no_camera", {k: v for k, v in session().items() if k != "camera"}),
    ("camera_array", session(camera=[0, 0, 5])),
    ("eye_two_numbers", session(camera=with_camera(eye=[0, 5]))),
    ("eye_strings", session(camera=with_camera(eye=["0", "1", "5"]))),
    ("no_target", session(camera=with_camera(target=None))),
    ("no_fov_nor_ortho", session(camera=with_camera(fov_y_deg=None))),
    ("width_zero", session(camera=with_camera(width=0))),
    ("width_2_31", session(camera=with_camera(width=2**31))),
    ("width_wraps_past_2_32", session(camera=with_camera(width=2**32 + 1024))),
    ("width_fraction", session(camera=with_camera(width=1024.5))),
    ("height_negative", session(camera=with_camera(height=-768))),
    ("fov_zero", session(camera=with_camera(fov_y_deg=0))),
    ("fov_180", session(camera=with_camera(fov_y_deg=180))),
    ("fov_1e-300", session(camera=with_camera(fov_y_deg=1e-300))),
    ("fov_string", session(camera=with_camera(fov_y_deg="40"))),
    ("eye_1e300", session(camera=with_camera(eye=[0, 1, 1e300]))),
    ("target_minus_1e200", session(camera=with_camera(target=[0, -1e200, 0]))),
    ("ortho_negative", session(camera=with_camera(ortho_height=-1))),
    ("near_clip_negative", session(camera=with_camera(near_clip=-1))),
    ("eye_is_target", session(camera=with_camera(eye=[0, 1, 0]))),
    ("up_along_view", session(camera=with_camera(up=[0, 0, 1]))),
    ("up_zero", session(camera=with_camera(up=[0, 0, 0]))),
    ("no_steps", {k: v for k, v in session().items() if k != "steps"}),
    ("steps_object", session() | {"steps": {"select": {}}}),
    ("step_empty", session(steps=[{}])),
    ("step_two_keys", session(steps=[{"undo": {}, "redo": {}}])),
    ("step_unknown", session(steps=[{"explode": {}}])),
    ("step_array", session(steps=[["undo"]])),
    ("interpretation_negative", session(steps=[SELECT, {"interpretation": -1}])),
    ("interpretation_wraps", session(steps=[SELECT, {"interpretation": 2**32}])),
    ("interpretation_fraction", session(steps=[SELECT, {"interpretation": 0.5}])),
    ("anchors_two", session(steps=[{"select": {"strokes": [ALONG], "anchors": 2}}])),
    ("anchors_wraps", session(steps=[{"select": {"strokes": [ALONG], "anchors": 2**32 + 5}}])),
    ("bones_zero", session(steps=[{"select": {"strokes": [LOW, HIGH], "bones": 0}}])),
    ("bones_wraps", session(steps=[{"select": {"strokes": [LOW, HIGH], "bones": 2**32 + 3}}])),
    ("root_band_negative", session(steps=[{"select": {"strokes": [LOW, HIGH], "root_band": -1}}])),
    ("root_band_huge", session(steps=[{"select": {"strokes": [LOW, HIGH], "root_band": 1e300}}])),
    ("root_band_string", session(steps=[{"select": {"strokes": [LOW, HIGH], "root_band": "2"}}])),
    ("weights_unknown", session(steps=[{"select": {"strokes": [ALONG], "weights": {"x": 1}}}])),
    ("weights_negative",
     session(steps=[{"select": {"strokes": [ALONG], "weights": {"angle": -1}}}])),
    ("weights_huge",
     session(steps=[{"select": {"strokes": [ALONG], "weights": {"angle": 1e308}}}])),
    ("weights_array", session(steps=[{"select": {"strokes": [ALONG], "weights": [1]}}])),
    ("prune_string", session(steps=[{"select": {"strokes": [ALONG], "prune": "yes"}}])),
    ("method_number", session(steps=[{"select": {"strokes": [ALONG], "method": 3}}])),
    ("no_strokes", session(steps=[{"select": {}}])),
    ("three_strokes", session(steps=[{"select": {"strokes": [LOW, HIGH, LOW]}}])),
    ("zero_strokes", session(steps=[{"select": {"strokes": []}}])),
    ("stroke_number", session(steps=[{"select": {"strokes": [5]}}])),
    ("stroke_point_one_number", session(steps=[{"select": {"strokes": [[[1], [2, 3]]]}}])),
    ("stroke_point_strings", session(steps=[{"select": {"strokes": [[["a", "b"]]]}}])),
    ("views_empty", session(steps=[{"select": {"strokes": [{"views": []}, HIGH]}}])),
    ("views_bad_camera", session(steps=[{"select": {"strokes": [
        {"views": [{"camera": with_camera(width=-1), "stroke": LOW}]}, HIGH]}}])),
    ("max_passes_huge", session(steps=[SELECT, DEFORM,
                                       {"resolve_intersections": {"max_passes": 10**9}}])),
    ("max_fit_loss_negative", session(steps=[SELECT, DEFORM, {"resolve_intersections": {
        "max_fit_loss_px": -1}}])),
    ("resolve_not_object", session(steps=[SELECT, DEFORM, {"resolve_intersections": 3}])),
    ("skinning_unknown", session(steps=[SELECT, {"deform": {"target": TARGET,
                                                            "skinning": "cubic"}}])),
    ("deform_without_target", session(steps=[SELECT, {"deform": {}}])),
    ("render_jpg", session(steps=[{"render": "x.jpg"}])),
    ("export_obj", session(steps=[SELECT, {"export_gltf": "x.obj"}])),
    ("save_selection_ply", session(steps=[SELECT, {"save_selection": "sel.ply"}])),
    ("save_mesh_empty_name", session(steps=[{"save_mesh": ""}])),
    ("save_mesh_nul", session(steps=[{"save_mesh": "a\u0000b.obj"}])),
    ("save_mesh_number", session(steps=[{"save_mesh": 3}])),
    ("resolve_after_deform_number", session(resolve_after_deform=3)),
]
cases("session/structure", [(n, session_case(s)) for n, s in bad_sessions], 1,
      "malformed_session")

# Camera numbers the parser takes but the mesh's size does not.
cases("session/camera_vs_mesh", [
    ("ortho_height_1e308", session_case(session(camera=with_camera(ortho_height=1e308)))),
    ("ortho_height_1e-300", session_case(session(camera=with_camera(ortho_height=1e-300)))),
    ("near_clip_1e20", session_case(session(camera=with_camera(near_clip=1e20)))),
    ("eye_1e12_away", session_case(session(camera=with_camera(eye=[0, 1, 1e12])))),
    ("camera_step_far", session_case(session(steps=[{"camera": with_camera(eye=[1e13, 1, 5])}]))),
], 2, "invalid_camera")

# -------------------------------------------------------------------------------------
# Strokes and steps that cannot be carried out


def stroke_case(steps, **kw):
    return session_case(session(steps=steps), **kw)


def loop_stroke():
    """Up the cylinder's front, round a 25-pixel arc of 240 degrees, and down across the
    way it came: one crossing, no sudden reversal."""
    pts = [(470 + i * 2.0, 480 - i * 3.5) for i in range(41)]
    d = (2 / math.hypot(2, 3.5), -3.5 / math.hypot(2, 3.5))
    c = (550 + 25 * d[1], 340 - 25 * d[0])
    a0 = math.atan2(340 - c[1], 550 - c[0])
    pts += [(c[0] + 25 * math.cos(a0 - math.radians(4 * k)),
             c[1] + 25 * math.sin(a0 - math.radians(4 * k))) for k in range(1, 61)]
    (x1, y1), (x0, y0) = pts[-1], pts[-2]
    t = math.hypot(x1 - x0, y1 - y0)
    pts += [(x1 + 3 * i * (x1 - x0) / t, y1 + 3 * i * (y1 - y0) / t) for i in range(1, 41)]
    return [list(p) for p in pts]


LOOP = loop_stroke()
zigzag = [[100 + (i % 2) * 800, 100 + i * 0.0005] for i in range(100_000)]
one_pixel = [[512, 400]] * 1_000_000
long_line = [[512, 480 - i * 190 / 1_000_000] for i in range(1_000_000)]
cases("steps", [
    ("stroke_pixel_9e8", stroke_case([{"select": {"strokes": [[[100, 100], [9e8, 200]]]}}])),
    ("stroke_pixel_1e200", stroke_case([{"select": {"strokes": [[[1e200, 1], [2, 3]]]}}])),
    ("stroke_pixel_minus_1e308", stroke_case([{"select": {"strokes": [LOW, [[-1e308, 3]]]}}])),
    ("stroke_empty", stroke_case([{"select": {"strokes": [[]]}}])),
    ("deform_target_1e308", stroke_case([SELECT, {"deform": {"target": [[1e308, 1e308],
                                                                         [-1e308, 5]]}}])),
    ("deform_target_empty", stroke_case([SELECT, {"deform": {"target": []}}])),
    ("views_far_pixels", stroke_case([{"select": {"strokes": [
        {"views": [{"camera": CAMERA, "stroke": [[5e9, 1]]}]}, HIGH]}}])),
], 2, "invalid_stroke")

for suffix, build, code in [
    ("stroke_misses", stroke_case([{"select": {"strokes": [[[10, 10], [40, 10], [80, 12]]]}}]),
     "stroke_misses_mesh"),
    ("two_strokes_miss", stroke_case([{"select": {"strokes": [[[10, 10], [40, 10]],
                                                              [[10, 700], [40, 700]]]}}]),
     "stroke_misses_mesh"),
    ("stroke_one_point", stroke_case([{"select": {"strokes": [[[512, 400]]]}}]),
     "stroke_too_short"),
    ("overlapping_ends", stroke_case([{"select": {"strokes": [LOW, LOW]}}]), "overlapping_ends"),
    ("one_stroke_loop", stroke_case([{"select": {"strokes": [LOOP]}}]), "stroke_has_loop"),
    ("one_stroke_reverses", stroke_case([{"select": {"strokes": [[[512, 480], [512, 300],
                                                                   [512, 460]]]}}]),
     "stroke_reverses"),
    ("deform_before_select", stroke_case([DEFORM]), "no_selection"),
    ("resolve_before_select", stroke_case([{"resolve_intersections": {}}]), "no_selection"),
    ("save_selection_before_select", stroke_case([{"save_selection": "s.obj"}]), "no_selection"),
    ("export_before_select", stroke_case([{"export_gltf": "r.glb"}]), "no_selection"),
    ("interpretation_before_select", stroke_case([{"interpretation": 0}]), "no_selection"),
    ("interpretation_99", stroke_case([{"select": {"strokes": [ALONG]}}, {"interpretation": 99}]),
     "no_such_interpretation"),
    ("undo_nothing", stroke_case([{"undo": {}}]), "nothing_to_undo"),
    ("redo_nothing", stroke_case([SELECT, {"redo": {}}]), "nothing_to_redo"),
    ("one_stroke_with_views", stroke_case([{"select": {"strokes": [
        {"views": [{"camera": CAMERA, "stroke": ALONG}]}]}}]), "invalid_step"),
    ("save_mesh_unknown_extension", stroke_case([{"save_mesh": "m.xyz"}]), "unsupported_format"),
    ("render_too_large", stroke_case([{"camera": with_camera(width=32768, height=32768)},
                                      {"render": "big.png"}]), "render_too_large"),
]:
    CASES.append(Case("steps/" + suffix, build, 2, code))

# A name that is none of an option's choices: refused as the file is read (exit 1, nothing
# runs), with the option's own code.
for suffix, build, code in [
    ("method_unknown", stroke_case([{"select": {"strokes": [ALONG], "method": "magic"}}]),
     "invalid_method"),
    ("end_planes_unknown", stroke_case([{"select": {"strokes": [LOW, HIGH],
                                                    "end_planes": "magic"}}]), "invalid_step"),
    ("alpha_unknown", stroke_case([{"select": {"strokes": [ALONG], "alpha": "magic"}}]),
     "invalid_step"),
]:
    CASES.append(Case("steps/" + suffix, build, 1, code))

# Heavy but legal input: bounded work, whatever the result.
cases("bounded", [
    ("one_stroke_of_a_million_points_on_one_pixel",
     stroke_case([{"select": {"strokes": [one_pixel]}}])),
    ("one_stroke_of_a_million_points",
     stroke_case([{"select": {"strokes": [long_line]}}])),
    ("zigzag_of_100k_points_across_the_view",
     stroke_case([{"select": {"strokes": [zigzag]}}])),
    ("two_strokes_of_a_million_points", stroke_case([{"select": {"strokes": [
        [[459.3 + i * 105.4 / 1e6, 485] for i in range(1_000_000)], HIGH]}}])),
    ("ten_thousand_camera_steps", stroke_case([{"camera": CAMERA}] * 10_000)),
    ("a_thousand_undo_redo", stroke_case([SELECT] + [{"undo": {}}, {"redo": {}}] * 1000)),
    ("views_of_a_thousand_parts", stroke_case([{"select": {"strokes": [
        {"views": [{"camera": CAMERA, "stroke": [p]} for p in LOW * 111]}, HIGH]}}])),
], None, None, seconds=60)

# -------------------------------------------------------------------------------------
# Meshes


def mesh_case(name, data, ext=None):
    def build(w):
        p = w.file("in/" + name, data, protect=True)
        return w.run(w.session(session(mesh=os.path.basename(p))))
    return build


sparse_obj = None


@case("mesh/sparse_2gb_obj", 2, "unreadable_mesh", says="more than")
def _(w):
    p = w.path("in/big.obj")
    with open(p, "wb") as f:
        f.write(b"v 0 0 0\n")
        f.truncate(2 << 30)
    return w.run(w.session(session(mesh="big.obj")))


@case("mesh/fifo", 2, "unreadable_mesh", says="not a regular file", seconds=20)
def _(w):
    os.mkfifo(w.path("in/pipe.off"))
    return w.run(w.session(session(mesh="pipe.off")))


@case("mesh/symlink_loop", 2, "unreadable_mesh")
def _(w):
    os.symlink(w.path("in/b.obj"), w.path("in/a.obj"))
    os.symlink(w.path("in/a.obj"), w.path("in/b.obj"))
    return w.run(w.session(session(mesh="a.obj")))


cases("mesh", [
    ("dev_zero", session_case(session(mesh="/dev/zero"))),
    ("a_folder", lambda w: (os.makedirs(w.path("in/dir.obj")),
                            w.run(w.session(session(mesh="dir.obj"))))[1]),
    ("missing", session_case(session(mesh="none.obj"))),
], 2, "unreadable_mesh", seconds=20)

long_line_obj = b"v 0 0 0 " + b"1" * (2 << 20) + b"\n"
mesh_files = [
    # name, bytes, code
    ("only_header.off", b"OFF\n", "unreadable_mesh"),
    ("counts_1e12.off", b"OFF\n1000000000000 1 0\n0 0 0\n", "unreadable_mesh"),
    ("vertices_2_32_minus_1.off", b"OFF\n4294967295 0 0\n", "unreadable_mesh"),
    ("counts_negative.off", b"OFF\n-4 -4 0\n", "unreadable_mesh"),
    ("counts_words.off", b"OFF\nfour four zero\n", "unreadable_mesh"),
    ("4d.off", b"4OFF\n1 0 0\n0 0 0 0\n", "unsupported_format"),
    ("binary.off", b"OFF BINARY\n" + b"\0" * 64, "unsupported_format"),
    ("face_of_a_billion_corners.off", b"OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1000000000 0 1 2\n",
     "unreadable_mesh"),
    ("ends_early.off", tet_off()[:-12], "unreadable_mesh"),
    ("nan.off", tet_off().replace(b"1 0 0\n", b"nan 0 0\n", 1), "invalid_coordinates"),
    ("inf.obj", tet_obj().replace(b"v 1 0 0", b"v inf 0 0"), "invalid_coordinates"),
    ("1e400.obj", tet_obj().replace(b"v 1 0 0", b"v 1e400 0 0"), "invalid_coordinates"),
    ("empty.obj", b"", "empty_mesh"),
    ("only_vertices.obj", b"v 0 0 0\nv 1 0 0\n", "empty_mesh"),
    ("garbage.obj", random.Random(13).randbytes(4096).replace(b"\n", b" "), "empty_mesh"),
    ("garbage_lines.obj", b"\n".join(random.Random(14).randbytes(40) for _ in range(100)),
     "empty_mesh"),
    ("text.obj", b"this is not a mesh\n" * 10, "empty_mesh"),
    ("long_line.obj", long_line_obj, "unreadable_mesh"),
    ("vertex_two_numbers.obj", b"v 0 0\n", "unreadable_mesh"),
    ("index_zero.obj", tet_obj().replace(b"f 1 3 2", b"f 0 3 2"), None),
    ("index_2_40.obj", tet_obj() + b"f 1 2 1099511627776\n", None),
    ("index_words.obj", tet_obj() + b"f one two three\n", "unreadable_mesh"),
    ("all_faces_out_of_range.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 4 5 6\n", "empty_mesh"),
    ("one_point_everywhere.obj", b"v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n", "unsupported_scale"),
    ("size_1e-30.obj", tet_obj().replace(b"v 1 0 0", b"v 1e-30 0 0").replace(
        b"v 0 1 0", b"v 0 1e-30 0").replace(b"v 0 0 1", b"v 0 0 1e-30"), "unsupported_scale"),
    ("far_1e20.obj", tet_obj().replace(b"v 0 0 0", b"v 1e20 0 0"), "unsupported_scale"),
    ("ply_count_2_32.ply", b"ply\nformat ascii 1.0\nelement vertex 4294967295\nproperty float x\n"
     b"property float y\nproperty float z\nend_header\n0 0 0\n", "unreadable_mesh"),
    ("ply_list_past_end.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 0\n"
     b"property float x\nproperty float y\nproperty float z\nelement face 1\n"
     b"property list uint int vertex_indices\nend_header\n" + struct.pack("<I", 4000000000),
     "unreadable_mesh"),
    ("ply_no_end_header.ply", b"ply\nformat ascii 1.0\nelement vertex 4\n", "unreadable_mesh"),
    ("ply_bad_format.ply", b"ply\nformat utf16 1.0\nend_header\n", "unreadable_mesh"),
    ("ply_bad_type.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n",
     "unreadable_mesh"),
    ("ply_truncated_binary.ply", tet_ply_binary()[:-5], "unreadable_mesh"),
    ("ply_empty_element_1e12.ply", b"ply\nformat ascii 1.0\nelement junk 1000000000000\n"
     b"element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
     b"element face 4\nproperty list uchar int vertex_indices\nend_header\n"
     + b"".join(b"%g %g %g\n" % v for v in TET_V)
     + b"".join(b"3 %d %d %d\n" % f for f in TET_F), None),
    ("stl_count_past_end.stl", b" " * 80 + struct.pack("<I", 1000000) + b"abc", "unreadable_mesh"),
    ("stl_nan.stl", stl_binary(TET_TRIANGLES[:3] + [[(0, 0, 0), (1, 0, 0), (float("nan"), 0, 0)]]),
     "invalid_coordinates"),
    ("stl_ascii_bad_vertex.stl", b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n",
     "unreadable_mesh"),
    ("stl_not_stl.stl", b"hello", "unreadable_mesh"),
    ("stl_ascii_empty.stl", b"solid nothing\nendsolid nothing\n", "empty_mesh"),
    ("unknown_extension.xyz", b"1 2 3\n", "unsupported_format"),
    ("no_extension", tet_obj(), "unsupported_format"),
]
for name, data, code in mesh_files:
    CASES.append(Case("mesh/" + name, mesh_case(name, data), 2 if code else 0, code))

# Meshes that load (a tetrahedron is too small a limb to select on, which is its own error).
for name, data in [("tet.obj", tet_obj()), ("tet.off", tet_off()),
                   ("tet_little.ply", tet_ply_binary()), ("tet_big.ply", tet_ply_binary(True)),
                   ("tet.stl", stl_binary(TET_TRIANGLES)), ("TET.OBJ", tet_obj()),
                   ("crlf.obj", tet_obj().replace(b"\n", b"\r\n")),
                   ("bom.off", b"\xef\xbb\xbf" + tet_off()),
                   ("non_manifold.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\n"
                    b"f 1 2 3\nf 2 1 4\nf 1 2 5\n")]:
    CASES.append(Case("mesh/loads/" + name, mesh_case(name, data), 0, None))


@case("mesh/latin1_name_in_json", 1, "malformed_session")
def _(w):
    # JSON holds text: a file name that is not UTF-8 cannot be written in a session.
    return w.run(w.session(session(mesh=os.fsdecode(b"caf\xe9/none.obj"))))


# -------------------------------------------------------------------------------------
# Writes outside --out, and data loss


def outside_untouched(w, result):
    return []  # every case checks this; named for the cases that exist to check it


def write_case(steps, **kw):
    return lambda w: w.run(w.session(session(steps=steps)))


cases("paths", [
    ("save_mesh_dotdot", write_case([{"save_mesh": "../outside/x.obj"}])),
    ("save_mesh_absolute", write_case([{"save_mesh": "/tmp/sketchbone-corpus-x.obj"}])),
    ("save_mesh_dotdot_inside", write_case([{"save_mesh": "a/../../outside/x.obj"}])),
    ("save_mesh_report_json", write_case([{"save_mesh": "report.json"}])),
    ("save_mesh_dot", write_case([{"save_mesh": "."}])),
    ("save_selection_dotdot", write_case([SELECT, {"save_selection": "../outside/s.obj"}])),
    ("export_dotdot", write_case([SELECT, {"export_gltf": "../outside/r.glb"}])),
    ("render_dotdot", write_case([SELECT, {"render": "../outside/r.png"}])),
], 2, "invalid_path")


@case("paths/symlinked_folder_inside_out", 2, "invalid_path", says="symbolic link")
def _(w):
    os.makedirs(w.out)
    os.symlink(w.outside, os.path.join(w.out, "link"))
    return w.run(w.session(session(steps=[{"save_mesh": "link/x.obj"}])))


@case("paths/symlinked_file_inside_out", 2, "invalid_path")
def _(w):
    os.makedirs(w.out)
    os.symlink(os.path.join(w.outside, "keep.txt"), os.path.join(w.out, "x.obj"))
    return w.run(w.session(session(steps=[{"save_mesh": "x.obj"}])))


@case("paths/symlink_to_a_new_file_outside", 0)
def _(w):
    # A link to a file that does not exist yet: writing replaces the link, never creates
    # the file it points to.
    os.makedirs(w.out)
    os.symlink(os.path.join(w.outside, "new.obj"), os.path.join(w.out, "x.obj"))
    return w.run(w.session(session(steps=[{"save_mesh": "x.obj"}])))


@case("paths/dangling_link_as_folder", 2, "write_failed")
def _(w):
    os.makedirs(w.out)
    os.symlink(os.path.join(w.outside, "newdir"), os.path.join(w.out, "sub"))
    return w.run(w.session(session(steps=[{"save_mesh": "sub/x.obj"}])))


@case("paths/report_json_is_a_symlink_out", 0)
def _(w):
    os.makedirs(w.out)
    os.symlink(os.path.join(w.outside, "keep.txt"), os.path.join(w.out, "report.json"))
    return w.run(w.session(session()))


@case("paths/report_json_is_a_folder", 1, report=False, says="report could not be written")
def _(w):
    os.makedirs(os.path.join(w.out, "report.json"))
    return w.run(w.session(session()))


@case("paths/session_is_out_report_json", 1, "would_overwrite_input", report=False)
def _(w):
    return w.run(w.session(session(steps=[SELECT]), name="out/report.json"))


@case("paths/session_in_out_overwritten_by_a_step", 2, "would_overwrite_input")
def _(w):
    return w.run(w.session(session(steps=[{"save_mesh": "s.obj"}]), name="out/s.obj"))


@case("paths/mesh_in_out_overwritten", 2, "would_overwrite_input")
def _(w):
    w.file("out/m.obj", tet_obj(), protect=True)
    return w.run(w.session(session(mesh="../out/m.obj", steps=[{"save_mesh": "m.obj"}])))


@case("paths/mesh_hard_linked_into_out", 2, "would_overwrite_input")
def _(w):
    m = w.file("in/m.obj", tet_obj(), protect=True)
    os.makedirs(w.out)
    os.link(m, os.path.join(w.out, "copy.obj"))
    w.protected.append(os.path.join(w.out, "copy.obj"))
    return w.run(w.session(session(mesh="m.obj", steps=[{"save_mesh": "copy.obj"}])))


def cylinder_file(w, rel):
    """The bundled cylinder written as a mesh file at rel (by sketchbone itself)."""
    scratch = w.path("scratch")
    subprocess.run([BINARY, "run", w.session(session(steps=[{"save_mesh": "c.ply"}]),
                                             name="scratch/c.json"),
                    "--out", scratch, "--quiet"], check=True)
    os.makedirs(os.path.dirname(w.path(rel)), exist_ok=True)
    shutil.move(os.path.join(scratch, "c.ply"), w.path(rel))
    shutil.rmtree(scratch)
    w.protected.remove(os.path.join(scratch, "c.json"))
    w.protected.append(w.path(rel))
    return w.path(rel)


@case("paths/save_selection_ply_is_the_mesh", 2, "would_overwrite_input")
def _(w):
    cylinder_file(w, "out/sel.ply")
    s = session(mesh="../out/sel.ply", steps=[SELECT, {"save_selection": "sel.obj"}])
    return w.run(w.session(s))


@case("paths/earlier_selection_kept_when_its_ply_cannot_be_written", 2, "invalid_path")
def _(w):
    w.file("out/sel.obj", b"# an earlier selection\n", protect=True)
    os.makedirs(os.path.join(w.out, "sel.ply"))  # in the way of the PLY
    return w.run(w.session(session(steps=[SELECT, {"save_selection": "sel.obj"}])))


@case("paths/a_file_in_the_way_of_a_folder", 2, "write_failed")
def _(w):
    w.file("out/sub", b"a file", protect=True)
    return w.run(w.session(session(steps=[{"save_mesh": "sub/x.obj"}])))


@case("paths/a_folder_in_the_way_of_a_file", 2, "invalid_path")
def _(w):
    os.makedirs(os.path.join(w.out, "x.obj"))
    return w.run(w.session(session(steps=[{"save_mesh": "x.obj"}])))


@case("paths/name_too_long", 2, "write_failed")
def _(w):
    return w.run(w.session(session(steps=[{"save_mesh": "x" * 300 + ".obj"}])))


@case("paths/a_failed_step_writes_nothing_after_it", 2, "stroke_misses_mesh")
def _(w):
    steps = [{"select": {"strokes": [[[10, 10], [40, 10]]]}}, {"save_mesh": "after.obj"}]
    return w.run(w.session(session(steps=steps)))


def nothing_named(name):
    def check(w, result):
        return ["%s was written" % name] if os.path.exists(os.path.join(w.out, name)) else []
    return check


CASES[-1].check = nothing_named("after.obj")

cases("paths/writes", [
    ("subfolders_made_inside_out", write_case([{"save_mesh": "a/b/c/x.obj"}])),
    ("upper_case_extensions", write_case([SELECT, {"save_mesh": "X.OBJ"},
                                          {"export_gltf": "R.GLB"}, {"save_selection": "S.OBJ"}])),
    ("the_same_file_twice", write_case([{"save_mesh": "x.obj"}, {"save_mesh": "x.obj"}])),
    ("every_writer", write_case([SELECT, DEFORM, {"save_mesh": "m.off"}, {"save_mesh": "m.ply"},
                                 {"save_mesh": "m.stl"}, {"save_selection": "s.obj"},
                                 {"export_gltf": "r.gltf"}, {"render": "v.png"}])),
], 0, None)


def existing_files_kept(w, result):
    problems = []
    sel = os.path.join(w.out, "sel.obj")
    if os.path.exists(sel) and open(sel, "rb").read() != b"# an earlier selection\n":
        problems.append("the earlier sel.obj was replaced or lost")
    return problems


for c in CASES:
    if c.name == "paths/earlier_selection_kept_when_its_ply_cannot_be_written":
        c.check = existing_files_kept

# -------------------------------------------------------------------------------------
# Found by trying the program as a hostile user after the corpus above passed.


@case("found/a_long_name_whose_temporary_was_a_planted_link", 0)
def _(w):
    # A temporary name too long for the file system once fell back to a fixed name, opened
    # through whatever link was planted there.
    name = "y" * 231 + ".obj"
    os.makedirs(w.out)
    os.symlink(os.path.join(w.outside, "keep.txt"), os.path.join(w.out, ".sketchbone-tmp-" + name))
    return w.run(w.session(session(steps=[{"save_mesh": name}])))


cases("found/names_up_to_255_bytes", [
    ("save_mesh_250", write_case([{"save_mesh": "z" * 246 + ".obj"}])),
    ("save_selection_250", write_case([SELECT, {"save_selection": "s" * 246 + ".obj"}])),
], 0, None)


@case("found/ply_declaring_20m_vertices_in_a_sparse_file", 2, "mesh_too_large")
def _(w):
    # Within the file size cap, and every vertex's bytes there: too many vertices still.
    p = w.path("in/big.ply")
    with open(p, "wb") as f:
        f.write(b"ply\nformat binary_little_endian 1.0\nelement vertex 20000000\n"
                b"property uchar x\nproperty uchar y\nproperty uchar z\nelement face 0\n"
                b"property list uchar int vertex_indices\nend_header\n")
        f.truncate(70 << 20)
    w.protected.append(p)
    return w.run(w.session(session(mesh="big.ply")))


@case("found/ply_declaring_100m_empty_faces", 2, "mesh_too_large")
def _(w):
    p = w.path("in/faces.ply")
    with open(p, "wb") as f:
        f.write(b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty uchar x\n"
                b"property uchar y\nproperty uchar z\nelement face 100000000\n"
                b"property list uchar int vertex_indices\nend_header\n\0\1\2\3\4\5\6\7\8")
        f.truncate(110 << 20)
    w.protected.append(p)
    return w.run(w.session(session(mesh="faces.ply")))


@case("found/out_is_a_link_loop", 1, "write_failed", report=False)
def _(w):
    os.symlink(w.path("l2"), w.path("l1"))
    os.symlink(w.path("l1"), w.path("l2"))
    return ["run", w.session(), "--out", w.path("l1")]


case("found/out_has_a_300_byte_name", 1, "write_failed", report=False)(
    lambda w: ["run", w.session(), "--out", w.path("x" * 300)])
case("found/builtin_of_ten_million_faces", 1, "malformed_session")(
    session_case(session(mesh={"builtin": "cylinder", "faces": 10_000_000})))
case("found/max_passes_10000", 1, "malformed_session")(
    session_case(session(steps=[SELECT, DEFORM, {"resolve_intersections": {"max_passes": 10000}}])))
case("found/grid_of_1024_anchors", 2, "invalid_step", says="use at most")(
    session_case(session(steps=[{"select": {"strokes": [ALONG], "anchors": 1024,
                                            "alpha": "grid"}}])))
case("found/chain_before_any_selection", 2, "no_selection")(
    session_case(session(steps=[{"chain": 0}])))
case("found/chain_that_is_not_there", 2, "no_such_chain")(
    session_case(session(steps=[SELECT, {"chain": 1}])))
case("found/chain_undone", 2, "no_such_chain")(
    session_case(session(steps=[SELECT, SELECT, {"undo": {}}, {"chain": 1}])))
case("found/chain_negative", 1, "malformed_session")(
    session_case(session(steps=[SELECT, {"chain": -1}])))
case("found/chain_a_fraction", 1, "malformed_session")(
    session_case(session(steps=[SELECT, {"chain": 0.5}])))
case("found/chain_an_object", 1, "malformed_session")(
    session_case(session(steps=[SELECT, {"chain": {"k": 0}}])))
case("found/key_before_any_selection", 2, "no_selection")(
    session_case(session(steps=[{"key": {"time": 1}}])))
case("found/key_time_going_back", 2, "invalid_key_time")(
    session_case(session(steps=[SELECT, DEFORM, {"key": {"time": 2}}, {"key": {"time": 1}}])))
case("found/key_time_repeated", 2, "invalid_key_time")(
    session_case(session(steps=[SELECT, {"key": {"time": 0}}, DEFORM, {"key": {"time": 0}}])))
case("found/key_times_one_float_apart", 2, "invalid_key_time")(
    session_case(session(steps=[SELECT, {"key": {"time": 1e8}}, {"key": {"time": 1e8 + 1}}])))
case("found/key_time_negative", 1, "malformed_session")(
    session_case(session(steps=[SELECT, {"key": {"time": -1}}])))
case("found/key_time_a_string", 1, "malformed_session")(
    session_case(session(steps=[SELECT, {"key": {"time": "1"}}])))
case("found/render_names_a_mesh", 1, report=False, says="NAME.png")(
    lambda w: w.run(w.session(session(steps=[SELECT, {"save_mesh": "m.obj"}])), "--render",
                    "m.obj"))
case("found/render_names_nothing", 1, report=False, says="NAME.png")(
    lambda w: w.run(w.session(session(steps=[SELECT])), "--render", ""))


@case("found/save_selection_whose_ply_links_to_its_obj", 2, "invalid_path", says="same file")
def _(w):
    w.file("out/x.obj", b"# kept\n", protect=True)
    os.symlink("x.obj", os.path.join(w.out, "x.ply"))
    return w.run(w.session(session(steps=[SELECT, {"save_selection": "x.obj"}])))


@case("found/a_mesh_ten_million_units_from_the_origin", 0)
def _(w):
    # Rays are cast about the mesh's centre: far from the origin it selects as near it.
    p = cylinder_file(w, "in/c.ply")
    lines = open(p, "rb").read().split(b"\n")
    head = lines.index(b"end_header") + 1
    nv = int([l for l in lines if l.startswith(b"element vertex")][0].split()[2])
    for i in range(head, head + nv):
        x, y, z = lines[i].split()
        lines[i] = b"%.17g %s %s" % (float(x) + 1e7, y, z)
    w.file("in/far.ply", b"\n".join(lines), protect=True)
    cam = with_camera(eye=[1e7, 1, 5], target=[1e7, 1, 0])
    return w.run(w.session(session(mesh="far.ply", camera=cam, steps=[SELECT])))


def binary_stl_with_solid_header():
    b = stl_binary(TET_TRIANGLES)
    return b"solid exported by someone" + b[25:] + b"\0"


case("found/binary_stl_whose_header_says_solid", 0)(
    mesh_case("solid.stl", binary_stl_with_solid_header()))


def unwelded_obj():
    out = b""
    for k, f in enumerate(TET_F):
        out += b"".join(b"v %g %g %g\n" % TET_V[i] for i in f)
        out += b"f %d %d %d\n" % (3 * k + 1, 3 * k + 2, 3 * k + 3)
    return out


case("found/unwelded_obj", 2, "unwelded_mesh")(mesh_case("soup.obj", unwelded_obj()))
case("found/whole_numbers_written_as_floats", 0)(
    session_case(session(mesh={"builtin": "cylinder", "faces": 2000.0},
                         camera=with_camera(width=1.024e3),
                         steps=[{"select": {"strokes": [LOW, HIGH], "bones": 2e0}}])))


def no_folder(name):
    def check(w, result):
        return ["the failed step left %s" % name] if os.path.exists(os.path.join(w.out, name)) else []
    return check


case("found/a_refused_save_leaves_no_folder", 2, "unsupported_format",
     check=no_folder("newdir"))(session_case(session(steps=[{"save_mesh": "newdir/sub/m.xyz"}])))
case("found/a_refused_export_leaves_no_folder", 2, "no_selection", check=no_folder("d1"))(
    session_case(session(steps=[{"export_gltf": "d1/d2/r.glb"}])))
case("found/sigterm_stops_between_steps", 2, "interrupted", signal_after=2, seconds=120)(
    session_case(session(steps=[{"save_mesh": "x.obj"}] * 100000)))


def fewer_pairs_after(w, result):
    report = json.load(open(os.path.join(w.out, "report.json")))
    r = [s for s in report["steps"] if s["kind"] == "resolve_intersections"][0]
    if r["after"]["intersecting_face_pairs"] > r["before"]["intersecting_face_pairs"]:
        return ["resolving left more pairs than it found: %r" % r]
    deforms = [s for s in report["steps"] if s["kind"] == "deform"]
    if "intersections" in deforms[-1]:
        return ["the later deform reports the earlier resolution as its own"]
    return []


# The creature's front leg (the demo's strokes) bent up into its body: resolving once made
# more pairs than it found and kept them; the deform after it reported them as its own.
CREATURE_CAMERA = {"eye": [2.0, 1.3, 4.2], "target": [0.3, 0.9, 0.0], "up": [0, 1, 0],
                   "fov_y_deg": 40, "width": 1024, "height": 768}
CREATURE_SELECT = {"select": {"strokes": [
    [[531.7, 469.3], [542.9, 472.5], [552.4, 473.3], [565.4, 473.3], [574.7, 472.5],
     [582.9, 470.0]],
    [[533.7, 554.8], [540.4, 560.8], [551.5, 562.5], [564.3, 562.5], [574.8, 561.0],
     [581.4, 557.0]]], "bones": 3}}
case("found/resolving_never_leaves_more_pairs", 0, check=fewer_pairs_after, seconds=120)(
    session_case(session(mesh={"builtin": "creature"}, camera=CREATURE_CAMERA, steps=[
        CREATURE_SELECT, {"deform": {"target": [[557, 468 - 4 * i] for i in range(23)]}},
        {"resolve_intersections": {}},
        {"deform": {"target": [[557, 468], [575, 500], [600, 530]]}}])))

# -------------------------------------------------------------------------------------
# Running a case


def run_case(c, args):
    problems = []
    root = tempfile.mkdtemp(prefix="sketchbone-corpus-")
    try:
        w = World(root)
        argv = c.build(w)
        before = snapshot(root)
        protected = {os.fsencode(p): before.get(os.fsencode(p)) for p in w.protected}
        env = dict(os.environ)
        env["ASAN_OPTIONS"] = "exitcode=86:detect_leaks=1:hard_rss_limit_mb=%d" % args.memory_mb
        env["UBSAN_OPTIONS"] = "exitcode=87:print_stacktrace=1:halt_on_error=1"
        if args.lsan_suppressions:
            env["LSAN_OPTIONS"] = "suppressions=" + args.lsan_suppressions
        seconds = c.seconds * args.time_scale
        start = time.monotonic()
        proc = subprocess.Popen([args.binary] + argv, cwd=w.cwd, env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                start_new_session=True)
        # The memory bound (AddressSanitizer keeps its own: it reserves address space).
        if not args.sanitized:
            limit = args.memory_mb << 20
            resource.prlimit(proc.pid, resource.RLIMIT_AS, (limit, limit))
        resource.prlimit(proc.pid, resource.RLIMIT_CORE, (0, 0))
        try:
            if c.signal_after is not None:
                try:
                    out, err = proc.communicate(timeout=c.signal_after * args.time_scale)
                except subprocess.TimeoutExpired:
                    proc.send_signal(signal.SIGTERM)
                    out, err = proc.communicate(timeout=seconds)
            else:
                out, err = proc.communicate(timeout=seconds)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            out, err = proc.communicate()
            problems.append("hung: still running after %.0f s" % seconds)
        elapsed = time.monotonic() - start
        code = proc.returncode
        stderr = err.decode("utf-8", "replace")
        if code < 0:
            problems.append("crashed: signal %d" % -code)
        elif code in (86, 87) or "Sanitizer" in stderr or "runtime error:" in stderr:
            problems.append("sanitizer: " + stderr[-1500:])
        elif c.exit is not None and code != c.exit:
            problems.append("exit %d, expected %d; stderr: %s" % (code, c.exit, stderr[-400:]))
        if code in (0, 1, 2) and "terminate called" in stderr:
            problems.append("an exception escaped: " + stderr[-400:])
        after = snapshot(root)
        out_real = os.fsencode(os.path.realpath(w.out))
        out_prefixes = (os.fsencode(w.out) + b"/", out_real + b"/")

        def in_out(p):
            return p.startswith(out_prefixes) or p in (os.fsencode(w.out), out_real)

        for p, was in before.items():
            if in_out(p):
                continue
            if after.get(p) != was:
                problems.append("changed outside --out: %s" % os.fsdecode(p))
        for p in after:
            if p not in before and not in_out(p):
                problems.append("written outside --out: %s" % os.fsdecode(p))
            if b".sketchbone-tmp" in os.path.basename(p) and p not in before:
                problems.append("temporary left: %s" % os.fsdecode(p))
        for p, was in protected.items():
            if after.get(p) != was:
                problems.append("an input changed: %s" % os.fsdecode(p))
        if os.listdir(w.cwd):
            problems.append("wrote into the working folder: %s" % os.listdir(w.cwd))
        report_path = os.path.join(os.fsencode(w.out), b"report.json")
        has_report = os.path.isfile(report_path) and not os.path.islink(report_path)
        if c.report and code in (0, 1, 2) and not problems:
            if not has_report:
                problems.append("no report written")
            else:
                raw = open(report_path, "rb").read()
                try:
                    report = json.loads(raw.decode("utf-8"))
                except (UnicodeDecodeError, ValueError) as e:
                    problems.append("the report is not UTF-8 JSON: %s" % e)
                    report = None
                if report is not None:
                    if report.get("format") != "sketchbone-report/1":
                        problems.append("the report's format is %r" % report.get("format"))
                    if report.get("ok") != (code == 0):
                        problems.append("report ok=%r with exit %d" % (report.get("ok"), code))
                    got = (report.get("error") or {}).get("code")
                    if c.code and got != c.code:
                        message = (report.get("error") or {}).get("message", "")
                        problems.append("error code %r, expected %r (%s)" % (got, c.code,
                                                                             message[:300]))
                    if code != 0 and got and got not in stderr:
                        problems.append("stderr does not name the code %r: %r" % (got,
                                                                                 stderr[-300:]))
                    if c.says and c.says not in json.dumps(report, ensure_ascii=False) + stderr:
                        problems.append("neither report nor stderr says %r" % c.says)
        elif not c.report and c.code and c.code not in stderr:
            problems.append("stderr does not name the code %r: %r" % (c.code, stderr[-300:]))
        if not c.report and c.says and c.says not in stderr + out.decode("utf-8", "replace"):
            problems.append("the output does not say %r: %r" % (c.says, stderr[-300:]))
        if c.check and not problems:
            problems.extend(c.check(w, proc))
        return c.name, problems, elapsed
    finally:
        shutil.rmtree(root, ignore_errors=True)
        extra = "/tmp/sketchbone-corpus-x.obj"
        if os.path.exists(extra):
            os.remove(extra)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--binary", required=True)
    parser.add_argument("--sanitized", action="store_true",
                        help="a sanitizer build: memory bounded by ASan, times doubled")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    parser.add_argument("--only", default="")
    parser.add_argument("--memory-mb", type=int, default=4096)
    parser.add_argument("--lsan-suppressions", default="")
    args = parser.parse_args()
    args.binary = os.path.abspath(args.binary)
    global BINARY
    BINARY = args.binary
    args.time_scale = 3 if args.sanitized else 1
    chosen = [c for c in CASES if args.only in c.name]
    names = [c.name for c in CASES]
    assert len(names) == len(set(names)), "case names repeat"
    failed, times = 0, []
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for name, problems, elapsed in pool.map(lambda c: run_case(c, args), chosen):
            times.append((elapsed, name))
            if problems:
                failed += 1
                print("FAIL %s" % name)
                for p in problems:
                    print("     %s" % p)
    times.sort(reverse=True)
    print("%d cases, %d failed; slowest: %s" % (
        len(chosen), failed, ", ".join("%s %.1f s" % (n, t) for t, n in times[:3])))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
