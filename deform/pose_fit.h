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
#include <array>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/result.h"
#include "deform/skinning.h"
#include "selection/surface_stroke.h"

namespace sketchbone::deform {

/// A target stroke and the camera it was drawn in.
struct Target {
  Camera camera;
  std::vector<Eigen::Vector2d> stroke;  // pixels, from either end
};

/// A point the posed limb's axis must stay `clearance` away from (the resolution at the
/// pose, seed §6): a vertex of the rest of the mesh the limb entered (it does not move),
/// or a point of the limb's own axis where the limb folds onto itself (it moves with its
/// bones). Points are given at rest with their influences and move by linear blending of
/// their bones' motions.
struct Contact {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  skeleton::Influences point_influences;  // count 0: the point does not move
  std::array<Eigen::Vector3d, 2> axis;    // a segment of the limb's axis at rest
  std::array<skeleton::Influences, 2> axis_influences;
  double clearance = 0;  // world units
};

struct FitOptions {
  int samples_per_bone = 6;       // points per bone matched against the stroke
  double smoothness = 0.005;      // per radian of rotation between consecutive bones
  double twist = 0.05;            // per radian of turn about a bone away from its rest pose
  double depth = 0.02;            // per limb length of joint motion along the newest view
  int max_iterations = 100;       // per solve
  int max_rounds = 40;            // solves, each with the correspondence the last one gave
                                  // (8 ended a fit seen nearly end-on at 5 px: the
                                  // correspondence converges slowly under foreshortening)
  std::vector<Contact> contacts;  // kept clear (a one-sided penalty)
  double contact = 20;            // per limb length of a contact's clearance missing
  // Views whose targets cannot all be met share the error: the views' weights are
  // rebalanced (at most `balance_rounds` times) while the worst view is more than
  // `balance_px` off and 1.25 times as far off as the best.
  int balance_rounds = 4;
  double balance_px = 1.0;
};

struct ViewFit {
  double rms_px = 0, max_px = 0;
  double rms_px_before = 0;  // the previous pose's, against the same target
};

struct FitReport {
  double rms_px = 0, max_px = 0;  // the newest target's
  std::vector<ViewFit> views;     // per target, oldest first
  int iterations = 0;
  bool converged = false;
  double bone_length_change = 0;  // largest relative change of a bone's length
  // The earlier view that gave way most to the newest target (its rms grew by more than
  // `FitOptions::balance_px`), or -1; and by how many pixels.
  int gave_way = -1;
  double gave_way_px = 0;
  int balance_rounds = 0;  // rebalancings of the views' weights that ran
};

/// Fits `pose` (the start, and the previous pose the depth regulariser keeps to; twist is
/// kept to the rest pose) to the targets;
/// the last target is the newest.
/// @return the report, or Error{invalid_stroke} for a target of fewer than two finite
///         points or one far outside its view, Error{invalid_camera | fit_failed}
Result<FitReport> fit_pose(const skeleton::Rig& rig, const std::vector<Target>& targets, Pose& pose,
                           const FitOptions& options = {});

/// The solver's name and version ("Ceres 2.1.0").
std::string solver_version();

/// Keeps the solver's own log lines off stderr (the results say what went wrong).
void silence_solver_logs();

/// The fit of a pose to one target, without optimising (for reports and tests).
ViewFit measure_fit(const skeleton::Rig& rig, const Pose& pose, const Target& target,
                    int samples_per_bone = 6);

}  // namespace sketchbone::deform
