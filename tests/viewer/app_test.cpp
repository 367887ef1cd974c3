// The viewer's input layer without a window: events drive selections, interpretations,
// deformations and undo; bad input becomes a message, never a crash; a saved session
// opened again gives the same mesh.

#include "viewer/app.h"

#include "support/fixtures.h"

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
  const auto shape = selection::make_creature({8000});
  auto opened = App::open({"", "creature", 8000}, 1024, 768);
  ASSERT_TRUE(opened.ok());
  App& app = **opened;
  app.out_dir = tmp.path().string();
  const Camera cam = app.view().camera();
  auto index = std::move(selection::index_mesh(shape.mesh)).value();
  const auto& leg = *shape.limb("front_left_leg");
  // A stroke off the mesh: a message, nothing selected.
  drag(app, {{5, 5}, {40, 8}});
  drag(app, {{5, 60}, {40, 62}});
  EXPECT_FALSE(app.error().empty());
  EXPECT_FALSE(app.session().state().selection);
  // Two strokes across the leg: selected.
  drag(app, cross_stroke(index, cam, leg, 0.42));
  EXPECT_FALSE(app.session().state().selection);  // waits for the second
  drag(app, cross_stroke(index, cam, leg, 0.74));
  ASSERT_TRUE(app.session().state().selection) << app.error();
  EXPECT_TRUE(app.error().empty()) << app.error();
  key(app, 'N');
  key(app, viewer::keys::kTab);
  const auto& rig = *app.session().state().rig;
  ScreenStroke target;
  const Vector2d root = *selection::project_to_pixel(cam, rig.joints.front());
  for (int k = 0; k <= 20; ++k) target.push_back(root + Vector2d(2.0 * k, 3.0 * k));
  drag(app, target);
  ASSERT_TRUE(app.session().state().deform.has_value()) << app.error();
  key(app, '3');  // another view, another target, then undone
  drag(app, target);
  key(app, 'Z', viewer::keys::kControl);
  const auto mesh = app.session().current_mesh();
  key(app, 'S', viewer::keys::kControl);
  ASSERT_TRUE(app.error().empty()) << app.error();
  auto replayed = App::open_session((tmp.path() / "session.json").string(), 1024, 768);
  ASSERT_TRUE(replayed.ok()) << replayed.error().message;
  const auto again = (*replayed)->session().current_mesh();
  double worst = 0;
  for (auto v : mesh.vertices())
    worst = std::max(worst, (selection::position(mesh, v) - selection::position(again, v)).norm());
  EXPECT_LT(worst, 1e-9);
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
  for (int i = 0; i < 6; ++i) key(app, 'Z', viewer::keys::kControl);
  EXPECT_NE(app.error().find("nothing_to_undo"), std::string::npos);
}

}  // namespace
}  // namespace sketchbone::testing
