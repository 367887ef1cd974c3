// Cut cylinders: posed with the rig, they follow the skinned mesh; they find a body the
// limb is bent into, no contact when there is none, and a limb folded onto itself.

#include "deform/cut_cylinders.h"

#include <cmath>
#include <numbers>

#include "selection/two_stroke.h"
#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

using deform::Pose;

// A cylinder along +y (r 0.25, y 0..2), with a ball of radius 0.3 beside it at (1, 1.5, 0)
// (the "body" a bent limb can enter), its upper part selected and rigged with `bones` bones.
struct Scene {
  Mesh mesh;
  selection::Selection sel;
  skeleton::Rig rig;
  std::vector<Vector3d> rest;
  std::vector<int> still;
  Camera cam = look_at(Vector3d(0.5, 1.2, 0), Vector3d(0, 0, 1), 5);

  explicit Scene(int bones, double length = 2) {
    auto shape = make_cylinder(0.25, length, {12000});
    mesh = shape.mesh;
    const auto ball = make_sphere(0.3, 3);
    std::vector<VertexHandle> map;
    for (auto v : ball.mesh.vertices())
      map.push_back(mesh.add_vertex(to_point(position(ball.mesh, v) + Vector3d(1, 1.5, 0))));
    for (auto f : ball.mesh.faces()) {
      std::vector<VertexHandle> c;
      for (auto v : ball.mesh.fv_range(f)) c.push_back(map[v.idx()]);
      mesh.add_face(c);
    }
    update_normals(mesh);
    auto index = std::move(index_mesh(mesh)).value();
    const auto& axis = *shape.limb("axis");
    auto s = selection::select_two_strokes(index, cam, cross_stroke(index, cam, axis, 0.5),
                                           cross_stroke(index, cam, axis, length - 0.2));
    EXPECT_TRUE(s.ok()) << s.error().message;
    sel = std::move(s).value();
    skeleton::JointOptions jo;
    jo.bones = bones;
    jo.narrowing_window = 0;
    rig = std::move(skeleton::bind(mesh, sel, skeleton::place_joints(sel, jo))).value();
    for (auto v : mesh.vertices()) rest.push_back(position(mesh, v));
    std::vector<char> moves(rest.size(), 0);
    for (int v : rig.vertices) moves[v] = 1;
    for (std::size_t v = 0; v < rest.size(); ++v)
      if (!moves[v]) still.push_back(static_cast<int>(v));
  }
};

Pose bend(int bones, double degrees_per_bone, const Vector3d& axis = Vector3d::UnitZ()) {
  Pose p;
  for (int b = 0; b < bones; ++b)
    p.rotations.emplace_back(
        Eigen::AngleAxisd((b + 1) * degrees_per_bone * std::numbers::pi / 180, axis));
  return p;
}

TEST(CutCylinders, PosedRingsFollowTheSkinnedMesh) {
  Scene s(3);
  const auto rest = deform::rest_cylinder(s.sel);
  ASSERT_EQ(rest.rings.size(), s.sel.cuts.size());
  EXPECT_NEAR(rest.rings.front().centre.y(), 0.5, 0.02);  // root first
  for (const auto& r : rest.rings) EXPECT_NEAR(r.radius, 0.25, 0.01);
  const Pose pose = bend(3, -25);  // toward +x
  std::vector<Vector3d> skinned;
  deform::skin(s.rig, pose, s.rest, skinned);
  const auto posed = deform::posed_cylinder(s.rig, rest, pose);
  ASSERT_EQ(posed.rings.size(), rest.rings.size());
  // Each posed ring point is where the skinned mesh is: near a skinned ROI vertex.
  double worst = 0;
  for (const auto& ring : posed.rings)
    for (const auto& p : ring.polygon) {
      double d = 1e300;
      for (int v : s.rig.vertices) d = std::min(d, (skinned[v] - p).norm());
      worst = std::max(worst, d);
    }
  EXPECT_LT(worst, 0.05);  // about one edge of this mesh
}

