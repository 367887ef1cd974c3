#include "selection/two_stroke.h"

#include <cstdio>
#include <random>
#include <tuple>

#include "core/mesh_readers.h"
#include "selection/limb_section.h"
#include "selection/quality.h"
#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

using selection::Selection;

constexpr double kSkeletonTolerance = 0.05;  // median skeleton error, relative to the radius
constexpr double kNormalToleranceDeg = 3;    // end-plane normals

struct Case {
  std::string name;
  std::function<Shape()> make;
  std::string limb;
  double s0, s1;       // arc lengths of the two end strokes along the limb
  Vector3d view_from;  // camera direction, from the middle of the selected part
  double ortho = 0;    // > 0: orthographic camera of this view height
  double reach = 1.3;  // vertices within reach * radius of the axis belong to the limb
};

struct Measured {
  double median_error = 0, max_error = 0;  // skeleton, relative to the local radius
  double first_deg = 0, last_deg = 0;      // end-plane normals against the true tangents
};

Measured measure(const Selection& sel, const Limb& limb, double s0, double s1) {
  Measured m;
  std::vector<double> errs;
  for (const auto& p : sel.skeleton) {
    double s = 0;
    const double d = limb.distance_to_axis(p, &s);
    errs.push_back(d / limb.radius_at(s));
  }
  m.median_error = median(errs);
  m.max_error = *std::max_element(errs.begin(), errs.end());
  m.first_deg = line_angle_deg(sel.planes.front().normal, limb.tangent_at(s0));
  m.last_deg = line_angle_deg(sel.planes.back().normal, limb.tangent_at(s1));
  return m;
}

Camera camera_for(const Case& c, const Limb& limb) {
  Camera cam = look_at(limb.point_at(0.5 * (c.s0 + c.s1)), c.view_from, 3.5);
  cam.ortho_height = c.ortho;
  return cam;
}

// The ROI is the limb's vertices between the two cross-sections: every vertex near the
// limb whose closest axis point lies clearly between s0 and s1 is in it, and no vertex
// clearly outside that range or away from the limb is. "Clearly": beyond one mean edge,
// the width of the tessellated cut.
void expect_roi_is_the_limb_between(const Shape& shape, const MeshIndex& index, const Limb& limb,
                                    const Selection& sel, double s0, double s1, double reach) {
  const double band = 1.5 * index.mean_edge;
  std::size_t missing = 0, extra = 0;
  for (auto v : shape.mesh.vertices()) {
    const Vector3d p = position(shape.mesh, v);
    double s = 0;
    const double d = limb.distance_to_axis(p, &s);
    const bool on_limb = d < reach * limb.radius_at(s) + band;
    const bool in = sel.roi.vertex_in[v.idx()];
    if (on_limb && s > s0 + band && s < s1 - band) missing += !in;
    if (!on_limb || s < s0 - band || s > s1 + band) extra += in;
  }
  EXPECT_EQ(missing, 0u);
  EXPECT_EQ(extra, 0u);
}

class TwoStrokeOnShapes : public ::testing::TestWithParam<Case> {};

