// The viewer's input layer without a window: events drive selections, interpretations,
// deformations and undo; bad input becomes a message, never a crash; a saved session
// opened again gives the same mesh.

#include "viewer/app.h"

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>

#include "support/fixtures.h"
#include "support/limb_strokes.h"

namespace sketchbone::testing {
namespace {

using viewer::App;
using viewer::InputEvent;

void drag(App& app, const ScreenStroke& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    InputEvent e;
    e.type = i == 0              ? InputEvent::Type::kMouseDown
             : i + 1 == s.size() ? InputEvent::Type::kMouseUp
                                 : InputEvent::Type::kMouseMove;
    e.x = s[i].x();
    e.y = s[i].y();
    app.handle(e);
  }
}

// A stroke drawn a sample a frame (the app ticks between them); then, when `hold_frames`,
// the pen stays where it stopped for that many frames, and `held` is called, before it lifts.
void draw_in_frames(App& app, const ScreenStroke& s, int hold_frames = 0,
                    const std::function<void()>& held = {}) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    InputEvent e;
    e.type = i == 0 ? InputEvent::Type::kMouseDown : InputEvent::Type::kMouseMove;
    e.x = s[i].x();
    e.y = s[i].y();
    app.handle(e);
    app.tick(1.0 / 30);
  }
  for (int k = 0; k < hold_frames; ++k) app.tick(1.0 / 30);
  if (held) held();
  InputEvent up;
  up.type = InputEvent::Type::kMouseUp;
  up.x = s.back().x();
  up.y = s.back().y();
  app.handle(up);
}

// The stroke as a pen moving at a steady pace draws it: a sample every `step_px` pixels.
ScreenStroke paced(const ScreenStroke& s, double step_px) {
  double length = 0;
  for (std::size_t i = 1; i < s.size(); ++i) length += (s[i] - s[i - 1]).norm();
  std::vector<Vector3d> flat;
  for (const auto& p : s) flat.emplace_back(p.x(), p.y(), 0);
  ScreenStroke out;
  for (const auto& p : selection::resample_polyline(flat, static_cast<int>(length / step_px) + 1))
    out.emplace_back(p.x(), p.y());
  return out;
}

void key(App& app, int k, int mods = 0) {
  InputEvent e;
  e.type = InputEvent::Type::kKey;
  e.key = k;
  e.mods = mods;
  app.handle(e);
}

TEST(ViewerApp, ReplayFilesThatCannotBeUsedAreRefused) {
  TempDir tmp;
  EXPECT_EQ(viewer::read_events((tmp.path() / "absent.json").string()).error().code,
            "unreadable_replay");
  EXPECT_EQ(
      viewer::read_events(tmp.write("a.json", "{\"events\": [{\"type\": \"jump\"}]}")).error().code,
      "malformed_replay");
  EXPECT_EQ(viewer::read_events(tmp.write("b.json", "[1, 2")).error().code, "malformed_replay");
  const auto ok = viewer::read_events(
      tmp.write("c.json",
                "{\"events\": [{\"frame\": 5, \"type\": \"quit\"}, {\"frame\": 1, \"type\": "
                "\"key\", \"key\": 78}]}"));
  ASSERT_TRUE(ok.ok());
  ASSERT_EQ(ok->size(), 2u);
  EXPECT_EQ(ok->front().key, 78);  // in frame order
  // Written and read back, the same events.
  const auto again = viewer::read_events(tmp.write("d.json", viewer::events_json(*ok).dump()));
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->size(), 2u);
  EXPECT_EQ(again->back().type, InputEvent::Type::kQuit);
}

