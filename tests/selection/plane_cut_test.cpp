#include "selection/plane_cut.h"

#include "core/mesh_index.h"
#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

using selection::cut_mesh;
using selection::Plane;

// The face the camera-less way: the surface point straight out along +z from (x, y).
RayHit surface_hit(const MeshIndex& index, const Vector3d& from, const Vector3d& dir) {
  auto hit = index.caster.intersect({from, dir.normalized()});
  EXPECT_TRUE(hit);
  return *hit;
}

int segments_of(const Mesh& mesh) {
  // Vertices of the first ring: those at y == 0 on the lateral surface (radius 0.25).
  int n = 0;
  for (auto v : mesh.vertices()) {
    const Vector3d p = position(mesh, v);
    n += std::abs(p.y()) < 1e-12 && std::abs(std::hypot(p.x(), p.z()) - 0.25) < 1e-12;
  }
  return n;
}

TEST(PlaneCut, CylinderCrossSectionHasExactDescriptors) {
  const auto shape = make_cylinder(0.25, 2, {20000});
  auto index = std::move(index_mesh(shape.mesh)).value();
  const int n = segments_of(shape.mesh);
  const double r = 0.25, pi = std::numbers::pi;
  for (double y : {0.7345, 1.0}) {  // between rings, and (for some ring count) on one
    const auto hit = surface_hit(index, Vector3d(0.01, y, 2), Vector3d(0, 0, -1));
    auto cut = cut_mesh(shape.mesh, Plane{hit.point, Vector3d(0, 1, 0)}, hit.face, hit.point);
    ASSERT_TRUE(cut.ok());
    EXPECT_TRUE(cut->closed);
    EXPECT_NEAR(cut->circumference, n * 2 * r * std::sin(pi / n), 1e-9);
    EXPECT_NEAR(cut->area, 0.5 * n * r * r * std::sin(2 * pi / n), 1e-9);
    // The plane passes through the hit point (float-accurate ray hit), not exactly y.
    EXPECT_NEAR((cut->centroid - Vector3d(0, hit.point.y(), 0)).norm(), 0, 1e-12);
    EXPECT_NEAR(cut->form_factor, 4 * pi * cut->area / (cut->circumference * cut->circumference),
                1e-12);
    EXPECT_GT(cut->form_factor, 0.99);
    EXPECT_EQ(cut->segment_normals.size(), cut->polygon.size());
    for (const auto& m : cut->segment_normals) EXPECT_LT(std::abs(m.y()), 1e-9);  // radial
  }
}

TEST(PlaneCut, PlanesThroughVerticesAndAlongEdgesGiveClosedLoops) {
  const auto shape = make_cylinder(0.25, 2, {5000});
  auto index = std::move(index_mesh(shape.mesh)).value();
  const int n = segments_of(shape.mesh);
  // Through a ring of vertices: find a ring height.
  double ring_y = -1;
  for (auto v : shape.mesh.vertices()) {
    const Vector3d p = position(shape.mesh, v);
    if (p.y() > 0.5 && p.y() < 1.5 && std::abs(std::hypot(p.x(), p.z()) - 0.25) < 1e-12) {
      ring_y = p.y();
      break;
    }
  }
  ASSERT_GT(ring_y, 0);
  const auto hit = surface_hit(index, Vector3d(0.01, ring_y + 1e-3, 2), Vector3d(0, 0, -1));
  auto cut =
      cut_mesh(shape.mesh, Plane{Vector3d(0, ring_y, 0), Vector3d(0, 1, 0)}, hit.face, hit.point);
  ASSERT_TRUE(cut.ok());
  EXPECT_TRUE(cut->closed);
  EXPECT_NEAR(cut->circumference, n * 2 * 0.25 * std::sin(std::numbers::pi / n), 1e-9);
  // Along the axis, through the vertex column at angle 0 (the +z side): a loop over the
  // caps and down both sides.
  const auto side = surface_hit(index, Vector3d(0, 1, 2), Vector3d(0, 0, -1));
  auto along =
      cut_mesh(shape.mesh, Plane{Vector3d(0, 1, 0), Vector3d(1, 0, 0)}, side.face, side.point);
  ASSERT_TRUE(along.ok());
  EXPECT_TRUE(along->closed);
  EXPECT_NEAR(along->circumference, 2 * 2.0 + 4 * 0.25, 0.01);
}

TEST(PlaneCut, OpenCutAtAHole) {
  auto shape = make_cylinder(0.25, 2, {5000});
  auto& mesh = shape.mesh;
  mesh.request_face_status();
  mesh.request_edge_status();
  mesh.request_vertex_status();
  for (auto f : mesh.faces()) {
    bool top = true;
    for (auto v : mesh.fv_range(f)) top = top && position(mesh, v).y() > 2 - 1e-9;
    if (top) mesh.delete_face(f, false);
  }
  mesh.garbage_collection();
  auto index = std::move(index_mesh(mesh)).value();
  EXPECT_FALSE(index.closed);
  const auto side = surface_hit(index, Vector3d(0.013, 1, 2), Vector3d(0, 0, -1));
  auto cut = cut_mesh(mesh, Plane{side.point, Vector3d(1, 0, 0)}, side.face, side.point);
  ASSERT_TRUE(cut.ok());
  EXPECT_FALSE(cut->closed);
  EXPECT_EQ(cut->segment_normals.size() + 1, cut->polygon.size());
  // Both ends lie on the rim of the hole.
  EXPECT_NEAR(cut->polygon.front().y(), 2, 1e-9);
  EXPECT_NEAR(cut->polygon.back().y(), 2, 1e-9);
  EXPECT_NEAR(cut->circumference, 2 * 2.0 + 2 * 0.25, 0.01);  // down, across the base, up
}

