"""The Blender add-on (blender/sketchbone_blender.py), headless: strokes made by script as
annotation strokes, seen through a scene camera; the add-on selects, rigs and poses the
creature's front leg from two views as the demo session does, and Blender's posed mesh
(its Armature modifier, Preserve Volume: dual quaternions) is `sketchbone run`'s.

Run inside Blender: blender -b --factory-startup --python-exit-code 1 --python addon_test.py -- \
    MODULE_DIR ADDON_DIR SKETCHBONE EXAMPLES_DIR
Exits 77 (skipped) where Blender's Python cannot import numpy or the module.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

import bpy
from mathutils import Matrix, Vector

module_dir, addon_dir, binary, examples = sys.argv[sys.argv.index("--") + 1:][:4]
try:
    import numpy as np
    sys.path.insert(0, module_dir)
    import sketchbone as sb
except ImportError as e:
    print(f"Blender's Python cannot import {e.name}: skipped")
    sys.exit(77)
sys.path.insert(0, addon_dir)
import sketchbone_blender as addon  # noqa: E402

addon.register()

failures = []


def check(ok, what):
    print(("ok: " if ok else "FAILED: ") + what)
    if not ok:
        failures.append(what)


with open(os.path.join(examples, "creature_front_leg.json")) as f:
    demo = json.load(f)

# The scene: only the bundled creature, in sketchbone's vertex order, and a camera.
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
creature = sb.Session.open(builtin="creature")
mesh = bpy.data.meshes.new("creature")
mesh.from_pydata(creature.rest_positions.tolist(), [], creature.faces.tolist())
obj = bpy.data.objects.new("creature", mesh)
scene.collection.objects.link(obj)
bpy.context.view_layer.objects.active = obj
obj.select_set(True)

camera_obj = bpy.data.objects.new("view", bpy.data.cameras.new("view"))
scene.collection.objects.link(camera_obj)
scene.camera = camera_obj


def look(c):
    """Puts the scene camera where the session's camera is (vertical field of view)."""
    eye, target, up = Vector(c["eye"]), Vector(c["target"]), Vector(c["up"])
    z = (eye - target).normalized()
    x = up.cross(z).normalized()
    y = z.cross(x)
    m = Matrix.Identity(4)
    for i in range(3):
        m[i][0], m[i][1], m[i][2], m[i][3] = x[i], y[i], z[i], eye[i]
    camera_obj.matrix_world = m
    camera_obj.data.sensor_fit = "VERTICAL"
    camera_obj.data.lens = camera_obj.data.sensor_height / (2 * math.tan(math.radians(c["fov_y_deg"]) / 2))
    scene.render.resolution_x, scene.render.resolution_y = c["width"], c["height"]
    scene.render.resolution_percentage = 100
    bpy.context.view_layer.update()
    return sb.Camera(eye=c["eye"], target=c["target"], up=c["up"], fov_y_deg=c["fov_y_deg"],
                     width=c["width"], height=c["height"])


def draw(camera, pixels, depth=1.5):
    """An annotation stroke through the pixels, as the Annotate tool places one on the view
    plane: each pixel's ray at `depth` from the eye."""
    eye, target = np.array(camera.eye), np.array(camera.target)
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, camera.up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    t = math.tan(math.radians(camera.fov_y_deg) / 2)
    aspect = camera.width / camera.height
    if scene.grease_pencil is None:
        scene.grease_pencil = bpy.data.grease_pencils.new("Annotations")
    gp = scene.grease_pencil
    layer = gp.layers.active or gp.layers.new("Note", set_active=True)
    frame = addon.annotation_frame(scene) or layer.frames.new(scene.frame_current)
    stroke = frame.strokes.new()
    stroke.points.add(len(pixels))
    for i, (u, v) in enumerate(pixels):
        x = (2 * u / camera.width - 1) * t * aspect
        y = (1 - 2 * v / camera.height) * t
        stroke.points[i].co = tuple(eye + depth * (forward + x * right + y * up))
    return stroke


# The demo's steps through the add-on's operators.
steps = demo["steps"]
cam = look(demo["camera"])
for stroke in steps[0]["select"]["strokes"]:
    draw(cam, stroke)
# The strokes read back as the pixels drawn.
back = addon.stroke_pixels(addon.camera_of_object(sb, camera_obj, scene),
                           addon.annotation_strokes(bpy.context)[0])
