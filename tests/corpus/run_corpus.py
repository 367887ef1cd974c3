#!/usr/bin/env python3
"""The limb corpus (issue 16): limbs of ../shared/data's meshes that no example tunes,
selected, posed and judged the way a new user goes about it (README, "Your first session
on your own mesh").

Each limb of limbs.json names a mesh, a camera that sees the limb (view A), and two pixels
on it, one near its root and one near its end. For each limb:

1. `sketchbone pick` at both pixels gives the strokes across the limb (the visible side
   of its cross-section there).
2. Two strokes: those strokes selected. Judged by the report: ok, or an error code.
3. One stroke: `along_stroke` draws the two-stroke skeleton through view A (or, when the
   two-stroke selection failed, the line between the picked cross-sections' centres), and
   that stroke is selected alone.
4. Deform from two views: the two-stroke skeleton bent in 3D (every joint turned by the
   limb's `bend_deg` over the bone count, about an axis across the limb tilted 45 degrees
   out of view A's picture plane, so that view A alone cannot tell the pose) is drawn
   through view A and through view B (view A turned `view_b_deg` about the camera's up
   around its target); the session deforms to the first, changes camera, deforms to the
   second. Judged by the second deform's report: both views' rms within 3 px, no face
   turned over, no edge stretched beyond 2 times.

A limb may say what it expects instead of success (`"expect": {"two_stroke": CODE}`): a
case that cannot succeed must fail with that code or warn, never be a wrong ok.

    run_corpus.py --binary SKETCHBONE --along ALONG_STROKE --data DIR
                  [--limbs limbs.json] [--only NAME] [--table] [--jobs N] [--keep DIR]
                  [--root-band R] [--need N]

Prints one line per limb (or, with --table, the README's Markdown table) and a summary.
Exit status 0 when every limb met its bar (with --need N: when at least N limbs succeeded
in each part), 1 when not, 77 when DIR is absent.
"""

import argparse
import concurrent.futures
import json
import math
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
MAX_RMS_PX = 3.0
MAX_STRETCH = 2.0


# --- small vector helpers (no numpy on a fresh machine) --------------------------------
def sub(a, b): return [x - y for x, y in zip(a, b)]
def add(a, b): return [x + y for x, y in zip(a, b)]
def scale(a, s): return [x * s for x in a]
def dot(a, b): return sum(x * y for x, y in zip(a, b))
def cross(a, b): return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
def norm(a): return math.sqrt(dot(a, a))
def unit(a): return scale(a, 1 / norm(a))


def rotate(v, axis, angle):
    """Rodrigues: v turned by angle (radians) about the unit axis."""
    c, s = math.cos(angle), math.sin(angle)
    return add(add(scale(v, c), scale(cross(axis, v), s)), scale(axis, dot(axis, v) * (1 - c)))


def turned_camera(camera, degrees):
    """The camera carried `degrees` about its up vector around its target."""
    up = unit(camera.get("up", [0, 1, 0]))
    eye = add(camera["target"], rotate(sub(camera["eye"], camera["target"]), up, math.radians(degrees)))
    return dict(camera, eye=eye)


def bent_chain(joints, axis, total_deg):
    """The chain with every joint turned by total/bones about `axis` (the root stays)."""
    bones = len(joints) - 1
    step = math.radians(total_deg) / bones
    out = [joints[0]]
    for k in range(bones):
        bone = sub(joints[k + 1], joints[k])
        out.append(add(out[-1], rotate(bone, axis, step * (k + 1))))
    return out


# --- running the program ---------------------------------------------------------------
class Runner:
    def __init__(self, binary, along, data, work):
        self.binary, self.along_binary, self.data, self.work = binary, along, data, work

    def write_session(self, path, limb, camera, steps):
        session = {"format": "sketchbone-session/1",
                   "mesh": os.path.join(self.data, limb["mesh"]),
                   "camera": camera, "steps": steps}
        with open(path, "w") as f:
            json.dump(session, f)

    def run(self, session, out):
        t = time.monotonic()
        r = subprocess.run([self.binary, "run", session, "--out", out, "-q"],
                           capture_output=True, text=True, timeout=300)
        seconds = time.monotonic() - t
        path = os.path.join(out, "report.json")
        if not os.path.exists(path):
            raise RuntimeError(f"{session}: no report (exit {r.returncode}): {r.stderr[:300]}")
        with open(path) as f:
            return json.load(f), seconds

    def pick(self, session, pixel):
        r = subprocess.run([self.binary, "pick", session, "--pixel", str(pixel[0]), str(pixel[1])],
                           capture_output=True, text=True, timeout=120)
        return json.loads(r.stdout) if r.stdout.strip() else {"hit": False}

    def along(self, session, points=None, report=None):
        args = [self.along_binary, session, "--spacing", "4"]
        if report:
            args += ["--report", report]
        else:
            args += ["--points"] + [repr(x) for p in points for x in p]
        r = subprocess.run(args, capture_output=True, text=True, timeout=120)
        if r.returncode != 0:
            raise RuntimeError(f"along_stroke: {r.stderr.strip()}")
        return json.loads(r.stdout)


