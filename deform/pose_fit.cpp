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

namespace sketchbone::deform {

std::string solver_version() { return std::string("Ceres ") + CERES_VERSION_STRING; }

void silence_solver_logs() {
  // Ceres reports through glog; sketchbone reports failures itself (fit_failed), so the
  // solver's own lines (a warning per bad residual) would only be noise on stderr.
  FLAGS_minloglevel = google::GLOG_FATAL;
}

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// What the projection needs of a camera, as plain numbers (for the sample residuals, which
// project as project_to_pixel does, with the derivative).
struct Projector {
  Vector3d eye, right, up, forward;
  double focal = 1, aspect = 1, half_h = 0;  // half_h > 0: orthographic
  double width = 1, height = 1;

  explicit Projector(const Camera& c) {
    const auto fr = camera_frame(c);
    eye = c.eye;
    right = fr.right;
    up = fr.up;
    forward = fr.forward;
    aspect = c.aspect();
    half_h = c.orthographic() ? 0.5 * c.ortho_height : 0;
    focal = 1.0 / std::tan(0.5 * c.fov_y_deg * std::numbers::pi / 180);
    width = c.width;
    height = c.height;
  }
};

// A target stroke resampled by arc length, turned so that it starts at the root.
struct Track {
  std::vector<Vector2d> points;
  std::vector<double> arc;
  double length = 0;

  Vector2d at(double fraction) const {
    const double s = std::clamp(fraction, 0.0, 1.0) * length;
    const std::size_t i = std::min<std::size_t>(
        std::upper_bound(arc.begin(), arc.end(), s) - arc.begin(), points.size() - 1);
    const std::size_t a = std::max<std::size_t>(i, 1) - 1;
    const double len = arc[a + 1] - arc[a];
    const double t = len > 0 ? (s - arc[a]) / len : 0;
    return points[a] + t * (points[a + 1] - points[a]);
  }
};

Result<Track> make_track(const Target& target, const Vector2d& root_px) {
  Track t;
  for (const auto& p : target.stroke) {
    if (!p.allFinite()) return make_error("invalid_stroke", "the target stroke has a NaN pixel");
    if (t.points.empty() || (p - t.points.back()).norm() > 1e-9) t.points.push_back(p);
  }
  if (t.points.size() < 2)
    return make_error("invalid_stroke", "the target stroke needs at least two distinct points");
  if ((t.points.back() - root_px).norm() < (t.points.front() - root_px).norm())
    std::reverse(t.points.begin(), t.points.end());
  t.arc.assign(t.points.size(), 0);
  for (std::size_t i = 1; i < t.points.size(); ++i)
    t.arc[i] = t.arc[i - 1] + (t.points[i] - t.points[i - 1]).norm();
  t.length = t.arc.back();
  if (t.length < 2)
    return make_error("invalid_stroke", "the target stroke is shorter than 2 pixels");
  return t;
}

// The chain's rest geometry and where the samples sit on it.
struct ChainSamples {
  Vector3d root;
  std::vector<Vector3d> rest_bone;  // joint b+1 - joint b at rest
  std::vector<int> bone;            // per sample
  std::vector<double> t;            // per sample: fraction along its bone
  std::vector<double> fraction;     // per sample: fraction of the chain's length from the root
  double total = 0;
};

ChainSamples chain_samples(const skeleton::Rig& rig, int per_bone) {
  ChainSamples c;
  c.root = rig.joints[0];
  std::vector<double> cum{0};
  for (int b = 0; b < rig.bones(); ++b) {
    c.rest_bone.push_back(rig.joints[b + 1] - rig.joints[b]);
    cum.push_back(cum.back() + c.rest_bone.back().norm());
  }
  c.total = cum.back();
  for (int b = 0; b < rig.bones(); ++b) {
    for (int k = 1; k <= per_bone; ++k) {
      const double t = static_cast<double>(k) / per_bone;
      c.bone.push_back(b);
      c.t.push_back(t);
      c.fraction.push_back((cum[b] + t * c.rest_bone[b].norm()) / c.total);
    }
  }
  return c;
}

// A rest bone vector v turned by the unit quaternion q = (w, x, y, z) (Ceres's order),
// v + 2w (u x v) + 2 u x (u x v) with u = (x, y, z), and its derivative by q (3 x 4).
// Off the unit sphere the formula is not a rotation, but along the sphere's tangent — all
// the quaternion manifold moves in — its derivative is the rotation's.
Vector3d rotate(const double* q, const Vector3d& v, Eigen::Matrix<double, 3, 4>* d) {
  const double w = q[0];
  const Vector3d u(q[1], q[2], q[3]);
  const Vector3d uv = u.cross(v);
  if (d) {
    Eigen::Matrix3d skew_v;
    skew_v << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    d->col(0) = 2 * uv;
    d->rightCols<3>() = -2 * w * skew_v + 2 * u.dot(v) * Eigen::Matrix3d::Identity() +
                        2 * u * v.transpose() - 4 * v * u.transpose();
  }
  return v + 2 * w * uv + 2 * u.cross(uv);
}

// One sample of the chain (on bone b, a fraction t along it), projected, against its goal
// pixel, divided by the track's length. It depends on bones 0..b only.
class SampleCost final : public ceres::CostFunction {
 public:
  SampleCost(const ChainSamples& chain, const Projector& camera, std::size_t sample,
             const Vector2d& goal, double scale)
      : chain_(chain),
        camera_(camera),
        bone_(chain.bone[sample]),
        t_(chain.t[sample]),
        goal_(goal),
        scale_(scale) {
    set_num_residuals(2);
    for (int b = 0; b <= bone_; ++b) mutable_parameter_block_sizes()->push_back(4);
  }

