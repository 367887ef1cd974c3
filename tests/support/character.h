#pragma once
// A whole character for tests and benchmarks: the bundled creature's limbs selected by two
// strokes across each (on the mesh as posed) and posed as targets drawn from two views.

#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/shapes.h"
#include "session/session.h"
#include "support/fixtures.h"
#include "support/poses.h"

namespace sketchbone::testing {

inline std::unique_ptr<session::Session> open_creature(int faces = 20000) {
  auto s = session::Session::open(session::MeshSource{"", "creature", faces});
  if (!s.ok()) throw std::runtime_error(s.error().message);
  return std::move(s).value();
}

inline std::vector<Vector3d> points_of(const Mesh& mesh) {
  std::vector<Vector3d> p;
  for (auto v : mesh.vertices()) p.push_back(position(mesh, v));
  return p;
}

// Two strokes across a limb at arc lengths s0 and s1, drawn on the mesh as it is posed now
// (or as the rest mesh shows them, when `at_rest`).
inline Status select_across(session::Session& s, const Camera& camera, const Limb& limb, double s0, double s1,
                     int bones, bool at_rest = false,
                     double root_band = skeleton::BindOptions().root_band) {
  const Mesh posed = at_rest ? s.mesh() : s.current_mesh();
  auto index = std::move(index_mesh(posed)).value();
  if (auto ok = s.set_camera(camera); !ok.ok()) return ok;
  session::SelectRequest r;
  r.strokes = {cross_stroke(index, camera, limb, s0),
               cross_stroke(index, camera, limb, s1)};
  r.bones = bones;
  r.root_band = root_band;
  return s.select(r);
}

// Poses the current chain as `pose` (in its rest frame) would be drawn in each view: the
// posed skeleton where it is drawn (its parent's motion applied), through each camera.
inline Status pose_from(session::Session& s, const deform::Pose& pose, const std::vector<Camera>& views,
                 deform::Skinning skinning = deform::Skinning::kDualQuaternion) {
  for (const Camera& camera : views) {
    const auto& st = s.state();
    const RigidMotion frame = s.chain_frame(st, st.current);
    const auto target = target_of(*st.chain()->rig, pose, moved_by(camera, inverse(frame)));
    if (auto ok = s.set_camera(camera); !ok.ok()) return ok;
    if (auto ok = s.deform(target, skinning); !ok.ok()) return ok;
  }
  return ok_status();
}

// The creature's limbs, each with the arc lengths of its two strokes, its bones, a pose and
// the side it is seen from.
struct LimbPlan {
  std::string name;
  double s0, s1;
  deform::Pose pose;
  double side;  // +1: seen from +z, -1: from -z
};

inline std::vector<LimbPlan> creature_plan() {
  const Vector3d z = Vector3d::UnitZ();
  return {{"front_left_leg", 0.38, 0.62, bend({25, 20}, z), 1},
          {"front_right_leg", 0.38, 0.62, bend({-20, -15}, z), -1},
          {"hind_left_leg", 0.38, 0.62, bend({-25, 30}, z), 1},
          {"hind_right_leg", 0.38, 0.62, bend({15, 20}, z), -1},
          {"tail", 0.5, 0.75, bend({20, 15}, z), 1},
          {"neck", 0.4, 0.62, bend({-15, -15}, z), 1}};
}

// The two views of a limb: from its side, and turned 70° about the vertical.
inline std::vector<Camera> views_of(const Limb& limb, double side) {
  const Vector3d mid = limb.point_at(0.5 * limb.length());
  const double a = 70 * std::numbers::pi / 180;
  return {look_at(mid, Vector3d(0, 0.15, side), 2.2),
          look_at(mid, Vector3d(std::sin(a), 0.15, side * std::cos(a)), 2.2)};
}

}  // namespace sketchbone::testing
