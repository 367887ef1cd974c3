#pragma once
// glTF 2.0 export of a rigged session (through tinygltf): the rest mesh, a skin whose
// joints are the rig's bones plus one fixed joint for the rest of the mesh, and one
// animation with a keyframe per pose, one second apart, so that Blender or three.js plays
// the session back. Bone b's node sits at its rest joint, a child of bone b-1; its local
// translation is the rest bone before it (constant, since bone lengths are kept) and its
// local rotation R_{b-1}^-1 R_b; the inverse bind matrix of bone b is a translation by minus
// its rest joint. glTF players blend linearly; the file's "extras" say how sketchbone
// skinned it ("dual_quaternion" or "linear").

#include <string>
#include <vector>

#include "deform/skinning.h"
#include "selection/mesh.h"
#include "selection/result.h"
#include "skeleton/rig.h"

namespace sketchbone::deform {

/// Writes `path` (.glb binary, .gltf text with the buffer embedded), whole or not at all.
/// @return ok, or Error{unsupported_format | write_failed}
Status export_gltf(const selection::Mesh& rest, const skeleton::Rig& rig,
                   const std::vector<Pose>& keyframes, Skinning skinning, const std::string& path);

}  // namespace sketchbone::deform