TEST_P(TwoStrokeOnShapes, SkeletonPlanesAndRoiMatchTheTruth) {
  const Case& c = GetParam();
  const Shape shape = c.make();
  auto index = index_mesh(shape.mesh);
  ASSERT_TRUE(index.ok());
  const Limb& limb = *shape.limb(c.limb);
  const Camera cam = camera_for(c, limb);
  const ScreenStroke a = cross_stroke(*index, cam, limb, c.s0);
  const ScreenStroke b = cross_stroke(*index, cam, limb, c.s1);
  ASSERT_GT(a.size(), 20u);
  ASSERT_GT(b.size(), 20u);
  for (auto method : {selection::EndPlaneMethod::kRegression, selection::EndPlaneMethod::kAxis}) {
    selection::TwoStrokeOptions options;
    options.end_planes.method = method;
    const char* mname = method == selection::EndPlaneMethod::kAxis ? "axis" : "regression";
    auto sel = selection::select_two_strokes(*index, cam, a, b, options);
    ASSERT_TRUE(sel.ok()) << mname << ": " << sel.error().code << ": " << sel.error().message;
    const Measured m = measure(*sel, limb, c.s0, c.s1);
    // Measured values, for the README's and the notes' tables (--gtest_output=xml).
    RecordProperty(std::string(mname) + "_median_error", std::to_string(m.median_error));
    RecordProperty(std::string(mname) + "_max_error", std::to_string(m.max_error));
    RecordProperty(std::string(mname) + "_normal_deg",
                   std::to_string(std::max(m.first_deg, m.last_deg)));
    double total_ms = 0;
    for (const auto& [stage, ms] : sel->timings_ms) total_ms += ms;
    RecordProperty(std::string(mname) + "_ms", std::to_string(total_ms));
    EXPECT_LT(m.median_error, kSkeletonTolerance) << mname;
    EXPECT_LT(m.max_error, 0.25) << mname;
    EXPECT_LT(m.first_deg, kNormalToleranceDeg) << mname;
    EXPECT_LT(m.last_deg, kNormalToleranceDeg) << mname;
    EXPECT_EQ(sel->planes.size(), sel->cuts.size());
    EXPECT_EQ(sel->skeleton.size(), sel->cuts.size());
    for (const auto& cut : sel->cuts) EXPECT_TRUE(cut.closed);
    ASSERT_TRUE(sel->geodesic);
    EXPECT_GT(sel->geodesic->length, 0.9 * (c.s1 - c.s0) - 2 * limb.radius_at(c.s0));
    expect_roi_is_the_limb_between(shape, *index, limb, *sel, c.s0, c.s1, c.reach);
    // A right selection has nothing to doubt of itself.
    EXPECT_EQ(sel->quality.far_vertices, 0) << mname;
    EXPECT_EQ(sel->quality.skeleton_outside, 0) << mname;
    EXPECT_LT(sel->quality.roi_area_ratio, 1.3) << mname;
    EXPECT_GT(sel->quality.roi_area_ratio, 0.7) << mname;
    EXPECT_TRUE(selection::quality_warnings(*sel).empty())
        << mname << ": " << selection::quality_warnings(*sel).front();
  }
}

Shape creature() { return make_creature({40000}); }

INSTANTIATE_TEST_SUITE_P(
    Shapes, TwoStrokeOnShapes,
    ::testing::Values(
        Case{"cylinder", [] { return make_cylinder(0.25, 2, {20000}); }, "axis", 0.5, 1.5,
             Vector3d(0.3, 0.2, 1)},
        Case{"cylinder_oblique_view", [] { return make_cylinder(0.25, 2, {20000}); }, "axis", 0.4,
             1.6, Vector3d(1, 0.9, 0.6)},
        Case{"cylinder_orthographic", [] { return make_cylinder(0.25, 2, {20000}); }, "axis", 0.5,
             1.5, Vector3d(0.2, -0.3, 1), 2.5},
        Case{"cone", [] { return make_cone(0.5, 1.5, {30000}); }, "axis", 0.3, 0.95,
             Vector3d(0.1, 0.3, 1)},
        Case{"bent_tube", [] { return make_bent_tube(0.2, 0.8, 90, 0.6, {30000}); }, "axis", 0.3,
             2.15, Vector3d(0, 0, 1)},
        Case{"bump_cylinder", [] { return make_bump_cylinder(0.25, 2, 0.12, {30000}); }, "axis",
             0.45, 1.55, Vector3d(1, 0.2, 0.4), 0, 1.6},
        Case{"star_prong", [] { return make_star({40000}); }, "prong0", 0.75, 1.35,
             Vector3d(0.2, 0.1, 1)},
        Case{"creature_front_leg", creature, "front_left_leg", 0.42, 0.74, Vector3d(0.3, 0.15, 1)},
        Case{"creature_hind_leg", creature, "hind_right_leg", 0.45, 0.72, Vector3d(-0.3, 0.1, -1)},
        Case{"creature_tail", creature, "tail", 0.4, 0.8, Vector3d(0.1, 0.5, 1)},
        Case{"creature_neck", creature, "neck", 0.35, 0.6, Vector3d(0.2, 0.1, 1)}),
    [](const ::testing::TestParamInfo<Case>& param_info) { return param_info.param.name; });

class TwoStrokeCylinder : public ::testing::Test {
 protected:
  TwoStrokeCylinder()
      : shape_(make_cylinder(0.25, 2, {20000})),
        index_(std::move(index_mesh(shape_.mesh)).value()),
        limb_(shape_.limbs[0]),
        cam_(look_at(Vector3d(0, 1, 0), Vector3d(0.3, 0.2, 1), 3.5)) {}
  ScreenStroke at(double s) const { return cross_stroke(index_, cam_, limb_, s); }
  Shape shape_;
  MeshIndex index_;
  Limb limb_;
  Camera cam_;
};

