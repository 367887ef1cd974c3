// The sides of a contact brought to meet, on two sheets that face each other.

#include "deform/meet.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "deform/intersections.h"
#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

// Two square sheets of n x n vertices, `spacing` apart, facing each other: the first at
// z = 0 facing +z, the second at z = `height` facing -z. Each vertex's neighbours and faces.
struct Sheets {
  std::vector<Vector3d> points;
  std::vector<std::array<int, 3>> corners;
  std::vector<int> neighbour_start, neighbours, face_start, faces;
  int n = 0;

  Sheets(int size, double spacing, double height) : n(size) {
    for (int sheet = 0; sheet < 2; ++sheet)
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
          points.emplace_back((i - (n - 1) / 2.0) * spacing, (j - (n - 1) / 2.0) * spacing,
                              sheet ? height : 0.0);
    for (int sheet = 0; sheet < 2; ++sheet)
      for (int i = 0; i + 1 < n; ++i)
        for (int j = 0; j + 1 < n; ++j) {
          const int a = index(sheet, i, j), b = index(sheet, i + 1, j),
                    c = index(sheet, i + 1, j + 1), d = index(sheet, i, j + 1);
          if (sheet == 0) {  // facing +z
            corners.push_back({a, b, c});
            corners.push_back({a, c, d});
          } else {  // facing -z
            corners.push_back({a, c, b});
            corners.push_back({a, d, c});
          }
        }
    std::vector<std::vector<int>> next(points.size()), around(points.size());
    for (std::size_t f = 0; f < corners.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int u = corners[f][k], w = corners[f][(k + 1) % 3];
        next[u].push_back(w);
        next[w].push_back(u);
        around[u].push_back(static_cast<int>(f));
      }
    neighbour_start.push_back(0);
    face_start.push_back(0);
    for (std::size_t v = 0; v < points.size(); ++v) {
      std::sort(next[v].begin(), next[v].end());
      next[v].erase(std::unique(next[v].begin(), next[v].end()), next[v].end());
      neighbours.insert(neighbours.end(), next[v].begin(), next[v].end());
      neighbour_start.push_back(static_cast<int>(neighbours.size()));
      faces.insert(faces.end(), around[v].begin(), around[v].end());
      face_start.push_back(static_cast<int>(faces.size()));
    }
  }

  int index(int sheet, int i, int j) const { return sheet * n * n + i * n + j; }
  deform::MeshGraph graph() const {
    return {corners, neighbour_start, neighbours, face_start, faces};
  }
  // The pairs of faces of different sheets that intersect, at p.
  std::vector<std::pair<int, int>> crossing(const std::vector<Vector3d>& p) const {
    std::vector<std::pair<int, int>> out;
    const std::size_t half = corners.size() / 2;
    for (std::size_t f = 0; f < half; ++f)
      for (std::size_t g = half; g < corners.size(); ++g) {
        const auto &a = corners[f], &b = corners[g];
        if (deform::triangles_intersect(p[a[0]], p[a[1]], p[a[2]], p[b[0]], p[b[1]], p[b[2]]))
          out.emplace_back(static_cast<int>(f), static_cast<int>(g));
      }
    return out;
  }
};

