// The turn round a limb's section at the silhouette, without a window: a stroke drawn
// across a cylinder to its silhouette starts a turn about the cylinder's axis, and the
// steps take the pen on round the section until the view has gone most of the way round.

#include "selection/section_turn.h"

#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

using selection::near_silhouette;
using selection::SectionTurnOptions;
using selection::start_section_turn;
using selection::step_section_turn;

struct Drawn {
  ScreenStroke pixels;
  std::vector<Vector3d> surface;
};

Drawn draw(const MeshIndex& index, const Camera& camera, const ScreenStroke& stroke) {
  Drawn d;
  for (const auto& px : stroke) {
    const auto hit = index.caster.intersect(pixel_ray(camera, px));
    if (!hit) continue;
    d.pixels.push_back(px);
    d.surface.push_back(hit->point);
  }
  return d;
}

class SectionTurnTest : public ::testing::Test {
 protected:
  const Shape shape = make_cylinder(0.3, 2.0, {8000});
  const MeshIndex index = std::move(index_mesh(shape.mesh)).value();
  const Limb& limb = shape.limbs.front();
  const Camera camera = look_at(limb.point_at(1.0), Vector3d(0.2, 0.1, 1), 3);
};

TEST_F(SectionTurnTest, TheSilhouetteIsFoundWhereTheSurfaceTurnsAway) {
  const Drawn d = draw(index, camera, cross_stroke_to_silhouette(index, camera, limb, 1.0));
  ASSERT_GT(d.pixels.size(), 10u);
  const Vector2d dir = (d.pixels.back() - d.pixels[d.pixels.size() - 4]).normalized();
  EXPECT_TRUE(near_silhouette(index, camera, d.pixels.back(), dir));
  // The middle of the stroke faces the eye: not near.
  const std::size_t mid = d.pixels.size() / 2;
  const Vector2d mid_dir = (d.pixels[mid + 1] - d.pixels[mid]).normalized();
  EXPECT_FALSE(near_silhouette(index, camera, d.pixels[mid], mid_dir));
  // Off the mesh, nothing.
  EXPECT_FALSE(near_silhouette(index, camera, Vector2d(2, 2), dir));
}

TEST_F(SectionTurnTest, TheTurnGoesOnRoundTheSection) {
  const Drawn d = draw(index, camera, cross_stroke_to_silhouette(index, camera, limb, 1.0));
  ASSERT_GT(d.pixels.size(), 10u);
  const Vector2d pen = d.pixels.back();
  const auto hit = index.caster.intersect(pixel_ray(camera, pen));
  ASSERT_TRUE(hit);
  auto turn = start_section_turn(index, camera, pen, *hit, d.surface);
  ASSERT_TRUE(turn.ok()) << turn.error().message;
  // About the cylinder's axis, through it, round its circular section.
  EXPECT_LT(line_angle_deg(turn->axis, limb.tangent_at(1.0)), 2);
  EXPECT_LT(limb.distance_to_axis(turn->pivot), 0.02);
  for (const auto& p : turn->loop) EXPECT_NEAR(limb.distance_to_axis(p), 0.3, 0.02);
  // Stepped a frame at a time, the pen goes round: all round the section, seen where the
  // new view shows it, and the view turns about the axis through the pivot.
  Camera view = camera;
  const int n = static_cast<int>(turn->loop.size());
  int advanced = 0;  // points gone on round the loop, the turn's way
  double turned_deg = 0;
  for (int frame = 0; frame < 150; ++frame) {
    const auto step = step_section_turn(index, *turn, view, 1.0 / 30);
    if (!step) break;
    const auto seen = project_to_pixel(step->camera, turn->loop[step->at]);
    ASSERT_TRUE(seen);
    EXPECT_LT((*seen - step->pen).norm(), 1e-6);
    EXPECT_NEAR((step->camera.eye - turn->pivot).norm(), (camera.eye - turn->pivot).norm(), 1e-9);
    turned_deg += line_angle_deg(view.eye - turn->pivot, step->camera.eye - turn->pivot);
    view = step->camera;
    advanced += ((step->at - turn->at) * turn->step + n) % n;
    turn->at = step->at;
    turn->pen = step->pen;
  }
  // (It stops where the pen stalls: on a plain cylinder it goes on all round, and on.)
  EXPECT_GT(turned_deg, 360);
  EXPECT_GT(advanced, n);
}

TEST_F(SectionTurnTest, AStraightStrokeSaysNothingYet) {
  // Drawn along the cylinder: no arc, so no plane to turn in.
  ScreenStroke along;
  for (int i = 0; i <= 20; ++i)
    along.push_back(*project_to_pixel(camera, limb.point_at(0.6 + 0.04 * i) + Vector3d(0, 0, 0.3)));
  const Drawn d = draw(index, camera, along);
  ASSERT_GT(d.pixels.size(), 10u);
  const auto hit = index.caster.intersect(pixel_ray(camera, d.pixels.back()));
  ASSERT_TRUE(hit);
  const auto turn = start_section_turn(index, camera, d.pixels.back(), *hit, d.surface);
  ASSERT_FALSE(turn.ok());
  EXPECT_EQ(turn.error().code, "too_little_drawn");
}

TEST_F(SectionTurnTest, NoTurnWhereTheLimbPointsAtTheEye) {
  const Drawn d = draw(index, camera, cross_stroke_to_silhouette(index, camera, limb, 1.0));
  ASSERT_GT(d.pixels.size(), 10u);
  const auto hit = index.caster.intersect(pixel_ray(camera, d.pixels.back()));
  ASSERT_TRUE(hit);
  // Seen from far along the axis, the pen's ray runs along the limb.
  Camera end_on = look_at(hit->point, limb.tangent_at(1.0), 60, Vector3d::UnitX());
  const auto pen = project_to_pixel(end_on, hit->point);
  ASSERT_TRUE(pen);
  const auto turn = start_section_turn(index, end_on, *pen, *hit, d.surface);
  ASSERT_FALSE(turn.ok());
  EXPECT_EQ(turn.error().code, "no_section");
  EXPECT_NE(turn.error().message.find("points at the eye"), std::string::npos);
}

}  // namespace
}  // namespace sketchbone::testing
