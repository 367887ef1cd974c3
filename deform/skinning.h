#pragma once
// A pose of a rig and the skinned mesh. A pose gives every bone a rotation from its rest
// orientation; the root joint stays where it is and every other joint follows from the
// bones before it, so bone lengths are kept exactly. The ROI is skinned by dual-quaternion
// blending (no candy-wrapper collapse at a twisted joint) or linear blending.

#include <Eigen/Geometry>
#include <vector>

#include "core/mesh.h"
#include "core/rigid_motion.h"
#include "skeleton/rig.h"

namespace sketchbone::deform {

struct Pose {
  std::vector<Eigen::Quaterniond> rotations;  // per bone: rest direction to posed (unit)

  static Pose rest(const skeleton::Rig& rig);
};

/// Posed joints, root first: the root at rest, each next one a bone length further along
/// the bone's rotated rest direction.
std::vector<Eigen::Vector3d> posed_joints(const skeleton::Rig& rig, const Pose& pose);

using ::sketchbone::RigidMotion;

/// Each bone's motion from rest to pose (about its rest start joint).
std::vector<RigidMotion> bone_motions(const skeleton::Rig& rig, const Pose& pose);

enum class Skinning { kDualQuaternion, kLinear };

struct SkinOptions {
  Skinning method = Skinning::kDualQuaternion;
  unsigned threads = 0;  // 0: one per core (small ROIs use one)
};

/// Writes the skinned positions of the rig's vertices into `positions` (indexed by vertex,
/// the rest positions for every other vertex), from the rest positions `rest`.
void skin(const skeleton::Rig& rig, const Pose& pose, const std::vector<Eigen::Vector3d>& rest,
          std::vector<Eigen::Vector3d>& positions, const SkinOptions& options = {});

/// Points bound with the same influences (a cut's polygon) skinned by dual quaternions.
std::vector<Eigen::Vector3d> skin_points(const skeleton::Rig& rig, const Pose& pose,
                                         const skeleton::Influences& influences,
                                         const std::vector<Eigen::Vector3d>& points);

/// Sets the mesh's points to `positions` for the rig's vertices and updates the face and
/// vertex normals around them.
void apply_positions(const skeleton::Rig& rig, const std::vector<Eigen::Vector3d>& positions,
                     Mesh& mesh);
/// The same for the given vertices (ascending), whichever they are.
void apply_positions(const std::vector<int>& vertices,
                     const std::vector<Eigen::Vector3d>& positions, Mesh& mesh);

}  // namespace sketchbone::deform
