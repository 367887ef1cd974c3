#pragma once
// Private to deform/ (pose_fit.cpp and its tests): the residuals of the pose fit, with the
// hand-derived Jacobians of the chain's samples, depths and contacts (checked against
// Ceres's numeric differentiation in tests/deform/pose_costs_test.cpp).

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/camera.h"
#include "core/geometry.h"
#include "core/numeric.h"
#include "deform/pose_fit.h"
#include "skeleton/rig.h"

namespace sketchbone::deform::costs {

using Eigen::Vector2d;
using Eigen::Vector3d;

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
    focal = 1.0 / std::tan(0.5 * c.fov_y_deg * kDeg);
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

inline Result<Track> make_track(const Target& target, const Vector2d& root_px) {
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

inline ChainSamples chain_samples(const skeleton::Rig& rig, int per_bone) {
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
inline Vector3d rotate(const double* q, const Vector3d& v, Eigen::Matrix<double, 3, 4>* d) {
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
  void set_scale(double scale) { scale_ = scale; }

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
inline Vector3d blend_point(const ChainSamples& chain, const std::vector<Vector3d>& rest_joints,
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

inline int last_bone(const Contact& c) {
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
    const double t = segment_parameter(p, a, b);
    const Vector3d diff = p - (a + t * (b - a));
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

// The turn about the bone's direction in a reference pose (the rest pose) since that pose.
struct TwistCost {
  double weight;
  std::array<double, 4> reference;  // w, x, y, z
  Vector3d axis;                   // the bone's direction in the reference pose

  template <typename T>
  bool operator()(const T* q, T* residual) const {
    const T p_inv[4] = {T(reference[0]), T(-reference[1]), T(-reference[2]), T(-reference[3])};
    T d[4];
    ceres::QuaternionProduct(q, p_inv, d);
    const T sign = d[0] < T(0) ? T(-1) : T(1);
    residual[0] =
        T(2 * weight) * sign * (d[1] * T(axis.x()) + d[2] * T(axis.y()) + d[3] * T(axis.z()));
    return true;
  }
};

}  // namespace sketchbone::deform::costs
