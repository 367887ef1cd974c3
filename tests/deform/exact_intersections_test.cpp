// The self-intersection test judged by CGAL's kernel of exact predicates, an independent
// implementation: triangle pairs made to sit on the edge of touching (a corner on the
// other's plane or edge within rounding, exactly coplanar pairs, tiny triangles far from
// the origin), and whole meshes, the bundled creature at rest and with its front half
// pushed down through its legs.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <functional>
#include <iterator>
#include <random>

#include "core/predicates.h"
#include "deform/intersections.h"
#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Tri = std::array<Vector3d, 3>;

K::Point_3 point(const Vector3d& p) { return {p.x(), p.y(), p.z()}; }

bool cgal_meet(const Tri& a, const Tri& b) {
  const K::Triangle_3 ta(point(a[0]), point(a[1]), point(a[2]));
  const K::Triangle_3 tb(point(b[0]), point(b[1]), point(b[2]));
  return CGAL::do_intersect(ta, tb);
}

bool degenerate(const Tri& t) {
  return K::Triangle_3(point(t[0]), point(t[1]), point(t[2])).is_degenerate();
}

// Pairs from `make`, each judged by both; the disagreements.
int disagreements(const std::function<std::pair<Tri, Tri>()>& make, int count, int& meeting) {
  int wrong = 0;
  meeting = 0;
  for (int i = 0; i < count; ++i) {
    const auto [a, b] = make();
    if (degenerate(a) || degenerate(b)) continue;
    const bool ours = deform::triangles_intersect(a[0], a[1], a[2], b[0], b[1], b[2]);
    const bool judge = cgal_meet(a, b);
    meeting += judge;
    wrong += ours != judge;
    // The order of the triangles and of their corners says nothing.
    wrong += deform::triangles_intersect(b[2], b[0], b[1], a[1], a[0], a[2]) != judge;
  }
  return wrong;
}

TEST(ExactIntersections, TrianglePairsOnTheEdgeOfTouchingAgreeWithCgal) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  auto random_point = [&] { return Vector3d(u(rng), u(rng), u(rng)); };
  auto random_tri = [&] { return Tri{random_point(), random_point(), random_point()}; };
  // A point of the triangle, computed in doubles: within rounding of its plane, either side.
  auto on_triangle = [&](const Tri& t) {
    double s = u(rng), r = u(rng);
    if (s + r > 1) s = 1 - s, r = 1 - r;
    return Vector3d(t[0] + s * (t[1] - t[0]) + r * (t[2] - t[0]));
  };
  auto on_edge = [&](const Tri& t) {
    const int e = static_cast<int>(u(rng) * 3) % 3;
    return Vector3d(t[e] + u(rng) * (t[(e + 1) % 3] - t[e]));
  };
  // On the plane x + y + z = 1, exactly (dyadic coordinates).
  auto on_slanted_plane = [&] {
    const double x = std::floor(u(rng) * 64) / 128, y = std::floor(u(rng) * 64) / 128;
    return Vector3d(x, y, 1 - x - y);
  };
  const long fallbacks_before = exact_fallbacks();
  struct Case {
    const char* name;
    std::function<std::pair<Tri, Tri>()> make;
  };
  const Case cases[] = {
      {"random", [&] { return std::pair{random_tri(), random_tri()}; }},
      {"a corner on the other's face",
       [&] {
         const Tri a = random_tri();
         return std::pair{a, Tri{on_triangle(a), random_point(), random_point()}};
       }},
      {"a corner on the other's edge",
       [&] {
         const Tri a = random_tri();
         return std::pair{a, Tri{on_edge(a), random_point(), random_point()}};
       }},
      {"an edge through the other's face",
       [&] {
         const Tri a = random_tri();
         const Vector3d m = on_triangle(a), d = random_point() - Vector3d(0.5, 0.5, 0.5);
         return std::pair{a, Tri{m + d, m - 0.7 * d, random_point()}};
       }},
      {"coplanar, on an axis plane",
       [&] {
         auto p = [&] { return Vector3d(u(rng), u(rng), 0.375); };
         return std::pair{Tri{p(), p(), p()}, Tri{p(), p(), p()}};
       }},
      {"coplanar, on a slanted plane",
       [&] {
         auto p = on_slanted_plane;
         return std::pair{Tri{p(), p(), p()}, Tri{p(), p(), p()}};
       }},
      {"tiny, far from the origin",
       [&] {
         const Vector3d o(1000, -2000, 3000);
         auto p = [&] { return Vector3d(o + 1e-7 * random_point()); };
         const Tri a{p(), p(), p()};
         return std::pair{a, Tri{on_triangle(a), p(), p()}};
       }},
  };
  for (const Case& c : cases) {
    int meeting = 0;
    const int wrong = disagreements(c.make, 20000, meeting);
    std::printf("%-32s %5d of 20000 pairs meet, %d disagreements\n", c.name, meeting, wrong);
    EXPECT_EQ(wrong, 0) << c.name;
    EXPECT_GT(meeting, 0) << c.name;  // the case is not vacuous
  }
  // The cases reach the exact arithmetic, not only the filter.
  EXPECT_GT(exact_fallbacks() - fallbacks_before, 1000);
}

