#include "deform/pose_fit.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <ceres/version.h>
#include <glog/logging.h>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>

#include "deform/pose_costs.h"

namespace sketchbone::deform {

std::string solver_version() { return std::string("Ceres ") + CERES_VERSION_STRING; }

void silence_solver_logs() {
  // Ceres reports through glog; sketchbone reports failures itself (fit_failed), so the
  // solver's own lines (a warning per bad residual) would only be noise on stderr.
  FLAGS_minloglevel = google::GLOG_FATAL;
}

using Eigen::Vector2d;
using Eigen::Vector3d;

using namespace costs;  // NOLINT(google-build-using-namespace): its own residuals

// The chain's samples seen through a camera, and each one's fraction of the projected
// chain's length from the root (foreshortening moves it from the 3D fraction).
// @return false when a point lies behind a perspective camera
bool projected_samples(const ChainSamples& chain, const std::vector<Vector3d>& joints,
                       const Camera& camera, std::vector<Vector2d>& px,
                       std::vector<double>& fraction) {
  px.clear();
  fraction.clear();
  const auto root = project_to_pixel(camera, joints[0]);
  if (!root) return false;
  double total = 0;
  for (std::size_t s = 0; s < chain.bone.size(); ++s) {
    const int b = chain.bone[s];
    const auto p = project_to_pixel(camera, joints[b] + chain.t[s] * (joints[b + 1] - joints[b]));
    if (!p) return false;
    total += (*p - (px.empty() ? *root : px.back())).norm();
    px.push_back(*p);
    fraction.push_back(total);
  }
  for (auto& f : fraction) f = total > 0 ? f / total : 0;
  return true;
}

ViewFit measure_fit(const skeleton::Rig& rig, const Pose& pose, const Target& target,
                    int samples_per_bone) {
  ViewFit fit;
  const auto joints = posed_joints(rig, pose);
  const auto root_px = project_to_pixel(target.camera, joints[0]);
  if (!root_px) return {1e9, 1e9};
  auto track = make_track(target, *root_px);
  if (!track.ok()) return fit;
  // Each sample against the stroke at its fraction of the projected chain's length.
  const ChainSamples chain = chain_samples(rig, std::max(1, samples_per_bone));
  std::vector<Vector2d> px;
  std::vector<double> fraction;
  if (!projected_samples(chain, joints, target.camera, px, fraction)) return {1e9, 1e9};
  double sum = 0;
  for (std::size_t s = 0; s < px.size(); ++s) {
    const double e = (px[s] - track->at(fraction[s])).norm();
    sum += e * e;
    fit.max_px = std::max(fit.max_px, e);
  }
  fit.rms_px = std::sqrt(sum / static_cast<double>(std::max<std::size_t>(px.size(), 1)));
  return fit;
}

Result<FitReport> fit_pose(const skeleton::Rig& rig, const std::vector<Target>& targets, Pose& pose,
                           const FitOptions& options) {
  const int bones = rig.bones();
  if (bones < 1 || static_cast<int>(pose.rotations.size()) != bones)
    return make_error("no_selection", "the rig has no bones to pose");
  if (targets.empty()) return make_error("invalid_stroke", "no target stroke");
  for (const auto& t : targets) {
    if (auto ok = validate_camera(t.camera); !ok.ok()) return ok.error();
    if (auto ok = selection::validate_stroke(t.camera, t.stroke); !ok.ok()) return ok.error();
  }

  const Pose previous = pose;
  const auto previous_joints = posed_joints(rig, previous);
  const ChainSamples chain = chain_samples(rig, std::max(1, options.samples_per_bone));

  std::vector<std::array<double, 4>> q(bones);
  for (int b = 0; b < bones; ++b) {
    const Eigen::Quaterniond r = pose.rotations[b].normalized();
    q[b] = {r.w(), r.x(), r.y(), r.z()};
  }
  std::vector<double*> blocks;
  for (auto& b : q) blocks.push_back(b.data());

  std::vector<Track> tracks;
  std::vector<Projector> cameras;
  for (const auto& target : targets) {
    const auto root_px = project_to_pixel(target.camera, previous_joints[0]);
    if (!root_px)
      return make_error("invalid_camera", "the limb's root is behind a target's camera");
    auto track = make_track(target, *root_px);
    if (!track.ok()) return track.error();
    tracks.push_back(std::move(track).value());
    cameras.emplace_back(target.camera);
  }

  // Where each sample lies along the chain as seen through a camera, in the current pose.
  auto seen_fractions = [&](const Camera& camera) {
    Pose now;
    for (const auto& r : q) now.rotations.emplace_back(r[0], r[1], r[2], r[3]);
    std::vector<Vector2d> px;
    std::vector<double> fraction;
    if (!projected_samples(chain, posed_joints(rig, now), camera, px, fraction))
      return chain.fraction;
    return fraction;
  };

  // The direction the views see least: a view sees across its forward direction, so the
  // smallest eigenvector of the sum of (I - f f^T). One view: its depth, unseen, is held
  // to the previous pose; views 30° or more apart see every direction, and it fades out.
  Eigen::Matrix3d seen = Eigen::Matrix3d::Zero();
  for (const auto& c : cameras)
    seen += Eigen::Matrix3d::Identity() - c.forward * c.forward.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(seen);
  const Vector3d unseen = eig.eigenvectors().col(0);
  const double depth_weight =
      options.depth *
      std::max(0.0, 1 - eig.eigenvalues()(0) / (1 - std::cos(std::numbers::pi / 6)));

  // Solved again until the correspondence settles: each solve's pose gives the samples'
  // places on the target strokes (arc length on the screen) for the next one; at most
  // `options.max_rounds` solves, stopping once no sample's place moves by 0.1% of a stroke
  // (the correspondence converges linearly: a large change of view may end a little short).
  // One problem; between solves only the samples' goals change.
  ceres::Problem problem;
  std::vector<std::vector<SampleCost*>> samples(targets.size());
  std::vector<double*> chain_blocks;
  for (std::size_t v = 0; v < targets.size(); ++v) {
    for (std::size_t k = 0; k < chain.bone.size(); ++k) {
      chain_blocks.assign(blocks.begin(), blocks.begin() + chain.bone[k] + 1);
      samples[v].push_back(
          new SampleCost(chain, cameras[v], k, Vector2d::Zero(), 1.0 / tracks[v].length));
      problem.AddResidualBlock(samples[v].back(), nullptr, chain_blocks);
    }
  }
  if (depth_weight > 0) {
    for (int k = 1; k <= bones; ++k) {
      chain_blocks.assign(blocks.begin(), blocks.begin() + k);
      problem.AddResidualBlock(new DepthCost(chain, unseen, k, previous_joints[k], depth_weight),
                               nullptr, chain_blocks);
    }
  }
  for (int b = 0; b + 1 < bones; ++b) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<SmoothCost, 3, 4, 4>(new SmoothCost{options.smoothness}),
        nullptr, q[b].data(), q[b + 1].data());
  }
  // Twist is measured from the rest pose, not from the previous one: a stroke cannot show a
  // turn about the bone, and turns that are each without twist from the pose before them
  // add up to one that has it (a bone swung one way in one view, another in the next, ends
  // turned about itself by the area of the path its direction took; on a stubby leg bent
  // 60° from two views that was 57°, and the skin around the root turned over).
  for (int b = 0; b < bones; ++b) {
    const Vector3d axis = (rig.joints[b + 1] - rig.joints[b]).normalized();
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TwistCost, 1, 4>(
                                 new TwistCost{options.twist, {1, 0, 0, 0}, axis}),
                             nullptr, q[b].data());
  }
  std::vector<Vector3d> rest_joints(rig.joints.begin(), rig.joints.end());
  for (const auto& c : options.contacts) {
    const int last = last_bone(c);
    if (last < 0) continue;  // nothing of it moves
    chain_blocks.assign(blocks.begin(), blocks.begin() + last + 1);
    problem.AddResidualBlock(new ContactCost(chain, rest_joints, c, options.contact), nullptr,
                             chain_blocks);
  }
  for (auto& b : q) problem.SetManifold(b.data(), new ceres::QuaternionManifold);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-12;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;

  ceres::Solver::Summary summary;
  int iterations = 0;
  auto settle = [&] {
    std::vector<std::vector<double>> last(targets.size());
    for (int round = 0; round < std::max(1, options.max_rounds); ++round) {
      std::vector<std::vector<double>> now(targets.size());
      double moved = round == 0 ? 1 : 0;  // fractions of the stroke
      for (std::size_t v = 0; v < targets.size(); ++v) {
        now[v] = round == 0 ? chain.fraction : seen_fractions(targets[v].camera);
        if (round > 0)
          for (std::size_t k = 0; k < now[v].size(); ++k)
            moved = std::max(moved, std::abs(now[v][k] - last[v][k]));
      }
      if (moved < 1e-3) break;
      last = now;
      for (std::size_t v = 0; v < targets.size(); ++v)
        for (std::size_t k = 0; k < now[v].size(); ++k)
          samples[v][k]->set_goal(tracks[v].at(now[v][k]));
      ceres::Solve(so, &problem, &summary);
      iterations += static_cast<int>(summary.iterations.size());
    }
  };
  auto current_pose = [&] {
    Pose now;
    for (const auto& r : q) now.rotations.emplace_back(r[0], r[1], r[2], r[3]);
    for (auto& r : now.rotations) r.normalize();
    return now;
  };
  auto view_rms = [&](const Pose& now) {
    std::vector<double> rms;
    for (const auto& t : targets) rms.push_back(measure_fit(rig, now, t, options.samples_per_bone).rms_px);
    return rms;
  };
  settle();

  // Targets from several views that no pose meets all at once: least squares lets the
  // views share the error in whatever proportion their strokes' scales and the chain's
  // foreshortening give (a leg drawn bent one way from the front and another from the
  // side ended 4.4 px off in one view and 10.6 in the other). The views' weights are
  // raised where the error is larger, toward an even share (a minimax by reweighting),
  // and the pose whose worst view is closest is kept.
  int balance_rounds = 0;
  if (targets.size() > 1 && options.balance_rounds > 0) {
    std::vector<double> weight(targets.size(), 1.0);
    std::vector<double> rms = view_rms(current_pose());
    auto worst = [](const std::vector<double>& r) { return *std::max_element(r.begin(), r.end()); };
    auto best_q = q;
    double best_worst = worst(rms);
    for (int k = 0; k < options.balance_rounds; ++k) {
      const double hi = worst(rms), lo = *std::min_element(rms.begin(), rms.end());
      if (hi <= options.balance_px || hi <= 1.25 * lo) break;
      double mean = 0;
      for (double r : rms) mean += r;
      mean /= static_cast<double>(rms.size());
      for (std::size_t v = 0; v < targets.size(); ++v) {
        weight[v] *= std::clamp(rms[v] / mean, 0.5, 2.0);
        for (auto* sample : samples[v]) sample->set_scale(weight[v] / tracks[v].length);
      }
      settle();
      ++balance_rounds;
      rms = view_rms(current_pose());
      if (worst(rms) < best_worst) {
        best_worst = worst(rms);
        best_q = q;
      }
    }
    q = best_q;
  }

  bool finite = summary.termination_type != ceres::FAILURE;
  for (const auto& b : q)
    for (double c : b) finite = finite && std::isfinite(c);
  if (!finite) {
    pose = previous;
    return make_error("fit_failed", "the pose could not be fitted to the target (" +
                                        summary.message + "): draw the target again");
  }
  for (int b = 0; b < bones; ++b)
    pose.rotations[b] = Eigen::Quaterniond(q[b][0], q[b][1], q[b][2], q[b][3]).normalized();
  FitReport report;
  report.iterations = iterations;
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  report.balance_rounds = balance_rounds;
  for (const auto& t : targets) {
    report.views.push_back(measure_fit(rig, pose, t, options.samples_per_bone));
    report.views.back().rms_px_before = measure_fit(rig, previous, t, options.samples_per_bone).rms_px;
  }
  for (std::size_t v = 0; v + 1 < report.views.size(); ++v) {
    const double grew = report.views[v].rms_px - report.views[v].rms_px_before;
    if (grew > options.balance_px && grew > report.gave_way_px) {
      report.gave_way = static_cast<int>(v);
      report.gave_way_px = grew;
    }
  }
  report.rms_px = report.views.back().rms_px;
  report.max_px = report.views.back().max_px;
  const auto posed = posed_joints(rig, pose);
  for (int b = 0; b < bones; ++b) {
    const double rest = (rig.joints[b + 1] - rig.joints[b]).norm();
    const double now = (posed[b + 1] - posed[b]).norm();
    if (rest > 0)
      report.bone_length_change = std::max(report.bone_length_change, std::abs(now - rest) / rest);
  }
  return report;
}

}  // namespace sketchbone::deform
