#include "deform/skinning.h"

#include <algorithm>
#include <thread>

#include "core/parallel.h"
#include "deform/dual_quat.h"

namespace sketchbone::deform {

using Eigen::Quaterniond;
using Eigen::Vector3d;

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


void skin(const skeleton::Rig& rig, const Pose& pose, const std::vector<Vector3d>& rest,
          std::vector<Vector3d>& positions, const SkinOptions& options) {
  if (positions.size() != rest.size()) positions = rest;
  const auto motions = bone_motions(rig, pose);
  const auto duals = dq::to_duals(motions);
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
            positions[v] = dq::skin_influences(duals, inf, x);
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
  const auto duals = dq::to_duals(bone_motions(rig, pose));
  std::vector<Vector3d> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(dq::skin_influences(duals, influences, p));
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
