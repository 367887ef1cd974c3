// Closest points on segments and triangles against dense sampling, and a search, of the
// same shapes.

#include "core/geometry.h"

#include <limits>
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

TEST(Geometry, PointToTriangleMatchesSampling) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d p = 2 * random_point(rng), a = random_point(rng);
    Vector3d b = random_point(rng);
    // (every tenth a triangle without area: its corners on a line, or two of them one)
    Vector3d c = trial % 10 ? random_point(rng) : Vector3d(a + 0.3 * (b - a));
    if (trial % 20 == 5) c = b;
    if (trial % 20 == 15) b = a;
    const Vector3d q = closest_on_triangle(p, a, b, c);
    ASSERT_TRUE(q.allFinite()) << trial;
    // On the triangle: its barycentric coordinates in [0, 1] (where it has area).
    const Vector3d n = (b - a).cross(c - a);
    if (n.norm() > 1e-6) {
      EXPECT_NEAR(n.normalized().dot(q - a), 0, 1e-12) << trial;
      const double u = n.dot((c - b).cross(q - b)) / n.squaredNorm();
      const double v = n.dot((a - c).cross(q - c)) / n.squaredNorm();
      EXPECT_GE(u, -1e-12);
      EXPECT_GE(v, -1e-12);
      EXPECT_GE(1 - u - v, -1e-12);
    }
    // Nearer than every point of a fine sampling of it, and than any by more than its step.
    double sampled = std::numeric_limits<double>::infinity();
    constexpr int kSteps = 200;
    for (int i = 0; i <= kSteps; ++i)
      for (int j = 0; i + j <= kSteps; ++j) {
        const Vector3d x = a + (double(i) / kSteps) * (b - a) + (double(j) / kSteps) * (c - a);
        sampled = std::min(sampled, (x - p).norm());
      }
    const double d = (q - p).norm();
    EXPECT_LE(d, sampled + 1e-12) << trial;
    EXPECT_GE(d, sampled - 2.0 / kSteps * std::max((b - a).norm(), (c - a).norm())) << trial;
  }
  // In its plane inside it: the point itself; beyond a corner: the corner.
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_LT((closest_on_triangle({0.2, 0.3, 0}, a, b, c) - Vector3d(0.2, 0.3, 0)).norm(), 1e-15);
  EXPECT_LT((closest_on_triangle({0.2, 0.3, 5}, a, b, c) - Vector3d(0.2, 0.3, 0)).norm(), 1e-15);
  EXPECT_EQ(closest_on_triangle({2, -1, 1}, a, b, c), b);
  EXPECT_TRUE(closest_on_triangle({1, 1, 0}, a, b, c).isApprox(Vector3d(0.5, 0.5, 0)));
}

}  // namespace
}  // namespace sketchbone::testing
