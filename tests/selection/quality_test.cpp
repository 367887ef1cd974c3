// A selection's checks of itself (selection/quality.h), end cuts that must cross the limb
// (selection/end_planes.h), and the limb's cross-section under a pixel
// (selection/limb_section.h).

#include "selection/quality.h"

#include "core/mesh_readers.h"
#include "core/numeric.h"
#include "selection/limb_section.h"
#include "selection/two_stroke.h"
#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

// Two strokes across two prongs of the star: between their cuts lie the star's middle and
// its third prong, which no skeleton between the strokes describes. Refused; strokes across
// one prong are a selection with nothing to doubt.
TEST(Quality, StrokesOnTwoProngsOfTheStarAreRefused) {
  const Shape star = make_star({20000});
  auto index = std::move(index_mesh(star.mesh)).value();
  const Camera cam = look_at(Vector3d::Zero(), Vector3d(0.1, 0.15, 1), 5);
  const Limb& p0 = *star.limb("prong0");
  const Limb& p1 = *star.limb("prong1");
  auto across = [&](const Limb& limb, double s) { return cross_stroke(index, cam, limb, s); };

  auto two = selection::select_two_strokes(index, cam, across(p0, 1.1), across(p1, 1.1));
  ASSERT_FALSE(two.ok());
  EXPECT_EQ(two.error().code, "strokes_on_different_limbs");
  EXPECT_NE(two.error().message.find("farther than 2 cut radii"), std::string::npos)
      << two.error().message;

  auto one = selection::select_two_strokes(index, cam, across(p0, 0.7), across(p0, 1.3));
  ASSERT_TRUE(one.ok()) << one.error().message;
  EXPECT_EQ(one->quality.far_vertices, 0);
  EXPECT_EQ(one->quality.skeleton_outside, 0);
  EXPECT_LT(one->quality.max_turn_deg, 15);
  EXPECT_TRUE(selection::quality_warnings(*one).empty());
}

// human_man.obj (6890 vertices, T-pose): the left ankle and the right ankle, the left wrist
// and the right ankle, both thighs. Each pair used to give a region of most of the body
// (6043 vertices for the ankles) with a skeleton up one leg and down the other, reported
// ok. Strokes across one leg, thigh to ankle, select the leg.
TEST(Quality, StrokesOnTwoLimbsOfARealBodyAreRefused) {
  SKETCHBONE_REQUIRE_SHARED_DATA(data);
  auto loaded = load_mesh(data + "/odedstein/human_man.obj");
  ASSERT_TRUE(loaded.ok());
  auto index = std::move(index_mesh(loaded->mesh)).value();
  const Camera front = camera_at(Vector3d(0, 0.9, 3.2), Vector3d(0, 0.9, 0));
  // The stroke across the limb under a pixel, as `sketchbone pick` gives it.
  auto across = [&](double u, double v) {
    auto pick = selection::pick_pixel(index, front, Vector2d(u, v));
    EXPECT_TRUE(pick.ok() && pick->section);
    return pick.ok() ? pick->stroke : ScreenStroke{};
  };
  const ScreenStroke left_ankle = across(478, 660), right_ankle = across(545, 660),
                     left_wrist = across(290, 208), left_thigh = across(480, 450),
                     right_thigh = across(545, 450);
  struct Pair {
    const char* name;
    const ScreenStroke& a;
    const ScreenStroke& b;
  };
  for (const Pair& p :
       {Pair{"ankles", left_ankle, right_ankle}, Pair{"wrist_ankle", left_wrist, left_ankle},
        Pair{"thighs", left_thigh, right_thigh}}) {
    auto sel = selection::select_two_strokes(index, front, p.a, p.b);
    ASSERT_FALSE(sel.ok()) << p.name << ": " << sel->roi.vertices.size() << " ROI vertices";
    EXPECT_EQ(sel.error().code, "strokes_on_different_limbs") << p.name;
  }
  auto leg = selection::select_two_strokes(index, front, left_thigh, left_ankle);
  ASSERT_TRUE(leg.ok()) << leg.error().message;
  // (measured: 248 vertices, 7 of them far from the skeleton where the thigh meets the
  // hip, area ratio 0.95, sharpest turn 7 degrees)
  EXPECT_LT(leg->quality.far_fraction, 0.05);
  EXPECT_EQ(leg->quality.skeleton_outside, 0);
  EXPECT_LT(leg->roi.vertices.size(), 600u);
  EXPECT_TRUE(selection::quality_warnings(*leg).empty()) << selection::quality_warnings(*leg)[0];
}

