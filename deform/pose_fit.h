#pragma once
// The pose that makes the skeleton, seen through a camera, follow a target stroke (the
// seed's future work, §6), fitted with Ceres. Unknowns: each bone's rotation, a unit
// quaternion on its manifold; the root joint stays, and bone lengths are kept exactly by
// construction. Residuals, all scale-free: points along the posed bones projected through
// each target's camera against the target stroke at the same fraction of arc length from
// the root (which end of the stroke is the root is found from the root joint's
// projection); smoothness between consecutive bones; little twist about the bones; little
// change along the depth that no view sees. Earlier targets, from other
// views, stay as constraints: two views pin the pose in 3D.

#include <Eigen/Core>
#include <vector>

#include "deform/skinning.h"
#include "selection/camera.h"
#include "selection/result.h"

namespace sketchbone::deform {

/// A target stroke and the camera it was drawn in.
struct Target {
  selection::Camera camera;
  std::vector<Eigen::Vector2d> stroke;  // pixels, from either end
};

struct FitOptions {
  int samples_per_bone = 6;   // points per bone matched against the stroke
  double smoothness = 0.005;  // per radian of rotation between consecutive bones
  double twist = 0.05;        // per radian of turn about a bone since the previous pose
  double depth = 0.02;        // per limb length of joint motion along the newest view
  int max_iterations = 100;   // per solve
  int max_rounds = 8;         // solves, each with the correspondence the last one gave
};

struct ViewFit {
  double rms_px = 0, max_px = 0;
};

struct FitReport {
  double rms_px = 0, max_px = 0;  // the newest target's
  std::vector<ViewFit> views;     // per target, oldest first
  int iterations = 0;
  bool converged = false;
  double bone_length_change = 0;  // largest relative change of a bone's length
};

/// Fits `pose` (the start, and the previous pose the regularisers keep to) to the targets;
/// the last target is the newest.
/// @return the report, or Error{invalid_stroke} for a target of fewer than two finite
///         points, Error{invalid_camera}
Result<FitReport> fit_pose(const skeleton::Rig& rig, const std::vector<Target>& targets, Pose& pose,
                           const FitOptions& options = {});

/// The fit of a pose to one target, without optimising (for reports and tests).
ViewFit measure_fit(const skeleton::Rig& rig, const Pose& pose, const Target& target,
                    int samples_per_bone = 6);

}  // namespace sketchbone::deform
