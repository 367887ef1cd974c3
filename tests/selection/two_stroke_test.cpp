#include "selection/two_stroke.h"

#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

using selection::Limb;
using selection::MeshIndex;
using selection::Selection;
using selection::Shape;

struct Case {
  Shape shape;
  std::string limb;
  double s0, s1;        // arc lengths of the two end strokes along the limb
  Vector3d view_from;   // camera direction from the limb's middle
};

struct Measured {
  double median_skeleton_error = 0;  // relative to the local radius
  double max_skeleton_error = 0;
  double first_normal_deg = 0, last_normal_deg = 0;
};

Measured measure(const Selection& sel, const Limb& limb, double s0, double s1) {
  Measured m;
  std::vector<double> errs;
  for (const auto& p : sel.skeleton) {
    double s = 0;
    const double d = limb.distance_to_axis(p, &s);
    errs.push_back(d / limb.radius_at(s));
  }
  m.median_skeleton_error = median(errs);
  m.max_skeleton_error = *std::max_element(errs.begin(), errs.end());
  m.first_normal_deg = line_angle_deg(sel.planes.front().normal, limb.tangent_at(s0));
  m.last_normal_deg = line_angle_deg(sel.planes.back().normal, limb.tangent_at(s1));
  return m;
}

Result<Selection> select_case(const Case& c, const MeshIndex& index, const Camera& cam,
                              const selection::TwoStrokeOptions& opt = {}) {
  const Limb& limb = *c.shape.limb(c.limb);
  const ScreenStroke a = cross_stroke(index, cam, limb, c.s0);
  const ScreenStroke b = cross_stroke(index, cam, limb, c.s1);
  return selection::select_two_strokes(index, cam, a, b, opt);
}

TEST(TwoStroke, CylinderSkeletonPlanesAndRoi) {
  Case c{selection::make_cylinder(0.25, 2.0, {20000}), "axis", 0.5, 1.5, Vector3d(0.3, 0.2, 1)};
  auto index = selection::index_mesh(c.shape.mesh);
  ASSERT_TRUE(index.ok());
  const Limb& limb = *c.shape.limb("axis");
  const Camera cam = look_at(limb.point_at(1.0), c.view_from, 4);
  auto sel = select_case(c, *index, cam);
  ASSERT_TRUE(sel.ok()) << sel.error().code << ": " << sel.error().message;
  const Measured m = measure(*sel, limb, c.s0, c.s1);
  std::printf("cylinder: median %.4f max %.4f first %.3f deg last %.3f deg, %zu planes\n",
              m.median_skeleton_error, m.max_skeleton_error, m.first_normal_deg,
              m.last_normal_deg, sel->planes.size());
  for (auto& [k, v] : sel->timings_ms) std::printf("  %s %.2f ms\n", k.c_str(), v);
  EXPECT_LT(m.median_skeleton_error, 0.05);
  EXPECT_LT(m.first_normal_deg, 3);
  EXPECT_LT(m.last_normal_deg, 3);
  // ROI: exactly the vertices between the two end planes.
  const auto& mesh = c.shape.mesh;
  std::size_t expected = 0, wrong = 0;
  for (auto v : mesh.vertices()) {
    const Vector3d p = selection::position(mesh, v);
    const bool between = sel->planes.front().signed_distance(p) >= 0 &&
                         sel->planes.back().signed_distance(p) < 0;
    expected += between;
    wrong += between != static_cast<bool>(sel->roi.vertex_in[v.idx()]);
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(sel->roi.vertices.size(), expected);
}

TEST(TwoStroke, CreatureFrontLeg) {
  Shape shape = selection::make_creature({60000});
  auto index = selection::index_mesh(shape.mesh);
  ASSERT_TRUE(index.ok());
  const Limb& limb = *shape.limb("front_left_leg");
  const Camera cam = look_at(limb.point_at(0.4), Vector3d(0.2, 0.1, 1), 4);
  Case c{std::move(shape), "front_left_leg", 0.42, 0.72, {}};
  auto sel = select_case(c, *index, cam);
  ASSERT_TRUE(sel.ok()) << sel.error().code << ": " << sel.error().message;
  const Measured m = measure(*sel, *c.shape.limb("front_left_leg"), c.s0, c.s1);
  std::printf("creature leg: median %.4f max %.4f first %.3f last %.3f, %zu planes, roi %zu\n",
              m.median_skeleton_error, m.max_skeleton_error, m.first_normal_deg,
              m.last_normal_deg, sel->planes.size(), sel->roi.vertices.size());
  for (auto& [k, v] : sel->timings_ms) std::printf("  %s %.2f ms\n", k.c_str(), v);
  EXPECT_LT(m.median_skeleton_error, 0.05);
}

}  // namespace
}  // namespace sketchbone::testing