// armadillo.obj's left forearm seen from its side, straight strokes across it near the
// elbow and at the wrist (the line between the ends of the visible cross-section under
// each pixel). The axis method's shortest cut through the elbow stroke was a small oval
// grazing the forearm's armour (obliqueness 0.9): the region took the whole armadillo but
// its hand, reported ok. Now a grazing plane is not taken: both end cuts cross the limb and
// the region is the forearm.
TEST(Quality, AnEndPlaneThatGrazesTheLimbIsNotTaken) {
  SKETCHBONE_REQUIRE_SHARED_DATA(data);
  auto loaded = load_mesh(data + "/odedstein/armadillo.obj");
  ASSERT_TRUE(loaded.ok());
  const Mesh& mesh = loaded->mesh;
  auto index = std::move(index_mesh(mesh)).value();
  const Camera side = camera_at(Vector3d(-1.3, 0.25, 0.3), Vector3d(-0.33, 0.22, 0.05));
  auto straight_across = [&](double u, double v) {
    auto pick = selection::pick_pixel(index, side, Vector2d(u, v));
    EXPECT_TRUE(pick.ok() && pick->stroke.size() >= 2);
    ScreenStroke line;
    if (!pick.ok() || pick->stroke.size() < 2) return line;
    const Vector2d a = pick->stroke.front(), b = pick->stroke.back();
    for (int i = 0; i < 12; ++i) line.push_back(a + (b - a) * (i / 11.0));
    return line;
  };
  const ScreenStroke elbow = straight_across(480, 470), wrist = straight_across(620, 320);

  auto sel = selection::select_two_strokes(index, side, elbow, wrist);
  ASSERT_TRUE(sel.ok()) << sel.error().message;
  // (measured: obliqueness 0.45 and 0.15, no far vertex, area ratio 0.97, 1000-odd vertices)
  EXPECT_LT(sel->quality.end_obliqueness[0], 0.6);
  EXPECT_LT(sel->quality.end_obliqueness[1], 0.6);
  EXPECT_EQ(sel->quality.far_vertices, 0);
  EXPECT_LT(sel->roi.vertices.size(), 2500u) << "the forearm, not the armadillo";
  EXPECT_GT(sel->roi.vertices.size(), 300u);

  // Without the gate, the grazing oval is taken, and the selection's check of itself
  // refuses what it gives.
  selection::TwoStrokeOptions no_gate;
  no_gate.end_planes.max_obliqueness = 1;
  auto grazing = selection::select_two_strokes(index, side, elbow, wrist, no_gate);
  ASSERT_FALSE(grazing.ok());
  EXPECT_EQ(grazing.error().code, "strokes_on_different_limbs");
  EXPECT_NE(grazing.error().message.find("not one limb"), std::string::npos);
}

// The cross-section under a point of a tube or a cone: its axis is the limb's, its radius
// the limb's (the shortest cut through the point would tilt toward the cone's tip).
TEST(LimbSection, IsTheTubesCrossSection) {
  for (const Shape& shape : {make_cylinder(0.25, 2, {20000}), make_cone(0.5, 1.5, {30000}),
                             make_bent_tube(0.2, 0.8, 90, 0.6, {30000})}) {
    auto index = std::move(index_mesh(shape.mesh)).value();
    const Limb& limb = shape.limbs[0];
    for (double f : {0.3, 0.5, 0.7}) {
      const double s = f * limb.length();
      // The surface point the camera sees over the axis point at s.
      const Camera cam = look_at(limb.point_at(s), Vector3d(0.2, 0.1, 1), 3);
      auto pick = selection::pick_pixel(index, cam, *project_to_pixel(cam, limb.point_at(s)));
      ASSERT_TRUE(pick.ok()) << shape.name;
      ASSERT_TRUE(pick->section) << shape.name << ": " << pick->section_error;
      EXPECT_LT(line_angle_deg(pick->section->plane.normal, limb.tangent_at(s)), 3)
          << shape.name << " at " << f;
      double axial = 0;
      limb.distance_to_axis(pick->section->cut.centre, &axial);
      EXPECT_NEAR(pick->section->radius, limb.radius_at(axial), 0.03 * limb.radius_at(axial))
          << shape.name << " at " << f;
      // Obliqueness is the sine of the taper (0 on a tube, a cone's half-angle).
      const double h = 0.01;
      const double slope = (limb.radius_at(s + h) - limb.radius_at(s - h)) / (2 * h);
      EXPECT_NEAR(pick->section->obliqueness, std::sin(std::atan(std::abs(slope))), 0.03)
          << shape.name;
      // The stroke runs across the visible side, outline to outline: its ends lie about a
      // diameter apart on the screen.
      ASSERT_GE(pick->stroke.size(), 3u);
      const auto c = pick->section->cut.centre;
      const Vector3d side = limb.tangent_at(s).cross(cam.eye - c).normalized();
      const double diameter_px = (*project_to_pixel(cam, c + limb.radius_at(s) * side) -
                                  *project_to_pixel(cam, c - limb.radius_at(s) * side))
                                     .norm();
      EXPECT_GT((pick->stroke.front() - pick->stroke.back()).norm(), 0.8 * diameter_px)
          << shape.name;
    }
  }
  // A pixel off the mesh.
  const Shape cyl = make_cylinder(0.25, 2, {5000});
  auto index = std::move(index_mesh(cyl.mesh)).value();
  const Camera cam = look_at(Vector3d(0, 1, 0), Vector3d(0, 0, 1), 4);
  auto miss = selection::pick_pixel(index, cam, Vector2d(3, 3));
  ASSERT_FALSE(miss.ok());
  EXPECT_EQ(miss.error().code, "pixel_misses_mesh");
}