TEST_F(TwoStrokeCylinder, RoiIsExactlyTheVerticesBetweenTheEndPlanes) {
  auto sel = selection::select_two_strokes(index_, cam_, at(0.5), at(1.5));
  ASSERT_TRUE(sel.ok());
  std::size_t expected = 0, wrong = 0;
  for (auto v : shape_.mesh.vertices()) {
    const Vector3d p = position(shape_.mesh, v);
    const bool between =
        sel->planes.front().signed_distance(p) >= 0 && sel->planes.back().signed_distance(p) < 0;
    expected += between;
    wrong += between != static_cast<bool>(sel->roi.vertex_in[v.idx()]);
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(sel->roi.vertices.size(), expected);
  EXPECT_TRUE(std::is_sorted(sel->roi.vertices.begin(), sel->roi.vertices.end()));
}

TEST_F(TwoStrokeCylinder, JitteredStrokesAsAPersonDrawsThem) {
  std::mt19937 rng(3);
  std::normal_distribution<double> jitter(0, 0.8);
  for (int trial = 0; trial < 5; ++trial) {
    ScreenStroke a = at(0.5), b = at(1.5);
    for (auto* s : {&a, &b})
      for (auto& p : *s) p += Eigen::Vector2d(jitter(rng), jitter(rng));
    auto sel = selection::select_two_strokes(index_, cam_, a, b);
    ASSERT_TRUE(sel.ok()) << sel.error().message;
    const Measured m = measure(*sel, limb_, 0.5, 1.5);
    EXPECT_LT(m.median_error, kSkeletonTolerance);
    EXPECT_LT(m.first_deg, kNormalToleranceDeg);
    EXPECT_LT(m.last_deg, kNormalToleranceDeg);
  }
}

// A stroke across the limb with a loop in it is refused (seed §6), as one along it is; the
// same stroke without the loop selects (a helper's loop of 10 px in the window had been
// taken as drawn).
TEST_F(TwoStrokeCylinder, AStrokeWithALoopIsRefused) {
  const ScreenStroke plain = at(1.5);
  ASSERT_GE(plain.size(), 8u);
  ScreenStroke looped(plain.begin(), plain.begin() + static_cast<std::ptrdiff_t>(plain.size() / 2));
  const Eigen::Vector2d centre = looped.back(), along = (plain.back() - plain.front()).normalized();
  const Eigen::Vector2d across(-along.y(), along.x());
  for (int k = 1; k <= 24; ++k) {  // a loop of radius 8 px, starting and ending at the centre
    const double a = 2 * std::numbers::pi * k / 24;
    looped.push_back(centre + 8 * (std::sin(a) * along + (1 - std::cos(a)) * across));
  }
  looped.insert(looped.end(), plain.begin() + static_cast<std::ptrdiff_t>(plain.size() / 2) + 1,
                plain.end());
  ASSERT_TRUE(selection::select_two_strokes(index_, cam_, at(0.5), plain).ok());
  const auto refused = selection::select_two_strokes(index_, cam_, at(0.5), looped);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, "stroke_has_loop") << refused.error().message;
  EXPECT_NE(refused.error().message.find("second stroke"), std::string::npos);
}

TEST_F(TwoStrokeCylinder, StrokeOrderSetsTheDirectionAndTheRoot) {
  auto forward = selection::select_two_strokes(index_, cam_, at(0.4), at(1.2));
  auto backward = selection::select_two_strokes(index_, cam_, at(1.2), at(0.4));
  ASSERT_TRUE(forward.ok() && backward.ok());
  EXPECT_LT(forward->skeleton.front().y(), forward->skeleton.back().y());
  EXPECT_GT(backward->skeleton.front().y(), backward->skeleton.back().y());
  EXPECT_EQ(forward->roi.vertices, backward->roi.vertices);
  // The root is the end attached to the larger rest: the cap beyond 1.2 is larger.
  EXPECT_FALSE(forward->root_at_first);
  EXPECT_TRUE(backward->root_at_first);
}

