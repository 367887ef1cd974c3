#include "selection/one_stroke.h"

#include <limits>
#include <set>

#include "support/fixtures.h"
#include "support/limb_strokes.h"

namespace sketchbone::testing {
namespace {

using selection::OneStrokeMethod;

// A cylinder of radius 0.25 along its axis, seen from the side, and the stroke a person
// draws along it.
struct CylinderScene {
  Shape shape = make_cylinder(0.25, 2, {12000});
  MeshIndex index = std::move(index_mesh(shape.mesh)).value();
  const Limb& axis = *shape.limb("axis");
  Camera camera = look_at(axis.point_at(1.0), Vector3d(0.3, 0.2, 1), 3);
  ScreenStroke stroke(double from = 0.3, double to = 1.7) const {
    AlongStroke o;
    o.from = from;
    o.to = to;
    return along_stroke(camera, axis, o);
  }
};

double angle_deg(const Vector3d& a, const Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180 /
         std::numbers::pi;
}

TEST(OneStroke, MethodNamesRoundTrip) {
  for (const auto& name : selection::one_stroke_method_names()) {
    auto method = selection::parse_one_stroke_method(name);
    ASSERT_TRUE(method.ok()) << name;
    EXPECT_EQ(selection::method_name(*method), name);
  }
  EXPECT_EQ(selection::one_stroke_method_names().size(), 5u);
  auto bad = selection::parse_one_stroke_method("simulated_annealing");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, "invalid_method");
}

// Every optimiser finds the planes across a plain cylinder: there is nothing to get wrong,
// so each must be close (the table measures the hard shapes).
TEST(OneStroke, EveryMethodCutsAcrossAStraightCylinder) {
  CylinderScene scene;
  const auto stroke = scene.stroke();
  for (const auto& name : selection::one_stroke_method_names()) {
    selection::OneStrokeOptions options;
    options.method = *selection::parse_one_stroke_method(name);
    auto sel = selection::select_one_stroke(scene.index, scene.camera, stroke, options);
    ASSERT_TRUE(sel.ok()) << name << ": " << sel.error().message;
    EXPECT_EQ(sel->mode, selection::SelectionMode::kOneStroke);
    EXPECT_EQ(selection::method_name(sel->method), name);
    ASSERT_GE(sel->planes.size(), 8u) << name;
    ASSERT_EQ(sel->cuts.size(), sel->planes.size());
    ASSERT_EQ(sel->skeleton.size(), sel->planes.size());
    for (std::size_t i = 0; i < sel->planes.size(); ++i) {
      EXPECT_LT(angle_deg(sel->planes[i].normal, scene.axis.tangent_at(1.0)), 3)
          << name << " " << i;
      EXPECT_LT(scene.axis.distance_to_axis(sel->skeleton[i]), 0.05 * 0.25) << name << " " << i;
    }
    EXPECT_FALSE(sel->roi.vertices.empty()) << name;
  }
}

TEST(OneStroke, InterpretationsDifferAndCanBeChosen) {
  CylinderScene scene;
  auto sel = selection::select_one_stroke(scene.index, scene.camera, scene.stroke());
  ASSERT_TRUE(sel.ok()) << sel.error().message;
  ASSERT_TRUE(sel->alternatives);
  EXPECT_EQ(sel->interpretations, static_cast<int>(sel->alternatives->size()));
  EXPECT_GE(sel->interpretations, 1);

  auto first = selection::interpretation_of(scene.index, *sel, 0);
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->interpretation, 0);
  EXPECT_EQ(first->roi.vertices, sel->roi.vertices);
  ASSERT_EQ(first->planes.size(), sel->planes.size());
  for (std::size_t i = 0; i < sel->planes.size(); ++i)
    EXPECT_LT((first->planes[i].normal - sel->planes[i].normal).norm(), 1e-12);

  double previous_cost = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < sel->interpretations; ++k) {
    auto other = selection::interpretation_of(scene.index, *sel, k);
    ASSERT_TRUE(other.ok()) << k << ": " << other.error().message;
    EXPECT_EQ(other->interpretation, k);
    EXPECT_GE(other->cost, previous_cost - 1e-12) << "interpretations come in order of cost";
    previous_cost = other->cost;
    EXPECT_FALSE(other->roi.vertices.empty());
    if (k == 0) continue;
    // Genuinely different from the most likely one: at some anchors by 15° or more.
    int differing = 0;
    for (std::size_t i = 0; i < other->planes.size(); ++i)
      differing += angle_deg(other->planes[i].normal, sel->planes[i].normal) >= 15 ||
                   (other->skeleton[i] - sel->skeleton[i]).norm() >= 0.5 * 0.25;
    EXPECT_GE(differing, 2) << "interpretation " << k;
  }
  for (int k : {-1, sel->interpretations}) {
    auto none = selection::interpretation_of(scene.index, *sel, k);
    ASSERT_FALSE(none.ok());
    EXPECT_EQ(none.error().code, "no_such_interpretation");
  }
}

