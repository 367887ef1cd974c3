#pragma once
// glTF 2.0 export of a rigged session (through tinygltf): the rest mesh, a skin whose
// joints are the rig's bones plus one fixed joint for the rest of the mesh, and one
// animation with a keyframe per pose, one second apart, so that Blender or three.js plays
// the session back. Bone b's node sits at its rest joint, a child of bone b-1; its local
// translation is the rest bone before it (constant, since bone lengths are kept) and its
// local rotation R_{b-1}^-1 R_b; the inverse bind matrix of bone b is a translation by minus
// its rest joint. glTF players blend linearly; the file's "extras" say how sketchbone
// skinned it ("dual_quaternion" or "linear"). Where resolving intersections moved vertices
// beyond what skinning puts there (its surface stage), each such keyframe has a morph
// target, weighted 1 at that keyframe and 0 at the others: the moves taken back through
// each vertex's blended bone rotations, since glTF morphs the rest mesh before it skins.

#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/result.h"
#include "deform/skinning.h"
#include "skeleton/rig.h"

namespace sketchbone::deform {

/// A pose to play at a time, and the moves that the surface stage of resolving made after
/// skinning it (posed positions minus skinned ones, per vertex; empty: none).
struct Keyframe {
  Pose pose;
  std::vector<Eigen::Vector3d> surface_moves;
  double time = 0;  // seconds; increasing from keyframe to keyframe
};

/// Writes `path` (.glb binary, .gltf text with the buffer embedded), whole or not at all.
/// @return ok, or Error{unsupported_format | write_failed}
Status export_gltf(const Mesh& rest, const skeleton::Rig& rig,
                   const std::vector<Keyframe>& keyframes, Skinning skinning,
                   const std::string& path);

}  // namespace sketchbone::deform