TEST_F(TwoStrokeCylinder, OverlappingEndsAreRefused) {
  EXPECT_EQ(selection::select_two_strokes(index_, cam_, at(1.0), at(1.0)).error().code,
            "overlapping_ends");
  EXPECT_EQ(selection::select_two_strokes(index_, cam_, at(1.0), at(1.01)).error().code,
            "overlapping_ends");
  // A second stroke whose plane crosses the first cut inside the tube.
  const auto tilted = [&] {
    std::vector<Vector3d> loop;
    for (const auto& p : cross_section(limb_, 1.0))
      loop.push_back(Vector3d(p.x(), 1.0 + 0.8 * p.x(), p.z()));
    return visible_stroke(index_, cam_, loop, 0.05);
  }();
  EXPECT_EQ(selection::select_two_strokes(index_, cam_, at(1.0), tilted).error().code,
            "overlapping_ends");
}

TEST_F(TwoStrokeCylinder, StrokeErrorsHaveStableCodes) {
  const ScreenStroke off{{3, 3}, {40, 3}, {80, 4}};
  auto code = [&](const ScreenStroke& a, const ScreenStroke& b) {
    auto sel = selection::select_two_strokes(index_, cam_, a, b);
    return sel.ok() ? std::string("ok") : sel.error().code;
  };
  EXPECT_EQ(code(off, at(1.5)), "stroke_misses_mesh");
  EXPECT_EQ(code(at(0.5), off), "stroke_misses_mesh");
  const auto p = *project_to_pixel(cam_, Vector3d(0, 1, 0.25));
  EXPECT_EQ(code(at(0.5), {p, p + Eigen::Vector2d(0.2, 0.1)}), "stroke_too_short");
  EXPECT_EQ(code({}, at(1.5)), "invalid_stroke");
  EXPECT_EQ(code(at(0.5), {{1, 1}, {std::nan(""), 4}}), "invalid_stroke");
  selection::TwoStrokeOptions bad;
  bad.weights["sharpness"] = 1;
  EXPECT_EQ(selection::select_two_strokes(index_, cam_, at(0.5), at(1.5), bad).error().code,
            "invalid_weights");
}

// The stroke a person most often draws across a limb: a straight line on the screen, a
// little past both silhouettes. Its surface points lie in the plane through the eye, so
// its regression plane is the viewing plane; the end plane must still be the limb's
// cross-section.
ScreenStroke straight_screen_stroke(const Camera& cam, const Limb& limb, double s) {
  const Vector3d c = limb.point_at(s), t = limb.tangent_at(s);
  const Vector3d view = (c - cam.eye).normalized();
  const Vector3d across = t.cross(view).normalized();
  const Eigen::Vector2d a = *project_to_pixel(cam, c - 1.6 * limb.radius_at(s) * across);
  const Eigen::Vector2d b = *project_to_pixel(cam, c + 1.6 * limb.radius_at(s) * across);
  ScreenStroke stroke;
  for (int k = 0; k <= 40; ++k) stroke.push_back(a + (b - a) * (k / 40.0));
  return stroke;
}

TEST(TwoStroke, StraightScreenStrokesGiveCrossSections) {
  struct Straight {
    std::string name;
    Shape shape;
    std::string limb;
    double s0, s1;
  };
  std::vector<Straight> cases;
  cases.push_back({"cylinder", make_cylinder(0.25, 2, {20000}), "axis", 0.5, 1.5});
  cases.push_back({"cone", make_cone(0.5, 1.5, {30000}), "axis", 0.3, 0.95});
  cases.push_back({"creature", make_creature({40000}), "front_left_leg", 0.42, 0.74});
  for (const auto& c : cases) {
    auto index = std::move(index_mesh(c.shape.mesh)).value();
    const Limb& limb = *c.shape.limb(c.limb);
    for (double elevation : {0.0, 0.35, 0.7}) {
      const Camera cam =
          look_at(limb.point_at(0.5 * (c.s0 + c.s1)), Vector3d(0.25, elevation, 1), 3.5);
      auto sel = selection::select_two_strokes(index, cam, straight_screen_stroke(cam, limb, c.s0),
                                               straight_screen_stroke(cam, limb, c.s1));
      ASSERT_TRUE(sel.ok()) << c.name << " " << elevation << ": " << sel.error().message;
      const Measured m = measure(*sel, limb, c.s0, c.s1);
      EXPECT_LT(m.first_deg, kNormalToleranceDeg) << c.name << " at elevation " << elevation;
      EXPECT_LT(m.last_deg, kNormalToleranceDeg) << c.name << " at elevation " << elevation;
      EXPECT_LT(m.median_error, kSkeletonTolerance) << c.name << " at elevation " << elevation;
    }
  }
}

