// The rig, skinning and the Ceres pose fit on a cylinder, where the answer is known: a pose
// of the limb's true axis is made with known rotations and projected through a camera as
// the target stroke.

#include <numbers>

#include "deform/pose_fit.h"
#include "deform/skinning.h"
#include "selection/two_stroke.h"
#include "skeleton/rig.h"
#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

using deform::Pose;
using Eigen::AngleAxisd;
using Eigen::Quaterniond;

// A cylinder along +y (radius 0.25, y from 0 to 2), its upper part selected between two
// cross strokes (the root at the lower cut: more mesh lies below it), four bones.
struct LimbScene {
  Shape shape = make_cylinder(0.25, 2, {20000});
  MeshIndex index = std::move(index_mesh(shape.mesh)).value();
  const sketchbone::Limb& axis = *shape.limb("axis");
  Camera front = look_at(Vector3d(0, 1.2, 0), Vector3d(0, 0, 1), 5);
  selection::Selection sel;
  skeleton::Rig rig;
  std::vector<Vector3d> rest;

  explicit LimbScene(int bones = 4) {
    auto s = selection::select_two_strokes(index, front, cross_stroke(index, front, axis, 0.7),
                                           cross_stroke(index, front, axis, 1.8));
    EXPECT_TRUE(s.ok()) << s.error().message;
    sel = std::move(s).value();
    skeleton::JointOptions jo;
    jo.bones = bones;
    jo.narrowing_window = 0;
    rig = std::move(skeleton::bind(shape.mesh, sel, skeleton::place_joints(sel, jo))).value();
    for (auto v : shape.mesh.vertices()) rest.push_back(position(shape.mesh, v));
  }
};

// A target stroke: the posed chain's projection, finely sampled.
std::vector<Vector2d> projected_chain(const std::vector<Vector3d>& joints, const Camera& cam) {
  std::vector<Vector2d> px;
  for (std::size_t j = 0; j + 1 < joints.size(); ++j)
    for (int k = 0; k < 20; ++k)
      px.push_back(*project_to_pixel(cam, joints[j] + (k / 20.0) * (joints[j + 1] - joints[j])));
  px.push_back(*project_to_pixel(cam, joints.back()));
  return px;
}

Pose bent(int bones, const Vector3d& axis, double degrees_per_bone) {
  Pose p;
  for (int b = 0; b < bones; ++b)
    p.rotations.push_back(Quaterniond(
        AngleAxisd((b + 1) * degrees_per_bone * std::numbers::pi / 180, axis.normalized())));
  return p;
}

TEST(Rig, BindsTheRoiAndTheTipToTheBones) {
  LimbScene limb;
  const auto& rig = limb.rig;
  ASSERT_EQ(rig.bones(), 4);
  EXPECT_NEAR(rig.joints.front().y(), 0.7, 0.02);  // root at the lower cut
  EXPECT_NEAR(rig.joints.back().y(), 1.8, 0.02);
  EXPECT_GT(rig.beyond_tip, 0u);  // the cap above the tip cut
  for (std::size_t k = 0; k < rig.vertices.size(); ++k) {
    const auto& inf = rig.influences[k];
    double sum = 0;
    for (int i = 0; i < inf.count; ++i) sum += inf.weight[i];
    EXPECT_NEAR(sum, 1, 1e-12);
    EXPECT_LE(inf.count, 4);
    const double y = limb.rest[rig.vertices[k]].y();
    // Below the root cut only the band moves, and there less than at the cut.
    EXPECT_GT(y, 0.7 - rig.root_band_width - 0.01);
    if (y < 0.69) {
      EXPECT_LT(rig.arc[k], 0);
      EXPECT_LE(inf.weight[1], skeleton::influences_at(rig, 0).weight[1] + 1e-9);
    }
    if (y > 1.81) {      // beyond the tip: the last bone alone
      EXPECT_EQ(inf.count, 1);
      EXPECT_EQ(inf.bone[0], 3);
    }
    if (y < 0.705 && rig.band.empty()) {
      EXPECT_GT(inf.weight[0], 0.99);  // at the root cut: the fixed mesh
    }
  }
}

