#!/usr/bin/env python3
"""The contact cases of issue 17, measured through the real program.

Each case selects a limb as a user would (an example's select step, or a corpus limb's
two pixels through `sketchbone pick`), bends it so that it presses into itself or the
body (every bone turned by its angle about an axis, the root fixed, drawn as the target
through the case's camera with `along_stroke`), deforms, saves the skinned mesh, resolves
and saves the result. Measured per case: the new intersecting face pairs before and after
resolving (the exact test, and with --judge CGAL's of the same files), the limb's edges
the surface stage left past twice or half their skinned length, the enclosed volume's
change against the skinned mesh, the vertices moved, the time; and what the deform did to
the skin before and what resolving left (faces turned over, the largest stretch).

    run_contacts.py --binary build/viewer/sketchbone --along build/examples/along_stroke \\
        --data ../shared/data [--judge build/tests/cgal_pairs] [--only NAME] [--keep DIR]
        [--faces N] [--variants] [--meet] [--check | --resolved]

Prints one line per case and a Markdown table. Exit 77 without the data folder. With
--check (the CTest `contact_cases`) it exits 1 unless every case ran and resolving kept
what it promises today: never more new pairs after than before, none after on the cases
marked `resolves` and no face turned over there within two limb radii of the contact (what
the skin turned farther away, resolving does not move), no more than 1% of the limb's edges past twice or half their skinned
length, nothing moved where there was no new pair, and CGAL's counts the same as
sketchbone's. That every case ends with no pair is issue 17's aim, not asserted. With
--resolved it exits 1 unless every case run (--only) ends with no new pair, by both judges,
the skin whole and no face turned over within two limb radii of the contact (the CTest
`contact_100k`: the armadillo's knee at 120° and 140° at 117k faces and the hand_closed
finger at 100k).
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "corpus"))
import run_corpus as rc  # noqa: E402  (the corpus's runner and vector helpers)

ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))


def example_select(name):
    with open(os.path.join(ROOT, "examples", name)) as f:
        s = json.load(f)
    return s["mesh"], s["camera"], s["steps"][0]["select"]


# The armadillo's left leg from mid-thigh to the ankle, through the corpus's front view.
ARMADILLO_KNEE = {"mesh": "odedstein/armadillo.obj",
                  "camera": {"eye": [0, -0.07, 2], "target": [0, -0.07, 0], "up": [0, 1, 0],
                             "fov_y_deg": 40, "width": 1024, "height": 768},
                  "root": [428, 468], "tip": [424, 588]}

# human_man's right leg from the top of the thigh to the ankle, seen from his right.
HUMAN_LEG_SIDE = {"mesh": "odedstein/human_man.obj",
                  "camera": {"eye": [-2.2, 0.6, 0], "target": [-0.09, 0.6, 0], "up": [0, 1, 0],
                             "fov_y_deg": 40, "width": 1024, "height": 768},
                  "root": [512, 275], "tip": [512, 600]}

# The bundled bent tube, its ends through the tests' camera (the axis at 0.3 from the
# base and 0.15 before the end).
BENT_TUBE = {"mesh": {"builtin": "bent_tube", "faces": 20000},
             "camera": {"eye": [0.6, 0.8, 4.0], "target": [0.6, 0.8, 0], "up": [0, 1, 0],
                        "fov_y_deg": 40, "width": 1024, "height": 768},
             "root": [353.7, 515.9], "tip": [683.4, 225.8]}

# Each case: where the selection comes from, the bones, and the bends (degrees per bone,
# root first) about `axis` ("view": the camera's forward direction).
CASES = [
    {"name": "creature leg swung back 70°", "example": "creature_front_leg.json",
     "bend": [-70, 0, 0], "axis": [0, 0, 1]},
    {"name": "creature leg swung back 85°", "example": "creature_front_leg.json",
     "bend": [-85, 0, 0], "axis": [0, 0, 1], "resolves": True},
    {"name": "creature leg swung back 100°", "example": "creature_front_leg.json",
     "bend": [-100, 0, 0], "axis": [0, 0, 1], "resolves": True},
    {"name": "armadillo knee bent 90°", "pixels": ARMADILLO_KNEE, "bones": 2,
     "bend": [0, 90], "axis": "view", "resolves": True},
    {"name": "armadillo knee bent 120°", "pixels": ARMADILLO_KNEE, "bones": 2,
     "bend": [0, 120], "axis": "view", "resolves": True},
    {"name": "armadillo knee bent 140°", "pixels": ARMADILLO_KNEE, "bones": 2,
     "bend": [0, 140], "axis": "view", "resolves": True},
    {"name": "human_man elbow bent 120°", "example": "human_arm_deform.json",
     "bend": [0, 120], "axis": "view", "resolves": True},
    {"name": "human_man elbow bent 150°", "example": "human_arm_deform.json",
     "bend": [0, 150], "axis": "view", "resolves": True},
    {"name": "human_man thigh raised 125° into the belly", "pixels": HUMAN_LEG_SIDE,
     "bones": 2, "bend": [-125, 0], "axis": [1, 0, 0]},
    {"name": "hand_closed index finger turned into its neighbour", "corpus": "hand_closed index finger",
     "bones": 3, "bend": [30, 0, 0], "axis": "view", "resolves": True},
    {"name": "bent tube curled onto its base", "pixels": BENT_TUBE, "bones": 6,
     "bend": [-27] * 6, "axis": [0, 0, 1], "resolves": True},
    {"name": "dino leg bent toward its belly", "example": "dino_leg.json", "bones": 2,
     "bend": [-120, 0], "axis": [1, 0, 0]},
]


def variant(name, of, bend):
    """A case of CASES bent otherwise (none is marked `resolves`)."""
    case = dict(next(c for c in CASES if c["name"] == of), name=name, bend=bend)
    case.pop("resolves", None)
    return case


# Bends nobody tuned for, tried as a new user would (--variants runs these instead).
VARIANTS = [
    variant("creature leg swung back 92°", "creature leg swung back 85°", [-92, 0, 0]),
    variant("creature leg swung back 110°", "creature leg swung back 85°", [-110, 0, 0]),
    variant("creature leg swung back 80°, knee 40°", "creature leg swung back 85°", [-80, -40, 0]),
    variant("armadillo knee bent 105°", "armadillo knee bent 90°", [0, 105]),
    variant("armadillo knee bent 130°", "armadillo knee bent 90°", [0, 130]),
    variant("armadillo hip 40°, knee 120°", "armadillo knee bent 90°", [40, 120]),
    variant("human_man elbow bent 100°", "human_man elbow bent 120°", [0, 100]),
    variant("human_man elbow bent 135°", "human_man elbow bent 120°", [0, 135]),
    variant("hand_closed index finger turned 40°", "hand_closed index finger turned into its neighbour",
            [40, 0, 0]),
    variant("hand_closed index finger curled 20°, 10°, 10°",
            "hand_closed index finger turned into its neighbour", [20, 10, 10]),
    variant("bent tube curled 32° a bone", "bent tube curled onto its base", [-32] * 6),
    variant("dino leg bent 100°", "dino leg bent toward its belly", [-100, 0]),
    variant("creature knee 120°, ankle 60°", "creature leg swung back 85°", [0, 120, 60]),
    # limbs of no case above
    {"name": "elephant knee bent 100°", "example": "elephant_leg.json", "bones": 2,
     "bend": [0, 100], "axis": "view"},
    {"name": "elephant knee bent 135°", "example": "elephant_leg.json", "bones": 2,
     "bend": [0, 135], "axis": "view"},
    {"name": "dino tail curled 45° a bone", "example": "dino_tail.json", "bones": 3,
     "bend": [45, 45, 45], "axis": "view"},
    # (a helper's try: the pushes had torn the other leg's knee, off the limb, unnoticed)
    {"name": "human_man leg swung 25° across the other", "corpus": "human_man leg", "bones": 2,
     "bend": [-25, 0], "axis": "view"},
]


def read_obj(path):
    """An OBJ's vertices and triangles (polygons fanned from their first corner)."""
    v, tris = [], []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                v.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                idx = [int(p.split("/")[0]) - 1 for p in parts[1:]]
                tris += [(idx[0], idx[k], idx[k + 1]) for k in range(1, len(idx) - 1)]
    return v, tris