// Each end drawn all round the limb in one stroke while the view turns about it (the
// viewer's turn at the silhouette): across the front to near the silhouette (where the
// viewer starts turning: the last tenth of the cross-section left out), then held there.
// The whole loop fixes the plane's tilt in depth, which one view's half cannot.
TEST(TwoStroke, LoopsDrawnWhileTheViewTurnsGiveTheCrossSections) {
  const auto shape = make_creature({40000});
  auto index = std::move(index_mesh(shape.mesh)).value();
  for (const auto& [name, s0, s1, from] : {std::tuple{"tail", 0.4, 0.8, Vector3d(0.1, 0.5, 1)},
                                           std::tuple{"neck", 0.35, 0.6, Vector3d(0.2, 0.1, 1)}}) {
    const Limb& limb = *shape.limb(name);
    const double a = s0, b = s1;  // arc lengths along the limb
    std::vector<std::vector<selection::StrokeView>> loops;
    for (double s : {a, b}) {
      const Camera cam = look_at(limb.point_at(s), from, 3.5);
      ScreenStroke across = cross_stroke(index, cam, limb, s);
      across.resize(across.size() * 9 / 10);
      loops.push_back(turning_stroke(cam, across, limb.point_at(s), limb.tangent_at(s), 330, 4));
    }
    auto sel = selection::select_two_strokes(index, loops[0], loops[1]);
    ASSERT_TRUE(sel.ok()) << name << ": " << sel.error().message;
    const Measured m = measure(*sel, limb, a, b);
    EXPECT_LT(m.median_error, kSkeletonTolerance) << name;
    EXPECT_LT(m.first_deg, kNormalToleranceDeg) << name;
    EXPECT_LT(m.last_deg, kNormalToleranceDeg) << name;
    EXPECT_EQ(sel->end_planes, selection::EndPlaneMethod::kRegression) << name;
    // The surface strokes went round: their points lie on every side of the axis.
    for (const auto& stroke : sel->surface_strokes) {
      Vector3d mean = Vector3d::Zero();
      for (const auto& p : stroke) mean += p;
      mean /= static_cast<double>(stroke.size());
      EXPECT_LT(limb.distance_to_axis(mean), 0.3 * limb.radius_at(a)) << name;
    }
  }
}

TEST(TwoStroke, StrokesOnSeparateComponentsAreRefused) {
  // Two cylinders side by side in one mesh.
  const auto one = make_cylinder(0.25, 2, {5000});
  std::vector<Vector3d> verts;
  std::vector<std::vector<int>> faces;
  for (double dx : {-0.5, 0.5}) {
    const int base = static_cast<int>(verts.size());
    for (auto v : one.mesh.vertices()) verts.push_back(position(one.mesh, v) + Vector3d(dx, 0, 0));
    for (auto f : one.mesh.faces()) {
      std::vector<int> tri;
      for (auto v : one.mesh.fv_range(f)) tri.push_back(base + v.idx());
      faces.push_back(tri);
    }
  }
  auto two = mesh_from_triangles(verts, faces);
  ASSERT_TRUE(two.ok());
  auto index = std::move(index_mesh(two->mesh)).value();
  EXPECT_EQ(index.components, 2);
  const Camera cam = look_at(Vector3d(0, 1, 0), Vector3d(0, 0, 1), 4);
  Limb left{"left", {Vector3d(-0.5, 0, 0), Vector3d(-0.5, 2, 0)}, {0.25, 0.25}};
  Limb right{"right", {Vector3d(0.5, 0, 0), Vector3d(0.5, 2, 0)}, {0.25, 0.25}};
  auto sel = selection::select_two_strokes(index, cam, cross_stroke(index, cam, left, 0.5),
                                           cross_stroke(index, cam, right, 1.5));
  ASSERT_FALSE(sel.ok());
  EXPECT_EQ(sel.error().code, "strokes_on_separate_components");
}

}  // namespace
}  // namespace sketchbone::testing