TEST(ViewerApp, EventsSelectDeformUndoAndTheSavedSessionReplays) {
  TempDir tmp;
  const auto shape = make_creature({8000});
  auto opened = App::open({"", "creature", 8000}, 1024, 768);
  ASSERT_TRUE(opened.ok());
  App& app = **opened;
  app.out_dir = tmp.path().string();
  const Camera cam = app.view().camera();
  auto index = std::move(index_mesh(shape.mesh)).value();
  const auto& leg = *shape.limb("front_left_leg");
  // A stroke off the mesh: a message, nothing selected.
  drag(app, {{5, 5}, {40, 8}});
  drag(app, {{5, 60}, {40, 62}});
  EXPECT_FALSE(app.error().empty());
  EXPECT_FALSE(app.session().state().chain());
  // Two strokes across the leg: selected.
  drag(app, cross_stroke(index, cam, leg, 0.42));
  EXPECT_FALSE(app.session().state().chain());  // waits for the second
  drag(app, cross_stroke(index, cam, leg, 0.74));
  ASSERT_TRUE(app.session().state().chain()) << app.error();
  EXPECT_TRUE(app.error().empty()) << app.error();
  key(app, 'N');
  key(app, viewer::keys::kTab);
  const auto& rig = *app.session().state().chain()->rig;
  ScreenStroke target;
  const Vector2d root = *project_to_pixel(cam, rig.joints.front());
  for (int k = 0; k <= 20; ++k) target.push_back(root + Vector2d(2.0 * k, 3.0 * k));
  drag(app, target);
  ASSERT_TRUE(app.session().state().deform.has_value()) << app.error();
  key(app, '3');  // another view, another target, then undone
  drag(app, target);
  key(app, 'Z', viewer::keys::kControl);
  // K marks the pose as a keyframe: the first at 0 s, the next a second later.
  key(app, 'K');
  key(app, 'K');
  ASSERT_TRUE(app.error().empty()) << app.error();
  auto times = [](const session::Session& s) {
    std::vector<double> t;
    for (const auto& k : s.keyframes()) t.push_back(k.time);
    return t;
  };
  EXPECT_EQ(times(app.session()), (std::vector<double>{0, 1}));
  const auto mesh = app.session().current_mesh();
  key(app, 'S', viewer::keys::kControl);
  ASSERT_TRUE(app.error().empty()) << app.error();
  auto replayed = App::open_session((tmp.path() / "session.json").string(), 1024, 768);
  ASSERT_TRUE(replayed.ok()) << replayed.error().message;
  const auto again = (*replayed)->session().current_mesh();
  double worst = 0;
  for (auto v : mesh.vertices())
    worst = std::max(worst, (position(mesh, v) - position(again, v)).norm());
  EXPECT_LT(worst, 1e-9);
  EXPECT_EQ(times((*replayed)->session()), (std::vector<double>{0, 1}));  // the keys were saved
  // Escape in the middle of a drag drops the stroke; the drag goes on without a crash.
  InputEvent down;
  down.type = InputEvent::Type::kMouseDown;
  app.handle(down);
  key(app, viewer::keys::kEscape);
  InputEvent move = down, up = down;
  move.type = InputEvent::Type::kMouseMove;
  move.x = 3;
  up.type = InputEvent::Type::kMouseUp;
  app.handle(move);
  app.handle(up);
  // Undo past the start is a message too.
  for (int i = 0; i < 8; ++i) key(app, 'Z', viewer::keys::kControl);
  EXPECT_NE(app.error().find("nothing_to_undo"), std::string::npos);
}

// In the background (as the window runs it), a resolve leaves the app busy until it is
// taken: input meanwhile is held off (an undo pressed does nothing), and once taken the
// session, its steps and the mesh are those of a resolve run at once.
TEST(ViewerApp, AResolveInTheBackgroundEndsAsOneRunAtOnce) {
  const auto shape = make_creature({8000});
  auto index = std::move(index_mesh(shape.mesh)).value();
  const auto& leg = *shape.limb("front_left_leg");
  auto posed = [&](bool background) {
    auto opened = App::open({"", "creature", 8000}, 1024, 768);
    EXPECT_TRUE(opened.ok());
    std::unique_ptr<App> app = std::move(opened).value();
    app->in_background = background;
    const Camera cam = app->view().camera();
    drag(*app, cross_stroke(index, cam, leg, 0.42));
    drag(*app, cross_stroke(index, cam, leg, 0.74));
    EXPECT_TRUE(app->session().state().chain()) << app->error();
    key(*app, viewer::keys::kTab);
    const auto& rig = *app->session().state().chain()->rig;
    ScreenStroke target;  // the leg swung back under the body
    const Vector2d root = *project_to_pixel(cam, rig.joints.front());
    for (int k = 0; k <= 20; ++k) target.push_back(root + Vector2d(-6.0 * k, 1.0 * k));
    drag(*app, target);
    EXPECT_FALSE(app->busy());  // (a deform that does not resolve runs at once)
    EXPECT_TRUE(app->session().state().deform.has_value()) << app->error();
    key(*app, 'R');
    if (background) {
      EXPECT_TRUE(app->busy());
      EXPECT_EQ(app->busy_with(), "resolving intersections");
      key(*app, 'Z', viewer::keys::kControl);  // held off: not undone
      while (app->busy()) app->tick(1.0 / 30);
    }
    EXPECT_FALSE(app->busy());
    EXPECT_TRUE(app->error().empty()) << app->error();
    EXPECT_TRUE(app->session().state().resolve.has_value());
    return app;
  };
  const auto now = posed(false), later = posed(true);
  const auto a = now->session().current_mesh(), b = later->session().current_mesh();
  for (auto v : a.vertices()) ASSERT_EQ(position(a, v), position(b, v)) << v.idx();
  EXPECT_EQ(now->session().state().resolve->passes, later->session().state().resolve->passes);
  TempDir tmp;
  now->save_session((tmp.path() / "now.json").string());
  later->save_session((tmp.path() / "later.json").string());
  std::ifstream x(tmp.path() / "now.json"), y(tmp.path() / "later.json");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(x), {}),
            std::string(std::istreambuf_iterator<char>(y), {}));
}

