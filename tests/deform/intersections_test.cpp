// The exact self-intersection test against cases whose answer is known.

#include "deform/intersections.h"

#include <algorithm>
#include <random>

#include "core/shapes.h"
#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

using deform::triangles_intersect;

TEST(Triangles, KnownCases) {
  const Vector3d a0(0, 0, 0), a1(1, 0, 0), a2(0, 1, 0);
  // Piercing: a triangle standing through the first one's middle.
  EXPECT_TRUE(triangles_intersect(a0, a1, a2, {0.2, 0.2, -1}, {0.3, 0.2, 1}, {0.25, 0.4, 0.5}));
  // Above it, parallel: apart.
  EXPECT_FALSE(triangles_intersect(a0, a1, a2, {0, 0, 0.1}, {1, 0, 0.1}, {0, 1, 0.1}));
  // Crossing its plane outside it.
  EXPECT_FALSE(triangles_intersect(a0, a1, a2, {2, 2, -1}, {3, 2, 1}, {2.5, 3, 0}));
  // Touching at a corner, and along an edge.
  EXPECT_TRUE(triangles_intersect(a0, a1, a2, {1, 0, 0}, {2, 0, 1}, {2, 0, -1}));
  EXPECT_TRUE(triangles_intersect(a0, a1, a2, {0, 0, 0}, {1, 0, 0}, {0, 0, 1}));
  // In one plane: overlapping, one inside the other, disjoint.
  EXPECT_TRUE(triangles_intersect(a0, a1, a2, {0.5, -0.5, 0}, {0.5, 0.5, 0}, {1.5, 0, 0}));
  EXPECT_TRUE(triangles_intersect(a0, a1, a2, {0.1, 0.1, 0}, {0.2, 0.1, 0}, {0.1, 0.2, 0}));
  EXPECT_FALSE(triangles_intersect(a0, a1, a2, {1, 1, 0}, {2, 1, 0}, {1, 2, 0}));
  // Symmetric in its arguments.
  EXPECT_TRUE(triangles_intersect({0.2, 0.2, -1}, {0.3, 0.2, 1}, {0.25, 0.4, 0.5}, a0, a1, a2));
}

// A closed axis-aligned box as 12 triangles, added to a mesh.
void add_box(Mesh& mesh, const Vector3d& lo, const Vector3d& hi) {
  std::vector<VertexHandle> v;
  for (int i = 0; i < 8; ++i)
    v.push_back(mesh.add_vertex(to_point(
        Vector3d(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z()))));
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh.add_face(v[q[0]], v[q[1]], v[q[2]]);
    mesh.add_face(v[q[0]], v[q[2]], v[q[3]]);
  }
}

TEST(IntersectingFaces, ACleanMeshHasNone) {
  const BvhDevice device = test_device();
  const auto sphere = make_sphere(1.0, 4);
  EXPECT_TRUE(deform::intersecting_face_pairs(device, sphere.mesh).empty());
  const auto creature = make_creature({20000});
  EXPECT_TRUE(deform::intersecting_face_pairs(device, creature.mesh).empty());
}

TEST(IntersectingFaces, TwoCrossingBoxes) {
  const BvhDevice device = test_device();
  Mesh apart, crossing;
  add_box(apart, Vector3d(0, 0, 0), Vector3d(1, 1, 1));
  add_box(apart, Vector3d(2, 0, 0), Vector3d(3, 1, 1));
  EXPECT_TRUE(deform::intersecting_face_pairs(device, apart).empty());
  add_box(crossing, Vector3d(0, 0, 0), Vector3d(1, 1, 1));
  add_box(crossing, Vector3d(0.5, 0.25, 0.25), Vector3d(1.5, 0.75, 0.75));
  const auto pairs = deform::intersecting_face_pairs(device, crossing);
  // The second box pierces the first one's +x side (2 triangles) with its 4 long sides
  // (8 triangles), and its -x end lies inside: every pair is one face of each box.
  ASSERT_FALSE(pairs.empty());
  for (const auto& [f, g] : pairs) {
    EXPECT_LT(f, 12);
    EXPECT_GE(g, 12);
  }
  std::set<int> first, second;
  for (const auto& [f, g] : pairs) {
    first.insert(f);
    second.insert(g);
  }
  EXPECT_EQ(first, (std::set<int>{10, 11}));  // the +x side of the first box
  EXPECT_EQ(second.size(), 8u);               // the four long sides of the second
}