TEST(PoseFit, FollowsATargetInItsViewWithBoneLengthsKept) {
  LimbScene limb;
  const Pose truth = bent(4, Vector3d(0, 0, 1), 15);  // a bend in the front view's plane
  const auto target_joints = deform::posed_joints(limb.rig, truth);
  Pose pose = Pose::rest(limb.rig);
  auto fit =
      deform::fit_pose(limb.rig, {{limb.front, projected_chain(target_joints, limb.front)}}, pose);
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_LT(fit->rms_px, 1.0);
  EXPECT_LT(fit->bone_length_change, 1e-9);
  const auto joints = deform::posed_joints(limb.rig, pose);
  const double length = limb.rig.joint_arc.back() - limb.rig.joint_arc.front();
  for (std::size_t j = 0; j < joints.size(); ++j)
    EXPECT_LT((joints[j] - target_joints[j]).norm(), 0.02 * length) << j;
}

// The rig fitted from its rest pose to `truth` drawn in the front view, then in `second`
// too (the pose left in `pose`).
Result<deform::FitReport> fit_in_two_views(const LimbScene& limb, const Pose& truth,
                                           const Camera& second, Pose& pose) {
  const auto target_joints = deform::posed_joints(limb.rig, truth);
  pose = Pose::rest(limb.rig);
  std::vector<deform::Target> targets{{limb.front, projected_chain(target_joints, limb.front)}};
  if (auto first = deform::fit_pose(limb.rig, targets, pose); !first.ok()) return first.error();
  targets.push_back({second, projected_chain(target_joints, second)});
  return deform::fit_pose(limb.rig, targets, pose);
}

TEST(PoseFit, TwoViewsPinTheJointsIn3D) {
  LimbScene limb;
  const Pose truth = bent(4, Vector3d(1, 0, 1), 14);  // out of the front view's plane
  const auto target_joints = deform::posed_joints(limb.rig, truth);
  const Camera side = look_at(Vector3d(0, 1.2, 0), Vector3d(1, 0, 0.2), 5);  // 79° away
  Pose pose;
  auto fit = fit_in_two_views(limb, truth, side, pose);
  ASSERT_TRUE(fit.ok());
  ASSERT_EQ(fit->views.size(), 2u);
  for (const auto& v : fit->views) EXPECT_LT(v.rms_px, 1.5);
  EXPECT_EQ(fit->gave_way, -1);  // views that agree: neither gives way
  const auto joints = deform::posed_joints(limb.rig, pose);
  const double length = limb.rig.joint_arc.back() - limb.rig.joint_arc.front();
  for (std::size_t j = 0; j < joints.size(); ++j)
    EXPECT_LT((joints[j] - target_joints[j]).norm(), 0.02 * length) << j;
  EXPECT_LT(fit->bone_length_change, 1e-9);
}

// A second view that sees the limb nearly end-on (from above, 17° off its axis): the
// samples' places on the foreshortened stroke settle slowly, and the fit must let them
// (measured: 0.75 px in the first view with 8 rounds, as before; 0.17 with the default).
TEST(PoseFit, AViewThatSeesTheLimbNearlyEndOnIsFollowedToo) {
  LimbScene limb(2);
  const Camera above = look_at(Vector3d(0, 1.2, 0), Vector3d(0.1, 1, 0.3), 5);
  Pose pose;
  auto fit = fit_in_two_views(limb, bent(2, Vector3d(1, 0, 1), 20), above, pose);
  ASSERT_TRUE(fit.ok());
  for (const auto& v : fit->views) EXPECT_LT(v.rms_px, 0.3);
}

