#pragma once
// Poses for tests, and the target strokes a person would draw for them.

#include <numbers>
#include <vector>

#include "core/camera.h"
#include "deform/pose_fit.h"
#include "selection/surface_stroke.h"
#include "skeleton/rig.h"

namespace sketchbone::testing {

/// The stroke a person would draw for a pose: the posed skeleton through the camera.
inline selection::ScreenStroke target_of(const skeleton::Rig& rig, const deform::Pose& pose,
                                         const Camera& camera) {
  const auto joints = deform::posed_joints(rig, pose);
  selection::ScreenStroke s;
  for (int b = 0; b < rig.bones(); ++b)
    for (int k = b == 0 ? 0 : 1; k <= 20; ++k)
      if (auto p = project_to_pixel(camera, joints[b] + k / 20.0 * (joints[b + 1] - joints[b])))
        s.push_back(*p);
  return s;
}

/// Each bone turned by its own angle (degrees) about `axis` on top of the one before it.
inline deform::Pose bend(const std::vector<double>& degrees, const Eigen::Vector3d& axis) {
  deform::Pose p;
  double total = 0;
  for (double d : degrees) {
    total += d;
    p.rotations.emplace_back(Eigen::AngleAxisd(total * std::numbers::pi / 180, axis.normalized()));
  }
  return p;
}

}  // namespace sketchbone::testing