TEST(MeetingSides, SheetsThatFaceEachOtherCloseTheirGapWithoutCrossing) {
  const Sheets s(21, 0.05, 0.2);
  // The middle of both sheets went in (within 0.2 of the axis).
  std::vector<int> went_in;
  for (std::size_t v = 0; v < s.points.size(); ++v)
    if (s.points[v].head<2>().norm() < 0.2) went_in.push_back(static_cast<int>(v));
  const std::vector<char> movable(s.points.size(), 1);
  std::vector<Vector3d> p = s.points;
  int judged = 0;
  auto judge = [&](const std::vector<Vector3d>& q) {
    ++judged;
    deform::MeetVerdict verdict;
    for (const auto& [f, g] : s.crossing(q))
      for (int face : {f, g})
        for (int v : s.corners[face]) verdict.hold.push_back(v);
    verdict.accepted = verdict.hold.empty();
    return verdict;
  };
  const deform::MeetOptions options;
  const auto report = deform::meet(s.graph(), movable, went_in, 1.0, options, judge, p);
  EXPECT_EQ(report.vertices, static_cast<int>(went_in.size()));
  EXPECT_NEAR(report.gap_before, 0.2, 1e-12);
  EXPECT_LT(report.gap_after, 0.01);
  EXPECT_GT(report.rounds, 0);
  EXPECT_GE(judged, report.rounds);
  EXPECT_TRUE(s.crossing(p).empty());
  // The middle of each sheet moved toward the other, to within a hundredth of the radius.
  const Vector3d lower = p[s.index(0, 10, 10)], upper = p[s.index(1, 10, 10)];
  EXPECT_GT(lower.z(), 0.05);
  EXPECT_LT(upper.z(), 0.15);
  EXPECT_LT(upper.z() - lower.z(), 0.01);
  EXPECT_GE(upper.z() - lower.z(), options.gap * 0.99);
  // Far from what went in (beyond `spread` along the sheet), nothing moved.
  for (std::size_t v = 0; v < p.size(); ++v) {
    if (s.points[v].head<2>().norm() > 0.2 + options.spread + 1e-9) {
      EXPECT_EQ(p[v], s.points[v]) << v;
    }
  }
  // The moves fade smoothly: no edge of the middle stretched past 2x.
  for (std::size_t v = 0; v < p.size(); ++v)
    for (int k = s.neighbour_start[v]; k < s.neighbour_start[v + 1]; ++k) {
      const int w = s.neighbours[k];
      EXPECT_LT((p[v] - p[w]).norm(), 2 * (s.points[v] - s.points[w]).norm());
    }
}

TEST(MeetingSides, WhatTheJudgeRefusesStaysWhereItWas) {
  const Sheets s(11, 0.05, 0.2);
  std::vector<int> went_in;
  for (std::size_t v = 0; v < s.points.size(); ++v)
    if (s.points[v].head<2>().norm() < 0.1) went_in.push_back(static_cast<int>(v));
  std::vector<Vector3d> p = s.points;
  auto refuse = [&](const std::vector<Vector3d>& q) {
    deform::MeetVerdict verdict;
    for (std::size_t v = 0; v < q.size(); ++v)
      if (q[v] != s.points[v]) verdict.hold.push_back(static_cast<int>(v));
    return verdict;
  };
  const auto report = deform::meet(s.graph(), std::vector<char>(p.size(), 1), went_in, 1.0,
                                   deform::MeetOptions{}, refuse, p);
  EXPECT_EQ(p, s.points);
  EXPECT_EQ(report.moved, 0);
  EXPECT_EQ(report.rounds, 0);
  EXPECT_GT(report.refused, 0);
  EXPECT_EQ(report.gap_after, report.gap_before);
  // Nor does a vertex that may not move.
  std::vector<char> still(p.size(), 0);
  const auto none = deform::meet(s.graph(), still, went_in, 1.0, deform::MeetOptions{},
                                 refuse, p);
  EXPECT_EQ(none.vertices, 0);
  EXPECT_EQ(p, s.points);
}

TEST(MeetingSides, WhatWentInIsBehindTheOtherSide) {
  Sheets s(21, 0.05, 0.1);
  // The upper sheet's middle pressed down through the lower one (to z = -0.05).
  std::vector<int> dented;
  for (int i = 0; i < s.n; ++i)
    for (int j = 0; j < s.n; ++j) {
      const int v = s.index(1, i, j);
      if (s.points[v].head<2>().norm() < 0.15) {
        s.points[v].z() = -0.05;
        dented.push_back(v);
      }
    }
  std::vector<int> candidates(s.points.size());
  for (std::size_t v = 0; v < candidates.size(); ++v) candidates[v] = static_cast<int>(v);
  const auto went_in = deform::went_into_another_part(s.graph(), candidates, s.points, 1.0, 1.0);
  for (int v : dented) EXPECT_TRUE(std::binary_search(went_in.begin(), went_in.end(), v)) << v;
  // The lower sheet's middle is inside the upper one's side now, too; nothing far from the
  // dent went anywhere.
  EXPECT_TRUE(std::binary_search(went_in.begin(), went_in.end(), s.index(0, 10, 10)));
  for (int v : went_in) EXPECT_LT(s.points[v].head<2>().norm(), 0.25) << v;
}

}  // namespace
}  // namespace sketchbone::testing