// A whole character in the viewer: each selection adds a chain; a click on a bone makes
// its chain the current one (C the next), a deform then poses that chain; the saved
// session holds the chain steps and replays to the same mesh.
TEST(ViewerApp, AClickOnABonePicksItsChainAndTheSessionKeepsIt) {
  TempDir tmp;
  auto opened = App::open({"", "creature", 8000}, 1024, 768);
  ASSERT_TRUE(opened.ok());
  App& app = **opened;
  app.out_dir = tmp.path().string();
  const Camera cam = app.view().camera();
  const auto shape = make_creature({8000});
  auto index = std::move(index_mesh(shape.mesh)).value();
  for (const char* limb : {"front_left_leg", "hind_left_leg"}) {
    const auto& leg = *shape.limb(limb);
    drag(app, cross_stroke(index, cam, leg, 0.42));
    drag(app, cross_stroke(index, cam, leg, 0.74));
    ASSERT_TRUE(app.error().empty()) << limb << ": " << app.error();
  }
  const auto& st = app.session().state();
  ASSERT_EQ(st.chains.size(), 2u);
  EXPECT_EQ(st.current, 1);
  // A click off every bone changes nothing; one on the front leg's bone picks chain 0.
  auto click = [&](const Vector2d& at) {
    InputEvent e;
    e.x = at.x();
    e.y = at.y();
    e.type = InputEvent::Type::kMouseDown;
    app.handle(e);
    e.type = InputEvent::Type::kMouseUp;
    app.handle(e);
  };
  click({5, 5});
  EXPECT_EQ(app.session().state().current, 1);
  const auto joints = app.session().chain_joints(app.session().state(), 0);
  const Vector2d on_bone = *project_to_pixel(cam, 0.5 * (joints[0] + joints[1]));
  EXPECT_EQ(app.chain_at(on_bone), 0);
  click(on_bone);
  EXPECT_EQ(app.session().state().current, 0) << app.error();
  // Tab: deform mode; the target poses chain 0.
  key(app, viewer::keys::kTab);
  const Vector2d root = *project_to_pixel(cam, joints.front());
  ScreenStroke target;
  for (int k = 0; k <= 20; ++k) target.push_back(root + Vector2d(2.0 * k, 3.0 * k));
  drag(app, target);
  ASSERT_TRUE(app.session().state().deform.has_value()) << app.error();
  EXPECT_EQ(app.session().state().deform->chain, 0);
  EXPECT_FALSE(app.session().state().chains[0].targets.empty());
  EXPECT_TRUE(app.session().state().chains[1].targets.empty());
  key(app, 'C');
  EXPECT_EQ(app.session().state().current, 1);
  const auto mesh = app.session().current_mesh();
  key(app, 'S', viewer::keys::kControl);
  ASSERT_TRUE(app.error().empty()) << app.error();
  std::ifstream in(tmp.path() / "session.json");
  const auto saved = nlohmann::json::parse(in);
  std::vector<int> chains;
  for (const auto& step : saved["steps"])
    if (step.contains("chain")) chains.push_back(step["chain"]);
  EXPECT_EQ(chains, (std::vector<int>{0, 1}));
  auto replayed = App::open_session((tmp.path() / "session.json").string(), 1024, 768);
  ASSERT_TRUE(replayed.ok()) << replayed.error().message;
  EXPECT_EQ((*replayed)->session().state().current, 1);
  const auto again = (*replayed)->session().current_mesh();
  double worst = 0;
  for (auto v : mesh.vertices())
    worst = std::max(worst, (position(mesh, v) - position(again, v)).norm());
  EXPECT_LT(worst, 1e-9);
}

