#include "selection/surface_stroke.h"

#include <numbers>
#include <random>

#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

using selection::project_stroke;

class StrokeOnCylinder : public ::testing::Test {
 protected:
  StrokeOnCylinder()
      : shape_(make_cylinder(0.25, 2, {20000})),
        index_(std::move(index_mesh(shape_.mesh)).value()),
        camera_(look_at(Vector3d(0, 1, 0), Vector3d(0, 0, 1), 3)) {}
  Shape shape_;
  MeshIndex index_;
  Camera camera_;
};

TEST_F(StrokeOnCylinder, PointsLieOnTheSurfaceEvenlySpaced) {
  const ScreenStroke s = cross_stroke(index_, camera_, shape_.limbs[0], 1.0);
  auto stroke = project_stroke(index_, camera_, s);
  ASSERT_TRUE(stroke.ok());
  ASSERT_GT(stroke->points.size(), 10u);
  std::vector<double> gaps;
  for (std::size_t i = 0; i < stroke->points.size(); ++i) {
    const Vector3d p = stroke->points[i].point;
    EXPECT_NEAR(std::hypot(p.x(), p.z()), 0.25, 2e-3);  // on the (faceted) cylinder
    EXPECT_NEAR(stroke->points[i].normal.norm(), 1, 1e-9);
    if (i) gaps.push_back((p - stroke->points[i - 1].point).norm());
  }
  const auto [lo, hi] = std::minmax_element(gaps.begin(), gaps.end());
  EXPECT_LT(*hi / *lo, 1.5);
}

TEST_F(StrokeOnCylinder, JitterIsFiltered) {
  const ScreenStroke clean = cross_stroke(index_, camera_, shape_.limbs[0], 1.0);
  ScreenStroke noisy = clean;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.7);
  for (auto& p : noisy) p += Eigen::Vector2d(noise(rng), noise(rng));
  selection::StrokeOptions off;
  off.smoothing_px = 0;
  auto raw = project_stroke(index_, camera_, noisy, off);
  auto filtered = project_stroke(index_, camera_, noisy);
  ASSERT_TRUE(raw.ok() && filtered.ok());
  // The true stroke lies in the plane y = 1: the filtered one stays closer to it.
  auto spread = [](const selection::SurfaceStroke& s) {
    double e = 0;
    for (const auto& p : s.points) e += std::abs(p.point.y() - 1.0);
    return e / static_cast<double>(s.points.size());
  };
  EXPECT_LT(spread(*filtered), 0.8 * spread(*raw));
}

TEST_F(StrokeOnCylinder, SamplesOffTheMeshAreDropped) {
  ScreenStroke s = cross_stroke(index_, camera_, shape_.limbs[0], 1.0);
  // Extend the stroke past both silhouettes into empty space.
  const Eigen::Vector2d a = s.front(), b = s.back();
  s.insert(s.begin(), a + (a - b).normalized() * 60);
  s.push_back(b + (b - a).normalized() * 60);
  auto stroke = project_stroke(index_, camera_, s);
  ASSERT_TRUE(stroke.ok());
  EXPECT_GT(stroke->missed_samples, 80);
  for (const auto& p : stroke->points) EXPECT_NEAR(p.point.y(), 1.0, 0.01);
}

TEST_F(StrokeOnCylinder, ErrorsHaveStableCodes) {
  EXPECT_EQ(project_stroke(index_, camera_, {}).error().code, "invalid_stroke");
  EXPECT_EQ(project_stroke(index_, camera_, {{1, 1}, {std::nan(""), 2}}).error().code,
            "invalid_stroke");
  EXPECT_EQ(project_stroke(index_, camera_, {{5, 5}, {60, 5}}).error().code, "stroke_misses_mesh");
  const auto centre = *project_to_pixel(camera_, Vector3d(0, 1, 0.25));
  EXPECT_EQ(
      project_stroke(index_, camera_, {centre, centre + Eigen::Vector2d(0.3, 0)}).error().code,
      "stroke_too_short");
}