  void set_goal(const Vector2d& goal) { goal_ = goal; }

  bool Evaluate(double const* const* q, double* residual, double** jacobians) const override {
    std::vector<Eigen::Matrix<double, 3, 4>> dv(jacobians ? bone_ + 1 : 0);
    Vector3d p = chain_.root;
    for (int b = 0; b <= bone_; ++b)
      p += (b < bone_ ? 1.0 : t_) * rotate(q[b], chain_.rest_bone[b], jacobians ? &dv[b] : nullptr);
    const Vector3d d = p - camera_.eye;
    const double cx = camera_.right.dot(d), cy = camera_.up.dot(d);
    Eigen::Matrix<double, 2, 3> dpx;
    double x, y;
    if (camera_.half_h > 0) {
      x = cx / (camera_.half_h * camera_.aspect);
      y = cy / camera_.half_h;
      dpx.row(0) = camera_.right.transpose() / (camera_.half_h * camera_.aspect);
      dpx.row(1) = camera_.up.transpose() / camera_.half_h;
    } else {
      double depth = camera_.forward.dot(d);
      // Behind a perspective camera the depth is clamped, so the residual stays finite.
      const bool clamped = depth < 1e-6;
      if (clamped) depth = 1e-6;
      const double fx = camera_.focal / camera_.aspect, fy = camera_.focal;
      x = fx * cx / depth;
      y = fy * cy / depth;
      const Eigen::RowVector3d f =
          clamped ? Eigen::RowVector3d::Zero() : Eigen::RowVector3d(camera_.forward);
      dpx.row(0) = fx * (camera_.right.transpose() / depth - cx * f / (depth * depth));
      dpx.row(1) = fy * (camera_.up.transpose() / depth - cy * f / (depth * depth));
    }
    residual[0] = ((x + 1) / 2 * camera_.width - goal_.x()) * scale_;
    residual[1] = ((1 - y) / 2 * camera_.height - goal_.y()) * scale_;
    if (!jacobians) return true;
    dpx.row(0) *= camera_.width / 2 * scale_;
    dpx.row(1) *= -camera_.height / 2 * scale_;
    for (int b = 0; b <= bone_; ++b) {
      if (!jacobians[b]) continue;
      Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> j(jacobians[b]);
      j = (b < bone_ ? 1.0 : t_) * dpx * dv[b];
    }
    return true;
  }