// A selection that doubts itself says so under the status line: one stroke along two
// prongs of the star holds the third prong between its end cuts (README, "What it does
// now"), far from the skeleton. Undone, the warning goes with it.
TEST(ViewerApp, ADoubtfulSelectionShowsItsWarnings) {
  auto opened = App::open({"", "star", 20000}, 1024, 768);
  ASSERT_TRUE(opened.ok());
  App& app = **opened;
  const Camera cam = app.view().camera();
  const auto star = make_star({20000});
  const auto drawn = joined_limbs(to_tip(*star.limb("prong1")), to_tip(*star.limb("prong0")));
  AlongStroke o;
  o.from = 0.35;
  o.to = 2.85;
  o.seed = 8;
  key(app, 'O');
  ASSERT_TRUE(app.one_stroke());
  EXPECT_TRUE(app.warnings().empty());
  drag(app, along_stroke(cam, drawn, o));
  ASSERT_TRUE(app.error().empty()) << app.error();
  ASSERT_EQ(app.session().state().chains.size(), 1u);
  const auto& quality = app.session().state().chain()->selection->quality;
  EXPECT_GT(quality.far_fraction, 0.05);
  const auto warnings = app.warnings();
  ASSERT_FALSE(warnings.empty());
  EXPECT_TRUE(std::any_of(warnings.begin(), warnings.end(), [](const std::string& w) {
    return w.find("farther than 2 cut radii") != std::string::npos;
  }));
  key(app, 'Z', viewer::keys::kControl);
  EXPECT_TRUE(app.session().state().chains.empty());
  EXPECT_TRUE(app.warnings().empty());
}

// Files open by path (the panel's field) or by being dropped on the window: a mesh, a
// session (replayed into the app); one that cannot be opened is a message, and what was
// open stays.
TEST(ViewerApp, MeshesAndSessionsOpenByPathOrDrop) {
  TempDir tmp;
  auto opened = App::open({"", "creature", 8000}, 1024, 768);
  ASSERT_TRUE(opened.ok());
  App& app = **opened;
  app.out_dir = tmp.path().string();
  const std::size_t creature = app.session().mesh().n_vertices();
  key(app, 'M', viewer::keys::kControl);  // mesh.obj
  const auto shape = make_creature({8000});
  auto index = std::move(index_mesh(shape.mesh)).value();
  const auto& leg = *shape.limb("front_left_leg");
  drag(app, cross_stroke(index, app.view().camera(), leg, 0.42));
  drag(app, cross_stroke(index, app.view().camera(), leg, 0.74));
  ASSERT_TRUE(app.session().state().chain()) << app.error();
  const std::size_t roi = app.session().state().chain()->selection->roi.vertices.size();
  key(app, 'S', viewer::keys::kControl);  // session.json
  const auto cylinder = make_cylinder(0.25, 2, {2000});
  const std::string other = (tmp.path() / "cylinder.off").string();
  ASSERT_TRUE(save_mesh(cylinder.mesh, other).ok());

  app.open_file(other);
  EXPECT_TRUE(app.error().empty()) << app.error();
  EXPECT_EQ(app.session().mesh().n_vertices(), cylinder.mesh.n_vertices());
  EXPECT_FALSE(app.session().state().chain());
  InputEvent drop;
  drop.type = InputEvent::Type::kDrop;
  drop.path = (tmp.path() / "session.json").string();
  app.handle(drop);
  EXPECT_TRUE(app.error().empty()) << app.error();
  EXPECT_EQ(app.session().mesh().n_vertices(), creature);
  ASSERT_TRUE(app.session().state().chain());
  EXPECT_EQ(app.session().state().chain()->selection->roi.vertices.size(), roi);
  EXPECT_EQ(app.out_dir, tmp.path().string());  // kept
  drop.path = (tmp.path() / "mesh.obj").string();
  app.handle(drop);
  EXPECT_EQ(app.session().mesh().n_vertices(), creature);
  EXPECT_FALSE(app.session().state().chain());
  for (const std::string bad : {"absent.obj", "absent.json", "session.json.txt"}) {
    app.open_file((tmp.path() / bad).string());
    EXPECT_FALSE(app.error().empty()) << bad;
    EXPECT_EQ(app.session().mesh().n_vertices(), creature) << bad;
  }
}

