// A part's silhouette in a view (deform/silhouette.h): a flat part turned about its axis
// moves it, a round one does not, a shift moves it by about as much.

#include "deform/silhouette.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "core/camera.h"

namespace sketchbone::testing {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// An open tube along y from -1 to 1 with an elliptical section (radius `rx` along x, `rz`
// along z): its points and faces.
struct Tube {
  std::vector<Vector3d> points;
  std::vector<std::array<int, 3>> faces;
  Tube(double rx, double rz, int around = 48, int along = 40) {
    for (int j = 0; j <= along; ++j)
      for (int i = 0; i < around; ++i) {
        const double t = 2 * std::numbers::pi * i / around;
        points.emplace_back(rx * std::cos(t), -1 + 2.0 * j / along, rz * std::sin(t));
      }
    for (int j = 0; j < along; ++j)
      for (int i = 0; i < around; ++i) {
        const int a = j * around + i, b = j * around + (i + 1) % around;
        faces.push_back({a, b, b + around});
        faces.push_back({a, b + around, a + around});
      }
  }
};

// Front view, orthographic, 4 units tall: 192 pixels to a unit.
Camera front() {
  Camera c;
  c.eye = {0, 0, 5};
  c.ortho_height = 4;
  return c;
}

std::vector<Vector2d> project(const Camera& camera, const std::vector<Vector3d>& points,
                              const Eigen::Affine3d& motion = Eigen::Affine3d::Identity()) {
  std::vector<Vector2d> px;
  for (const auto& p : points) px.push_back(*project_to_pixel(camera, motion * p));
  return px;
}

std::vector<int> every(std::size_t n, std::size_t stride = 7) {
  std::vector<int> out;
  for (std::size_t k = 0; k < n; k += stride) out.push_back(static_cast<int>(k));
  return out;
}

// How far the tube's silhouette moved when moved by `motion`.
double moved(const Tube& tube, const Eigen::Affine3d& motion, double enough = 1e3) {
  const Camera camera = front();
  const auto before = project(camera, tube.points);
  const auto after = project(camera, tube.points, motion);
  const auto frame = deform::part_frame(before);
  const deform::ViewRegion before_region(before, tube.faces, frame);
  const deform::ViewRegion after_region(after, tube.faces, frame);
  return deform::silhouette_moved(before, before_region, after, after_region,
                                  every(tube.points.size()), enough);
}

Eigen::Affine3d turned_about_y(double degrees) {
  return Eigen::Affine3d(Eigen::AngleAxisd(degrees * std::numbers::pi / 180, Vector3d::UnitY()));
}

TEST(Silhouette, ARoundPartTurnedAboutItsAxisHasNotMoved) {
  const Tube round(0.3, 0.3);
  EXPECT_EQ(moved(round, Eigen::Affine3d::Identity()), 0.0);
  // (a quarter turn and an odd one: the same region, to within a cell)
  EXPECT_LT(moved(round, turned_about_y(90)), 0.5);
  EXPECT_LT(moved(round, turned_about_y(37)), 0.5);
}

TEST(Silhouette, AFlatPartTurnedAboutItsAxisHasMovedByUpToHalfItsWidth) {
  // 0.6 units wide and 0.06 deep (115 and 12 pixels): edge-on after a quarter turn. Its
  // points were up to 52 pixels outside the thin region.
  const Tube flat(0.3, 0.03);
  const double quarter = moved(flat, turned_about_y(90));
  EXPECT_GT(quarter, 15.0);
  EXPECT_LT(quarter, 58.0);
  // Less of a turn, less of a move: at 60° it is 58 pixels wide (its edges 28 pixels in),
  // more than a fit budget of 3 pixels; at 30°, 100 wide (8 in), less.
  const double sixty = moved(flat, turned_about_y(60)), thirty = moved(flat, turned_about_y(30));
  EXPECT_GT(sixty, 3.0);
  EXPECT_LT(sixty, quarter);
  EXPECT_LT(thirty, sixty);
  EXPECT_GT(thirty, 0.5);
}

TEST(Silhouette, AShiftMovesItByAtMostAsMuch) {
  // 0.03 units across the view: 5.76 pixels. The side it leaves and the side it enters are
  // that far outside; the rest stays inside.
  const Tube round(0.3, 0.3);
  Eigen::Affine3d shift = Eigen::Affine3d::Identity();
  shift.translate(Vector3d(0.03, 0, 0));
  const double d = moved(round, shift);
  EXPECT_GT(d, 1.0);
  EXPECT_LT(d, 5.76);
  // Along its own axis by as much: only its ends move (by 1.5% of its length).
  Eigen::Affine3d along = Eigen::Affine3d::Identity();
  along.translate(Vector3d(0, 0.03, 0));
  EXPECT_LT(moved(round, along), d);
}

TEST(Silhouette, DistancesAreTakenOnlyUpToWhereTheAnswerIsClear) {
  // Moved far off its frame: each distance stops at enough * sqrt(2 n), so the rms is
  // enough or more, and at most that cap.
  const Tube round(0.3, 0.3);
  Eigen::Affine3d far = Eigen::Affine3d::Identity();
  far.translate(Vector3d(1.5, 0, 0));
  const double enough = 3;
  const double d = moved(round, far, enough);
  const double cap = enough * std::sqrt(2.0 * static_cast<double>(every(round.points.size()).size()));
  EXPECT_GE(d, enough);
  EXPECT_LE(d, cap + 1e-9);
  // Within reach, the distance is the true one: the same with any larger enough.
  Eigen::Affine3d near = Eigen::Affine3d::Identity();
  near.translate(Vector3d(0.03, 0, 0));
  EXPECT_EQ(moved(round, near, 3), moved(round, near, 1e6));
  // Asked to tell whether it is within a tenth of a pixel, the shift of 5.76 pixels is
  // past it: the bound comes back (the first distance past it ends the measure).
  const double tenth = moved(round, near, 0.1);
  EXPECT_EQ(tenth, 0.1 * std::sqrt(2.0 * static_cast<double>(every(round.points.size()).size())));
  // With no bound asked (0), every distance is taken: the same as with a large one.
  EXPECT_EQ(moved(round, near, 0), moved(round, near, 1e6));
}

TEST(Silhouette, ARegionOfNothingIsAsFarAsTheCap) {
  const std::vector<Vector2d> px{{0, 0}, {10, 0}, {0, 10}};
  const deform::ViewRegion none(px, {}, deform::part_frame(px));
  EXPECT_TRUE(none.empty());
  EXPECT_EQ(none.distance({5, 5}, 7.0), 7.0);
  const deform::ViewRegion one(px, {{0, 1, 2}}, deform::part_frame(px));
  EXPECT_FALSE(one.empty());
  EXPECT_EQ(one.distance({2, 2}, 7.0), 0.0);
  EXPECT_NEAR(one.distance({-3, 2}, 100.0), 3.0, 1.0);
  // Beyond the frame (16 pixels and a quarter of the region around it): the way to the
  // frame and on to the region.
  EXPECT_NEAR(one.distance({-40, 2}, 100.0), 40.0, 1.0);
  EXPECT_EQ(one.distance({-40, 2}, 30.0), 30.0);  // (past the cap: the cap)
  // (not finite: the cap)
  EXPECT_EQ(one.distance({std::nan(""), 2}, 7.0), 7.0);
}

}  // namespace
}  // namespace sketchbone::testing
