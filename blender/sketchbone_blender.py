"""sketchbone for Blender: select a limb of the active mesh with one or two annotation
strokes, get an Armature with the chain's bones and vertex groups from sketchbone's
binding, and pose the chain with a target stroke from any view (pose-mode bone rotations,
keyframed), resolving the self-intersections as shape keys if asked.

It runs sketchbone's Python module (`import sketchbone`): Blender 3.4 from Debian runs the
system's Python 3.11, which imports the module built in sketchbone's build/python/ (set the
folder in the add-on's preferences, or SKETCHBONE_PYTHON in the environment).

Draw with the Annotate tool in the 3D viewport (any placement), then, in the sidebar's
sketchbone tab (or F3): "Select limb" takes the last two strokes (or one, along the limb);
"Pose chain" takes the last stroke as the target. The view they were drawn in is the
viewport's (or the scene camera's when there is no viewport, as in `blender -b`).
"""

bl_info = {
    "name": "sketchbone",
    "author": "the sketchbone developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > sketchbone",
    "description": "Select, rig and pose a limb by sketching strokes",
    "category": "Rigging",
}

import math
import os
import sys

import bpy
import numpy as np
from mathutils import Matrix, Vector

FIXED_BONE = "fixed"  # the bone of the rest of the mesh: it never moves

# One sketchbone session per mesh object (by name), for this Blender run only: the session
# holds the selection history, which a .blend file does not keep.
SESSIONS = {}


def import_sketchbone(folder=None):
    """The sketchbone module, from `folder`, SKETCHBONE_PYTHON or sys.path."""
    for path in (folder, os.environ.get("SKETCHBONE_PYTHON")):
        if path and path not in sys.path:
            sys.path.insert(0, path)
    import sketchbone  # noqa: E402  (raises ImportError with Python's own message)
    return sketchbone


def _module(context=None):
    prefs = None
    if context is not None and __name__ in context.preferences.addons:
        prefs = context.preferences.addons[__name__].preferences
    return import_sketchbone(prefs.module_folder if prefs else None)


# --------------------------------------------------------------------------------------
# Views: a sketchbone camera for the view the strokes were drawn in


def camera_of_object(sb, camera_object, scene):
    """The sketchbone camera of a Blender camera object, at the scene's render size."""
    render = scene.render
    width = round(render.resolution_x * render.resolution_percentage / 100)
    height = round(render.resolution_y * render.resolution_percentage / 100)
    data = camera_object.data
    m = camera_object.matrix_world
    eye = m.translation
    forward = -(m.to_3x3() @ Vector((0, 0, 1))).normalized()
    up = (m.to_3x3() @ Vector((0, 1, 0))).normalized()
    fit = data.sensor_fit
    if fit == "AUTO":
        fit = "HORIZONTAL" if width >= height else "VERTICAL"
    aspect = width / height
    if data.type == "ORTHO":
        ortho_height = data.ortho_scale if fit == "VERTICAL" else data.ortho_scale / aspect
        return sb.Camera(eye=tuple(eye), target=tuple(eye + forward), up=tuple(up),
                         width=width, height=height, ortho_height=ortho_height)
    if fit == "VERTICAL":
        fov_y = 2 * math.atan(data.sensor_height / (2 * data.lens))
    else:
        fov_y = 2 * math.atan(math.tan(2 * math.atan(data.sensor_width / (2 * data.lens)) / 2) / aspect)
    return sb.Camera(eye=tuple(eye), target=tuple(eye + forward), up=tuple(up),
                     fov_y_deg=math.degrees(fov_y), width=width, height=height)


def camera_of_viewport(sb, region, region_3d):
    """The sketchbone camera of a 3D viewport (its region's size and projection)."""
    view = region_3d.view_matrix.inverted()
    eye = view.translation
    forward = -(view.to_3x3() @ Vector((0, 0, 1))).normalized()
    up = (view.to_3x3() @ Vector((0, 1, 0))).normalized()
    p = region_3d.window_matrix
    if region_3d.is_perspective:
        return sb.Camera(eye=tuple(eye), target=tuple(eye + forward), up=tuple(up),
                         fov_y_deg=math.degrees(2 * math.atan(1 / p[1][1])),
                         width=region.width, height=region.height)
    return sb.Camera(eye=tuple(eye), target=tuple(eye + forward), up=tuple(up),
                     width=region.width, height=region.height, ortho_height=2 / p[1][1])