// Targets that no pose meets both: the limb drawn bent to the right from the front and
// bent as much toward the viewer from the side (each bend keeps the tip higher than both
// together can). The views share the error rather than one view taking most of it, and
// the report names the earlier view that gave way (measured: 4.4 and 10.6 px without the
// rebalancing, 7.1 and 9.0 with it).
TEST(PoseFit, ViewsThatCannotBothBeMetShareTheErrorAndSayWhichGaveWay) {
  LimbScene limb;
  const Camera side = look_at(Vector3d(0, 1.2, 0), Vector3d(1, 0, 0.2), 5);
  const auto front_joints = deform::posed_joints(limb.rig, bent(4, Vector3d(0, 0, 1), 10));
  const auto side_joints = deform::posed_joints(limb.rig, bent(4, Vector3d(1, 0, 0), 10));
  std::vector<deform::Target> targets{{limb.front, projected_chain(front_joints, limb.front)}};
  auto fit_both = [&](int balance_rounds) {
    Pose pose = Pose::rest(limb.rig);
    deform::FitOptions options;
    options.balance_rounds = balance_rounds;
    EXPECT_TRUE(deform::fit_pose(limb.rig, {targets.front()}, pose, options).ok());
    auto both = targets;
    both.push_back({side, projected_chain(side_joints, side)});
    return deform::fit_pose(limb.rig, both, pose, options).value();
  };
  const deform::FitReport unbalanced = fit_both(0), balanced = fit_both(4);
  auto worst = [](const deform::FitReport& r) {
    return std::max(r.views[0].rms_px, r.views[1].rms_px);
  };
  std::printf("worst view %.2f px without rebalancing, %.2f with (%.2f and %.2f)\n",
              worst(unbalanced), worst(balanced), balanced.views[0].rms_px,
              balanced.views[1].rms_px);
  EXPECT_GT(balanced.balance_rounds, 0);
  EXPECT_LT(worst(balanced), 0.9 * worst(unbalanced));
  EXPECT_LT(std::max(balanced.views[0].rms_px, balanced.views[1].rms_px),
            1.5 * std::min(balanced.views[0].rms_px, balanced.views[1].rms_px));
  // The front view met its target alone; the side's target moved it.
  EXPECT_LT(balanced.views[0].rms_px_before, 0.5);
  EXPECT_EQ(balanced.gave_way, 0);
  EXPECT_NEAR(balanced.gave_way_px, balanced.views[0].rms_px - balanced.views[0].rms_px_before,
              1e-12);
  EXPECT_LT(balanced.bone_length_change, 1e-9);
}

double volume(const Mesh& mesh) {
  double v = 0;
  for (auto f : mesh.faces()) {
    std::vector<Vector3d> p;
    for (auto vh : mesh.fv_range(f)) p.push_back(position(mesh, vh));
    v += p[0].dot(p[1].cross(p[2])) / 6;
  }
  return v;
}

// Triangles turned over: the posed normal against the rest normal carried by the rotation
// of the bone that weighs most at the face's first corner (a face far along a 90° bend
// turns by 90°; a flip is a face turned over relative to that).
int flipped(const skeleton::Rig& rig, const Pose& pose, const Mesh& before, const Mesh& after) {
  std::vector<int> dominant(before.n_vertices(), -1);
  for (std::size_t k = 0; k < rig.vertices.size(); ++k) {
    const auto& inf = rig.influences[k];
    int best = 0;
    for (int i = 1; i < inf.count; ++i)
      if (inf.weight[i] > inf.weight[best]) best = i;
    dominant[rig.vertices[k]] = inf.bone[best];
  }
  int n = 0;
  for (auto f : before.faces()) {
    std::vector<Vector3d> a, b;
    int bone = -1;
    for (auto vh : before.fv_range(f)) {
      a.push_back(position(before, vh));
      if (a.size() == 1) bone = dominant[vh.idx()];
    }
    for (auto vh : after.fv_range(f)) b.push_back(position(after, vh));
    Vector3d na = (a[1] - a[0]).cross(a[2] - a[0]);
    const Vector3d nb = (b[1] - b[0]).cross(b[2] - b[0]);
    if (bone >= 0) na = pose.rotations[bone] * na;
    n += na.dot(nb) < 0;
  }
  return n;
}