def read_mesh(path):
    """An OBJ's or OFF's vertices and triangles."""
    if not path.lower().endswith(".off"):
        return read_obj(path)
    with open(path) as f:
        lines = [line.split("#")[0].split() for line in f]
    lines = [line for line in lines if line]
    if not lines[0][0].endswith("OFF"):  # OFF, COFF (a colour after each vertex), NOFF...
        raise ValueError(f"{path}: not an OFF file")
    head = lines[0][1:] or lines.pop(1)
    del lines[0]
    nv, nf = int(head[0]), int(head[1])
    v = [[float(x) for x in line[:3]] for line in lines[:nv]]
    tris = []
    for line in lines[nv:nv + nf]:
        idx = [int(x) for x in line[1:1 + int(line[0])]]
        tris += [(idx[0], idx[j], idx[j + 1]) for j in range(1, len(idx) - 1)]
    return v, tris


def split_longest(v, tris, faces):
    """The triangles with their longest edges split at their midpoints, as many as bring the
    mesh to about `faces` (a closed mesh gains two faces an edge): a triangle with one edge
    split becomes two, with two three (its quad cut along the shorter diagonal), with three
    four; the shape unchanged, every corner kept in its winding."""
    edges = {}
    for t in tris:
        for k in range(3):
            a, b = t[k], t[(k + 1) % 3]
            edges[(min(a, b), max(a, b))] = None

    def length2(e):
        return sum((x - y) ** 2 for x, y in zip(v[e[0]], v[e[1]]))
    wanted = max(0, (faces - len(tris) + 1) // 2)
    mids = {}
    for e in sorted(edges, key=lambda e: (-length2(e), e))[:wanted]:
        mids[e] = len(v)
        v.append([(x + y) / 2 for x, y in zip(v[e[0]], v[e[1]])])

    def mid(a, b):
        return mids.get((min(a, b), max(a, b)))
    finer = []
    for t in tris:
        cut = [mid(t[k], t[(k + 1) % 3]) for k in range(3)]
        n = sum(m is not None for m in cut)
        if n == 0:
            finer.append(t)
            continue
        # Turn the corners so that the first edge is split, and with two split, the last not.
        k = next(k for k in range(3) if cut[k] is not None and (n != 2 or cut[(k + 2) % 3] is None))
        a, b, c = t[k], t[(k + 1) % 3], t[(k + 2) % 3]
        ab, bc, ca = cut[k], cut[(k + 1) % 3], cut[(k + 2) % 3]
        if n == 1:
            finer += [(a, ab, c), (ab, b, c)]
        elif n == 2:  # ab and bc split: the corner at b, and the quad a, ab, bc, c
            finer.append((ab, b, bc))
            if length2((a, bc)) <= length2((ab, c)):
                finer += [(a, ab, bc), (a, bc, c)]
            else:
                finer += [(a, ab, c), (ab, bc, c)]
        else:
            finer += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
    return finer


def subdivided(path, faces, folder):
    """The mesh at `path` brought to about `faces`, its shape unchanged, written as an OBJ in
    `folder`: split at its edges' midpoints (each triangle into four) while that leaves it
    under 80% of `faces` and no more than 30% over it; then, if still under 80%, its longest
    edges split until it has `faces` (human_man at 55k and hand_closed at 64k faces would
    go to 220k and 256k by a fourfold split)."""
    out = os.path.join(folder, f"{os.path.splitext(os.path.basename(path))[0]}_{faces}.obj")
    if os.path.exists(out):
        return out
    v, tris = read_mesh(path)
    while len(tris) < 0.8 * faces and 4 * len(tris) <= 1.3 * faces:
        mids, finer = {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in mids:
                mids[key] = len(v)
                v.append([(x + y) / 2 for x, y in zip(v[a], v[b])])
            return mids[key]
        for a, b, c in tris:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            finer += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
        tris = finer
    if len(tris) < 0.8 * faces:
        tris = split_longest(v, tris, faces)
    os.makedirs(folder, exist_ok=True)
    with open(out + ".part", "w") as f:
        f.writelines(f"v {x!r} {y!r} {z!r}\n" for x, y, z in v)
        f.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in tris)
    os.replace(out + ".part", out)
    return out


def volume(mesh):
    """The enclosed volume of a mesh's triangles."""
    v, tris = mesh
    return sum(rc.dot(v[a], rc.cross(v[b], v[c])) for a, b, c in tris) / 6


def torn_edges(before, after):
    """The edges of the whole mesh whose length in `after` is over twice or under half their
    length in `before` (an independent count of the report's `damaged_edges`)."""
    edges = {tuple(sorted((t[k], t[(k + 1) % 3]))) for t in before[1] for k in range(3)}
    torn = 0
    for a, b in edges:
        was, now = math.dist(before[0][a], before[0][b]), math.dist(after[0][a], after[0][b])
        torn += was > 0 and (now > 2 * was or now < 0.5 * was)
    return torn


def turned_over(before, after):
    """The triangles of `after` whose normal turned by 90° or more against `before`."""
    def normal(v, t):
        return rc.cross(rc.sub(v[t[1]], v[t[0]]), rc.sub(v[t[2]], v[t[0]]))
    return sum(rc.dot(normal(before[0], t), normal(after[0], t)) <= 0 for t in before[1])


def bent(joints, angles, axis):
    out = [joints[0]]
    turn = 0.0
    for k in range(len(joints) - 1):
        turn += math.radians(angles[k] if k < len(angles) else 0)
        out.append(rc.add(out[-1], rc.rotate(rc.sub(joints[k + 1], joints[k]), axis, turn)))
    return out


def session_mesh(mesh, data):
    if isinstance(mesh, dict):
        return mesh
    # An example's mesh path is relative to examples/; a corpus's to the data folder.
    return os.path.normpath(os.path.join(ROOT, "examples", mesh))


def judged(judge, rest, posed, resolved=None):
    """CGAL's new pairs of `posed` against `rest` (tests/contact/cgal_pairs.cpp), and with
    `resolved` the gap it left where those pairs were."""
    done = subprocess.run([judge, rest, posed] + ([resolved] if resolved else []),
                          capture_output=True, text=True, check=True)
    return json.loads(done.stdout)


def limb_radius(selection):
    """The limb's radius as the rig takes it: its cuts' mean circumference over 2 pi."""
    cuts = selection["cuts"]
    return sum(c["circumference"] for c in cuts) / len(cuts) / (2 * math.pi) if cuts else 0


def run_case(runner, case, corpus, folder, judge=None, faces=None, resolve_options=None):
    os.makedirs(folder, exist_ok=True)
    if "example" in case:
        mesh, camera, select = example_select(case["example"])
        mesh = session_mesh(mesh, runner.data)
        select = dict(select)
    else:
        limb = case["pixels"] if "pixels" in case else corpus[case["corpus"]]
        mesh = limb["mesh"] if isinstance(limb["mesh"], dict) else os.path.join(runner.data, limb["mesh"])
        camera, select = limb["camera"], None
    if faces and isinstance(mesh, dict):
        mesh = dict(mesh, faces=faces)
    elif faces:
        mesh = subdivided(mesh, faces, os.path.join(os.path.dirname(folder), "meshes"))
    if select is None:  # picked through the camera
        base = os.path.join(folder, "base.json")
        write(base, mesh, camera, [])
        picks = [runner.pick(base, limb[end]) for end in ("root", "tip")]
        if not all(p.get("hit") and p.get("stroke") for p in picks):
            return {"error": "pick_missed"}
        select = {"strokes": [[[round(u, 2), round(v, 2)] for u, v in p["stroke"]] for p in picks]}
    if "bones" in case:
        select["bones"] = case["bones"]
    sel_path = os.path.join(folder, "select.json")
    write(sel_path, mesh, camera, [{"select": select}])
    report, _ = runner.run(sel_path, os.path.join(folder, "select"))
    step = report["steps"][0]
    if not step.get("ok"):
        return {"error": step.get("error", {}).get("code", "?")}
    joints = step["selection"]["joints"]
    axis = case["axis"]
    if axis == "view":
        axis = rc.unit(rc.sub(camera["target"], camera["eye"]))
    target = runner.along(sel_path, points=bent(joints, case["bend"], rc.unit(axis)))
    path = os.path.join(folder, "contact.json")
    write(path, mesh, camera, [{"select": select}, {"save_mesh": "rest.obj"},
                               {"deform": {"target": target}}, {"save_mesh": "skinned.obj"},
                               {"resolve_intersections": resolve_options or {}}, {"save_mesh": "resolved.obj"}])
    out = os.path.join(folder, "contact")
    report, _ = runner.run(path, out)
    steps = report["steps"]
    failed = [s for s in steps if not s.get("ok")]
    if failed:
        return {"error": failed[0].get("error", {}).get("code", "?")}
    d, r = steps[2], steps[4]
    skinned, resolved = (read_obj(os.path.join(out, n)) for n in ("skinned.obj", "resolved.obj"))
    v0, v1 = volume(skinned), volume(resolved)
    row = {"turned_after": r["turned_over_faces"], "stretch_after": r["max_edge_stretch"],
           "flipped_vs_skinned": turned_over(skinned, resolved),
           "torn_vs_skinned": torn_edges(skinned, resolved)}
    if judge:
        rest = os.path.join(out, "rest.obj")
        r_limb = limb_radius(steps[0]["selection"])
        before = judged(judge, rest, os.path.join(out, "skinned.obj"),
                        os.path.join(out, "resolved.obj"))
        after = judged(judge, rest, os.path.join(out, "resolved.obj"))
        gap = before["gap"]
        if gap["count"] and r_limb > 0 and not r["kept_input"]:
            row |= {"gap_median": gap["median"] / r_limb, "gap_p90": gap["p90"] / r_limb}
        row |= {"judge_before": before["new_pairs"], "judge_after": after["new_pairs"],
               "judge_pairs": after["pairs"]}
    return row | {"fit_px": d["fit"]["rms_px"], "turned": d["turned_over_faces"],
            "stretch": d["max_edge_stretch"],
            "before": r["before"]["intersecting_face_pairs"],
            "after": r["after"]["intersecting_face_pairs"],
            "damaged": r["damaged_edges"], "edges": r["limb_edges"],
            "volume": v1 / v0 - 1 if v0 else 0, "moved": r["moved_vertices"],
            "passes": r["passes"], "best_pass": r["best_pass"], "turned_back": r["unfolded_faces"],
            "turned_near": r["turned_near_contact"], "blend": r["pose_blend"], "undone": r["surface_undone"],
            "fit_loss": r["fit_loss_px"], "silhouette": r["silhouette_moved_px"],
            "silhouette_after": r["silhouette_after_px"],
            "clearance": r["clearance"],
            "kept": r["kept_input"], "ms": r["timings_ms"]["total"]}


def write(path, mesh, camera, steps):
    with open(path, "w") as f:
        json.dump({"format": "sketchbone-session/1", "mesh": mesh, "camera": camera,
                   "steps": steps}, f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", required=True)
    ap.add_argument("--along", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--only", action="append",
                    help="only the cases whose name holds this (repeated: any of them)")
    ap.add_argument("--keep")
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--variants", action="store_true",
                    help="the bends nobody tuned for (VARIANTS) instead of the issue's cases")
    ap.add_argument("--resolved", action="store_true",
                    help="exit 1 unless every case run ends with no new pair (and CGAL agrees), "
                         "no more than 1%% of the limb's edges past 2x, no face turned over near the "
                         "contact and fewer pairs than before")
    ap.add_argument("--meet", action="store_true",
                    help="resolve with the sides of the contact brought to meet (the resolve "
                         "option `meet`)")
    ap.add_argument("--judge", help="tests/contact/cgal_pairs: CGAL's pairs of the same files")
    ap.add_argument("--faces", type=int,
                    help="each mesh at about this many faces (the bundled shapes made so, the "
                         "others split at their edges' midpoints)")
    args = ap.parse_args()
    if not os.path.isdir(args.data):
        print(f"run_contacts: {args.data} is absent: skipped")
        return 77
    with open(os.path.join(HERE, "..", "corpus", "limbs.json")) as f:
        limbs = json.load(f)
    limbs = limbs["limbs"] if isinstance(limbs, dict) else limbs
    corpus = {l["name"]: l for l in limbs}
    if args.keep:
        return report(args, corpus, args.keep)
    with tempfile.TemporaryDirectory(prefix="sketchbone_contacts_") as work:
        return report(args, corpus, work)


def report(args, corpus, work):
    """Runs the cases in `work`, prints their table and returns the exit status."""
    runner = rc.Runner(os.path.abspath(args.binary), os.path.abspath(args.along),
                       os.path.abspath(args.data), work)
    rows = []
    for case in VARIANTS if args.variants else CASES:
        if args.only and not any(part in case["name"] for part in args.only):
            continue
        row = run_case(runner, case, corpus, os.path.join(work, case["name"].replace(" ", "_")),
                       args.judge, args.faces, {"meet": True} if args.meet else None)
        row["name"] = case["name"]
        row["resolves"] = case.get("resolves", False)
        rows.append(row)
        print({k: v for k, v in row.items() if k != "judge_pairs"}, flush=True)
    print()
    print("| case | skin (turned over / stretch) | new pairs before → after | CGAL's | "
          "resolved skin (turned over / stretch) | turned back | gap at the contact (median / 90%, radii) | edges past 2× | volume | moved | passes | "
          "pose blend | time |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if "error" in r:
            print(f"| {r['name']} | {r['error']} |" + " |" * 11)
            continue
        note = " (surface undone)" if r["undone"] else " (input kept)" if r["kept"] else ""
        judge = f"{r['judge_before']} → {r['judge_after']}" if "judge_after" in r else "—"
        print(f"| {r['name']} | {r['turned']} / {r['stretch']:.2f}× | {r['before']} → {r['after']}{note} | "
              f"{judge} | {r['turned_after']} / {r['stretch_after']:.2f}× | {r['turned_back']} | "
              + (f"{r['gap_median']:.3f} / {r['gap_p90']:.3f} | " if "gap_median" in r else "— | ")
              + f"{r['damaged']} of {r['edges']} | {100 * r['volume']:+.2f}% | {r['moved']} | "
              f"{r['passes']} | {r['blend']:.2f} | {r['ms']:.0f} ms |")
    if args.resolved:
        unresolved = []
        for r in rows:
            if "error" in r:
                unresolved.append(f"{r['name']}: {r['error']}")
            elif r["after"] > 0 or r.get("judge_after", 0) > 0 or r["kept"]:
                unresolved.append(f"{r['name']}: {r['before']} -> {r['after']} new pairs "
                                  f"(CGAL: {r.get('judge_after', '-')})")
            elif r["damaged"] > 0.01 * r["edges"]:
                unresolved.append(f"{r['name']}: {r['damaged']} of {r['edges']} edges past 2x")
            elif r["turned_near"] > 0:
                unresolved.append(f"{r['name']}: {r['turned_near']} faces left turned over near "
                                  "the contact")
            elif r["fit_loss"] > 3 + 1e-6 or r["silhouette"] > 3 + 1e-6:
                unresolved.append(f"{r['name']}: the pose moved the limb past the fit budget "
                                  f"({r['fit_loss']:.2f} px of fit, {r['silhouette']:.2f} px of "
                                  "a part's silhouette)")
        for u in unresolved:
            print("FAIL", u)
        if unresolved or not rows:
            return 1
    if not args.check:
        return 0
    broken = []
    for r in rows:
        if "error" in r:
            broken.append(f"{r['name']}: {r['error']}")
            continue
        if r["after"] > r["before"]:
            broken.append(f"{r['name']}: {r['before']} -> {r['after']} new pairs")
        if r.get("resolves") and r["after"] > 0:
            broken.append(f"{r['name']}: {r['after']} new pairs left where there were none")
        if r.get("resolves") and r["turned_near"] > 0:
            broken.append(f"{r['name']}: {r['turned_near']} faces left turned over near the contact")
        if r["damaged"] > 0.01 * r["edges"] and not r["undone"]:  # (undone: none is left)
            broken.append(f"{r['name']}: {r['damaged']} of {r['edges']} edges past 2x")
        # Counted on the files, over the whole mesh (the rest's edges the pushes moved too),
        # where the pose stage kept the pose (else the skin of another pose is not the
        # skinned mesh the report's count is against).
        if r["torn_vs_skinned"] > 0.01 * r["edges"] and not r["undone"] and r["blend"] == 0:
            broken.append(f"{r['name']}: {r['torn_vs_skinned']} edges of the mesh past 2x or "
                          f"under half against the skinned one (of {r['edges']} on the limb; "
                          f"the report says {r['damaged']})")
        # The pose kept within the fit budget (3 px): the skeleton's fit, and each part's
        # silhouette in the target's view.
        if r["fit_loss"] > 3 + 1e-6 or r["silhouette"] > 3 + 1e-6:
            broken.append(f"{r['name']}: the pose gave up {r['fit_loss']:.2f} px of fit and moved "
                          f"a part's silhouette {r['silhouette']:.2f} px (budget 3)")
        if r["before"] == 0 and (r["moved"] or r["blend"] or r["volume"]):
            broken.append(f"{r['name']}: nothing to resolve, yet something moved")
        if "judge_after" in r and (r["judge_before"], r["judge_after"]) != (r["before"], r["after"]):
            broken.append(f"{r['name']}: CGAL finds {r['judge_before']} -> {r['judge_after']} "
                          f"new pairs, sketchbone {r['before']} -> {r['after']}")
    for b in broken:
        print("FAIL", b)
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