def viewport(context):
    """The 3D viewport an operator runs in, its main region and its view (from the viewport
    itself, its sidebar or F3), or (None, None)."""
    area = context.area
    if area is None or area.type != "VIEW_3D":
        return None, None
    region = next((r for r in area.regions if r.type == "WINDOW"), None)
    return region, area.spaces.active.region_3d


def view_camera(sb, context):
    """The camera of the view the strokes were drawn in: the viewport's (looking through the
    scene camera: the camera's), else the scene camera's."""
    region, region_3d = viewport(context)
    if region is not None and region_3d is not None and region_3d.view_perspective != "CAMERA":
        return camera_of_viewport(sb, region, region_3d)
    if context.scene.camera is None:
        raise RuntimeError("there is no view: draw in a 3D viewport, or give the scene a camera")
    return camera_of_object(sb, context.scene.camera, context.scene)


# --------------------------------------------------------------------------------------
# Strokes: the annotation tool's, as pixels of the view


def annotation_frame(scene):
    """The active annotation layer's frame shown now: the last at or before the current
    frame (None: nothing drawn)."""
    data = scene.grease_pencil
    if data is None or data.layers.active is None:
        return None
    layer = data.layers.active
    if layer.active_frame is not None:
        return layer.active_frame
    shown = [f for f in layer.frames if f.frame_number <= scene.frame_current]
    return max(shown, key=lambda f: f.frame_number) if shown else None


def annotation_strokes(context):
    """The strokes of the active annotation layer's frame shown now, oldest first."""
    frame = annotation_frame(context.scene)
    return [] if frame is None else list(frame.strokes)


def stroke_pixels(camera, stroke):
    """A stroke's pixels in the camera: a stroke placed in 3D (at the cursor or on the
    surface) projected; one placed on the view ("View" placement: its points are
    percentages of the view, y up) scaled to its pixels."""
    points = np.array([tuple(p.co) for p in stroke.points], dtype=float).reshape(-1, 3)
    if stroke.display_mode == "3DSPACE":
        return camera.project(points)
    if stroke.display_mode == "SCREEN":
        return np.column_stack([points[:, 0] / 100 * camera.width, (1 - points[:, 1] / 100) * camera.height])
    raise RuntimeError(f"an annotation stroke placed in {stroke.display_mode} is not in the 3D view: "
                       "draw it in the 3D viewport")


def take_strokes(context, camera, count, consume):
    strokes = annotation_strokes(context)
    if len(strokes) < count:
        raise RuntimeError(f"draw {count} annotation stroke{'s' if count > 1 else ''} first "
                           f"(the layer has {len(strokes)})")
    taken = strokes[-count:]
    pixels = [stroke_pixels(camera, s) for s in taken]
    if consume:
        frame = annotation_frame(context.scene)
        for s in taken:
            frame.strokes.remove(s)
    return pixels


# --------------------------------------------------------------------------------------
# The session of a mesh object, its armature and its pose


def world_vertices(obj):
    mesh = obj.data
    co = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    m = np.array(obj.matrix_world)
    return co @ m[:3, :3].T + m[:3, 3]


