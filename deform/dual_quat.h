#pragma once
// Dual-quaternion blending of rigid motions (private to deform): the skin of one rig and
// of the whole skeleton tree blend the same way.

#include <Eigen/Core>
#include <vector>

#include "deform/skinning.h"

namespace sketchbone::deform::dq {

// A unit dual quaternion (real, dual) as two 4-vectors (x, y, z, w), for blending.
struct DualQuat {
  Eigen::Vector4d real, dual;
};

inline const DualQuat kIdentity{Eigen::Vector4d(0, 0, 0, 1), Eigen::Vector4d::Zero()};

inline DualQuat to_dual(const RigidMotion& m) {
  const Eigen::Quaterniond& q = m.rotation;
  const Eigen::Quaterniond t(0, m.translation.x(), m.translation.y(), m.translation.z());
  const Eigen::Quaterniond d = t * q;
  return {q.coeffs(), 0.5 * d.coeffs()};
}

inline std::vector<DualQuat> to_duals(const std::vector<RigidMotion>& motions) {
  std::vector<DualQuat> duals;
  duals.reserve(motions.size());
  for (const auto& m : motions) duals.push_back(to_dual(m));
  return duals;
}

// The blended dual quaternion, normalised, applied to x: with r = (rw, rv) and d = (dw, dv)
// divided by |r|, x' = x + 2 rv x (rv x x + rw x) + 2 (rw dv - dw rv + rv x dv).
inline Eigen::Vector3d apply_blended(const DualQuat& b, const Eigen::Vector3d& x) {
  const double inv = 1.0 / b.real.norm();
  const Eigen::Vector3d rv = inv * b.real.head<3>(), dv = inv * b.dual.head<3>();
  const double rw = inv * b.real.w(), dw = inv * b.dual.w();
  const Eigen::Vector3d t = 2 * (rw * dv - dw * rv + rv.cross(dv));
  return x + 2 * rv.cross(rv.cross(x) + rw * x) + t;
}

// Blends n weighted bones' dual quaternions (bone(i) < 0: the fixed mesh, the identity),
// sign-aligned to the first, and applies the result to x.
template <class Bone, class Weight>
Eigen::Vector3d blend(const std::vector<DualQuat>& duals, int n, const Bone& bone,
                      const Weight& weight, const Eigen::Vector3d& x) {
  DualQuat b{Eigen::Vector4d::Zero(), Eigen::Vector4d::Zero()};
  const Eigen::Vector4d& pivot = bone(0) < 0 ? kIdentity.real : duals[bone(0)].real;
  for (int i = 0; i < n; ++i) {
    const DualQuat& d = bone(i) < 0 ? kIdentity : duals[bone(i)];
    const double w = d.real.dot(pivot) < 0 ? -weight(i) : weight(i);
    b.real += w * d.real;
    b.dual += w * d.dual;
  }
  return apply_blended(b, x);
}

// The blend of one rig vertex's influences.
inline Eigen::Vector3d skin_influences(const std::vector<DualQuat>& duals,
                                       const skeleton::Influences& inf, const Eigen::Vector3d& x) {
  return blend(
      duals, inf.count, [&](int i) { return inf.bone[i]; }, [&](int i) { return inf.weight[i]; },
      x);
}

}  // namespace sketchbone::deform::dq