// On the star, a stroke spanning two prongs: the second interpretation offered differs,
// and the first is across the prongs (the table checks the clusters of planes).
TEST(OneStroke, StarOffersAnotherReadingOfTwoProngs) {
  const auto star = make_star({20000});
  auto index = std::move(index_mesh(star.mesh)).value();
  const auto drawn = joined_limbs(to_tip(*star.limb("prong1")), to_tip(*star.limb("prong0")));
  AlongStroke o;  // as in the method table
  o.from = 0.35;
  o.to = 2.85;
  o.past_end_px = 12;
  o.seed = 8;
  const Camera cam = look_at(drawn.point_at(0.5 * (o.from + o.to)), Vector3d(0.1, 0.1, 1), 4.5);
  auto sel = selection::select_one_stroke(index, cam, along_stroke(cam, drawn, o));
  ASSERT_TRUE(sel.ok()) << sel.error().message;
  EXPECT_GE(sel->interpretations, 2);
  auto second = selection::interpretation_of(index, *sel, 1);
  ASSERT_TRUE(second.ok());
  EXPECT_GE(second->cost, sel->cost);
  int differing = 0;
  for (std::size_t i = 0; i < sel->planes.size(); ++i)
    differing += angle_deg(second->planes[i].normal, sel->planes[i].normal) >= 15;
  EXPECT_GE(differing, 2);
}

// A stroke along a limb is judged against the limb's thickness, not the mesh's edges: on a
// coarse cylinder (radius 0.25, mean edge under 0.1) a stroke along a third of a diameter
// selects, though it is shorter than three mean edges (the rule before); one along a
// fifth of a diameter (more than a mean edge) is too short, and the message says how
// thick the limb is.
TEST(OneStroke, AStrokeAlongIsJudgedAgainstTheLimbsThickness) {
  const Shape shape = make_cylinder(0.25, 2, {1000});
  const MeshIndex index = std::move(index_mesh(shape.mesh)).value();
  const Limb& axis = *shape.limb("axis");
  const Camera camera = look_at(axis.point_at(1.0), Vector3d(0.3, 0.2, 1), 3);
  ASSERT_GT(3 * index.mean_edge, 0.17);
  ASSERT_LT(index.mean_edge, 0.1);
  auto along = [&](double length) {
    AlongStroke o;
    o.from = 1.0 - length / 2;
    o.to = 1.0 + length / 2;
    return selection::select_one_stroke(index, camera, along_stroke(camera, axis, o));
  };
  const auto third = along(0.17);
  EXPECT_TRUE(third.ok()) << third.error().message;
  const auto fifth = along(0.11);
  ASSERT_FALSE(fifth.ok());
  EXPECT_EQ(fifth.error().code, "stroke_too_short");
  EXPECT_NE(fifth.error().message.find("thick"), std::string::npos) << fifth.error().message;
}

// A stroke begun on a larger part than the limb it runs along: from the creature's flank
// down its front leg, and from a palm up a finger. The limb starts where it leaves that
// part (the cuts perpendicular to the stroke drop there in one step), and a note says so;
// without it the region took the part too. Drawn from the tip into the part, the same.
void expect_limb_taken_where_it_leaves(const MeshIndex& index, const Camera& camera,
                                       const ScreenStroke& stroke, const char* name) {
  selection::OneStrokeOptions whole;
  whole.larger_part_jump = 0;
  const auto with_part = selection::select_one_stroke(index, camera, stroke, whole);
  ASSERT_TRUE(with_part.ok()) << name << ": " << with_part.error().message;
  for (const bool reversed : {false, true}) {
    const ScreenStroke drawn = reversed ? ScreenStroke(stroke.rbegin(), stroke.rend()) : stroke;
    const auto sel = selection::select_one_stroke(index, camera, drawn);
    ASSERT_TRUE(sel.ok()) << name << ": " << sel.error().message;
    std::printf("%s%s: ROI %zu vertices, %.0f%% far (with the part: %zu, %.0f%% far)\n", name,
                reversed ? " (drawn from the tip)" : "", sel->roi.vertices.size(),
                100 * sel->quality.far_fraction, with_part->roi.vertices.size(),
                100 * with_part->quality.far_fraction);
    EXPECT_LT(sel->quality.far_fraction, 0.03) << name;
    EXPECT_LT(sel->quality.roi_area_ratio, 1.2) << name;
    EXPECT_LT(sel->roi.vertices.size(), with_part->roi.vertices.size()) << name;
    const bool noted = std::any_of(sel->notes.begin(), sel->notes.end(), [&](const std::string& n) {
      return n.find(reversed ? "ended on a part" : "began on a part") != std::string::npos;
    });
    EXPECT_TRUE(noted) << name;
  }
  EXPECT_GT(with_part->quality.far_fraction, 0.1) << name;
}