off = np.abs(back - np.array(steps[0]["select"]["strokes"][0])).max()
check(off < 1e-3, f"an annotation stroke projects back to its pixels through the scene camera ({off:.2g} px)")
check(bpy.ops.sketchbone.select_limb(strokes=2, bones=steps[0]["select"]["bones"]) == {"FINISHED"},
      "select_limb finished")
rig = bpy.data.objects.get("creature_sketchbone")
check(rig is not None and rig.type == "ARMATURE", "an armature was made")
names = sorted(b.name for b in rig.data.bones)
check(names == sorted(["fixed", "chain0_bone0", "chain0_bone1", "chain0_bone2"]), f"its bones: {names}")
check(rig.data.bones["chain0_bone1"].parent.name == "chain0_bone0", "each bone hangs from the one before")
check(sorted(g.name for g in obj.vertex_groups) == names, "a vertex group per bone")
check(not addon.annotation_strokes(bpy.context), "the strokes were used up")

frame = 1
for s in steps[1:]:
    (kind, value), = s.items()
    if kind == "camera":
        cam = look(value)
    elif kind == "deform":
        frame += 1
        scene.frame_set(frame)
        draw(cam, value["target"])
        check(bpy.ops.sketchbone.pose_chain() == {"FINISHED"}, f"pose_chain finished at frame {frame}")
check(rig.animation_data is not None and rig.animation_data.action is not None
      and len(rig.animation_data.action.fcurves) >= 3 * 7, "the pose is keyframed")

def run_posed(mesh_source, camera, session_steps):
    """`sketchbone run` of these steps: the posed mesh it saves, in full precision."""
    tmp = tempfile.mkdtemp()
    with open(os.path.join(tmp, "session.json"), "w") as f:
        json.dump({"format": "sketchbone-session/1", "mesh": mesh_source, "camera": camera,
                   "steps": session_steps + [{"save_mesh": "posed.obj"}]}, f)
    subprocess.run([binary, "run", os.path.join(tmp, "session.json"), "--out", os.path.join(tmp, "out"), "-q"],
                   check=True)
    with open(os.path.join(tmp, "out", "posed.obj")) as f:
        return np.array([[float(x) for x in line.split()[1:4]] for line in f if line.startswith("v ")])


ran = run_posed(demo["mesh"], demo["camera"],
                [s for s in steps if any(k in s for k in ("select", "camera", "deform"))])


def evaluated(at_frame):
    scene.frame_set(at_frame)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    m = obj.evaluated_get(depsgraph).to_mesh()
    co = np.empty(3 * len(m.vertices))
    m.vertices.foreach_get("co", co)
    obj.evaluated_get(depsgraph).to_mesh_clear()
    return co.reshape(-1, 3)


diagonal = np.linalg.norm(np.ptp(ran, axis=0))
posed = evaluated(frame)
worst = np.abs(posed - ran).max() / diagonal
print(f"Blender's posed mesh against sketchbone run's: {worst:.2g} of the diagonal")
check(worst < 1e-5, "the posed mesh is sketchbone's within 1e-5 of the diagonal")
check(np.abs(posed - creature.rest_positions).max() > 0.05 * diagonal, "the leg moved")
check(np.abs(evaluated(1) - creature.rest_positions).max() < 1e-6 * diagonal, "frame 1 is the rest pose")

# Resolving as a shape key: the leg swung back 100° about its root, drawn from the first
# view and from above (two views pin the pose in 3D, and it intersects the body), on a
# second object with its own session.
obj2 = bpy.data.objects.new("creature2", mesh.copy())
scene.collection.objects.link(obj2)
bpy.context.view_layer.objects.active = obj2
obj = obj2
cam = look(demo["camera"])
for stroke in steps[0]["select"]["strokes"]:
    draw(cam, stroke)
check(bpy.ops.sketchbone.select_limb(strokes=2, bones=3) == {"FINISHED"}, "select_limb on the second object")
session = addon.SESSIONS["creature2"]
joints = session.selection.joints
turn = Matrix.Rotation(math.radians(-100), 3, "Z")
bent = [joints[0]] + [np.array(turn @ Vector(j - joints[0])) + joints[0] for j in joints[1:]]
along = np.concatenate([np.linspace(a, b, 10, endpoint=False) for a, b in zip(bent[:-1], bent[1:])] + [bent[-1:]])
scene.frame_set(5)
draw(cam, cam.project(along))
check(bpy.ops.sketchbone.pose_chain() == {"FINISHED"}, "pose_chain from the first view")
top = look({"eye": [0.3, 4.0, 0.21], "target": [0.3, 0.9, 0.2], "up": [0, 0, -1], "fov_y_deg": 40,
            "width": 1024, "height": 768})
