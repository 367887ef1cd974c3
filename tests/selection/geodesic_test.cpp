#include "selection/geodesic.h"

#include "core/mesh_index.h"
#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

using selection::PathEnd;

VertexHandle nearest_vertex(const Mesh& mesh, const Vector3d& p) {
  VertexHandle best;
  double d = 1e300;
  for (auto v : mesh.vertices()) {
    const double e = (position(mesh, v) - p).norm();
    if (e < d) d = e, best = v;
  }
  return best;
}

PathEnd vertex_end(const Mesh& mesh, VertexHandle v) {
  return {position(mesh, v), *mesh.vf_range(v).begin(), FaceHandle()};
}

// A helix on a cylinder: on the (faceted) surface unrolled, a straight line between two
// vertices of the lateral grid.
TEST(Geodesic, HelixOnACylinderWithinOnePercent) {
  const double r = 0.25;
  const auto shape = make_cylinder(r, 2, {40000});
  const auto& mesh = shape.mesh;
  // Columns of the lateral grid and the chord between neighbouring columns.
  int n = 0;
  for (auto v : mesh.vertices()) {
    const Vector3d p = position(mesh, v);
    n += std::abs(p.y()) < 1e-12 && std::abs(std::hypot(p.x(), p.z()) - r) < 1e-12;
  }
  const double chord = 2 * r * std::sin(std::numbers::pi / n);
  for (int columns : {n / 8, n / 4, 3 * n / 8}) {
    const auto a = nearest_vertex(mesh, Vector3d(0, 0.3, r));
    const double angle = 2 * std::numbers::pi * columns / n;
    const auto b = nearest_vertex(mesh, Vector3d(r * std::sin(angle), 1.7, r * std::cos(angle)));
    const double dy = position(mesh, b).y() - position(mesh, a).y();
    const double exact = std::hypot(columns * chord, dy);
    auto path = selection::shortest_path(mesh, {vertex_end(mesh, a)}, {vertex_end(mesh, b)});
    ASSERT_TRUE(path.ok());
    EXPECT_LT(std::abs(path->length - exact) / exact, 0.01) << columns << " columns";
    EXPECT_GE(path->length, exact * (1 - 1e-9));  // a path on the surface is never shorter
    // The edge graph alone is not good enough: the refinement is what makes 1%.
    selection::GeodesicOptions coarse;
    coarse.initial_steiner = 0;
    coarse.refined_steiner.clear();
    auto rough = selection::shortest_path(mesh, {vertex_end(mesh, a)}, {vertex_end(mesh, b)},
                                          nullptr, coarse);
    ASSERT_TRUE(rough.ok());
    EXPECT_GT(rough->length, path->length);
  }
}

TEST(Geodesic, GreatCircleOnASphereWithinOnePercent) {
  const auto sphere = make_sphere(1.0, 5);
  const auto& mesh = sphere.mesh;
  for (const Vector3d& target :
       {Vector3d(0, 0, 1), Vector3d(-1, 0.2, 0.3), Vector3d(0.1, -1, -0.2)}) {
    const auto a = nearest_vertex(mesh, Vector3d(1, 0, 0));
    const auto b = nearest_vertex(mesh, target.normalized());
    const Vector3d pa = position(mesh, a), pb = position(mesh, b);
    const double arc = std::acos(std::clamp(pa.normalized().dot(pb.normalized()), -1.0, 1.0));
    auto path = selection::shortest_path(mesh, {vertex_end(mesh, a)}, {vertex_end(mesh, b)});
    ASSERT_TRUE(path.ok());
    EXPECT_LT(std::abs(path->length - arc) / arc, 0.01);
    // Every point of the path is on the surface of the polyhedron (inside the sphere).
    for (const auto& p : path->points) EXPECT_LE(p.norm(), 1 + 1e-9);
  }
}

TEST(Geodesic, MultipleSourcesAndTargetsAndMasks) {
  const auto shape = make_cylinder(0.25, 2, {8000});
  const auto& mesh = shape.mesh;
  const auto a1 = nearest_vertex(mesh, Vector3d(0, 0.5, 0.25));
  const auto a2 = nearest_vertex(mesh, Vector3d(0, 0.9, -0.25));
  const auto b = nearest_vertex(mesh, Vector3d(0, 1.5, -0.25));
  auto path = selection::shortest_path(mesh, {vertex_end(mesh, a1), vertex_end(mesh, a2)},
                                       {vertex_end(mesh, b)});
  ASSERT_TRUE(path.ok());
  EXPECT_EQ(path->source, 1);  // the nearer source
  EXPECT_EQ(path->faces.size() + 1, path->points.size());
  // A mask that separates the ends: no path.
  std::vector<char> mask(mesh.n_faces(), 1);
  for (auto f : mesh.faces()) {
    const auto c = face_corners(mesh, f);
    if ((c[0] + c[1] + c[2]).y() / 3 > 1.1 && (c[0] + c[1] + c[2]).y() / 3 < 1.2) mask[f.idx()] = 0;
  }
  EXPECT_EQ(selection::shortest_path(mesh, {vertex_end(mesh, a2)}, {vertex_end(mesh, b)}, &mask)
                .error()
                .code,
            "no_path");
}

}  // namespace
}  // namespace sketchbone::testing
