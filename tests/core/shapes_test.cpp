#include "core/shapes.h"

#include "core/mesh_index.h"
#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

double signed_volume(const Mesh& mesh) {
  double v = 0;
  for (auto f : mesh.faces()) {
    const auto c = face_corners(mesh, f);
    v += c[0].dot(c[1].cross(c[2])) / 6;
  }
  return v;
}

void expect_closed_manifold(const Shape& s) {
  SCOPED_TRACE(s.name);
  const auto& mesh = s.mesh;
  ASSERT_GT(mesh.n_faces(), 0u);
  for (auto e : mesh.edges()) ASSERT_FALSE(mesh.is_boundary(e)) << "boundary edge";
  for (auto v : mesh.vertices()) {
    ASSERT_TRUE(mesh.is_manifold(v));
    ASSERT_GT(mesh.valence(v), 0u) << "isolated vertex";
  }
  // Euler characteristic 2: one closed genus-0 component.
  const long chi = static_cast<long>(mesh.n_vertices()) - static_cast<long>(mesh.n_edges()) +
                   static_cast<long>(mesh.n_faces());
  EXPECT_EQ(chi, 2);
  EXPECT_GT(signed_volume(mesh), 0) << "faces point inward";
  auto index = index_mesh(mesh);
  ASSERT_TRUE(index.ok());
  EXPECT_EQ(index->components, 1);
}

TEST(Shapes, EveryShapeIsClosedManifoldAndOutwardAtSeveralResolutions) {
  for (int faces : {500, 5000, 40000}) {
    expect_closed_manifold(make_cylinder(0.25, 2, {faces}));
    expect_closed_manifold(make_cone(0.5, 1.5, {faces}));
    expect_closed_manifold(make_bent_tube(0.2, 0.8, 90, 0.6, {faces}));
    expect_closed_manifold(make_bump_cylinder(0.25, 2, 0.12, {faces}));
    expect_closed_manifold(make_star({faces}));
    expect_closed_manifold(make_creature({faces}));
  }
  expect_closed_manifold(make_sphere(1, 3));
}

TEST(Shapes, FaceCountFollowsTheRequest) {
  for (int faces : {2000, 20000, 200000}) {
    for (const auto& name :
         {"cylinder", "cone", "bent_tube", "bump_cylinder", "star", "creature"}) {
      auto s = make_builtin(name, {faces});
      ASSERT_TRUE(s.ok());
      const double ratio = static_cast<double>(s->mesh.n_faces()) / faces;
      EXPECT_GT(ratio, 0.7) << name << " at " << faces;
      EXPECT_LT(ratio, 1.3) << name << " at " << faces;
    }
  }
  EXPECT_EQ(make_builtin("dragon").error().code, "unknown_builtin");
}

TEST(Shapes, SurfacesLieAtTheirLimbsRadius) {
  // On the tubes every lateral vertex is at the true radius from the true axis.
  for (const auto& s :
       {make_cylinder(0.25, 2, {8000}), make_bent_tube(0.2, 0.8, 90, 0.6, {8000})}) {
    const auto& limb = s.limbs.front();
    for (auto v : s.mesh.vertices()) {
      const Vector3d p = position(s.mesh, v);
      double t = 0;
      const double d = limb.distance_to_axis(p, &t);
      if (t < 1e-9 || t > limb.length() - 1e-9) continue;  // cap vertices
      // The bent tube's reference axis is a fine polyline through the true arc.
      EXPECT_NEAR(d, limb.radius_at(t), 2e-4 * limb.radius_at(t)) << s.name;
    }
  }
  // The implicit creature's legs: vertices near the middle of a leg are at its radius.
  const auto creature = make_creature({60000});
  const auto& leg = *creature.limb("front_left_leg");
  int checked = 0;
  for (auto v : creature.mesh.vertices()) {
    const Vector3d p = position(creature.mesh, v);
    double t = 0;
    const double d = leg.distance_to_axis(p, &t);
    if (t < 0.45 || t > 0.7 || d > 2 * leg.radius_at(t)) continue;
    EXPECT_NEAR(d, leg.radius_at(t), 0.02 * leg.radius_at(t));
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(Shapes, MillionFaceCreatureIsManifold) {
  // 2.5 minutes under AddressSanitizer, past CI's time; the same code is checked there at
  // up to 40k faces (EveryShapeIsClosedManifoldAndOutwardAtSeveralResolutions) and built
  // at 200k (FaceCountFollowsTheRequest).
  if (kSanitized) GTEST_SKIP() << "a million faces: run in the normal build";
  const auto s = make_creature({1'000'000});
  EXPECT_GT(s.mesh.n_faces(), 700'000u);
  expect_closed_manifold(s);
}

}  // namespace
}  // namespace sketchbone::testing