TEST(IntersectingFaces, AVertexPushedThroughTheOtherSide) {
  const BvhDevice device = test_device();
  auto sphere = make_sphere(1.0, 4);
  const auto before = deform::intersecting_face_pairs(device, sphere.mesh);
  ASSERT_TRUE(before.empty());
  // The vertex nearest +z pushed down to z = -1.3: its fan of faces now crosses the far side.
  VertexHandle top;
  double best = -1;
  for (auto v : sphere.mesh.vertices()) {
    const double z = position(sphere.mesh, v).z();
    if (z > best) best = z, top = v;
  }
  std::vector<Vector3d> moved;
  for (auto v : sphere.mesh.vertices()) moved.push_back(position(sphere.mesh, v));
  moved[top.idx()] = Vector3d(0, 0, -1.3);
  const auto after = deform::intersecting_face_pairs(device, sphere.mesh, moved);
  const auto fresh = deform::new_pairs(before, after);
  EXPECT_FALSE(fresh.empty());
  // Every new pair has a face of the pushed vertex's fan.
  std::set<int> fan;
  for (auto f : sphere.mesh.vf_range(top)) fan.insert(f.idx());
  for (const auto& [f, g] : fresh) EXPECT_TRUE(fan.count(f) || fan.count(g)) << f << " " << g;
  // The same from the tester that knows which faces may move.
  const deform::SelfIntersections tester(device, sphere.mesh, {fan.begin(), fan.end()});
  EXPECT_TRUE(tester.input_pairs().empty());
  EXPECT_EQ(tester.new_pairs(moved), fresh);
}

// A pair the input already has is not new; one the pose makes is.
TEST(IntersectingFaces, OnlyPairsTheInputLackedAreNew) {
  const BvhDevice device = test_device();
  Mesh mesh;
  add_box(mesh, Vector3d(0, 0, 0), Vector3d(1, 1, 1));
  add_box(mesh, Vector3d(0.5, 0.25, 0.25), Vector3d(1.5, 0.75, 0.75));  // already crossing
  add_box(mesh, Vector3d(3, 0, 0), Vector3d(4, 1, 1));                  // the one that moves
  const auto input = deform::intersecting_face_pairs(device, mesh);
  std::vector<int> third;
  for (int f = 24; f < 36; ++f) third.push_back(f);
  const deform::SelfIntersections tester(device, mesh, third);
  EXPECT_TRUE(tester.input_pairs().empty());  // none of the input's pairs has a moving face
  std::vector<Vector3d> posed;
  for (auto v : mesh.vertices()) posed.push_back(position(mesh, v));
  EXPECT_TRUE(tester.new_pairs(posed).empty());
  for (int v = 16; v < 24; ++v) posed[v] -= Vector3d(2.7, 0, 0);  // into the second box
  const auto fresh = tester.new_pairs(posed);
  ASSERT_FALSE(fresh.empty());
  for (const auto& [f, g] : fresh) EXPECT_GE(g, 24);
  const auto all = deform::intersecting_face_pairs(device, mesh, posed);
  EXPECT_EQ(deform::new_pairs(input, all), fresh);
}

// The input's pairs taken from another test of the same mesh: the same as tested anew,
// whichever faces the two share.
TEST(IntersectingFaces, TheInputsPairsTakenFromAnotherTest) {
  const BvhDevice device = test_device();
  Mesh mesh;
  add_box(mesh, Vector3d(0, 0, 0), Vector3d(1, 1, 1));
  add_box(mesh, Vector3d(0.5, 0.25, 0.25), Vector3d(1.5, 0.75, 0.75));  // crossing the first
  add_box(mesh, Vector3d(0.2, 0.5, -0.5), Vector3d(0.4, 0.7, 2));        // through both
  add_box(mesh, Vector3d(3, 0, 0), Vector3d(4, 1, 1));                  // apart
  const int faces = static_cast<int>(mesh.n_faces());
  ASSERT_FALSE(deform::intersecting_face_pairs(device, mesh).empty());
  auto range = [](int lo, int hi) {
    std::vector<int> f;
    for (int i = lo; i < hi; ++i) f.push_back(i);
    return f;
  };
  const std::vector<std::vector<int>> sets = {range(0, 12), range(6, 30), range(12, 48),
                                              range(30, faces), range(0, faces), {}};
  for (const auto& known_faces : sets) {
    const deform::SelfIntersections known(device, mesh, known_faces);
    for (const auto& moving : sets) {
      const deform::SelfIntersections anew(device, mesh, moving);
      const deform::SelfIntersections taken(device, mesh, moving, known);
      EXPECT_EQ(taken.input_pairs(), anew.input_pairs())
          << known_faces.size() << " known, " << moving.size() << " moving";
    }
  }
}