// A first stroke with no point on the mesh is refused at once, not after the second (a
// helper's replay: "first stroke drawn" for a stroke in the empty corner); a refused
// selection leaves no stale status, and a new stroke clears an earlier refusal.
TEST(ViewerApp, AFirstStrokeOffTheMeshIsRefusedAtOnce) {
  auto opened = App::open({"", "creature", 8000}, 1024, 768);
  ASSERT_TRUE(opened.ok());
  App& app = **opened;
  const ScreenStroke corner{{5, 5}, {25, 6}, {45, 7}, {65, 8}};
  drag(app, corner);
  EXPECT_EQ(app.error().rfind("stroke_misses_mesh: first stroke", 0), 0u) << app.error();
  EXPECT_EQ(app.status().find("first stroke drawn"), std::string::npos) << app.status();
  const auto shape = make_creature({8000});
  auto index = std::move(index_mesh(shape.mesh)).value();
  const auto& leg = *shape.limb("front_left_leg");
  drag(app, cross_stroke(index, app.view().camera(), leg, 0.42));
  EXPECT_TRUE(app.error().empty()) << app.error();
  EXPECT_NE(app.status().find("first stroke drawn"), std::string::npos) << app.status();
  drag(app, cross_stroke(index, app.view().camera(), leg, 0.74));
  ASSERT_TRUE(app.session().state().chain()) << app.error();
  // Two strokes on one spot: refused, and the status asks for both again.
  drag(app, cross_stroke(index, app.view().camera(), leg, 0.5));
  drag(app, cross_stroke(index, app.view().camera(), leg, 0.5));
  EXPECT_FALSE(app.error().empty());
  EXPECT_EQ(app.status().find("first stroke drawn"), std::string::npos) << app.status();
}

// A screenshot never draws over one already in the folder: another app opened in the same
// window starts its count again (a helper's replay lost three pictures to a dropped file),
// and a window of an earlier run may have written there.
TEST(ViewerApp, AScreenshotTakesTheNextNumberWithNoFile) {
  TempDir tmp;
  auto opened = App::open({"", "creature", 2000}, 640, 480);
  ASSERT_TRUE(opened.ok());
  App& app = **opened;
  app.out_dir = tmp.path().string();
  std::vector<std::string> taken;
  app.on_screenshot = [&](const std::string& path) {
    taken.push_back(path);
    std::ofstream(path) << "png";
  };
  std::ofstream(tmp.path() / "screenshot-2.png") << "earlier";
  key(app, viewer::keys::kF12);
  key(app, viewer::keys::kF12);
  ASSERT_EQ(taken.size(), 2u);
  EXPECT_EQ(taken[0], (tmp.path() / "screenshot-1.png").string());
  EXPECT_EQ(taken[1], (tmp.path() / "screenshot-3.png").string());
  std::ifstream earlier(tmp.path() / "screenshot-2.png");
  std::string text;
  earlier >> text;
  EXPECT_EQ(text, "earlier");
}