TEST(PlaneCut, TheLoopIsTheOneThroughTheAnchor) {
  const auto shape = make_creature({40000});
  auto index = std::move(index_mesh(shape.mesh)).value();
  // The plane y = 0.45 crosses all four legs; each anchor picks its own leg.
  for (const char* name : {"front_left_leg", "hind_right_leg"}) {
    const auto& leg = *shape.limb(name);
    const Vector3d c = leg.point_at(0.5);
    const auto hit = surface_hit(index, c + Vector3d(0, 0, c.z() > 0 ? 1 : -1),
                                 Vector3d(0, 0, c.z() > 0 ? -1 : 1));
    auto cut = cut_mesh(shape.mesh, Plane{hit.point, Vector3d(0, 1, 0)}, hit.face, hit.point);
    ASSERT_TRUE(cut.ok());
    EXPECT_TRUE(cut->closed);
    EXPECT_LT(leg.distance_to_axis(cut->centroid), 0.02 * leg.radius_at(0.5)) << name;
    EXPECT_NEAR(cut->circumference, 2 * std::numbers::pi * leg.radius_at(0.5), 0.02) << name;
  }
}

TEST(PlaneCut, LimitsAndErrors) {
  const auto shape = make_cylinder(0.25, 2, {5000});
  auto index = std::move(index_mesh(shape.mesh)).value();
  const auto hit = surface_hit(index, Vector3d(0.01, 1, 2), Vector3d(0, 0, -1));
  const Plane across{hit.point, Vector3d(0, 1, 0)};
  selection::CutOptions short_limit;
  short_limit.max_circumference = 0.5;
  EXPECT_EQ(cut_mesh(shape.mesh, across, hit.face, hit.point, short_limit).error().code,
            "cut_too_long");
  std::vector<char> mask(shape.mesh.n_faces(), 0);
  mask[hit.face.idx()] = 1;
  selection::CutOptions masked;
  masked.face_mask = &mask;
  EXPECT_EQ(cut_mesh(shape.mesh, across, hit.face, hit.point, masked).error().code,
            "cut_leaves_region");
  // A plane far from the anchor's face does not cut there.
  const Plane away{Vector3d(0, 1.8, 0), Vector3d(0, 1, 0)};
  EXPECT_EQ(cut_mesh(shape.mesh, away, hit.face, hit.point).error().code, "no_cut");
}

TEST(PlaneCut, DescriptorsOfAKnownPolygon) {
  selection::Cut square;
  square.closed = true;
  square.polygon = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}};
  const Plane plane{Vector3d::Zero(), Vector3d(0, 0, 1)};
  selection::describe_cut(plane, square);
  EXPECT_DOUBLE_EQ(square.circumference, 8);
  EXPECT_NEAR(square.area, 4, 1e-12);
  EXPECT_NEAR(square.form_factor, std::numbers::pi / 4, 1e-12);
  EXPECT_NEAR((square.centroid - Vector3d(1, 1, 0)).norm(), 0, 1e-12);
  // An L shape: the area centroid is not the mean of the corners.
  selection::Cut ell;
  ell.closed = true;
  ell.polygon = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  selection::describe_cut(plane, ell);
  EXPECT_NEAR(ell.area, 3, 1e-12);
  EXPECT_NEAR((ell.centroid - Vector3d(5.0 / 6, 5.0 / 6, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((ell.centre - ell.centroid).norm(), 0, 1e-12);  // inside: the centroid itself
}

// A cut bent like a crescent (a half ring): its centroid lies in the hollow, outside the
// cut; the centre is the middle of the ring's width on the line through the centroid.
TEST(PlaneCut, TheCentreOfABentCutIsInsideIt) {
  selection::Cut ring;
  ring.closed = true;
  const int k = 32;
  for (int i = 0; i <= k; ++i) {  // outer arc, radius 1, from angle 0 to pi
    const double a = std::numbers::pi * i / k;
    ring.polygon.emplace_back(std::cos(a), std::sin(a), 0);
  }
  for (int i = k; i >= 0; --i) {  // inner arc, radius 0.8, back
    const double a = std::numbers::pi * i / k;
    ring.polygon.emplace_back(0.8 * std::cos(a), 0.8 * std::sin(a), 0);
  }
  const Plane plane{Vector3d::Zero(), Vector3d(0, 0, 1)};
  selection::describe_cut(plane, ring);
  EXPECT_LT(ring.centroid.norm(), 0.8);  // in the hollow
  EXPECT_NEAR(ring.centre.x(), 0, 1e-9);
  EXPECT_NEAR(ring.centre.y(), 0.9, 0.01);  // on the ring, midway across it
  EXPECT_NEAR(ring.centre.z(), 0, 1e-12);
}

}  // namespace
}  // namespace sketchbone::testing