// The cow's tail (cgal/cow.off) is thinner than two of the mesh's mean edges: the far side
// of its cross-section lies within the distance a thick limb's visibility test allows, and
// the picked stroke used to be the whole loop, front and back (its ends one pixel apart).
// Now it is the visible side, outline to outline.
TEST(LimbSection, ThePickedStrokeOnAThinLimbIsItsVisibleSide) {
  SKETCHBONE_REQUIRE_SHARED_DATA(data);
  auto loaded = load_mesh(data + "/cgal/cow.off");
  ASSERT_TRUE(loaded.ok());
  auto index = std::move(index_mesh(loaded->mesh)).value();
  const Camera cam = camera_at(Vector3d(-0.45, 0, 0.8), Vector3d(-0.45, 0, 0));
  for (const Vector2d& pixel : {Vector2d(528.7, 203.0), Vector2d(524.0, 414.8)}) {
    auto pick = selection::pick_pixel(index, cam, pixel);
    ASSERT_TRUE(pick.ok());
    ASSERT_TRUE(pick->section) << pick->section_error;
    EXPECT_LT(pick->section->radius, 2 * index.mean_edge);
    ASSERT_GE(pick->stroke.size(), 2u);
    // The projected width of the cut, against the stroke's span.
    double width = 0;
    for (const auto& a : pick->section->cut.polygon)
      for (const auto& b : pick->section->cut.polygon)
        width = std::max(width, (*project_to_pixel(cam, a) - *project_to_pixel(cam, b)).norm());
    EXPECT_GT((pick->stroke.front() - pick->stroke.back()).norm(), 0.7 * width);
  }
}

// Obliqueness: 0 for a sphere's great circle, near 1 for a plane that cuts a small cap off
// it (a shorter cut, and not across anything).
TEST(LimbSection, ObliquenessTellsACrossSectionFromACap) {
  auto sphere = make_builtin("sphere", {20000});
  ASSERT_TRUE(sphere.ok());
  const Mesh& mesh = sphere->mesh;
  auto index = std::move(index_mesh(mesh)).value();
  const Camera cam = look_at(Vector3d::Zero(), Vector3d(0, 0, 1), 4);
  auto hit = index.caster.intersect(pixel_ray(cam, *project_to_pixel(cam, Vector3d(0, 0, 1))));
  ASSERT_TRUE(hit);
  const selection::Plane great{Vector3d(0, 0, 0.999), Vector3d::UnitY()};
  auto a = selection::cut_mesh(mesh, great, hit->face, hit->point);
  ASSERT_TRUE(a.ok());
  EXPECT_LT(selection::cut_obliqueness(great, *a), 0.02);
  // The plane z = 0.9 cuts a cap off the sphere near the same point.
  const selection::Plane cap{Vector3d(0, 0, 0.9), Vector3d::UnitZ()};
  auto hit2 = index.caster.intersect(Ray{Vector3d(0.436, 0, 2), Vector3d(0, 0, -1)});
  ASSERT_TRUE(hit2);
  auto c = selection::cut_mesh(mesh, cap, hit2->face, Vector3d(0.436, 0, 0.9));
  ASSERT_TRUE(c.ok());
  EXPECT_LT(c->circumference, 0.5 * a->circumference);
  EXPECT_NEAR(selection::cut_obliqueness(cap, *c), 0.9, 0.03);
}

}  // namespace
}  // namespace sketchbone::testing