// A flat grid of n x n cells (two triangles each) from `corner` along `u` and `v`, added to
// a mesh. @return its first vertex's index
int add_grid(Mesh& mesh, const Vector3d& corner, const Vector3d& u, const Vector3d& v, int n) {
  const int first = static_cast<int>(mesh.n_vertices());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      mesh.add_vertex(to_point(Vector3d(corner + (double(i) / n) * u + (double(j) / n) * v)));
  auto at = [&](int i, int j) { return VertexHandle(first + j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      mesh.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      mesh.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  return first;
}

// The faces of `mesh` with a corner for which `at` (of the vertex's index) holds, ascending.
template <typename Holds>
std::vector<int> faces_with_a_corner(const Mesh& mesh, Holds&& at) {
  std::vector<int> faces;
  for (auto f : mesh.faces())
    for (auto v : mesh.fv_range(f))
      if (at(v.idx())) {
        faces.push_back(f.idx());
        break;
      }
  return faces;
}

// A baseline whose pairs are taken from another test's (of fewer moving faces, the rest of
// the mesh at rest) finds what a baseline anew finds, and so does every later state tested
// against it by the faces it moved: with the other test's state as it is (its BVH shared)
// and moved on by a few faces.
TEST(IntersectingFaces, ABaselineTakenFromAnotherTestsFindsTheSamePairs) {
  const BvhDevice device = test_device();
  auto sphere = make_sphere(1.0, 4);
  // (and a box through its side below, crossing it at rest where only the second test moves)
  add_box(sphere.mesh, Vector3d(0.85, -0.05, -0.35), Vector3d(1.1, 0.05, -0.1));
  std::vector<Vector3d> rest;
  for (auto v : sphere.mesh.vertices()) rest.push_back(position(sphere.mesh, v));
  auto faces_above = [&](double z) {  // those with a corner above z
    return faces_with_a_corner(sphere.mesh, [&](int v) { return rest[v].z() > z; });
  };
  auto faces_moved = [&](const std::vector<Vector3d>& from, const std::vector<Vector3d>& to) {
    return faces_with_a_corner(sphere.mesh, [&](int v) { return from[v] != to[v]; });
  };
  const deform::SelfIntersections known(device, sphere.mesh, faces_above(0));
  const deform::SelfIntersections zone(device, sphere.mesh, faces_above(-0.4), known);
  ASSERT_FALSE(zone.input_pairs().empty());
  std::vector<int> upper, lower;  // the vertices the known test moves, and the zone's others
  for (std::size_t v = 0; v < rest.size(); ++v) {
    if (rest[v].z() > 0.1) upper.push_back(static_cast<int>(v));
    if (rest[v].z() > -0.3 && rest[v].z() < -0.05) lower.push_back(static_cast<int>(v));
  }
  std::mt19937 random(11);
  auto pick = [&](const std::vector<int>& from) { return from[random() % from.size()]; };
  std::vector<Vector3d> from_at = rest;
  for (int k = 0; k < 6; ++k) from_at[pick(upper)] *= -1.3;
  const auto from = known.baseline(from_at);
  int differed = 0;
  for (int moved_on = 0; moved_on < 2; ++moved_on) {
    std::vector<Vector3d> base = from_at;
    if (moved_on)
      for (int k = 0; k < 4; ++k) base[pick(upper)] *= -0.8;
    const auto touched = faces_moved(from_at, base);
    ASSERT_EQ(touched.empty(), moved_on == 0);
    const auto taken = zone.baseline(base, known, *from, touched);
    const auto at_base = zone.new_pairs(base);
    ASSERT_FALSE(at_base.empty());
    EXPECT_EQ(zone.new_pairs(*taken, base, {}), at_base) << "moved on: " << moved_on;
    for (int round = 0; round < 20; ++round) {
      std::vector<Vector3d> now = base;
      std::uniform_real_distribution<double> along(-1.5, 1.5);
      for (int k = 0; k < 1 + round % 4; ++k) {
        const int v = pick(round % 2 ? lower : upper);
        now[v] = Vector3d(along(random) * base[v]);
      }
      const auto whole = zone.new_pairs(now);
      EXPECT_EQ(zone.new_pairs(*taken, now, faces_moved(base, now)), whole)
          << "moved on: " << moved_on << ", round " << round;
      differed += whole != at_base;
    }
  }
  EXPECT_GE(differed, 10);  // the moves did change the pairs
}

// Two sheets that cross at rest (10 cells a unit): one slid along the other by a cell or
// one and a half crosses the next faces, which are new pairs but the rest's own crossing carried
// along; slid by five cells, or a third sheet pushed through the first, they make pairs
// that are not.
TEST(IntersectingFaces, TheRestsOwnCrossingCarriedAlongIsToldApart) {
  const BvhDevice device = test_device();
  Mesh mesh;
  add_grid(mesh, Vector3d(0, 0, 0), Vector3d::UnitX(), Vector3d::UnitY(), 10);
  const int wall = add_grid(mesh, Vector3d(0.43, 0, -0.5), Vector3d::UnitY(), Vector3d::UnitZ(), 10);
  const int far = add_grid(mesh, Vector3d(0.6, 0.2, 0.3), Vector3d(0.3, 0, 0),
                           Vector3d(0, 0.3, 0), 3);
  std::vector<int> moving;
  for (int f = 200; f < static_cast<int>(mesh.n_faces()); ++f) moving.push_back(f);
  const deform::SelfIntersections tester(device, mesh, moving);
  ASSERT_FALSE(tester.input_pairs().empty());
  std::vector<Vector3d> rest;
  for (auto v : mesh.vertices()) rest.push_back(position(mesh, v));
  auto slid = [&](double dx) {
    std::vector<Vector3d> p = rest;
    for (int v = wall; v < far; ++v) p[v].x() += dx;
    return p;
  };
  const deform::CarriedFromInput carried(mesh, tester.input_pairs());
  // A cell: every new pair is carried; with no ring of slack, not every one.
  const auto near = tester.new_pairs(slid(0.1));
  ASSERT_FALSE(near.empty());
  EXPECT_EQ(carried.count(near), static_cast<int>(near.size()));
  EXPECT_LT(deform::CarriedFromInput(mesh, tester.input_pairs(), 0).count(near),
            static_cast<int>(near.size()));
  // A cell and a half on, still within the rings; five cells on, none is.
  const auto two = tester.new_pairs(slid(0.15));
  ASSERT_FALSE(two.empty());
  EXPECT_EQ(carried.count(two), static_cast<int>(two.size()));
  const auto gone = tester.new_pairs(slid(0.5));
  ASSERT_FALSE(gone.empty());
  EXPECT_EQ(carried.count(gone), 0);
  // The third sheet pushed down through the first, the wall as it was: none is carried.
  std::vector<Vector3d> pushed = rest;
  for (int v = far; v < static_cast<int>(rest.size()); ++v) {
    pushed[v].z() = -0.1;
    if ((v - far) % 4 == 0) pushed[v].z() = 0.1;
  }
  const auto through = tester.new_pairs(pushed);
  ASSERT_FALSE(through.empty());
  EXPECT_EQ(carried.count(through), 0);
  // Without pairs at rest, nothing is carried.
  EXPECT_EQ(deform::CarriedFromInput(mesh, {}).count(near), 0);
}

// A state tested against a baseline by the faces it moved alone finds what the whole test
// finds: pairs kept, made and lost, among moved faces, against unmoved and still ones.
TEST(IntersectingFaces, TestedAgainstABaselineByTheMovedFacesAlone) {
  const BvhDevice device = test_device();
  auto sphere = make_sphere(1.0, 4);
  std::vector<Vector3d> rest;
  for (auto v : sphere.mesh.vertices()) rest.push_back(position(sphere.mesh, v));
  // the faces that may move: those with a corner above z = 0
  const auto upper = faces_with_a_corner(sphere.mesh, [&](int v) { return rest[v].z() > 0; });
  const deform::SelfIntersections tester(device, sphere.mesh, upper);
  std::vector<int> movable;
  for (std::size_t v = 0; v < rest.size(); ++v)
    if (rest[v].z() > 0.1) movable.push_back(static_cast<int>(v));
  // The baseline: a few vertices pushed through the far side.
  std::vector<Vector3d> base = rest;
  std::mt19937 random(7);
  auto pick = [&] { return movable[random() % movable.size()]; };
  for (int k = 0; k < 6; ++k) base[pick()] *= -1.3;
  const auto baseline = tester.baseline(base);
  const auto at_base = tester.new_pairs(base);
  ASSERT_FALSE(at_base.empty());
  EXPECT_EQ(tester.new_pairs(*baseline, base, {}), at_base);
  int differed = 0;
  for (int round = 0; round < 30; ++round) {
    std::vector<Vector3d> now = base;
    std::uniform_real_distribution<double> along(-1.5, 1.5);
    for (int k = 0; k < 1 + round % 5; ++k) {
      const int v = pick();
      now[v] = round % 3 == 0 ? rest[v] : Vector3d(along(random) * base[v]);
    }
    const auto touched =
        faces_with_a_corner(sphere.mesh, [&](int v) { return now[v] != base[v]; });
    const auto whole = tester.new_pairs(now);
    EXPECT_EQ(tester.new_pairs(*baseline, now, touched), whole) << "round " << round;
    differed += whole != at_base;
  }
  EXPECT_GE(differed, 10);  // the moves did change the pairs (16 of the 30 rounds)
}

}  // namespace
}  // namespace sketchbone::testing