 private:
  const ChainSamples& chain_;
  const Projector& camera_;
  int bone_;
  double t_;
  Vector2d goal_;
  double scale_;
};

// Joint k (k >= 1) moving along the newest view's depth since the previous pose, relative
// to the chain's length. It depends on bones 0..k-1.
class DepthCost final : public ceres::CostFunction {
 public:
  DepthCost(const ChainSamples& chain, const Vector3d& forward, int joint, const Vector3d& previous,
            double weight)
      : chain_(chain),
        forward_(forward),
        joint_(joint),
        previous_(previous),
        weight_(weight / chain.total) {
    set_num_residuals(1);
    for (int b = 0; b < joint_; ++b) mutable_parameter_block_sizes()->push_back(4);
  }

  bool Evaluate(double const* const* q, double* residual, double** jacobians) const override {
    Vector3d p = chain_.root;
    Eigen::Matrix<double, 3, 4> dv;
    for (int b = 0; b < joint_; ++b) {
      const bool want = jacobians && jacobians[b];
      p += rotate(q[b], chain_.rest_bone[b], want ? &dv : nullptr);
      if (want) {
        Eigen::Map<Eigen::RowVector4d> j(jacobians[b]);
        j = weight_ * forward_.transpose() * dv;
      }
    }
    residual[0] = weight_ * (p - previous_).dot(forward_);
    return true;
  }

 private:
  const ChainSamples& chain_;
  Vector3d forward_;
  int joint_;
  Vector3d previous_;
  double weight_;
};

// A rest point bound by `inf` moved by linear blending of its bones' motions (bone k takes
// x to R_k (x - rest joint k) + posed joint k; bone -1 leaves it), with its derivative by
// each quaternion of bones 0..last (d[m], 3 x 4).
Vector3d blend_point(const ChainSamples& chain, const std::vector<Vector3d>& rest_joints,
                     double const* const* q, const skeleton::Influences& inf, const Vector3d& x,
                     int last, std::vector<Eigen::Matrix<double, 3, 4>>* d) {
  if (d) d->assign(last + 1, Eigen::Matrix<double, 3, 4>::Zero());
  if (inf.count == 0) return x;
  Vector3d out = Vector3d::Zero();
  Eigen::Matrix<double, 3, 4> dv;
  for (int i = 0; i < inf.count; ++i) {
    const int k = inf.bone[i];
    const double w = inf.weight[i];
    if (k < 0) {
      out += w * x;
      continue;
    }
    out += w * (rotate(q[k], x - rest_joints[k], d ? &dv : nullptr) + chain.root);
    if (d) (*d)[k] += w * dv;
    for (int m = 0; m < k; ++m) {
      out += w * rotate(q[m], chain.rest_bone[m], d ? &dv : nullptr);
      if (d) (*d)[m] += w * dv;
    }
  }
  return out;
}

int last_bone(const Contact& c) {
  int last = -1;
  for (const auto* inf : {&c.point_influences, &c.axis_influences[0], &c.axis_influences[1]})
    for (int i = 0; i < inf->count; ++i) last = std::max(last, inf->bone[i]);
  return last;
}

// A contact's missing clearance, max(0, clearance - |p - y|) with y the posed axis
// segment's point nearest p, relative to the chain's length. The nearest point moves with
// the pose, but the distance's derivative along the segment is zero there (or the point is
// held at an end), so it is differentiated as fixed.
class ContactCost final : public ceres::CostFunction {
 public:
  ContactCost(const ChainSamples& chain, const std::vector<Vector3d>& rest_joints,
              const Contact& contact, double weight)
      : chain_(chain),
        rest_joints_(rest_joints),
        contact_(contact),
        last_(last_bone(contact)),
        weight_(weight / chain.total) {
    set_num_residuals(1);
    for (int b = 0; b <= last_; ++b) mutable_parameter_block_sizes()->push_back(4);
  }