namespace sketchbone::testing {
namespace {

// A thin limb of a coarse mesh: a finger of human_man.obj is about four mean edges round.
// Strokes across it, from outline to outline, select it (they are measured against the cut
// they mark, not the mesh's mean edge); a stroke over a sliver of the cut is refused, and
// the message says what would do.
TEST(TwoStroke, ThinLimbsOfCoarseMeshesAreJudgedByTheirCut) {
  SKETCHBONE_REQUIRE_SHARED_DATA(data);
  auto loaded = load_mesh(data + "/odedstein/human_man.obj");
  ASSERT_TRUE(loaded.ok());
  const Mesh& mesh = loaded->mesh;
  auto index = std::move(index_mesh(mesh)).value();
  // The middle finger of the left hand (T-pose, palm down): its tip is the vertex farthest
  // along +x; its centre a little back from there, among the vertices near the tip's y, z.
  VertexHandle tip(0);
  for (auto v : mesh.vertices())
    if (position(mesh, v).x() > position(mesh, tip).x()) tip = v;
  const Vector3d t = position(mesh, tip);
  auto centre_at = [&](double back) {
    Vector3d c = Vector3d::Zero();
    int n = 0;
    for (auto v : mesh.vertices()) {
      const Vector3d p = position(mesh, v);
      if (std::abs(p.x() - (t.x() - back)) < 0.004 && std::abs(p.y() - t.y()) < 0.015 &&
          std::abs(p.z() - t.z()) < 0.011) {
        c += p;
        ++n;
      }
    }
    return Vector3d(c / std::max(n, 1));
  };
  const Vector3d base = centre_at(0.06), near_tip = centre_at(0.02);
  const Camera above = look_at(0.5 * (base + near_tip), Vector3d::UnitY(), 0.3, Vector3d::UnitX());
  auto across = [&](const Vector3d& c) {
    // The whole visible part of the cut, from outline to outline (no overshoot).
    return stroke_across_loop(index, above, loop_across(mesh, c, Vector3d::UnitX()), 0);
  };
  const auto a = across(base), b = across(near_tip);
  ASSERT_GE(a.size(), 3u);
  ASSERT_GE(b.size(), 3u);
  // Against the mesh's edges they are short: the old rule (three mean edges, whatever the
  // limb) refused them.
  selection::StrokeOptions old;
  old.min_length_edges = 3;
  old.outline_deg = 0;
  int refused_before = 0;
  for (const auto* s : {&a, &b}) {
    auto p = selection::project_stroke(index, above, *s, old);
    refused_before += !p.ok() && p.error().code == "stroke_too_short";
  }
  EXPECT_GE(refused_before, 1);
  auto sel = selection::select_two_strokes(index, above, a, b);
  ASSERT_TRUE(sel.ok()) << sel.error().message;
  // The skeleton runs along the finger, between the two centres, and the ROI is the
  // finger's (not the hand's or a neighbour's).
  const Vector3d dir = (near_tip - base).normalized();
  auto off_axis = [&](const Vector3d& p) {
    const double s = (p - base).dot(dir);
    return (p - base - s * dir).norm();
  };
  double worst_skeleton = 0, worst_roi = 0;
  for (const auto& p : sel->skeleton) worst_skeleton = std::max(worst_skeleton, off_axis(p));
  for (int v : sel->roi.vertices)
    worst_roi = std::max(worst_roi, off_axis(position(mesh, VertexHandle(v))));
  // (measured: 0.0066 and 0.014, 51 vertices; the finger is about 0.009 in radius, its
  // neighbours' axes 0.02 away)
  EXPECT_LT(worst_skeleton, 0.008);
  EXPECT_LT(worst_roi, 0.017);
  EXPECT_GT(sel->roi.vertices.size(), 15u);
  EXPECT_LT(sel->roi.vertices.size(), 120u) << "the finger, not the hand";
  // A sliver in the middle of the second stroke: a tenth of it.
  ScreenStroke sliver;
  const std::size_t m = b.size() / 2, w = std::max<std::size_t>(1, b.size() / 20);
  for (std::size_t i = m - w; i <= m + w; ++i) sliver.push_back(b[i]);
  auto refused = selection::select_two_strokes(index, above, a, sliver);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, "stroke_too_short");
  EXPECT_NE(refused.error().message.find("of the cut it marks"), std::string::npos)
      << refused.error().message;
}

}  // namespace
}  // namespace sketchbone::testing

