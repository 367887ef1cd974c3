"""The Python module against the program: the same session through both gives the same
mesh; errors carry the stable codes; heavy calls release the GIL.

Run by CTest (python_module) with the module's folder on PYTHONPATH and SKETCHBONE_BINARY
and SKETCHBONE_EXAMPLES set.
"""
import json
import os
import sys
import subprocess
import threading
import time

import numpy as np
import pytest

import sketchbone as sb

EXAMPLES = os.environ["SKETCHBONE_EXAMPLES"]
BINARY = os.environ["SKETCHBONE_BINARY"]


def demo():
    with open(os.path.join(EXAMPLES, "creature_front_leg.json")) as f:
        return json.load(f)


def camera(c):
    return sb.Camera(eye=c["eye"], target=c["target"], up=c["up"], fov_y_deg=c["fov_y_deg"],
                     width=c["width"], height=c["height"])


def read_obj_vertices(path):
    with open(path) as f:
        return np.array([[float(x) for x in line.split()[1:4]] for line in f if line.startswith("v ")])


@pytest.fixture(scope="module")
def posed(tmp_path_factory):
    """The demo's selection and its two deforms, through the module."""
    d = demo()
    s = sb.Session.open(builtin="creature")
    s.camera = camera(d["camera"])
    for step in d["steps"]:
        (kind, value), = step.items()
        if kind == "select":
            s.select([np.array(x) for x in value["strokes"]], bones=value["bones"])
        elif kind == "camera":
            s.camera = camera(value)
        elif kind == "deform":
            s.deform(np.array(value["target"]))
    return s


def test_the_demo_through_the_module_is_the_demo_through_run(posed, tmp_path):
    # The program's run of the same session, its posed mesh written in full precision.
    d = demo()
    d["mesh"] = {"builtin": "creature"}
    d["steps"] = [s for s in d["steps"] if any(k in s for k in ("select", "camera", "deform"))]
    d["steps"].append({"save_mesh": "posed.obj"})
    path = tmp_path / "demo.json"
    path.write_text(json.dumps(d))
    subprocess.run([BINARY, "run", str(path), "--out", str(tmp_path / "out"), "-q"], check=True)
    ran = read_obj_vertices(tmp_path / "out" / "posed.obj")
    assert posed.positions.shape == ran.shape
    diagonal = np.linalg.norm(ran.max(axis=0) - ran.min(axis=0))
    assert np.abs(posed.positions - ran).max() <= 1e-9 * diagonal
    assert np.abs(posed.positions - posed.rest_positions).max() > 0.05 * diagonal


def test_the_selection_reads_as_arrays(posed):
    sel = posed.selection
    k = len(sel.plane_points)
    assert k >= 3
    assert sel.plane_points.shape == (k, 3) and sel.plane_normals.shape == (k, 3)
    assert np.allclose(np.linalg.norm(sel.plane_normals, axis=1), 1)
    assert len(sel.cuts) == k and all(c.shape[1] == 3 for c in sel.cuts)
    assert sel.skeleton.shape == (k, 3)
    assert sel.joints.shape == (4, 3)  # three bones
    roi = np.array(sel.roi)
    assert len(roi) > 100 and np.all(np.diff(roi) > 0)
    assert sel.report["mode"] == "two_strokes"
    assert posed.chain_count == 1 and posed.current_chain == 0
    assert posed.chain_parent(0) is None
    # Vertices outside the ROI and its root band stay where they were.
    moved = np.flatnonzero(np.abs(posed.positions - posed.rest_positions).max(axis=1) > 0)
    assert 0 < len(moved) < len(posed.positions) // 2
    report = posed.deform_report
    assert len(report["views"]) == 2 and report["fit"]["rms_px"] < 10


def test_undo_redo_resolve_and_export(tmp_path):
    d = demo()
    s = sb.Session.open(builtin="creature", faces=8000)
    s.camera = camera(d["camera"])
    s.select([np.array(x) for x in d["steps"][0]["select"]["strokes"]], bones=3)
    s.deform(np.array(d["steps"][4]["deform"]["target"]), skinning="linear")
    posed = s.positions
    s.undo()
    assert np.array_equal(s.positions, s.rest_positions)
    s.redo()
    assert np.array_equal(s.positions, posed)
    s.resolve(max_passes=10, meet=True)
    assert s.resolve_report["before"]["intersecting_face_pairs"] >= \
        s.resolve_report["after"]["intersecting_face_pairs"]
    assert set(s.resolve_report["meet"]) == {"vertices", "moved", "rounds", "refused",
                                             "gap_before", "gap_after"}
    s.key(1.5)
    s.export_gltf(str(tmp_path / "rig.glb"))
    assert (tmp_path / "rig.glb").read_bytes()[:4] == b"glTF"
    s.save_selection(str(tmp_path / "sel.glb"))
    s.save_mesh(str(tmp_path / "posed.ply"))
    assert (tmp_path / "sel.glb").stat().st_size > 0 and (tmp_path / "posed.ply").stat().st_size > 0
    assert valid_gltf(tmp_path / "rig.glb", tmp_path / "sel.glb")


def test_a_mesh_from_arrays():
    cylinder = sb.Session.open(builtin="cylinder", faces=2000)
    s = sb.Session.from_arrays(cylinder.rest_positions, cylinder.faces)
    assert np.array_equal(s.rest_positions, cylinder.rest_positions)
    assert np.array_equal(s.faces, cylinder.faces)
    pixels = sb.Camera(eye=(0, 1, 5), target=(0, 1, 0)).project(s.rest_positions)
    assert pixels.shape == (len(s.rest_positions), 2) and np.isfinite(pixels).all()