def session_of(sb, obj):
    """The sketchbone session of a mesh object, opened on its world-space triangles."""
    session = SESSIONS.get(obj.name)
    if session is not None:
        return session
    mesh = obj.data
    mesh.calc_loop_triangles()
    faces = np.empty(3 * len(mesh.loop_triangles), dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", faces)
    session = sb.Session.from_arrays(world_vertices(obj), faces.reshape(-1, 3), name=obj.name)
    SESSIONS[obj.name] = session
    return session


def rig_name(obj):
    return obj.name + "_sketchbone"


def build_armature(context, obj, session):
    """The armature of the session's skeleton tree (every chain), the mesh's vertex groups
    from the binding, and an Armature modifier skinning as sketchbone does."""
    name = rig_name(obj)
    arm_obj = bpy.data.objects.get(name)
    if arm_obj is None:
        arm_obj = bpy.data.objects.new(name, bpy.data.armatures.new(name))
        context.scene.collection.objects.link(arm_obj)
    arm_obj.matrix_world = Matrix.Identity(4)  # bones in world space, as the session's
    bones = session.bones
    previous = context.view_layer.objects.active
    context.view_layer.objects.active = arm_obj
    mode = arm_obj.mode
    bpy.ops.object.mode_set(mode="EDIT")
    edit = arm_obj.data.edit_bones
    for b in list(edit):
        edit.remove(b)
    fixed = edit.new(FIXED_BONE)
    size = float(np.linalg.norm(np.ptp(world_vertices(obj), axis=0)))
    fixed.head, fixed.tail = (0, 0, 0), (0, 0, 0.05 * size)
    made = []
    for b in bones:
        e = edit.new(b["name"])
        e.head, e.tail = Vector(b["head"]), Vector(b["tail"])
        e.use_connect = False
        made.append(e)
    for b, e in zip(bones, made):
        e.parent = fixed if b["parent"] < 0 else made[b["parent"]]
    bpy.ops.object.mode_set(mode="OBJECT")
    for pb in arm_obj.pose.bones:
        pb.rotation_mode = "QUATERNION"
    context.view_layer.objects.active = previous
    if mode != "OBJECT" and previous is arm_obj:
        bpy.ops.object.mode_set(mode=mode)

    # Vertex groups: the fixed share and each bone's, exactly as bound.
    weights = session.skin_weights
    names = [FIXED_BONE] + [b["name"] for b in bones]
    for group in list(obj.vertex_groups):
        if group.name == FIXED_BONE or group.name.startswith("chain"):
            obj.vertex_groups.remove(group)
    for column, group_name in enumerate(names):
        group = obj.vertex_groups.new(name=group_name)
        w = weights[:, column]
        for v in np.flatnonzero(w > 0):
            group.add([int(v)], float(w[v]), "REPLACE")
    modifier = obj.modifiers.get("sketchbone") or obj.modifiers.new("sketchbone", "ARMATURE")
    modifier.object = arm_obj
    modifier.use_vertex_groups = True
    modifier.use_bone_envelopes = False
    modifier.use_deform_preserve_volume = session.skinning == "dual_quaternion"
    return arm_obj


def apply_pose(arm_obj, session, frame):
    """Sets every bone's pose-mode rotation and location to the session's pose and keys
    them at `frame` (None: not keyed): each bone's armature-space pose matrix is its motion
    times its rest."""
    motions = [Matrix(m.tolist()) for m in session.bone_motions()]
    rest = {b.name: b.matrix_local.copy() for b in arm_obj.data.bones}
    bones = session.bones
    posed = {FIXED_BONE: rest[FIXED_BONE]}
    for g, b in enumerate(bones):
        posed[b["name"]] = motions[g] @ rest[b["name"]]
    for b in bones:
        parent = FIXED_BONE if b["parent"] < 0 else bones[b["parent"]]["name"]
        relative_rest = rest[parent].inverted() @ rest[b["name"]]
        basis = relative_rest.inverted() @ posed[parent].inverted() @ posed[b["name"]]
        pb = arm_obj.pose.bones[b["name"]]
        pb.matrix_basis = basis
        if frame is not None:
            pb.keyframe_insert("location", frame=frame, group=b["name"])
            pb.keyframe_insert("rotation_quaternion", frame=frame, group=b["name"])


def key_rest(arm_obj, frame, prefix=""):
    """Keys the bones whose names start with `prefix` (all: "") at rest at `frame`."""
    for pb in arm_obj.pose.bones:
        if not pb.name.startswith(prefix):
            continue
        pb.matrix_basis = Matrix.Identity(4)
        pb.keyframe_insert("location", frame=frame, group=pb.name)
        pb.keyframe_insert("rotation_quaternion", frame=frame, group=pb.name)


def blended_rotations(session):
    """Each vertex's rotation as the Armature modifier blends its bones' (n, 3, 3): with
    Preserve Volume (dual quaternions) the rotation of the normalised blend of their
    quaternions, each turned to the side of the heaviest; otherwise the blend of their
    matrices. A vertex of no bone keeps the identity."""
    weights = session.skin_weights
    motions = session.bone_motions()
    if session.skinning != "dual_quaternion":
        rotations = np.array([np.eye(3)] + [m[:3, :3] for m in motions])
        blended = np.einsum("vb,bij->vij", weights, rotations)
    else:
        quats = np.array([(1.0, 0.0, 0.0, 0.0)] +
                         [tuple(Matrix(m[:3, :3].tolist()).to_quaternion()) for m in motions])  # w x y z
        heaviest = quats[np.argmax(weights, axis=1)]
        signs = np.sign(np.einsum("vq,bq->vb", heaviest, quats))
        signs[signs == 0] = 1
        q = np.einsum("vb,vb,bq->vq", weights, signs, quats)
        q /= np.maximum(np.linalg.norm(q, axis=1), 1e-300)[:, None]
        w, x, y, z = q.T
        blended = np.stack([
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1)], axis=1)
    blended[weights.sum(axis=1) == 0] = np.eye(3)
    return blended