namespace sketchbone::testing {
namespace {

// Two strokes across limbs of real meshes no example uses (each stroke the one `sketchbone
// pick` gives at a pixel on the limb; the cameras and pixels were chosen by a person trying
// the program). The inner planes are judged against the limb's own cross-section through a
// point of their cut (selection/limb_section.h: the shortest loop that crosses the limb,
// turned to the axis its surface normals least lean into). With the tilt alone (alpha =
// 90° to the geodesic), they lay several degrees off; the alternating alpha and beta
// passes bring them to the cross-sections.
TEST(TwoStroke, InnerPlanesOnRealLimbsAreTheirCrossSections) {
  SKETCHBONE_REQUIRE_SHARED_DATA(data);
  struct Limb {
    const char* name;
    const char* mesh;
    Vector3d eye, target;
    Vector2d first, last;
  };
  const Limb limbs[] = {
      {"camel_leg", "cgal/camel.off", {2.2, 0, 0}, {0, 0, 0}, {484.5, 400.1}, {491.3, 586.9}},
      {"camel_neck", "cgal/camel.off", {2.2, 0, 0}, {0, 0, 0}, {392.3, 294.4}, {356.8, 207.7}},
      {"armadillo_leg",
       "odedstein/armadillo.obj",
       {0, -0.07, 2},
       {0, -0.07, 0},
       {441.5, 437.0},
       {431.6, 590.2}},
      {"bunny_ear", "odedstein/bunny.obj", {0, 0, 3.2}, {0, 0, 0}, {411.8, 223.6}, {499.7, 188.5}},
      {"human_leg",
       "odedstein/human_man.obj",
       {0.1, 0.5, 2.2},
       {0.1, 0.5, 0},
       {420.5, 247.8},
       {419.3, 557.4}},
      {"cow_leg", "cgal/cow.off", {0, 0, 2}, {0, 0, 0}, {565.9, 471.4}, {576.3, 522.8}},
  };
  std::vector<double> all_before, all_after;
  for (const Limb& limb : limbs) {
    auto loaded = load_mesh(data + "/" + limb.mesh);
    ASSERT_TRUE(loaded.ok()) << limb.mesh;
    const Mesh& mesh = loaded->mesh;
    auto index = std::move(index_mesh(mesh)).value();
    const Camera cam = camera_at(limb.eye, limb.target);
    auto across = [&](const Vector2d& pixel) {
      auto pick = selection::pick_pixel(index, cam, pixel);
      EXPECT_TRUE(pick.ok() && pick->section) << limb.name;
      return pick.ok() ? pick->stroke : ScreenStroke{};
    };
    const ScreenStroke a = across(limb.first), b = across(limb.last);
    auto deviations = [&](bool passes) {
      selection::TwoStrokeOptions options;
      options.alpha_passes = passes;
      auto sel = selection::select_two_strokes(index, cam, a, b, options);
      EXPECT_TRUE(sel.ok()) << limb.name << ": " << sel.error().message;
      std::vector<double> out;
      if (!sel.ok()) return out;
      for (std::size_t i = 1; i + 1 < sel->cuts.size(); ++i) {
        const auto& cut = sel->cuts[i];
        const FaceHandle f = mesh.face_handle(cut.crossed.front());
        auto section =
            selection::limb_section_at(mesh, surface_point(mesh, f, cut.polygon.front()));
        if (!section.ok()) continue;
        out.push_back(line_angle_deg(section->plane.normal, sel->planes[i].normal));
      }
      return out;
    };
    const auto before = deviations(false), after = deviations(true);
    ASSERT_FALSE(after.empty()) << limb.name;
    RecordProperty(std::string(limb.name) + "_median_deg_beta_only",
                   std::to_string(median(before)));
    RecordProperty(std::string(limb.name) + "_median_deg", std::to_string(median(after)));
    std::printf(
        "%-14s inner planes off the cross-section: median %.2f deg (tilt only %.2f), max "
        "%.2f (%.2f)\n",
        limb.name, median(after), median(before), *std::max_element(after.begin(), after.end()),
        *std::max_element(before.begin(), before.end()));
    // (measured: medians 1.2 to 1.9 degrees, 1.6 to 6.8 with the tilt alone)
    EXPECT_LT(median(after), 2.5) << limb.name;
    all_before.insert(all_before.end(), before.begin(), before.end());
    all_after.insert(all_after.end(), after.begin(), after.end());
  }
  std::printf("all: median %.2f deg (tilt only %.2f)\n", median(all_after), median(all_before));
  // (measured: 1.26 degrees over the six limbs' inner planes, 4.75 with the tilt alone)
  EXPECT_LT(median(all_after), 2.0);
  EXPECT_LT(median(all_after), median(all_before));
}

}  // namespace
}  // namespace sketchbone::testing
