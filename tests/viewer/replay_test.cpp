// The real viewer under Xvfb with Mesa's software OpenGL, driven by recorded input events
// (issue 6): a two-stroke selection, the next interpretation, a deform from one view, a
// turn, a deform from another, undo, a screenshot, the session and the mesh saved. The
// screenshot shows the mesh with green cuts and a blue skeleton; the saved session,
// replayed by `sketchbone run`, gives the same mesh.

#include <stb_image.h>
#include <sys/wait.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "session/session.h"
#include "support/fixtures.h"
#include "viewer/app.h"

namespace sketchbone::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using viewer::InputEvent;

// Under AddressSanitizer the viewer runs without leak detection: Mesa's GLX driver leaves
// two 56-byte blocks and is unloaded before LeakSanitizer looks, so the report names no
// module and no suppression can match it (seen in CI; the EGL path, where the renderer and
// the app are leak-checked in viewer_tests, does not leak).
const std::string kViewerEnvironment = kSanitized ? "ASAN_OPTIONS=detect_leaks=0 " : "";

// A stroke as the mouse draws it: down, moves, up, in one frame.
void drag(std::vector<InputEvent>& events, const ScreenStroke& stroke, int frame) {
  for (std::size_t i = 0; i < stroke.size(); ++i) {
    InputEvent e;
    e.type = i == 0                   ? InputEvent::Type::kMouseDown
             : i + 1 == stroke.size() ? InputEvent::Type::kMouseUp
                                      : InputEvent::Type::kMouseMove;
    e.x = stroke[i].x();
    e.y = stroke[i].y();
    e.frame = frame;
    events.push_back(e);
  }
}

void key(std::vector<InputEvent>& events, int k, int mods, int frame) {
  InputEvent e;
  e.type = InputEvent::Type::kKey;
  e.key = k;
  e.mods = mods;
  e.frame = frame;
  events.push_back(e);
}

// The rest skeleton's pixels turned by `deg` about the root's pixel: a target stroke.
ScreenStroke turned(const skeleton::Rig& rig, const Camera& cam, double deg) {
  const Vector2d root = *project_to_pixel(cam, rig.joints.front());
  const Eigen::Rotation2Dd r(deg * std::numbers::pi / 180);
  ScreenStroke s;
  for (int b = 0; b < rig.bones(); ++b)
    for (int k = 0; k <= 10; ++k)
      s.push_back(root +
                  r * (*project_to_pixel(
                           cam, rig.joints[b] + k / 10.0 * (rig.joints[b + 1] - rig.joints[b])) -
                       root));
  return s;
}

std::vector<Vector3d> obj_vertices(const fs::path& path) {
  std::ifstream in(path);
  std::vector<Vector3d> v;
  std::string tag;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ss(line);
    if (ss >> tag && tag == "v") {
      Vector3d p;
      ss >> p.x() >> p.y() >> p.z();
      v.push_back(p);
    }
  }
  return v;
}

// Runs the viewer on the creature under Xvfb with a replay; its output goes to `out`, what
// it printed to out/stdout.txt and out/stderr.txt.
void run_viewer(const std::string& replay, const std::string& out, int faces, int w, int h,
                bool errors_expected = false) {
  fs::create_directories(out);
  const std::string cmd = kViewerEnvironment + "xvfb-run -a -s '-screen 0 1280x1024x24' " +
                          std::string(SKETCHBONE_BINARY) + " view --builtin creature --faces " +
                          std::to_string(faces) + " --size " + std::to_string(w) + " " +
                          std::to_string(h) + " --hidden --replay '" + replay + "' --out '" + out +
                          "' >'" + out + "/stdout.txt' 2>'" + out + "/stderr.txt'";
  const int status = std::system(cmd.c_str());
  std::ifstream err(out + "/stderr.txt");
  const std::string errors((std::istreambuf_iterator<char>(err)), {});
  ASSERT_EQ(WEXITSTATUS(status), 0) << cmd << "\n" << errors;
  if (!errors_expected) {
    EXPECT_EQ(errors.find("last error"), std::string::npos) << errors;
  }
}