// The predicates themselves, where the filter cannot decide: points on a plane exactly
// (dyadic, so their differences are exact doubles and the sum of exact products decides)
// or within rounding of one (differences that are not exact: GMP decides), nudged by an
// ulp or not, signed as CGAL's exact kernel signs them.
TEST(ExactIntersections, OrientationsAgreeWithCgal) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  auto nudged = [&](double x) {  // one in sixteen an ulp up or down
    const double r = u(rng);
    return r < 15.0 / 16 ? x : std::nextafter(x, r < 31.0 / 32 ? 1e300 : -1e300);
  };
  auto dyadic = [&](double scale) {
    const double x = std::floor(u(rng) * 4096) / 4096 * scale, y = std::floor(u(rng) * 4096) / 4096 * scale;
    return Vector3d(nudged(x), nudged(y), nudged(scale - x - y));
  };
  auto rounded = [&] {  // on x + 2y + 3z = 1 within rounding
    const double x = u(rng), y = u(rng);
    return Vector3d(nudged(x), nudged(y), nudged((1 - x - 2 * y) / 3));
  };
  const long before = exact_fallbacks();
  int wrong3 = 0, wrong2 = 0, zeros = 0, flat_zeros = 0;
  for (int i = 0; i < 200000; ++i) {
    // (and near the expansion's range, where a difference or product leaves it: GMP)
    constexpr std::array<double, 5> kScales{1, 1e-6, 1e6, 0x1p-290, 0x1p+290};
    const double scale = kScales[i % kScales.size()];
    std::array<Vector3d, 4> p;
    for (auto& q : p) q = i % 2 ? dyadic(scale) : rounded();
    const int ours = orient3d(p[0], p[1], p[2], p[3]);
    const CGAL::Orientation theirs =
        CGAL::orientation(point(p[0]), point(p[1]), point(p[2]), point(p[3]));
    // CGAL's sign is that of the determinant with the last point first: d below the plane
    // of a, b, c seen counterclockwise is CGAL's NEGATIVE.
    wrong3 += ours != -static_cast<int>(theirs);
    zeros += ours == 0;
    // In the plane: the points' x and z (on the line x + z = scale where y is 0 exactly).
    const Eigen::Vector2d a(p[0].x(), p[0].z() + p[0].y()), b(p[1].x(), p[1].z() + p[1].y()),
        c(p[2].x(), p[2].z() + p[2].y());
    const CGAL::Orientation flat = CGAL::orientation(K::Point_2(a.x(), a.y()), K::Point_2(b.x(), b.y()),
                                                     K::Point_2(c.x(), c.y()));
    wrong2 += orient2d(a, b, c) != static_cast<int>(flat);
    flat_zeros += flat == CGAL::COLLINEAR;
  }
  std::printf("orientations: %d and %d zero, %ld left to exact arithmetic, %d and %d "
              "disagreements\n",
              zeros, flat_zeros, exact_fallbacks() - before, wrong3, wrong2);
  EXPECT_EQ(wrong3, 0);
  EXPECT_EQ(wrong2, 0);
  EXPECT_GT(zeros, 1000);
  EXPECT_GT(flat_zeros, 1000);
  EXPECT_GT(exact_fallbacks() - before, 100000);
}