// Beyond the seed (§6): the pen held near the silhouette turns the view about the limb, so
// each end of a two-stroke selection is drawn all round the creature's tail in one stroke.
// A quick stroke across the silhouette, or the turn switched off (T), turns nothing.
TEST(ViewerApp, HeldAtTheSilhouetteTheViewTurnsAndAStrokeGoesAllRound) {
  TempDir tmp;
  const auto shape = make_creature({20000});
  auto index = std::move(index_mesh(shape.mesh)).value();
  auto opened = App::open({"", "creature", 20000}, 1024, 768);
  ASSERT_TRUE(opened.ok());
  App& app = **opened;
  app.out_dir = tmp.path().string();
  const auto& tail = *shape.limb("tail");
  auto across_to_silhouette = [&](double s) {  // drawn at 2 pixels a frame, then held
    return paced(cross_stroke_to_silhouette(index, app.view().camera(), tail, s), 2);
  };
  const Vector3d from(0.1, 0.5, 1);
  app.view() = viewer::OrbitCamera::of(look_at(tail.point_at(0.6), from, 3.5));
  // Across at 4 pixels a frame: it passes the silhouette, but is never held there.
  const Camera still = app.view().camera();
  draw_in_frames(app, paced(cross_stroke(index, still, tail, 0.4), 4));
  EXPECT_EQ(app.view().camera().eye, still.eye);
  key(app, viewer::keys::kEscape);
  // Held: the view turns, the stroke goes round; both ends so.
  for (double s : {0.4, 0.8}) {
    app.view() = viewer::OrbitCamera::of(look_at(tail.point_at(s), from, 3.5));
    draw_in_frames(app, across_to_silhouette(s), 150);  // 5 s: 450° at 90°/s
  }
  ASSERT_TRUE(app.session().state().chain()) << app.error() << app.status();
  const auto& sel = *app.session().state().chain()->selection;
  EXPECT_LT(line_angle_deg(sel.planes.front().normal, tail.tangent_at(0.4)), 3);
  EXPECT_LT(line_angle_deg(sel.planes.back().normal, tail.tangent_at(0.8)), 3);
  for (std::size_t k = 0; k < 2; ++k) {  // all round: the points turn 360° about the axis
    const double at = k ? 0.8 : 0.4;
    const Vector3d t = tail.tangent_at(at), u = t.unitOrthogonal(), w = t.cross(u);
    const auto& stroke = sel.surface_strokes[k];
    double turned = 0, last = 0;
    for (std::size_t i = 0; i < stroke.size(); ++i) {
      const Vector3d d = stroke[i] - tail.point_at(at);
      const double a = std::atan2(d.dot(w), d.dot(u));
      if (i) turned += std::remainder(a - last, 2 * std::numbers::pi);
      last = a;
      EXPECT_NEAR(tail.distance_to_axis(stroke[i]), tail.radius_at(at), 0.15 * tail.radius_at(at));
    }
    EXPECT_GT(std::abs(turned) * 180 / std::numbers::pi, 360) << k;
  }
  // The saved session holds each stroke as its views and replays to the same skeleton.
  key(app, 'S', viewer::keys::kControl);
  ASSERT_TRUE(app.error().empty()) << app.error();
  std::ifstream in(tmp.path() / "session.json");
  const auto saved = nlohmann::json::parse(in);
  nlohmann::json select;
  for (const auto& step : saved["steps"])
    if (step.contains("select")) select = step["select"];
  ASSERT_EQ(select["strokes"].size(), 2u);
  EXPECT_GT(select["strokes"][0]["views"].size(), 50u);
  auto replayed = App::open_session((tmp.path() / "session.json").string(), 1024, 768);
  ASSERT_TRUE(replayed.ok()) << replayed.error().message;
  ASSERT_TRUE((*replayed)->session().state().chain());
  const auto& again = (*replayed)->session().state().chain()->selection->skeleton;
  ASSERT_EQ(again.size(), sel.skeleton.size());
  for (std::size_t i = 0; i < again.size(); ++i)
    EXPECT_LT((again[i] - sel.skeleton[i]).norm(), 1e-9);
  // Switched off, the same held stroke turns nothing.
  key(app, 'T');
  EXPECT_FALSE(app.auto_turn());
  app.view() = viewer::OrbitCamera::of(look_at(tail.point_at(0.4), from, 3.5));
  const Camera before = app.view().camera();
  draw_in_frames(app, across_to_silhouette(0.4), 60);
  EXPECT_EQ(app.view().camera().eye, before.eye);
}

// Where the pen's point on the section is lost from view (here: faces are never seen
// square enough), the turn stops at once and says so, and the view stays; the stroke is
// kept and the selection made from it.
TEST(ViewerApp, ATurnThatLosesThePenStopsAndSaysSo) {
  const auto shape = make_creature({20000});
  auto index = std::move(index_mesh(shape.mesh)).value();
  auto opened = App::open({"", "creature", 20000}, 1024, 768);
  ASSERT_TRUE(opened.ok());
  App& app = **opened;
  const auto& tail = *shape.limb("tail");
  app.turn_options.grazing = 1.01;  // no face is ever seen well enough to follow
  for (double s : {0.4, 0.8}) {
    app.view() = viewer::OrbitCamera::of(look_at(tail.point_at(s), Vector3d(0.1, 0.5, 1), 3.5));
    const Camera before = app.view().camera();
    draw_in_frames(app, paced(cross_stroke_to_silhouette(index, before, tail, s), 2), 60, [&] {
      EXPECT_NE(app.status().find("the turn stopped"), std::string::npos) << app.status();
      EXPECT_EQ(app.view().camera().eye, before.eye);  // never turned
    });
  }
  ASSERT_TRUE(app.session().state().chain()) << app.error();
  const auto& planes = app.session().state().chain()->selection->planes;
  EXPECT_LT(line_angle_deg(planes.front().normal, tail.tangent_at(0.4)), 3);
  EXPECT_LT(line_angle_deg(planes.back().normal, tail.tangent_at(0.8)), 3);
}