def add_resolved_shape_key(obj, session, frame):
    """What resolving moved beyond the skinning, as a shape key keyed 1 at `frame` and 0 a
    frame before and after (posed again at that frame: replaced): shape keys apply before
    the armature, so each move is taken back through the vertex's blended bone rotation as
    the modifier blends it."""
    moves = session.surface_moves
    if moves is None or not np.any(moves):
        return None
    back = np.linalg.solve(blended_rotations(session), moves[:, :, None])[:, :, 0]
    # World offsets into the object's frame: x_world = M x_local, so d_local = M^-1 d_world.
    back = back @ np.linalg.inv(np.array(obj.matrix_world)[:3, :3]).T
    if obj.data.shape_keys is None:
        obj.shape_key_add(name="Basis", from_mix=False)
    name = f"frame_{frame}_resolved"
    if name in obj.data.shape_keys.key_blocks:  # posed again at this frame: replaced
        obj.shape_key_remove(obj.data.shape_keys.key_blocks[name])
    key = obj.shape_key_add(name=name, from_mix=False)
    co = np.empty(3 * len(obj.data.vertices))
    obj.data.vertices.foreach_get("co", co)
    key.data.foreach_set("co", (co.reshape(-1, 3) + back).ravel())
    for f, value in ((frame - 1, 0.0), (frame, 1.0), (frame + 1, 0.0)):
        key.value = value
        key.keyframe_insert("value", frame=f)
    return key


# --------------------------------------------------------------------------------------
# Operators and the panel


def _mesh_object(context):
    obj = context.active_object
    if obj is None or obj.type != "MESH":
        raise RuntimeError("make a mesh the active object")
    return obj


def _selected(context):
    """The active mesh and its session, which has a selection."""
    obj = _mesh_object(context)
    session = SESSIONS.get(obj.name)
    if session is None:
        raise RuntimeError("select a limb first")
    return obj, session


def _report_error(operator, error, sb):
    code = getattr(error, "code", None)
    operator.report({"ERROR"}, f"sketchbone: {code}: {error.message}" if code else f"sketchbone: {error}")
    return {"CANCELLED"}