TEST(CutCylinders, ALimbBentIntoTheBallIsFoundAndAStraightOneIsNot) {
  Scene s(3);
  const auto rest = deform::rest_cylinder(s.sel);
  const auto none =
      deform::detect(deform::posed_cylinder(s.rig, rest, Pose::rest(s.rig)), s.rest, s.still);
  EXPECT_TRUE(none.penetrating.empty());
  EXPECT_TRUE(none.folds.empty());
  // Bent toward +x, the limb passes through the ball at (1, 1.5, 0).
  const auto hit =
      deform::detect(deform::posed_cylinder(s.rig, rest, bend(3, -30)), s.rest, s.still);
  ASSERT_FALSE(hit.penetrating.empty());
  EXPECT_GT(hit.max_depth, 0.05);
  for (const auto& p : hit.penetrating) {
    EXPECT_GT(s.rest[p.vertex].x(), 0.6);  // ball vertices, nothing of the cylinder's base
    EXPECT_NEAR(p.outward.norm(), 1, 1e-9);
  }
  // Bent the other way, away from the ball: no contact.
  const auto away =
      deform::detect(deform::posed_cylinder(s.rig, rest, bend(3, 30)), s.rest, s.still);
  EXPECT_TRUE(away.penetrating.empty());
}

TEST(CutCylinders, ALimbFoldedOntoItselfIsFound) {
  Scene s(6, 4);  // a long limb, six bones
  const auto rest = deform::rest_cylinder(s.sel);
  EXPECT_TRUE(deform::detect(deform::posed_cylinder(s.rig, rest, bend(6, 15)), s.rest, s.still)
                  .folds.empty());
  // 60° per bone: the chain curls round and its far end comes back onto its start.
  const auto folded =
      deform::detect(deform::posed_cylinder(s.rig, rest, bend(6, 60)), s.rest, s.still);
  EXPECT_FALSE(folded.folds.empty());
  for (const auto& [i, j] : folded.folds)
    EXPECT_GE(rest.rings[j].arc - rest.rings[i + 1].arc, 3 * 0.5 - 0.05);
}

TEST(CutCylinders, ThePartBeyondTheTipIsOneMoreSegment) {
  deform::CutCylinder rest;
  for (int i = 0; i < 3; ++i) {
    deform::CutRing ring;
    ring.centre = Vector3d(0, i, 0);
    ring.arc = i;
    for (int k = 0; k < 8; ++k) {
      const double a = k * std::numbers::pi / 4;
      ring.polygon.emplace_back(0.5 * std::cos(a), i, 0.5 * std::sin(a));
    }
    ring.radius = 0.5;
    rest.rings.push_back(ring);
  }
  // A hand: points up to 0.8 past the last ring, some to the side of its axis.
  const std::vector<Vector3d> hand{{0.3, 2.2, 0}, {-0.2, 2.8, 0.1}, {0, 2.5, -0.4}};
  const auto tip = deform::with_tip_segment(rest, hand, Vector3d::UnitY());
  ASSERT_EQ(tip.rings.size(), 4u);
  ASSERT_EQ(tip.bounds.size(), 3u);
  EXPECT_TRUE(tip.rings.back().centre.isApprox(Vector3d(0, 2.8, 0)));
  EXPECT_NEAR(tip.rings.back().radius, 0.5, 1e-12);
  EXPECT_NEAR(tip.rings.back().arc, 2.8, 1e-12);
  EXPECT_TRUE(tip.bounds.back().contains(Vector3d(0.4, 2.5, 0)));
  for (std::size_t i = 0; i < rest.rings.size(); ++i)
    EXPECT_EQ(tip.rings[i].centre, rest.rings[i].centre);
  // Points that do not reach past the last ring by a quarter of its radius add nothing.
  EXPECT_EQ(deform::with_tip_segment(rest, {{0, 2.1, 0}, {0.4, 1.5, 0}}, Vector3d::UnitY())
                .rings.size(),
            3u);
  EXPECT_EQ(deform::with_tip_segment(rest, {}, Vector3d::UnitY()).rings.size(), 3u);
}

}  // namespace
}  // namespace sketchbone::testing