TEST(OneStroke, AStrokeBegunOnTheBodyStartsTheLegWhereItLeavesIt) {
  const Shape shape = make_creature({20000});
  const MeshIndex index = std::move(index_mesh(shape.mesh)).value();
  const Limb& leg = *shape.limb("front_left_leg");
  const Camera camera = look_at(leg.point_at(0.3 * leg.length()), Vector3d(0.2, 0.1, 1), 2.5);
  AlongStroke o;
  o.from = 0;
  o.to = 0.9 * leg.length();
  expect_limb_taken_where_it_leaves(index, camera, along_stroke(camera, leg, o), "creature leg");
}

TEST(OneStroke, AStrokeBegunInThePalmStartsTheFingerWhereItLeavesIt) {
  SKETCHBONE_REQUIRE_SHARED_DATA(data);
  auto loaded = load_mesh(data + "/odedstein/hand_closed.obj");
  ASSERT_TRUE(loaded.ok());
  const MeshIndex index = std::move(index_mesh(loaded->mesh)).value();
  // examples/hand_finger_one_stroke.json's camera, and its stroke begun 180 px lower, in
  // the palm.
  const Camera camera = camera_at(Vector3d(0.05, 0.75, 0.9), Vector3d(0.03, 0.75, 0.05));
  ScreenStroke stroke;
  for (double t = 0; t <= 1; t += 0.01)
    stroke.push_back(Vector2d(477.3 - 180 * 0.13 + t * (535.8 - 477.3 + 180 * 0.13),
                              515.1 + 180 - t * (515.1 + 180 - 114.8)));
  expect_limb_taken_where_it_leaves(index, camera, stroke, "hand finger");
}

TEST(OneStroke, DefectiveStrokesGetTheirErrors) {
  CylinderScene scene;
  auto code_of = [&](const ScreenStroke& s) {
    auto sel = selection::select_one_stroke(scene.index, scene.camera, s);
    return sel.ok() ? std::string("ok") : sel.error().code;
  };
  EXPECT_EQ(code_of({}), "invalid_stroke");
  EXPECT_EQ(code_of({Vector2d(500, 380)}), "stroke_too_short");
  ScreenStroke nan = scene.stroke();
  nan[3].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(code_of(nan), "invalid_stroke");
  // Far off the cylinder, in the empty corner of the view.
  ScreenStroke off;
  for (int i = 0; i < 40; ++i) off.push_back(Vector2d(20 + 3 * i, 20));
  EXPECT_EQ(code_of(off), "stroke_misses_mesh");
  // A few pixels along the limb: too short to place planes.
  const ScreenStroke full = scene.stroke();
  EXPECT_EQ(code_of({full[20], full[21]}), "stroke_too_short");
  // A loop drawn in the middle of the stroke.
  ScreenStroke loop(full.begin(), full.begin() + full.size() / 2);
  const Vector2d c = loop.back() + Vector2d(0, 25);  // through the stroke's last point
  for (int i = 1; i <= 40; ++i) {
    const double a = -std::numbers::pi / 2 + 2 * std::numbers::pi * i / 40;
    loop.push_back(c + 25 * Vector2d(std::cos(a), std::sin(a)));
  }
  loop.insert(loop.end(), full.begin() + full.size() / 2, full.end());
  EXPECT_EQ(code_of(loop), "stroke_has_loop");
  // There and back again along the limb.
  ScreenStroke back(full.begin(), full.end());
  back.insert(back.end(), full.rbegin() + 1, full.rbegin() + full.size() / 2);
  EXPECT_EQ(code_of(back), "stroke_reverses");
}

TEST(OneStroke, JitterIsNotALoopNorAReversal) {
  CylinderScene scene;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    AlongStroke o;
    o.from = 0.3;
    o.to = 1.7;
    o.jitter_px = 1.5;
    o.spacing_px = 1.5;
    o.seed = seed;
    const auto stroke = along_stroke(scene.camera, scene.axis, o);
    const auto shape = selection::check_stroke_shape(stroke);
    EXPECT_TRUE(shape.ok()) << seed << ": " << (shape.ok() ? "" : shape.error().message);
    EXPECT_TRUE(selection::select_one_stroke(scene.index, scene.camera, stroke).ok()) << seed;
  }
}

// Drawn on past the end of the cylinder, into the empty view: the part off the mesh is
// ignored, the part on it selected up to the end.
TEST(OneStroke, AStrokeLeavingTheMeshSelectsUpToTheEnd) {
  CylinderScene scene;
  AlongStroke o;
  o.from = 0.3;
  o.to = 1.9;
  o.past_end_px = 80;
  const auto stroke = along_stroke(scene.camera, scene.axis, o);
  auto sel = selection::select_one_stroke(scene.index, scene.camera, stroke);
  ASSERT_TRUE(sel.ok()) << sel.error().message;
  double last = 0;
  for (const auto& p : sel->skeleton) {
    double s = 0;
    EXPECT_LT(scene.axis.distance_to_axis(p, &s), 0.05 * 0.25);
    last = std::max(last, s);
  }
  EXPECT_GT(last, 1.8);
}

}  // namespace
}  // namespace sketchbone::testing