scene.frame_set(6)
draw(top, top.project(along), depth=2.5)
# (the pose kept: resolving by the pose alone, which this pose allows, moves no surface and
# makes no shape key)
check(bpy.ops.sketchbone.pose_chain(resolve=True, resolve_pose=False) == {"FINISHED"},
      "pose_chain from above, resolving with the pose kept")
report = session.resolve_report
print(f"resolve: {report['before']['intersecting_face_pairs']} -> "
      f"{report['after']['intersecting_face_pairs']} new face pairs, {report['moved_vertices']} moved")
check(report["before"]["intersecting_face_pairs"] > 0 and report["after"]["intersecting_face_pairs"] == 0,
      "the pose intersected and was resolved")
check(report["pose_blend"] == 0, "the pose was kept")
check(obj2.data.shape_keys is not None and "frame_6_resolved" in obj2.data.shape_keys.key_blocks,
      "the resolution is a shape key")
resolved = evaluated(6)
worst = np.abs(resolved - session.positions).max() / diagonal
print(f"Blender's resolved mesh against the session's: {worst:.2g} of the diagonal")
check(worst < 1e-5, "the resolved mesh, shape key and armature, is the session's within 1e-5")
moves = np.abs(session.surface_moves).max()
check(moves > 1e-3 * diagonal, f"resolving moved the surface ({moves:.3g})")
check(np.abs(evaluated(8) - resolved).max() > 0.5 * moves, "the shape key is off after its frame")

# A whole character's first two chains (examples/creature_character.json): a leg posed from
# two views, then its foot selected on the posed leg (nested: it hangs from the leg's last
# bone) and posed. One armature holds both chains as one tree; Blender's mesh is run's.
with open(os.path.join(examples, "creature_character.json")) as f:
    character = json.load(f)
steps3 = [s for s in character["steps"][:10] if "key" not in s]
obj3 = bpy.data.objects.new("creature3", mesh.copy())
scene.collection.objects.link(obj3)
bpy.context.view_layer.objects.active = obj3
obj = obj3
cam = look(character["camera"])
frame = 20
for s in steps3:
    (kind, value), = s.items()
    if kind == "camera":
        cam = look(value)
    elif kind == "select":
        for stroke in value["strokes"]:
            draw(cam, stroke)
        check(bpy.ops.sketchbone.select_limb(strokes=2, bones=value["bones"]) == {"FINISHED"},
              f"select_limb (chain {addon.SESSIONS['creature3'].chain_count - 1 if 'creature3' in addon.SESSIONS else 0})")
    elif kind == "deform":
        frame += 1
        scene.frame_set(frame)
        draw(cam, value["target"])
        check(bpy.ops.sketchbone.pose_chain() == {"FINISHED"}, f"pose_chain at frame {frame}")
session3 = addon.SESSIONS["creature3"]
rig3 = bpy.data.objects["creature3_sketchbone"]
parent = session3.chain_parent(1)
check(session3.chain_count == 2 and parent is not None and parent["chain"] == 0, f"the foot hangs from the leg: {parent}")
expected_parent = f"chain0_bone{parent['bone']}" if parent else None
check(rig3.data.bones["chain1_bone0"].parent is not None
      and rig3.data.bones["chain1_bone0"].parent.name == expected_parent,
      f"the foot's first bone hangs from {expected_parent} in the armature")
ran3 = run_posed(character["mesh"], character["camera"], steps3)
worst = np.abs(evaluated(frame) - ran3).max() / diagonal
print(f"Blender's posed character (a leg and its nested foot) against sketchbone run's: {worst:.2g} of the diagonal")
check(worst < 1e-5, "the nested chain's pose is sketchbone's within 1e-5 of the diagonal")
# Before it was posed, the foot is at rest: the frame it was selected at is the leg's pose.
leg = run_posed(character["mesh"], character["camera"], steps3[:6])
worst = np.abs(evaluated(frame - 1) - leg).max() / diagonal
check(worst < 1e-5, f"at the frame the foot was selected, the leg's pose and the foot at rest ({worst:.2g})")
sys.exit(1 if failures else 0)