// The turn at the silhouette on the examples' real meshes: at either end, a stroke drawn
// over the visible part of the example's end cut and held there goes all round the limb
// (the dinosaur's leg from its hip, the elephant's past its trunk, the arm past the
// torso), and the end plane found from it is the example's.
TEST(ViewerApp, HeldAtTheSilhouetteOfRealLimbsTheStrokeGoesAllRound) {
  SKETCHBONE_REQUIRE_SHARED_DATA(data);
  for (const std::string example : {"dino_tail", "elephant_leg", "dino_leg", "human_arm"})
    for (const int end : {0, 1}) {  // 0: the first stroke is held, 1: the second
      SCOPED_TRACE(example + " end " + std::to_string(end));
      const std::string path = std::string(SKETCHBONE_EXAMPLES_DIR) + "/" + example + ".json";
      auto opened = App::open_session(path, 1024, 768);
      ASSERT_TRUE(opened.ok()) << opened.error().message;
      App& app = **opened;
      ASSERT_TRUE(app.session().state().chain());
      const auto plain = *app.session().state().chain()->selection;
      const auto& index = app.session().index();
      const Camera cam = app.view().camera();
      std::ifstream in(path);
      const auto saved = nlohmann::json::parse(in);
      ScreenStroke other;  // the example's stroke across the other end
      for (const auto& p : saved["steps"][0]["select"]["strokes"][1 - end])
        other.emplace_back(p[0].get<double>(), p[1].get<double>());
      const auto& cut = end ? plain.cuts.back() : plain.cuts.front();
      const Vector3d axis = end ? plain.planes.back().normal : plain.planes.front().normal;
      // Drawn over what is seen of the cut, up to the silhouette (not past it: a ray just
      // past meets the near side a little in front of the cut).
      const ScreenStroke held =
          paced(visible_stroke(index, cam, cut.polygon, 0.1 * index.mean_edge), 2);
      ASSERT_GT(held.size(), 5u);
      if (end) drag(app, other);
      draw_in_frames(app, held, 150, [&] {  // 5 s: 450° at 90°/s
        EXPECT_EQ(app.status().find("the turn stopped"), std::string::npos) << app.status();
      });
      EXPECT_TRUE(app.error().empty()) << app.error();
      app.view() = viewer::OrbitCamera::of(cam);
      if (!end) drag(app, other);
      ASSERT_TRUE(app.error().empty()) << app.error();
      ASSERT_TRUE(app.session().state().chain());
      const auto& sel = *app.session().state().chain()->selection;
      ASSERT_EQ(sel.surface_strokes.size(), 2u);
      ASSERT_GT(sel.surface_strokes[end].size(), plain.surface_strokes[end].size());  // a new one
      // How far round the example's end cut the surface stroke goes, about its centroid.
      const Vector3d u = axis.unitOrthogonal(), w = axis.cross(u);
      const auto& stroke = sel.surface_strokes[end];
      double turned = 0, last = 0;
      for (std::size_t i = 0; i < stroke.size(); ++i) {
        const Vector3d d = stroke[i] - cut.centroid;
        const double a = std::atan2(d.dot(w), d.dot(u));
        if (i) turned += std::remainder(a - last, 2 * std::numbers::pi);
        last = a;
      }
      turned = std::abs(turned) * 180 / std::numbers::pi;
      const double plane_deg =
          line_angle_deg(end ? sel.planes.back().normal : sel.planes.front().normal, axis);
      std::printf("%s, end %d: %.0f° round, end plane %.1f° off\n", example.c_str(), end, turned,
                  plane_deg);
      EXPECT_GT(turned, 360);
      EXPECT_LT(plane_deg, 3);
    }
}

}  // namespace
}  // namespace sketchbone::testing