def step_error(step):
    return step["error"]["code"] if not step.get("ok") else None


def first_failure(report):
    for step in report["steps"]:
        if not step.get("ok"):
            return step["error"]["code"], step["error"]["message"]
    if "error" in report:
        return report["error"]["code"], report["error"]["message"]
    return None, None


ROOT_BAND = None  # None: the default


def select_steps(limb, strokes):
    select = {"strokes": strokes}
    if "bones" in limb:
        select["bones"] = limb["bones"]
    if ROOT_BAND is not None:
        select["root_band"] = ROOT_BAND
    return [{"select": select}]


def run_limb(runner, limb):
    name = limb["name"].replace(" ", "_")
    folder = os.path.join(runner.work, name)
    os.makedirs(folder, exist_ok=True)
    view_a = limb["camera"]
    view_b = turned_camera(view_a, limb.get("view_b_deg", 70))
    row = {"name": limb["name"], "mesh": os.path.basename(limb["mesh"])}

    base = os.path.join(folder, "base.json")
    runner.write_session(base, limb, view_a, [])
    picks = [runner.pick(base, limb[end]) for end in ("root", "tip")]
    if not all(p.get("hit") and p.get("stroke") for p in picks):
        row["two_stroke"] = row["one_stroke"] = row["deform"] = "pick_missed"
        return row
    strokes = [[[round(u, 2), round(v, 2)] for u, v in p["stroke"]] for p in picks]

    # Two strokes.
    two = os.path.join(folder, "two.json")
    runner.write_session(two, limb, view_a, select_steps(limb, strokes))
    report, seconds = runner.run(two, os.path.join(folder, "two"))
    code, message = first_failure(report)
    row["two_stroke"] = code or "ok"
    row["two_stroke_s"] = seconds
    joints = None
    if code is None:
        sel = report["steps"][0]["selection"]
        q = sel["quality"]
        row.update(roi=len(sel["roi_vertices"]), far=q["far_fraction"], area=q["roi_area_ratio"],
                   turn=q["max_turn_deg"], bones=len(sel["joints"]) - 1,
                   warnings=len(sel["warnings"]), select_ms=sel["timings_ms"]["total"])
        row["warning_text"] = sel["warnings"]
        joints = sel["joints"]
    else:
        row["two_stroke_message"] = message

    # One stroke, drawn along the limb through view A.
    if joints:
        stroke = runner.along(base, report=os.path.join(folder, "two", "report.json"))
    else:
        stroke = runner.along(base, points=[picks[0]["section"]["centre"], picks[1]["section"]["centre"]])
    one = os.path.join(folder, "one.json")
    runner.write_session(one, limb, view_a, select_steps(limb, [stroke]))
    report1, _ = runner.run(one, os.path.join(folder, "one"))
    code1, message1 = first_failure(report1)
    row["one_stroke"] = code1 or "ok"
    if code1 is None:
        sel1 = report1["steps"][0]["selection"]
        row.update(one_roi=len(sel1["roi_vertices"]), one_far=sel1["quality"]["far_fraction"],
                   one_warnings=len(sel1["warnings"]))
    else:
        row["one_stroke_message"] = message1

    # Deform from two views.
    if not joints:
        row["deform"] = "no_selection"
        return row
    along_limb = unit(sub(joints[-1], joints[0]))
    forward = unit(sub(view_a["target"], view_a["eye"]))
    across = cross(along_limb, forward)
    if norm(across) < 1e-6:
        across = cross(along_limb, [0, 1, 0])
    axis = rotate(unit(across), along_limb, math.radians(45))
    posed = bent_chain(joints, axis, limb.get("bend_deg", 60))
    cam_b = os.path.join(folder, "view_b.json")
    runner.write_session(cam_b, limb, view_b, [])
    target_a = runner.along(base, points=posed)
    target_b = runner.along(cam_b, points=posed)
    deform = os.path.join(folder, "deform.json")
    runner.write_session(deform, limb, view_a, select_steps(limb, strokes) + [
        {"deform": {"target": target_a}}, {"camera": view_b}, {"deform": {"target": target_b}}])
    report2, seconds2 = runner.run(deform, os.path.join(folder, "deform"))
    code2, message2 = first_failure(report2)
    if code2:
        row["deform"], row["deform_message"] = code2, message2
        return row
    last = report2["steps"][3]
    views = [v["rms_px"] for v in last["views"]]
    row.update(rms_a=views[0], rms_b=views[1], turned=last["turned_over_faces"],
               stretch=last["max_edge_stretch"], converged=last["fit"]["converged"],
               deform_warnings=last.get("warnings", []),
               deform_ms=report2["steps"][1]["timings_ms"]["total"] + last["timings_ms"]["total"])
    good = max(views) <= MAX_RMS_PX and row["turned"] == 0 and row["stretch"] < MAX_STRETCH
    row["deform"] = "ok" if good else "off"
    return row