class SKETCHBONE_OT_select_limb(bpy.types.Operator):
    """Select a limb of the active mesh with the last annotation strokes and rig it"""
    bl_idname = "sketchbone.select_limb"
    bl_label = "Select limb"
    # No redo panel and no Ctrl+Z: the session is not part of Blender's undo (its own Undo
    # step undoes it and rebuilds the armature), and a redo would select again.
    bl_options = set()

    strokes: bpy.props.IntProperty(name="Strokes", description="Two across the limb, or one along it",
                                   default=2, min=1, max=2)
    bones: bpy.props.IntProperty(name="Bones", description="Bones of the chain (0: automatic)",
                                 default=0, min=0, max=32)
    consume: bpy.props.BoolProperty(name="Remove the strokes", default=True)

    def execute(self, context):
        sb = _module(context)
        try:
            obj = _mesh_object(context)
            session = session_of(sb, obj)
            camera = view_camera(sb, context)
            session.camera = camera
            pixels = take_strokes(context, camera, self.strokes, self.consume)
            options = {"bones": self.bones} if self.bones else {}
            session.select(pixels, **options)
            arm_obj = build_armature(context, obj, session)
            scene = context.scene
            if session.chain_count == 1:
                key_rest(arm_obj, scene.frame_start)
            else:  # the earlier chains keep their keys; the new one is at rest until posed
                chain = f"chain{session.current_chain}_"
                key_rest(arm_obj, scene.frame_start, chain)
                key_rest(arm_obj, scene.frame_current, chain)
                apply_pose(arm_obj, session, None)  # every other bone as posed now, unkeyed
        except (sb.Error, RuntimeError) as e:
            return _report_error(self, e, sb)
        sel = session.selection
        self.report({"INFO"}, f"sketchbone: chain {session.current_chain}: {len(sel.joints) - 1} bones, "
                              f"{len(sel.roi)} vertices")
        return {"FINISHED"}


class SKETCHBONE_OT_pose_chain(bpy.types.Operator):
    """Pose the current chain so that, seen from this view, it follows the last annotation stroke"""
    bl_idname = "sketchbone.pose_chain"
    bl_label = "Pose chain"
    bl_options = set()  # as select_limb

    resolve: bpy.props.BoolProperty(name="Resolve intersections (shape key)", default=False)
    resolve_pose: bpy.props.BoolProperty(
        name="Resolving may move the pose",
        description="Resolving may turn the limb within the fit budget (else only the surface moves)",
        default=True)
    consume: bpy.props.BoolProperty(name="Remove the stroke", default=True)

    def execute(self, context):
        sb = _module(context)
        try:
            obj, session = _selected(context)
            camera = view_camera(sb, context)
            session.camera = camera
            (target,) = take_strokes(context, camera, 1, self.consume)
            session.deform(target, resolve=False)
            if self.resolve:
                session.resolve(pose=self.resolve_pose)
            arm_obj = bpy.data.objects[rig_name(obj)]
            frame = context.scene.frame_current
            apply_pose(arm_obj, session, frame)
            if self.resolve:
                add_resolved_shape_key(obj, session, frame)
        except (sb.Error, RuntimeError, KeyError) as e:
            return _report_error(self, e, sb)
        fit = session.deform_report["fit"]
        self.report({"INFO"}, f"sketchbone: posed within {fit['rms_px']:.1f} px rms, keyed at frame {frame}")
        return {"FINISHED"}


class SKETCHBONE_OT_undo(bpy.types.Operator):
    """Undo the last sketchbone step of the active mesh (its armature is rebuilt)"""
    bl_idname = "sketchbone.undo"
    bl_label = "Undo step"

    def execute(self, context):
        sb = _module(context)
        try:
            obj, session = _selected(context)
            session.undo()
            if session.chain_count:
                apply_pose(build_armature(context, obj, session), session, context.scene.frame_current)
        except (sb.Error, RuntimeError) as e:
            return _report_error(self, e, sb)
        return {"FINISHED"}


class SKETCHBONE_PT_panel(bpy.types.Panel):
    bl_label = "sketchbone"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "sketchbone"

    def draw(self, context):
        col = self.layout.column()
        col.operator("sketchbone.select_limb")
        col.operator("sketchbone.pose_chain")
        col.operator("sketchbone.undo")


class SKETCHBONE_preferences(bpy.types.AddonPreferences):
    bl_idname = __name__
    module_folder: bpy.props.StringProperty(name="sketchbone module folder", subtype="DIR_PATH",
                                            description="The folder of sketchbone's Python module (build/python)")

    def draw(self, context):
        self.layout.prop(self, "module_folder")


CLASSES = (SKETCHBONE_OT_select_limb, SKETCHBONE_OT_pose_chain, SKETCHBONE_OT_undo, SKETCHBONE_PT_panel,
           SKETCHBONE_preferences)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)


def unregister():
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
    SESSIONS.clear()