// A stroke's points must lie within a view's size of the view: a wild point is refused
// before any work, whatever else the stroke holds.
TEST_F(StrokeOnCylinder, PointsFarOutsideTheViewAreRefused) {
  const Eigen::Vector2d a(400, 300), b(600, 300);
  for (const Eigen::Vector2d& wild : {Eigen::Vector2d(9e8, 200), Eigen::Vector2d(1e200, 1),
                                      Eigen::Vector2d(-1e308, 3), Eigen::Vector2d(400, -800)}) {
    auto r = project_stroke(index_, camera_, {a, wild, b});
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, "invalid_stroke");
    EXPECT_NE(r.error().message.find("far outside"), std::string::npos) << r.error().message;
  }
  // Past the view's edge, by less than its size, is drawing: it is projected.
  EXPECT_TRUE(project_stroke(index_, camera_, {a, b, Eigen::Vector2d(1500, 300)}).ok());
}

// However long the stroke, its samples are bounded: a million points, or a zigzag over the
// whole view, are projected with at most max_samples casts a part (and few bisections).
TEST_F(StrokeOnCylinder, TheWorkIsBoundedWhateverTheStroke) {
  const auto top = *project_to_pixel(camera_, Vector3d(0, 1.8, 0.25));
  const auto bottom = *project_to_pixel(camera_, Vector3d(0, 0.2, 0.25));
  ScreenStroke dense;
  for (int i = 0; i <= 1'000'000; ++i) dense.push_back(bottom + (top - bottom) * (i / 1e6));
  selection::StrokeOptions options;
  options.max_samples = 4096;
  auto line = project_stroke(index_, camera_, dense, options);
  ASSERT_TRUE(line.ok()) << line.error().message;
  EXPECT_LE(line->points.size(), 4096u);
  EXPECT_NEAR(line->length, 1.6, 0.02);  // the same stroke, however sampled
  ScreenStroke zigzag;
  for (int i = 0; i < 100'000; ++i) zigzag.emplace_back(i % 2 ? 1000 : 20, 300 + i * 1e-3);
  auto z = project_stroke(index_, camera_, zigzag, options);  // returns, whatever it finds
  if (z.ok()) {
    EXPECT_LE(z->points.size(), 4096u);
  }
}

TEST(Stroke, AJumpAcrossASilhouetteIsCutOff) {
  // Two cylinders side by side, the far one seen behind the near one's silhouette.
  const auto shape = make_creature({40000});
  auto index = std::move(index_mesh(shape.mesh)).value();
  const auto& leg = *shape.limb("front_left_leg");
  const Camera cam = look_at(leg.point_at(0.55), Vector3d(0.35, 0, 1), 3);
  ScreenStroke s = cross_stroke(index, cam, leg, 0.55);
  // Continue past the near leg's right silhouette onto the leg behind it.
  const Eigen::Vector2d b = s.back(), dir = (s.back() - s.front()).normalized();
  for (int k = 1; k <= 60; ++k) s.push_back(b + dir * k);
  auto stroke = project_stroke(index, cam, s);
  ASSERT_TRUE(stroke.ok());
  for (const auto& p : stroke->points)
    EXPECT_LT(leg.distance_to_axis(p.point), 1.2 * leg.radius_at(0.55));
}

TEST(Stroke, ThePartUnderTheMiddleIsKeptWhenTheOvershootIsLonger) {
  // A thin tube in front of a wide one: a stroke across the thin tube overshoots onto the
  // wide one on both sides, in runs longer than the one on the thin tube.
  const auto thin = make_cylinder(0.08, 2, {4000});
  const auto wide = make_cylinder(1.2, 2, {20000});
  std::vector<Vector3d> verts;
  std::vector<std::vector<int>> faces;
  for (const auto* part : {&thin, &wide}) {
    const Vector3d offset = part == &thin ? Vector3d(0, 0, 0.5) : Vector3d(0, 0, -1.5);
    const int base = static_cast<int>(verts.size());
    for (auto v : part->mesh.vertices()) verts.push_back(position(part->mesh, v) + offset);
    for (auto f : part->mesh.faces()) {
      std::vector<int> tri;
      for (auto v : part->mesh.fv_range(f)) tri.push_back(base + v.idx());
      faces.push_back(tri);
    }
  }
  auto both = mesh_from_triangles(verts, faces);
  ASSERT_TRUE(both.ok());
  auto index = std::move(index_mesh(both->mesh)).value();
  const Camera cam = look_at(Vector3d(0, 1, 0.5), Vector3d(0, 0, 1), 3);
  const Eigen::Vector2d c = *project_to_pixel(cam, Vector3d(0, 1, 0.58));
  ScreenStroke s;
  for (int k = -160; k <= 160; ++k) s.push_back(c + Eigen::Vector2d(k, 0));
  auto stroke = project_stroke(index, cam, s);
  ASSERT_TRUE(stroke.ok());
  EXPECT_GT(stroke->cut_samples, 0);
  for (const auto& p : stroke->points) EXPECT_LT(std::hypot(p.point.x(), p.point.z() - 0.5), 0.081);
}

// Around the cylinder in one stroke: from its middle to near its right silhouette, then
// held there while the view turns all the way round.
TEST_F(StrokeOnCylinder, AStrokeDrawnWhileTheViewTurnsGoesAllRound) {
  const double theta = 75 * std::numbers::pi / 180;  // from the view direction, to the right
  const Eigen::Vector2d from = *project_to_pixel(camera_, Vector3d(0, 1, 0.25));
  const Eigen::Vector2d to =
      *project_to_pixel(camera_, Vector3d(0.25 * std::sin(theta), 1, 0.25 * std::cos(theta)));
  ScreenStroke first;
  for (int k = 0; k <= 20; ++k) first.push_back(from + (to - from) * k / 20.0);
  for (double step : {3.0, 20.0}) {  // a smooth turn, and one in big jumps
    const auto views =
        turning_stroke(camera_, first, Vector3d::Zero(), Vector3d::UnitY(), 360, step);
    auto stroke = project_stroke(index_, views);
    ASSERT_TRUE(stroke.ok()) << stroke.error().message;
    EXPECT_EQ(stroke->cut_samples, 0) << step;
    double turned = 0, last = std::atan2(stroke->points[0].point.x(), stroke->points[0].point.z());
    std::vector<double> gaps;
    for (std::size_t i = 0; i < stroke->points.size(); ++i) {
      const Vector3d p = stroke->points[i].point;
      EXPECT_NEAR(std::hypot(p.x(), p.z()), 0.25, 2e-3);
      EXPECT_NEAR(p.y(), 1, 1e-3);  // the pen's row looks along the section
      const double a = std::atan2(p.x(), p.z());
      turned += std::remainder(a - last, 2 * std::numbers::pi);
      last = a;
      if (i) gaps.push_back((p - stroke->points[i - 1].point).norm());
    }
    // 75° drawn, 360° turned: the pen's point went round 75 + 360 degrees, one way.
    EXPECT_NEAR(std::abs(turned) * 180 / std::numbers::pi, 435, 3) << step;
    const auto [lo, hi] = std::minmax_element(gaps.begin(), gaps.end());
    EXPECT_LT(*hi / *lo, 1.5) << step;
  }
}

TEST_F(StrokeOnCylinder, TurningStrokeErrorsHaveStableCodes) {
  const ScreenStroke s = cross_stroke(index_, camera_, shape_.limbs[0], 1.0);
  auto views = turning_stroke(camera_, s, Vector3d::Zero(), Vector3d::UnitY(), 30, 10);
  views[2].camera.width = 0;
  EXPECT_EQ(project_stroke(index_, views).error().code, "invalid_camera");
  views[2].camera = camera_;
  views[3].pixels[0].x() = std::nan("");
  EXPECT_EQ(project_stroke(index_, views).error().code, "invalid_stroke");
  EXPECT_EQ(project_stroke(index_, std::vector<selection::StrokeView>{}).error().code,
            "invalid_stroke");
  for (auto& v : views) v.pixels = {Eigen::Vector2d(1, 1)};  // the corner: off the mesh
  EXPECT_EQ(project_stroke(index_, views).error().code, "stroke_misses_mesh");
}

TEST(Polyline, ResampleKeepsEndsAndSpacing) {
  const std::vector<Vector3d> pts{{0, 0, 0}, {1, 0, 0}, {1, 2, 0}};
  const auto r = selection::resample_polyline(pts, 7);
  ASSERT_EQ(r.size(), 7u);
  EXPECT_EQ(r.front(), pts.front());
  EXPECT_NEAR((r.back() - pts.back()).norm(), 0, 1e-12);
  for (std::size_t i = 1; i < r.size(); ++i) EXPECT_NEAR((r[i] - r[i - 1]).norm(), 0.5, 1e-9);
  EXPECT_DOUBLE_EQ(selection::polyline_length(pts), 3.0);
}

}  // namespace
}  // namespace sketchbone::testing