  bool Evaluate(double const* const* q, double* residual, double** jacobians) const override {
    std::vector<Eigen::Matrix<double, 3, 4>> dp, da, db;
    const bool want = jacobians != nullptr;
    const Vector3d p = blend_point(chain_, rest_joints_, q, contact_.point_influences,
                                   contact_.point, last_, want ? &dp : nullptr);
    const Vector3d a = blend_point(chain_, rest_joints_, q, contact_.axis_influences[0],
                                   contact_.axis[0], last_, want ? &da : nullptr);
    const Vector3d b = blend_point(chain_, rest_joints_, q, contact_.axis_influences[1],
                                   contact_.axis[1], last_, want ? &db : nullptr);
    const Vector3d e = b - a;
    const double len2 = e.squaredNorm();
    const double t = len2 > 1e-300 ? std::clamp((p - a).dot(e) / len2, 0.0, 1.0) : 0.0;
    const Vector3d diff = p - (a + t * e);
    const double dist = diff.norm();
    const double missing = contact_.clearance - dist;
    const bool active = missing > 0 && dist > 1e-12;

    residual[0] = active ? weight_ * missing : 0.0;
    if (!want) return true;
    const Eigen::RowVector3d u =
        active ? Eigen::RowVector3d(diff.transpose() / dist) : Eigen::RowVector3d::Zero();
    for (int m = 0; m <= last_; ++m) {
      if (!jacobians[m]) continue;
      Eigen::Map<Eigen::RowVector4d> j(jacobians[m]);
      j = weight_ * (-u * dp[m] + (1 - t) * u * da[m] + t * u * db[m]);
    }
    return true;
  }

 private:
  const ChainSamples& chain_;
  const std::vector<Vector3d>& rest_joints_;
  Contact contact_;
  int last_;
  double weight_;
};

// The rotation between consecutive bones (2 vec(q_b+1 q_b^-1), about the angle).
struct SmoothCost {
  double weight;
  template <typename T>
  bool operator()(const T* a, const T* b, T* residual) const {
    const T a_inv[4] = {a[0], -a[1], -a[2], -a[3]};
    T d[4];
    ceres::QuaternionProduct(b, a_inv, d);
    const T sign = d[0] < T(0) ? T(-1) : T(1);
    for (int k = 0; k < 3; ++k) residual[k] = T(2 * weight) * sign * d[k + 1];
    return true;
  }
};

// The turn about the bone's previous direction since the previous pose.
struct TwistCost {
  double weight;
  std::array<double, 4> previous;  // w, x, y, z
  Vector3d axis;                   // the bone's direction in the previous pose

  template <typename T>
  bool operator()(const T* q, T* residual) const {
    const T p_inv[4] = {T(previous[0]), T(-previous[1]), T(-previous[2]), T(-previous[3])};
    T d[4];
    ceres::QuaternionProduct(q, p_inv, d);
    const T sign = d[0] < T(0) ? T(-1) : T(1);
    residual[0] =
        T(2 * weight) * sign * (d[1] * T(axis.x()) + d[2] * T(axis.y()) + d[3] * T(axis.z()));
    return true;
  }
};

}  // namespace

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
  for (int b = 0; b < bones; ++b) {
    const Vector3d axis = (previous_joints[b + 1] - previous_joints[b]).normalized();
    const auto& p = previous.rotations[b];
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TwistCost, 1, 4>(
                                 new TwistCost{options.twist, {p.w(), p.x(), p.y(), p.z()}, axis}),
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
  for (const auto& t : targets)
    report.views.push_back(measure_fit(rig, pose, t, options.samples_per_bone));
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