def judge(limb, row):
    """The limb's failures against its bar: success, or the failure it expects (a code, or
    a deform that cannot follow with the warning that says why)."""
    expect = limb.get("expect", {})
    failures = []
    for part in ("two_stroke", "one_stroke", "deform"):
        want = expect.get(part, "ok")
        if row.get(part) != want:
            failures.append(f"{part}: {row.get(part)} (expected {want})")
    if "warning" in expect and not any(expect["warning"] in w for w in row.get("warning_text", [])):
        failures.append(f"no warning that says \"{expect['warning']}\"")
    return failures


def fmt(x, digits=2):
    return "-" if x is None else (f"{x:.{digits}f}" if isinstance(x, float) else str(x))


def table(rows):
    lines = ["| limb | two strokes | ROI | far | area | bones | one stroke | view A px | view B px "
             "| turned over | stretch | select ms | deform ms |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| " + " | ".join([
            f"{r['name']} ({r['mesh']})", r.get("two_stroke", "-"), fmt(r.get("roi")), fmt(r.get("far")),
            fmt(r.get("area")), fmt(r.get("bones")), r.get("one_stroke", "-"), fmt(r.get("rms_a")),
            fmt(r.get("rms_b")), fmt(r.get("turned")), fmt(r.get("stretch")),
            fmt(r.get("select_ms"), 1), fmt(r.get("deform_ms"), 1)]) + " |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--binary", required=True)
    ap.add_argument("--along", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--limbs", default=os.path.join(HERE, "limbs.json"))
    ap.add_argument("--only")
    ap.add_argument("--table", action="store_true")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--keep", help="keep the sessions and reports in this folder")
    ap.add_argument("--need", type=int,
                    help="pass when at least this many limbs succeed in each of the three "
                         "parts (every failure still a code); without it, every limb must")
    ap.add_argument("--root-band", type=float,
                    help="every selection's \"root_band\" (root-cut radii; without it the default)")
    args = ap.parse_args()
    global ROOT_BAND
    ROOT_BAND = args.root_band
    if not os.path.isdir(args.data):
        print(f"{args.data} is absent: the limb corpus is skipped")
        return 77
    with open(args.limbs) as f:
        limbs = json.load(f)["limbs"]
    if args.only:
        limbs = [l for l in limbs if args.only in l["name"]]
    with tempfile.TemporaryDirectory(prefix="sketchbone-corpus-") as tmp:
        work = args.keep or tmp
        runner = Runner(os.path.abspath(args.binary), os.path.abspath(args.along),
                        os.path.abspath(args.data), work)
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            rows = list(pool.map(lambda l: run_limb(runner, l), limbs))
    failed = 0
    for limb, row in zip(limbs, rows):
        failures = judge(limb, row)
        failed += bool(failures)
        # A failure is a code, never a crash or a missing report (run() raises on those).
        for part in ("two_stroke", "one_stroke"):
            if row.get(part) not in (None, "ok") and not row.get(part + "_message"):
                print(f"{row['name']}: {part} failed with no message")
                return 1
        # A deform that followed its targets but hurt the skin says so.
        if row.get("deform") == "off" and max(row["rms_a"], row["rms_b"]) <= MAX_RMS_PX \
                and not row.get("deform_warnings"):
            print(f"{row['name']}: the deform turned or stretched the skin and did not warn")
            return 1
        if not args.table or failures:
            print(f"{'FAIL' if failures else 'ok  '} {row['name']:28s} two={row.get('two_stroke')} "
                  f"one={row.get('one_stroke')} deform={row.get('deform')} "
                  f"px={fmt(row.get('rms_a'))}/{fmt(row.get('rms_b'))} turned={fmt(row.get('turned'))} "
                  f"stretch={fmt(row.get('stretch'))} far={fmt(row.get('far'))} bones={fmt(row.get('bones'))}"
                  + (f"\n     {'; '.join(failures)}" if failures else ""))
            for key in ("two_stroke_message", "one_stroke_message", "deform_message"):
                if key in row and failures:
                    print(f"     {key}: {row[key][:240]}")
    if args.table:
        print(table(rows))
    print(f"{len(rows) - failed} of {len(rows)} limbs met their bar")
    counts = {part: sum(r.get(part) == "ok" for r in rows) for part in ("two_stroke", "one_stroke", "deform")}
    print("succeeded: " + ", ".join(f"{part} {n} of {len(rows)}" for part, n in counts.items()))
    if args.need is not None:
        short = [part for part, n in counts.items() if n < args.need]
        if short:
            print(f"fewer than {args.need} limbs succeeded: {', '.join(short)}")
            return 1
        return 0
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
