#pragma once
// glTF 2.0 export of a rigged session (through tinygltf): the rest mesh, one skin whose
// joints form the skeleton tree (a fixed root joint for the rest of the mesh, each chain's
// first bone a child of the bone it hangs from, each next bone a child of the one before),
// and one animation with a keyframe per pose of the whole character at its time, so that
// Blender or three.js plays the session back. A bone's node sits at its start joint; its
// world transform at a keyframe is its whole motion (the tree's) times a translation to
// its rest start joint, its local TRS that relative to its parent node (rotation and
// translation keyed); the inverse bind matrix of a bone is a translation by minus its rest
// start joint. Each vertex is bound to up to eight joints (JOINTS_0/1, WEIGHTS_0/1; beyond
// eight shares, the eight largest renormalised). glTF players blend linearly; the file's
// "extras" say how sketchbone skinned it ("dual_quaternion" or "linear"). Where resolving
// intersections moved vertices beyond what skinning puts there (its surface stage), each
// such keyframe has a morph target, weighted 1 at that keyframe and 0 at the others: the
// moves taken back through each vertex's blended bone rotations, since glTF morphs the
// rest mesh before it skins.

#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/result.h"
#include "deform/skinning.h"
#include "deform/skeleton_tree.h"

namespace sketchbone::deform {

/// A pose to play at a time, and the moves that the surface stage of resolving made after
/// skinning it (posed positions minus skinned ones, per vertex; empty: none).
struct Keyframe {
  std::vector<Pose> poses;  // per chain of the tree
  std::vector<Eigen::Vector3d> surface_moves;
  double time = 0;  // seconds; increasing from keyframe to keyframe
};

/// Writes `path` (.glb binary, .gltf text with the buffer embedded), whole or not at all.
/// @return ok, or Error{unsupported_format | write_failed}
Status export_gltf(const Mesh& rest, const SkeletonTree& tree,
                   const std::vector<Keyframe>& keyframes, Skinning skinning,
                   const std::string& path);

}  // namespace sketchbone::deform