// A 90° bend of the cylinder: outside the ROI nothing moves, the tip moves rigidly, no
// triangle flips, and the volume stays (dual quaternions; linear blending reported).
TEST(Skinning, ABentCylinderKeepsItsVolumeAndNoTriangleFlips) {
  LimbScene limb(3);
  const Pose pose = bent(3, Vector3d(0, 0, 1), 30);  // 30, 60, 90 degrees
  const double v0 = volume(limb.shape.mesh);
  for (auto method : {deform::Skinning::kDualQuaternion, deform::Skinning::kLinear}) {
    std::vector<Vector3d> out;
    deform::SkinOptions so;
    so.method = method;
    deform::skin(limb.rig, pose, limb.rest, out, so);
    Mesh mesh = limb.shape.mesh;
    deform::apply_positions(limb.rig, out, mesh);
    std::vector<char> moved(limb.rest.size(), 0);
    for (int v : limb.rig.vertices) moved[v] = 1;
    for (std::size_t v = 0; v < limb.rest.size(); ++v)
      if (!moved[v]) {
        EXPECT_EQ(out[v], limb.rest[v]);
      }
    // Beyond the tip: distances between its vertices are kept (one rigid motion).
    std::vector<int> tip;
    for (std::size_t k = 0; k < limb.rig.vertices.size(); ++k)
      if (limb.rest[limb.rig.vertices[k]].y() > 1.85) tip.push_back(limb.rig.vertices[k]);
    ASSERT_GT(tip.size(), 10u);
    for (std::size_t i = 1; i < tip.size(); i += 7)
      EXPECT_NEAR((out[tip[i]] - out[tip[0]]).norm(),
                  (limb.rest[tip[i]] - limb.rest[tip[0]]).norm(), 1e-9);
    // No gap at either end cut: the edges the root and tip cuts cross (one end on each side)
    // keep their length.
    const selection::Cut& root_cut =
        limb.sel.root_at_first ? limb.sel.cuts.front() : limb.sel.cuts.back();
    const selection::Cut& tip_cut =
        limb.sel.root_at_first ? limb.sel.cuts.back() : limb.sel.cuts.front();
    double end_stretch = 0, worst_stretch = 0;
    auto stretch = [&](HalfedgeHandle h) {
      const int a = limb.shape.mesh.from_vertex_handle(h).idx(),
                b = limb.shape.mesh.to_vertex_handle(h).idx();
      return std::abs((out[a] - out[b]).norm() / (limb.rest[a] - limb.rest[b]).norm() - 1);
    };
    for (const auto* cut : {&root_cut, &tip_cut})
      for (auto h : cut->crossed) end_stretch = std::max(end_stretch, stretch(h));
    for (auto h : limb.shape.mesh.halfedges()) worst_stretch = std::max(worst_stretch, stretch(h));
    std::printf("%s: edges across the end cuts stretch by at most %.1f%%, any edge by %.1f%%\n",
                method == deform::Skinning::kLinear ? "linear" : "dual quaternion",
                100 * end_stretch, 100 * worst_stretch);
    EXPECT_LT(end_stretch, 0.25);  // the outside of the bend itself stretches (reported)
    const double change = volume(mesh) / v0 - 1;
    const int flips = flipped(limb.rig, pose, limb.shape.mesh, mesh);
    std::printf("%s: volume change %.2f%%, %d flipped triangles\n",
                method == deform::Skinning::kLinear ? "linear" : "dual quaternion", 100 * change,
                flips);
    if (method == deform::Skinning::kDualQuaternion) {
      EXPECT_LT(std::abs(change), 0.03);
      EXPECT_EQ(flips, 0);
    }
  }
}

}  // namespace
}  // namespace sketchbone::testing