// Triangles without area (CGAL's test refuses them): their edges, or their corner.
TEST(ExactIntersections, TrianglesWithoutAreaAreTheirEdges) {
  const Tri a{Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0)};
  auto meets = [&](const Tri& b) { return deform::triangles_intersect(a[0], a[1], a[2], b[0], b[1], b[2]); };
  // A segment through the face, one beside it, one lying in the plane across an edge.
  EXPECT_TRUE(meets({Vector3d(0.2, 0.2, -1), Vector3d(0.2, 0.2, 1), Vector3d(0.2, 0.2, 0.5)}));
  EXPECT_FALSE(meets({Vector3d(0.8, 0.8, -1), Vector3d(0.8, 0.8, 1), Vector3d(0.8, 0.8, 0)}));
  EXPECT_TRUE(meets({Vector3d(-1, 0.5, 0), Vector3d(1, 0.5, 0), Vector3d(0, 0.5, 0)}));
  // A point on the face, one just off it.
  EXPECT_TRUE(meets({Vector3d(0.25, 0.25, 0), Vector3d(0.25, 0.25, 0), Vector3d(0.25, 0.25, 0)}));
  EXPECT_FALSE(meets({Vector3d(0.25, 0.25, 1e-300), Vector3d(0.25, 0.25, 1e-300),
                      Vector3d(0.25, 0.25, 1e-300)}));
  // Two segments: crossing, and skew.
  const Tri s{Vector3d(0, 0, 0), Vector3d(2, 2, 2), Vector3d(1, 1, 1)};
  const Tri crossing{Vector3d(2, 0, 0), Vector3d(0, 2, 2), Vector3d(1, 1, 1)};
  const Tri skew{Vector3d(2, 0, 0), Vector3d(0, 2, 2.5), Vector3d(1, 1, 1.25)};
  EXPECT_TRUE(deform::triangles_intersect(s[0], s[1], s[2], crossing[0], crossing[1], crossing[2]));
  EXPECT_FALSE(deform::triangles_intersect(s[0], s[1], s[2], skew[0], skew[1], skew[2]));
}

// CGAL's self-intersecting face pairs of the mesh with its vertices at p, of faces that
// share no corner.
std::vector<std::pair<int, int>> cgal_pairs(const Mesh& mesh, const std::vector<Vector3d>& p) {
  using SurfaceMesh = CGAL::Surface_mesh<K::Point_3>;
  SurfaceMesh sm;
  for (const auto& x : p) sm.add_vertex(point(x));
  for (auto f : mesh.faces()) {
    std::vector<SurfaceMesh::Vertex_index> c;
    for (auto v : mesh.fv_range(f)) c.emplace_back(static_cast<SurfaceMesh::size_type>(v.idx()));
    sm.add_face(c);
  }
  std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> found;
  CGAL::Polygon_mesh_processing::self_intersections(sm, std::back_inserter(found));
  // Faces that share a corner are neighbours to sketchbone's test, never a pair (a fold
  // between neighbours is a face turned over, which the deform's report counts instead).
  auto corners = [&](SurfaceMesh::Face_index f) {
    std::vector<SurfaceMesh::Vertex_index> c;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) c.push_back(v);
    std::sort(c.begin(), c.end());
    return c;
  };
  std::vector<std::pair<int, int>> out;
  for (const auto& [f, g] : found) {
    const auto cf = corners(f), cg = corners(g);
    std::vector<SurfaceMesh::Vertex_index> shared;
    std::set_intersection(cf.begin(), cf.end(), cg.begin(), cg.end(), std::back_inserter(shared));
    if (!shared.empty()) continue;
    const int a = static_cast<int>(f.idx()), b = static_cast<int>(g.idx());
    out.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ExactIntersections, WholeMeshesHaveCgalsPairs) {
  const BvhDevice device = BvhDevice::create().value();
  for (int faces : {10'000, 100'000}) {
    const Shape shape = make_creature({faces});
    const Mesh& mesh = shape.mesh;
    std::vector<Vector3d> rest, pushed;
    for (auto v : mesh.vertices()) rest.push_back(position(mesh, v));
    // The front half pushed down and back through the legs: many pairs, most of them
    // between faces that are far apart on the surface.
    for (const auto& x : rest)
      pushed.push_back(x.x() > 0.2 ? Vector3d(x + Vector3d(-0.05, -0.2, 0.03)) : x);
    for (const auto* p : {&rest, &pushed}) {
      const auto ours = deform::intersecting_face_pairs(device, mesh, *p);
      const auto judge = cgal_pairs(mesh, *p);
      std::printf("creature at %d faces, %s: %zu pairs, CGAL %zu\n", faces,
                  p == &rest ? "at rest" : "pushed", ours.size(), judge.size());
      EXPECT_EQ(ours, judge) << faces;
      if (p == &pushed) {
        EXPECT_GT(judge.size(), 20u);
      }
    }
  }
}

}  // namespace
}  // namespace sketchbone::testing