// The viewer's first view of a shape.
viewer::OrbitCamera first_view(const Shape& shape, int w, int h) {
  Eigen::AlignedBox3d box;
  for (auto v : shape.mesh.vertices()) box.extend(position(shape.mesh, v));
  return viewer::OrbitCamera::framing(box, w, h);
}

std::string text_of(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(Viewer, AReplayedSketchingSessionUnderXvfb) {
  TempDir tmp;
  const int w = 1024, h = 768, faces = 20000;
  // The viewer's first view of the creature, and the front leg's strokes seen through it.
  const auto shape = make_creature({faces});
  viewer::OrbitCamera view = first_view(shape, w, h);
  const Camera first = view.camera();
  auto index = std::move(index_mesh(shape.mesh)).value();
  const auto& leg = *shape.limb("front_left_leg");
  const ScreenStroke a = cross_stroke(index, first, leg, 0.42);
  const ScreenStroke b = cross_stroke(index, first, leg, 0.74);
  ASSERT_GT(a.size(), 3u);
  ASSERT_GT(b.size(), 3u);
  // The same selection through the library, for the rig the targets are drawn from.
  auto session = std::move(session::Session::open({"", "creature", faces})).value();
  ASSERT_TRUE(session->set_camera(first).ok());
  session::SelectRequest req;
  req.strokes = {a, b};
  ASSERT_TRUE(session->select(req).ok());
  const auto rig = session->state().chain()->rig;
  view.standard_view(3);
  const Camera side = view.camera();

  std::vector<InputEvent> events;
  int frame = 2;
  drag(events, a, frame++);
  drag(events, b, frame++);
  key(events, 'N', 0, frame++);                    // the next interpretation
  key(events, viewer::keys::kTab, 0, frame++);     // deform mode
  drag(events, turned(*rig, first, 30), frame++);  // from the first view
  key(events, '3', 0, frame++);                    // turn: the view from the right
  drag(events, turned(*rig, side, -20), frame++);  // from there
  drag(events, turned(*rig, side, -35), frame++);  // and again, then undone
  key(events, 'Z', viewer::keys::kControl, frame++);
  key(events, '0', 0, frame++);  // back to the first view for the picture
  key(events, viewer::keys::kF12, 0, frame++);
  key(events, 'S', viewer::keys::kControl, frame++);
  key(events, 'M', viewer::keys::kControl, frame++);
  InputEvent quit;
  quit.type = InputEvent::Type::kQuit;
  quit.frame = frame + 1;
  events.push_back(quit);
  const auto replay = tmp.write("events.json", viewer::events_json(events).dump());

  const std::string out = (tmp.path() / "out").string();
  run_viewer(replay, out, faces, w, h);
  if (::testing::Test::HasFatalFailure()) return;

  // The screenshot: the mesh with green cuts and a blue skeleton.
  int iw = 0, ih = 0, ic = 0;
  unsigned char* px = stbi_load((out + "/screenshot-1.png").c_str(), &iw, &ih, &ic, 3);
  ASSERT_NE(px, nullptr);
  ASSERT_EQ(iw, w);
  ASSERT_EQ(ih, h);
  auto count = [&](const viewer::Rgb& c, int tol) {
    int n = 0;
    for (int i = 0; i < iw * ih; ++i) {
      bool same = true;
      for (int k = 0; k < 3; ++k)
        same = same && std::abs(px[3 * i + k] - static_cast<int>(c[k] * 255)) <= tol;
      n += same;
    }
    return n;
  };
  const int green = count(viewer::colours::kCut, 40), blue = count(viewer::colours::kSkeleton, 40);
  const int drawn = iw * ih - count(viewer::colours::kBackground, 6);
  std::printf("screenshot: %d green, %d blue, %d drawn pixels\n", green, blue, drawn);
  EXPECT_GT(green, 300);
  EXPECT_GT(blue, 100);
  EXPECT_GT(drawn, 40000);  // the creature and the panel, not a blank window
  stbi_image_free(px);
  if (const char* keep = std::getenv("SKETCHBONE_KEEP_SCREENSHOTS"))  // for the README
    fs::copy_file(out + "/screenshot-1.png", fs::path(keep) / "viewer_replay.png",
                  fs::copy_options::overwrite_existing);

  // The saved session: one selection, the interpretation, two deforms and an undo (and the
  // cameras between them); replayed, the same mesh.
  std::ifstream in(out + "/session.json");
  json saved = json::parse(in);
  std::vector<std::string> kinds;
  for (const auto& s : saved["steps"]) kinds.push_back(s.begin().key());
  const std::vector<std::string> expected = {"select", "interpretation", "deform", "camera",
                                             "deform", "deform",         "undo"};
  EXPECT_EQ(kinds, expected);
  saved["steps"].push_back({{"save_mesh", "replayed.obj"}});
  const auto session_path = tmp.write("saved.json", saved.dump());
  const std::string run = std::string(SKETCHBONE_BINARY) + " run '" + session_path + "' --out '" +
                          out + "/replay' --quiet";
  ASSERT_EQ(std::system(run.c_str()), 0) << run;
  const auto viewed = obj_vertices(out + "/mesh.obj");
  const auto replayed = obj_vertices(out + "/replay/replayed.obj");
  ASSERT_EQ(viewed.size(), replayed.size());
  ASSERT_EQ(viewed.size(), shape.mesh.n_vertices());
  double worst = 0;
  for (std::size_t i = 0; i < viewed.size(); ++i)
    worst = std::max(worst, (viewed[i] - replayed[i]).norm());
  EXPECT_LT(worst, 1e-6);
  // And it was deformed: the leg moved.
  double moved = 0;
  for (std::size_t i = 0; i < viewed.size(); ++i)
    moved = std::max(moved,
                     (viewed[i] - position(shape.mesh, VertexHandle(static_cast<int>(i)))).norm());
  EXPECT_GT(moved, 0.05);
}

// The turn at the silhouette in the real window: the first end drawn across the tail and
// held near its silhouette while the view turns (the window ticks the app every frame),
// the view framed again (F), the second end drawn across as usual. The saved session
// holds the first stroke as its views; `sketchbone run` selects from it what the viewer did.
TEST(Viewer, AStrokeHeldAtTheSilhouetteGoesRoundUnderXvfb) {
  TempDir tmp;
  const int w = 1024, h = 768, faces = 20000;
  const auto shape = make_creature({faces});
  const Camera first = first_view(shape, w, h).camera();
  auto index = std::move(index_mesh(shape.mesh)).value();
  const auto& tail = *shape.limb("tail");
  // Across the tail's front, a sample a frame, to where its surface is 80° from the eye.
  const ScreenStroke across = cross_stroke_to_silhouette(index, first, tail, 0.4);
  ScreenStroke pen{across.front()};  // about 2.5 pixels a frame
  for (const auto& p : across)
    if ((p - pen.back()).norm() >= 2.5 || &p == &across.back()) pen.push_back(p);
  ASSERT_GT(pen.size(), 5u);
  std::vector<InputEvent> events;
  int frame = 2;
  for (std::size_t i = 0; i < pen.size(); ++i) {
    InputEvent e;
    e.type = i == 0 ? InputEvent::Type::kMouseDown : InputEvent::Type::kMouseMove;
    e.x = pen[i].x();
    e.y = pen[i].y();
    e.frame = frame++;
    events.push_back(e);
  }
  InputEvent up = events.back();
  up.type = InputEvent::Type::kMouseUp;
  key(events, viewer::keys::kF12, 0, frame + 40);  // mid-turn: what is in front clipped away
  up.frame = frame += 150;                         // held for 5 s of replay frames: 450° at 90°/s
  events.push_back(up);
  key(events, 'F', 0, ++frame);
  drag(events, cross_stroke(index, first, tail, 0.8), ++frame);
  key(events, '9', 0, ++frame);  // from behind, for the picture (the panel hides the tail)
  key(events, viewer::keys::kF12, 0, ++frame);
  key(events, 'S', viewer::keys::kControl, ++frame);
  InputEvent quit;
  quit.type = InputEvent::Type::kQuit;
  quit.frame = frame + 2;
  events.push_back(quit);
  const std::string out = (tmp.path() / "out").string();
  run_viewer(tmp.write("events.json", viewer::events_json(events).dump()), out, faces, w, h);
  if (::testing::Test::HasFatalFailure()) return;
  if (const char* keep = std::getenv("SKETCHBONE_KEEP_SCREENSHOTS")) {  // for the README
    fs::copy_file(out + "/screenshot-1.png", fs::path(keep) / "viewer_turning.png",
                  fs::copy_options::overwrite_existing);
    fs::copy_file(out + "/screenshot-2.png", fs::path(keep) / "viewer_turned_cut.png",
                  fs::copy_options::overwrite_existing);
  }
  EXPECT_TRUE(fs::exists(out + "/screenshot-2.png"));

  std::ifstream in(out + "/session.json");
  json saved = json::parse(in);
  json select;
  for (const auto& s : saved["steps"])
    if (s.contains("select")) select = s["select"];
  ASSERT_EQ(select["strokes"].size(), 2u) << saved.dump().substr(0, 400);
  EXPECT_GT(select["strokes"][0]["views"].size(), 100u);  // the first went round
  EXPECT_TRUE(select["strokes"][1].is_array());           // the second, through one view
  const std::string run = std::string(SKETCHBONE_BINARY) + " run '" + out +
                          "/session.json' --out '" + out + "/replay' --quiet";
  ASSERT_EQ(std::system(run.c_str()), 0) << run;
  std::ifstream rin(out + "/replay/report.json");
  const json report = json::parse(rin);
  json selection_report;
  for (const auto& s : report["steps"])
    if (s["kind"] == "select") selection_report = s["selection"];
  ASSERT_FALSE(selection_report.is_null());
  // The first end cut is the tail's cross-section there; the stroke went all round it.
  const auto& normal = selection_report["planes"][0]["normal"];
  EXPECT_LT(line_angle_deg(Vector3d(normal[0], normal[1], normal[2]), tail.tangent_at(0.4)), 3);
  const Vector3d t = tail.tangent_at(0.4), u = t.unitOrthogonal(), v = t.cross(u);
  double turned = 0, last = 0;
  bool started = false;
  for (const auto& p : selection_report["surface_strokes"][0]) {
    const Vector3d d = Vector3d(p[0], p[1], p[2]) - tail.point_at(0.4);
    const double a = std::atan2(d.dot(v), d.dot(u));
    if (started) turned += std::remainder(a - last, 2 * std::numbers::pi);
    started = true;
    last = a;
  }
  EXPECT_GT(std::abs(turned) * 180 / std::numbers::pi, 360);
}

// Files dropped on the window open on the loader's thread while the window goes on (the
// replay waits for them): a mesh that cannot be read is a message and the creature stays;
// a cylinder then replaces it.
TEST(Viewer, ADroppedMeshOpensWhileTheWindowGoesOn) {
  TempDir tmp;
  const auto cylinder = make_cylinder(0.25, 2, {60000});
  const std::string mesh = (tmp.path() / "cylinder.off").string();
  ASSERT_TRUE(save_mesh(cylinder.mesh, mesh).ok());
  std::vector<InputEvent> events;
  InputEvent drop;
  drop.type = InputEvent::Type::kDrop;
  drop.path = (tmp.path() / "absent.obj").string();
  drop.frame = 2;
  events.push_back(drop);
  drop.path = mesh;
  drop.frame = 4;
  events.push_back(drop);
  key(events, viewer::keys::kF12, 0, 5);
  InputEvent quit;
  quit.type = InputEvent::Type::kQuit;
  quit.frame = 7;
  events.push_back(quit);
  const std::string out = (tmp.path() / "out").string();
  run_viewer(tmp.write("events.json", viewer::events_json(events).dump()), out, 20000, 640, 480,
             true);
  if (::testing::Test::HasFatalFailure()) return;
  const std::string printed = text_of(out + "/stdout.txt");
  const std::string faces = std::to_string(cylinder.mesh.n_faces()) + " faces";
  EXPECT_NE(printed.find(faces), std::string::npos) << printed;
  EXPECT_EQ(text_of(out + "/stderr.txt").find("last error"), std::string::npos);  // cleared
  int iw = 0, ih = 0, ic = 0;
  unsigned char* px = stbi_load((out + "/screenshot-1.png").c_str(), &iw, &ih, &ic, 3);
  ASSERT_NE(px, nullptr) << text_of(out + "/stderr.txt");
  stbi_image_free(px);
}

}  // namespace
}  // namespace sketchbone::testing
