#include "deform/skinning.h"

#include <algorithm>
#include <thread>

#include "core/parallel.h"

namespace sketchbone::deform {

using Eigen::Quaterniond;
using Eigen::Vector3d;
using Eigen::Vector4d;

Pose Pose::rest(const skeleton::Rig& rig) {
  Pose p;
  p.rotations.assign(static_cast<std::size_t>(std::max(rig.bones(), 0)), Quaterniond::Identity());
  return p;
}

std::vector<Vector3d> posed_joints(const skeleton::Rig& rig, const Pose& pose) {
  std::vector<Vector3d> j(rig.joints.size());
  if (j.empty()) return j;
  j[0] = rig.joints[0];
  for (int b = 0; b < rig.bones(); ++b)
    j[b + 1] = j[b] + pose.rotations[b] * (rig.joints[b + 1] - rig.joints[b]);
  return j;
}

std::vector<RigidMotion> bone_motions(const skeleton::Rig& rig, const Pose& pose) {
  const auto posed = posed_joints(rig, pose);
  std::vector<RigidMotion> m(static_cast<std::size_t>(rig.bones()));
  for (int b = 0; b < rig.bones(); ++b) {
    m[b].rotation = pose.rotations[b].normalized();
    m[b].translation = posed[b] - m[b].rotation * rig.joints[b];
  }
  return m;
}

namespace {

// A unit dual quaternion (real, dual) as two 4-vectors (x, y, z, w), for blending.
struct DualQuat {
  Vector4d real, dual;
};

DualQuat to_dual(const RigidMotion& m) {
  const Quaterniond& q = m.rotation;
  const Quaterniond t(0, m.translation.x(), m.translation.y(), m.translation.z());
  const Quaterniond d = t * q;
  return {q.coeffs(), 0.5 * d.coeffs()};
}

// The blended dual quaternion, normalised, applied to x: with r = (rw, rv) and d = (dw, dv)
// divided by |r|, x' = x + 2 rv x (rv x x + rw x) + 2 (rw dv - dw rv + rv x dv).
Vector3d apply_blended(const DualQuat& b, const Vector3d& x) {
  const double inv = 1.0 / b.real.norm();
  const Vector3d rv = inv * b.real.head<3>(), dv = inv * b.dual.head<3>();
  const double rw = inv * b.real.w(), dw = inv * b.dual.w();
  const Vector3d t = 2 * (rw * dv - dw * rv + rv.cross(dv));
  return x + 2 * rv.cross(rv.cross(x) + rw * x) + t;
}

// Blends the influences' dual quaternions (sign-aligned to the first; the fixed mesh is
// the identity) and applies the result to x.
Vector3d dual_quaternion_skin(const std::vector<DualQuat>& duals, const skeleton::Influences& inf,
                              const Vector3d& x) {
  static const DualQuat identity{Vector4d(0, 0, 0, 1), Vector4d::Zero()};
  DualQuat b{Vector4d::Zero(), Vector4d::Zero()};
  const Vector4d& pivot = inf.bone[0] < 0 ? identity.real : duals[inf.bone[0]].real;
  for (int i = 0; i < inf.count; ++i) {
    const DualQuat& d = inf.bone[i] < 0 ? identity : duals[inf.bone[i]];
    const double w = d.real.dot(pivot) < 0 ? -inf.weight[i] : inf.weight[i];
    b.real += w * d.real;
    b.dual += w * d.dual;
  }
  return apply_blended(b, x);
}

}  // namespace

void skin(const skeleton::Rig& rig, const Pose& pose, const std::vector<Vector3d>& rest,
          std::vector<Vector3d>& positions, const SkinOptions& options) {
  if (positions.size() != rest.size()) positions = rest;
  const auto motions = bone_motions(rig, pose);
  std::vector<DualQuat> duals;
  for (const auto& m : motions) duals.push_back(to_dual(m));
  const RigidMotion fixed;
  const bool dqs = options.method == Skinning::kDualQuaternion;
  parallel_for_ranges(
      rig.vertices.size(),
      [&](std::size_t lo, std::size_t hi) {
        for (std::size_t k = lo; k < hi; ++k) {
          const int v = rig.vertices[k];
          const skeleton::Influences& inf = rig.influences[k];
          const Vector3d& x = rest[v];
          if (inf.count == 1) {
            positions[v] = inf.bone[0] < 0 ? x : motions[inf.bone[0]].apply(x);
            continue;
          }
          if (dqs) {
            positions[v] = dual_quaternion_skin(duals, inf, x);
          } else {
            Vector3d p = Vector3d::Zero();
            for (int i = 0; i < inf.count; ++i)
              p += inf.weight[i] * (inf.bone[i] < 0 ? fixed : motions[inf.bone[i]]).apply(x);
            positions[v] = p;
          }
        }
      },
      options.threads);
}

std::vector<Vector3d> skin_points(const skeleton::Rig& rig, const Pose& pose,
                                  const skeleton::Influences& influences,
                                  const std::vector<Vector3d>& points) {
  std::vector<DualQuat> duals;
  for (const auto& m : bone_motions(rig, pose)) duals.push_back(to_dual(m));
  std::vector<Vector3d> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(dual_quaternion_skin(duals, influences, p));
  return out;
}

void apply_positions(const skeleton::Rig& rig, const std::vector<Vector3d>& positions, Mesh& mesh) {
  apply_positions(rig.vertices, positions, mesh);
}

void apply_positions(const std::vector<int>& vertices, const std::vector<Vector3d>& positions,
                     Mesh& mesh) {
  std::vector<char> touched(mesh.n_vertices(), 0);
  std::vector<char> face_done(mesh.n_faces(), 0);
  for (int v : vertices) mesh.set_point(VertexHandle(v), to_point(positions[v]));
  for (int v : vertices) {
    for (auto f : mesh.vf_range(VertexHandle(v))) {
      if (face_done[f.idx()]) continue;
      face_done[f.idx()] = 1;
      mesh.set_normal(f, mesh.calc_face_normal(f));
      for (auto c : mesh.fv_range(f)) touched[c.idx()] = 1;
    }
  }
  for (std::size_t v = 0; v < touched.size(); ++v) {
    if (!touched[v]) continue;
    const VertexHandle vh(static_cast<int>(v));
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (auto f : mesh.vf_range(vh)) n += to_eigen(mesh.normal(f));
    if (n.norm() > 0) n.normalize();
    mesh.set_normal(vh, to_point(n));
  }
}

}  // namespace sketchbone::deform