def valid_gltf(*paths):
    """The Khronos validator (tests/gltf/validate.js) finds no error and no warning; where
    node or the validator is not installed, it is said and passes (as in the C++ tests)."""
    node, modules = os.environ.get("SKETCHBONE_NODE", ""), os.environ.get("SKETCHBONE_NODE_MODULES", "")
    if not node or node.endswith("-NOTFOUND") or not os.path.isdir(os.path.join(modules, "gltf-validator")):
        print("the Khronos glTF validator is not installed: glTF files not validated")
        return True
    done = subprocess.run([node, os.environ["SKETCHBONE_VALIDATE"], modules, *map(str, paths)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return True


def code_of(call):
    with pytest.raises(sb.Error) as e:
        call()
    assert isinstance(e.value, RuntimeError) and e.value.message
    return e.value.code


def test_errors_carry_the_stable_codes(tmp_path):
    assert code_of(lambda: sb.Session.open(str(tmp_path / "missing.obj"))) == "unreadable_mesh"
    assert code_of(lambda: sb.Session.open(builtin="teapot")) == "unknown_builtin"
    assert code_of(lambda: sb.Session.open(builtin="creature", faces=10)) == "invalid_argument"
    assert code_of(lambda: sb.Camera(eye=(0, 0, 0), target=(0, 0, 0))) == "invalid_camera"
    bad = np.array([[0, 0, 0], [1, 0, 0], [0, np.nan, 0]], float)
    assert code_of(lambda: sb.Session.from_arrays(bad, np.array([[0, 1, 2]]))) == "invalid_coordinates"
    assert code_of(lambda: sb.Session.from_arrays(bad[:2], np.array([[0, 1, 2]]))) == "empty_mesh"
    good = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    tet = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    assert code_of(lambda: sb.Session.from_arrays(good, tet.astype(float))) == "invalid_argument"
    assert code_of(lambda: sb.Session.from_arrays(good[:, :2], tet)) == "invalid_argument"
    assert sb.Session.from_arrays(good, tet).faces.shape == (4, 3)
    wrapped = tet.copy()
    wrapped[0, 0] += 2 ** 32  # not taken as vertex 0: the face names no vertex and is dropped
    assert sb.Session.from_arrays(good, wrapped).faces.shape == (3, 3)
    d = demo()
    s = sb.Session.open(builtin="creature", faces=8000)
    s.camera = camera(d["camera"])
    strokes = [np.array(x) for x in d["steps"][0]["select"]["strokes"]]
    assert code_of(lambda: s.selection) == "no_selection"
    assert code_of(s.undo) == "nothing_to_undo"
    assert code_of(lambda: s.deform(strokes[0])) == "no_selection"
    assert code_of(lambda: s.select([strokes[0] + 2000, strokes[1] + 2000])) == "invalid_stroke"
    assert code_of(lambda: s.select([strokes[0] * 0.01, strokes[1] * 0.01])) == "stroke_misses_mesh"
    assert code_of(lambda: s.select(strokes, bones=100)) == "invalid_argument"
    assert code_of(lambda: s.select(strokes, colour="red")) == "invalid_argument"
    assert code_of(lambda: s.resolve(passes=3)) == "invalid_argument"
    nan = strokes[0].copy()
    nan[2, 0] = np.nan
    assert code_of(lambda: s.select([nan, strokes[1]])) == "invalid_argument"
    assert code_of(lambda: s.select(strokes, method=object())) == "invalid_argument"
    assert code_of(lambda: s.select(strokes, bones=2 ** 70)) == "invalid_argument"
    deep = []
    deep.append(deep)
    assert code_of(lambda: s.select(strokes, weights=deep)) == "invalid_argument"
    s.select(strokes)  # the session is usable after every refusal
    assert code_of(lambda: s.choose_chain(3)) == "no_such_chain"
    assert code_of(lambda: s.key(-1)) == "invalid_key_time"
    assert code_of(lambda: s.export_gltf(str(tmp_path / "rig.fbx"))) == "unsupported_format"


def test_heavy_calls_release_the_gil():
    # While another thread opens and indexes a large mesh, this one keeps running.
    gaps = []
    done = threading.Event()

    def work():
        sb.Session.open(builtin="creature", faces=300000)
        done.set()

    t = threading.Thread(target=work)
    start = time.perf_counter()
    t.start()
    last = time.perf_counter()
    while not done.is_set():
        time.sleep(0.001)
        now = time.perf_counter()
        gaps.append(now - last)
        last = now
    t.join()
    took = time.perf_counter() - start
    if took < 0.3:
        pytest.skip(f"the open took {took:.2f} s: too quick to tell")
    assert max(gaps) < 0.5 * took, f"this thread stopped for {max(gaps):.2f} s of {took:.2f} s"


def test_the_example_script_runs(tmp_path):
    script = os.path.join(EXAMPLES, "python", "pose_limb.py")
    done = subprocess.run([sys.executable, script, str(tmp_path / "leg.glb")], capture_output=True,
                          text=True, check=True)
    assert "wrote" in done.stdout and (tmp_path / "leg.glb").read_bytes()[:4] == b"glTF"
    assert valid_gltf(tmp_path / "leg.glb")


def test_threads_reading_and_posing_one_session_do_not_deadlock(posed):
    # Reads that make Python objects (the selection's report, a dict) run Python code; they
    # must not hold the session's lock while they do, or a thread waiting for the lock with
    # the GIL held would stop both.
    done = []

    def reader(name):
        for _ in range(100):
            posed.selection.report
            posed.positions
            posed.deform_report
        done.append(name)

    threads = [threading.Thread(target=reader, args=(i,)) for i in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert sorted(done) == [0, 1, 2]
