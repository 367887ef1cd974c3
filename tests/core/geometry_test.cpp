// Closest points on segments against dense sampling, and a search, of the same segments.

#include "core/geometry.h"

#include <random>

#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

Vector3d random_point(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  return {u(rng), u(rng), u(rng)};
}

TEST(Geometry, PointToSegmentMatchesSampling) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d p = random_point(rng), a = random_point(rng), b = random_point(rng);
    double best = 1e9;
    for (int k = 0; k <= 2000; ++k) best = std::min(best, (p - (a + k / 2000.0 * (b - a))).norm());
    EXPECT_NEAR(segment_distance(p, a, b), best, 1e-5);
    EXPECT_LE(segment_distance(p, a, b), best + 1e-12);
    const Vector3d radial = segment_radial(p, a, b);
    EXPECT_NEAR(radial.norm(), 1, 1e-12);
    EXPECT_NEAR((closest_on_segment(p, a, b) + segment_distance(p, a, b) * radial - p).norm(), 0,
                1e-12);
  }
  // A point segment, and a point on the segment (its radial is still a unit perpendicular).
  const Vector3d a(0, 0, 0), b(1, 0, 0);
  EXPECT_EQ(segment_parameter(Vector3d(5, 1, 0), a, a), 0);
  EXPECT_EQ(segment_parameter(Vector3d(0.25, 0, 0), a, b), 0.25);
  EXPECT_NEAR(segment_radial(Vector3d(0.5, 0, 0), a, b).dot(b - a), 0, 1e-15);
  EXPECT_EQ(segment_parameter(Vector3d(-3, 2, 0), a, b), 0);
  EXPECT_EQ(segment_parameter(Vector3d(7, 2, 0), a, b), 1);
}

TEST(Geometry, SegmentToSegmentMatchesSampling) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 100; ++trial) {
    const Vector3d p0 = random_point(rng), p1 = random_point(rng);
    const Vector3d q0 = random_point(rng), q1 = trial % 10 ? random_point(rng) : q0;
    // The distance over (s, t) is convex: nested ternary searches find its minimum.
    auto ternary = [](const auto& f) {
      double lo = 0, hi = 1;
      for (int k = 0; k < 100; ++k) {
        const double a = lo + (hi - lo) / 3, b = hi - (hi - lo) / 3;
        (f(a) < f(b) ? hi : lo) = f(a) < f(b) ? b : a;
      }
      return f(0.5 * (lo + hi));
    };
    const double best = ternary([&](double si) {
      return ternary([&](double ti) { return (p0 + si * (p1 - p0) - q0 - ti * (q1 - q0)).norm(); });
    });
    EXPECT_NEAR(segments_distance(p0, p1, q0, q1), best, 1e-9) << trial;
    EXPECT_LE(segments_distance(p0, p1, q0, q1), best + 1e-12) << trial;
    const auto [s, t] = closest_segment_parameters(p0, p1, q0, q1);
    EXPECT_TRUE(s >= 0 && s <= 1 && t >= 0 && t <= 1);
  }
  // Parallel segments: the distance of their lines where they overlap.
  EXPECT_NEAR(segments_distance({0, 0, 0}, {2, 0, 0}, {1, 1, 0}, {3, 1, 0}), 1, 1e-15);
}

}  // namespace
}  // namespace sketchbone::testing
