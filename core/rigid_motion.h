#pragma once
// A rigid motion x -> rotation * x + translation: a bone's motion from rest to pose, and
// the frame a nested chain lives in.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sketchbone {

struct RigidMotion {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  /// A direction or offset: turned, not moved.
  Eigen::Vector3d turn(const Eigen::Vector3d& d) const { return rotation * d; }
  bool identity() const {
    return translation == Eigen::Vector3d::Zero() &&
           rotation.coeffs() == Eigen::Quaterniond::Identity().coeffs();
  }
};

/// (a ∘ b)(x) = a(b(x)).
inline RigidMotion compose(const RigidMotion& a, const RigidMotion& b) {
  return {(a.rotation * b.rotation).normalized(), a.rotation * b.translation + a.translation};
}

inline RigidMotion inverse(const RigidMotion& m) {
  const Eigen::Quaterniond r = m.rotation.conjugate();
  return {r, -(r * m.translation)};
}

}  // namespace sketchbone
