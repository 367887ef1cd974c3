"""Blender 3.4 imports a whole character's glTF as one armature whose bones are the
skeleton tree, and plays it back as sketchbone posed it.

Run inside Blender: blender -b --python-exit-code 1 --python blender_import.py -- \
    SKETCHBONE EXAMPLES_DIR
It runs examples/creature_character.json with sketchbone, imports the glTF, checks the
armature (one root joint "fixed", every chain's first bone parented as the report says,
each next bone to the one before, a vertex group per joint) and, with the Armature
modifier's Preserve Volume (Blender's dual quaternions, as sketchbone skins), the mesh at
the last keyframe against the posed mesh sketchbone saved: within 1e-5 of the diagonal.
Exits 77 (skipped) where Blender's Python has no numpy (its glTF importer needs it).
"""
import json
import os
import subprocess
import sys
import tempfile

import bpy

try:
    import numpy as np
except ImportError:
    print("Blender's Python has no numpy (python3-numpy): skipped")
    sys.exit(77)
if not hasattr(np, "bool"):  # Blender 3.4's glTF importer still says np.bool (numpy >= 1.24)
    np.bool = bool

sketchbone, examples = sys.argv[sys.argv.index("--") + 1:][:2]
tmp = tempfile.mkdtemp()
subprocess.run([sketchbone, "run", os.path.join(examples, "creature_character.json"),
                "--out", tmp, "-q"], check=True)
report = json.load(open(os.path.join(tmp, "report.json")))

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=os.path.join(tmp, "character.glb"))
arms = [o for o in bpy.data.objects if o.type == "ARMATURE"]
meshes = [o for o in bpy.data.objects if o.type == "MESH"]
assert len(arms) == 1 and len(meshes) == 1, (arms, meshes)
bones = arms[0].data.bones
chains = report["chains"]
assert len(bones) == 1 + sum(c["bones"] for c in chains), len(bones)
roots = [b.name for b in bones if b.parent is None]
assert roots == ["fixed"], roots
for c, chain in enumerate(chains):
    for b in range(chain["bones"]):
        bone = bones[f"chain{c}_bone{b}"]
        if b > 0:
            want = f"chain{c}_bone{b - 1}"
        elif chain["parent"] is None:
            want = "fixed"
        else:
            want = f"chain{chain['parent']['chain']}_bone{chain['parent']['bone']}"
        assert bone.parent.name == want, (bone.name, bone.parent.name, want)
mesh = meshes[0]
assert len(mesh.vertex_groups) == len(bones), len(mesh.vertex_groups)

posed = np.array([[float(x) for x in line.split()[1:4]]
                  for line in open(os.path.join(tmp, "character_posed.obj"))
                  if line.startswith("v ")])
for modifier in mesh.modifiers:
    if modifier.type == "ARMATURE":
        modifier.use_deform_preserve_volume = True
scene = bpy.context.scene
start, end = bpy.data.actions[0].frame_range
scene.frame_set(int(round(end)))
evaluated = mesh.evaluated_get(bpy.context.evaluated_depsgraph_get())
world = np.array(mesh.matrix_world)
points = np.array([world[:3, :3] @ np.array(v.co) + world[:3, 3]
                   for v in evaluated.data.vertices])
# glTF's +y up is Blender's +z up: Blender's (x, y, z) is glTF's (x, z, -y).
gltf = np.stack([points[:, 0], points[:, 2], -points[:, 1]], axis=1)
worst = 0.0  # each Blender vertex to the nearest posed vertex (the importer may split them)
for i in range(0, len(gltf), 500):
    d = np.sqrt(((gltf[i:i + 500, None, :] - posed[None, :, :]) ** 2).sum(-1)).min(1)
    worst = max(worst, float(d.max()))
diagonal = float(np.linalg.norm(posed.max(0) - posed.min(0)))
print(f"blender: {len(bones)} bones, one root; the last keyframe within "
      f"{worst / diagonal:.2e} of the diagonal of sketchbone's posed mesh")
assert worst <= 1e-5 * diagonal
