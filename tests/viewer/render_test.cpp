// Headless pictures (issue 6): the render step draws the session's current view with the
// window's renderer into a PNG, with no display. Checked by pixels: the mesh is there, the
// cuts are green where they project, the skeleton's joints blue where they project, the
// target red, the background where nothing is.

#include <stb_image.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <tuple>

#include "session/run.h"
#include "support/demo.h"
#include "support/fixtures.h"
#include "support/poses.h"
#include "viewer/offscreen.h"

namespace sketchbone::testing {
namespace {

using viewer::Image;
using viewer::Rgb;

bool near_colour(const Image& im, int x, int y, const Rgb& c, int tol = 60) {
  if (x < 0 || y < 0 || x >= im.width || y >= im.height) return false;
  const auto* p = &im.rgb[3 * (static_cast<std::size_t>(y) * im.width + x)];
  for (int k = 0; k < 3; ++k)
    if (std::abs(p[k] - static_cast<int>(c[k] * 255)) > tol) return false;
  return true;
}

// Whether a pixel of colour c lies within r pixels of (x, y).
bool colour_within(const Image& im, const Vector2d& at, const Rgb& c, int r) {
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if (near_colour(im, static_cast<int>(at.x()) + dx, static_cast<int>(at.y()) + dy, c))
        return true;
  return false;
}

int count_colour(const Image& im, const Rgb& c, int tol = 60) {
  int n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) n += near_colour(im, x, y, c, tol);
  return n;
}

// The demo: the creature's front leg selected with two strokes (three bones), bound
// without the band behind its root cut (so that a leg swung under the belly reaches into
// it, tests/deform/resolve_test.cpp).
std::unique_ptr<session::Session> demo(Camera& cam) {
  cam = demo_camera();
  auto s = std::move(session::Session::open({"", "creature", 20000})).value();
  EXPECT_TRUE(s->set_camera(cam).ok());
  session::SelectRequest req;
  req.strokes = demo_strokes();
  req.bones = 3;
  req.root_band = 0;
  const auto ok = s->select(req);
  EXPECT_TRUE(ok.ok()) << ok.error().message;
  return s;
}

class Render : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto made = viewer::Offscreen::create();
    ASSERT_TRUE(made.ok()) << made.error().message;
    offscreen_ = std::move(made).value().release();
  }
  static void TearDownTestSuite() { delete offscreen_; }
  static viewer::Offscreen* offscreen_;
};
viewer::Offscreen* Render::offscreen_ = nullptr;

TEST_F(Render, TheSelectionIsDrawnWhereItProjects) {
  Camera cam;
  auto session = demo(cam);
  const auto image = offscreen_->draw(viewer::build_scene(*session), cam);
  ASSERT_TRUE(image.ok()) << image.error().message;
  ASSERT_EQ(image->width, cam.width);
  ASSERT_EQ(image->height, cam.height);
  const int all = cam.width * cam.height;
  const int background = count_colour(*image, viewer::colours::kBackground, 3);
  EXPECT_GT(background, all / 3);       // not filled
  EXPECT_LT(background, all * 9 / 10);  // not blank: the creature is there
  const auto& sel = *session->state().chain()->selection;
  // Every joint is a blue dot where it projects (the skeleton is drawn over the mesh).
  for (const auto& j : session->state().chain()->joints.positions)
    EXPECT_TRUE(colour_within(*image, *project_to_pixel(cam, j), viewer::colours::kSkeleton, 2));
  // The cuts: green on the side facing the camera, near most of their visible points.
  int near = 0, seen = 0;
  for (const auto& c : sel.cuts)
    for (std::size_t i = 0; i < c.polygon.size(); ++i) {
      if (c.point_normals[i].dot(cam.eye - c.polygon[i]) <= 0) continue;  // the far side
      ++seen;
      near += colour_within(*image, *project_to_pixel(cam, c.polygon[i]), viewer::colours::kCut, 2);
    }
  ASSERT_GT(seen, 100);
  EXPECT_GT(near, seen * 8 / 10);
  // Nothing green or blue far from the leg.
  Eigen::AlignedBox2d leg;
  for (const auto& c : sel.cuts)
    for (const auto& p : c.polygon) leg.extend(*project_to_pixel(cam, p));
  leg.extend(leg.min() - Vector2d(8, 8));
  leg.extend(leg.max() + Vector2d(8, 8));
  int stray = 0;
  for (int y = 0; y < image->height; ++y)
    for (int x = 0; x < image->width; ++x)
      if (!leg.contains(Vector2d(x, y)) &&
          (near_colour(*image, x, y, viewer::colours::kCut, 40) ||
           near_colour(*image, x, y, viewer::colours::kSkeleton, 40)))
        ++stray;
  EXPECT_EQ(stray, 0);
}

TEST_F(Render, ADeformedLimbShowsItsTargetAndPosedSkeleton) {
  Camera cam;
  auto session = demo(cam);
  const auto& rig = *session->state().chain()->rig;
  // A target: the rest skeleton turned 40° about the root's pixel.
  const auto root = *project_to_pixel(cam, rig.joints.front());
  const Eigen::Rotation2Dd turn(40 * std::numbers::pi / 180);
  ScreenStroke target;
  for (int b = 0; b < rig.bones(); ++b)
    for (int k = 0; k < 10; ++k)
      target.push_back(
          root + turn * (*project_to_pixel(
                             cam, rig.joints[b] + k / 10.0 * (rig.joints[b + 1] - rig.joints[b])) -
                         root));
  ASSERT_TRUE(session->deform(target).ok());
  const auto image = offscreen_->draw(viewer::build_scene(*session), cam);
  ASSERT_TRUE(image.ok());
  const auto joints = deform::posed_joints(rig, session->state().chain()->pose);
  for (const auto& j : joints)
    EXPECT_TRUE(colour_within(*image, *project_to_pixel(cam, j), viewer::colours::kSkeleton, 2));
  EXPECT_GT(count_colour(*image, viewer::colours::kStroke, 40), 50);  // the target, in red
}

// A cube as OBJ: its faces outward, turned inward, or with its +z face missing (a hole).
std::string cube_obj(bool inward, bool hole) {
  std::string obj;
  for (int i = 0; i < 8; ++i)
    obj += "v " + std::to_string(i & 1) + " " + std::to_string((i >> 1) & 1) + " " +
           std::to_string((i >> 2) & 1) + "\n";
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};  // outward, 0-based
  for (int q = 0; q < 6; ++q) {
    if (hole && q == 1) continue;
    int a = quads[q][0] + 1, b = quads[q][1] + 1, c = quads[q][2] + 1, d = quads[q][3] + 1;
    if (inward) std::swap(b, d);
    obj += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + "\n";
    obj += "f " + std::to_string(a) + " " + std::to_string(c) + " " + std::to_string(d) + "\n";
  }
  return obj;
}

// Back faces are skipped only where none can be seen: a closed mesh facing outward. A mesh
// turned inside out, or with a hole, is drawn whole: through the hole, facing the camera,
// its inside shows (culled, the background would).
// The faces of the self-intersections a pose made are drawn red: those the session's state
// keeps, none after the resolution. Seen where
// the leg presses into it, along their mean normal (strokes are red too: not drawn).
TEST_F(Render, TheFacesOfNewSelfIntersectionsAreRed) {
  Camera cam;
  auto session = demo(cam);
  const auto& rig = *session->state().chain()->rig;
  ASSERT_TRUE(session->deform(target_of(rig, bend({-75, -20, -20}, Vector3d::UnitZ()), cam)).ok());
  // Looking at the faces the state keeps, along their mean normal.
  ASSERT_TRUE(session->state().intersecting_faces && session->state().positions);
  Vector3d centre = Vector3d::Zero(), normal = Vector3d::Zero();
  for (int f : *session->state().intersecting_faces) {
    std::array<Vector3d, 3> c;
    int k = 0;
    for (auto v : session->mesh().fv_range(FaceHandle(f))) c[k++] = (*session->state().positions)[v.idx()];
    centre += (c[0] + c[1] + c[2]) / 3;
    normal += (c[1] - c[0]).cross(c[2] - c[0]).normalized();
  }
  centre /= static_cast<double>(session->state().intersecting_faces->size());
  const Camera below = look_at(centre, normal.normalized(), 0.8);
  auto red = [&] {
    viewer::SceneOptions no_strokes;
    no_strokes.strokes = false;
    const auto scene = viewer::build_scene(*session, no_strokes);
    const auto image = offscreen_->draw(scene, below);
    EXPECT_TRUE(image.ok());
    int pixels = 0;  // red, however lit: red well above green and blue
    for (std::size_t i = 0; image.ok() && i < image->rgb.size(); i += 3)
      pixels += image->rgb[i] > 90 && image->rgb[i] > 3 * std::max(image->rgb[i + 1], image->rgb[i + 2]);
    return std::pair(scene.intersecting_faces, pixels);
  };
  const auto [faces, pixels] = red();
  ASSERT_TRUE(session->state().intersecting_faces);
  EXPECT_EQ(faces, static_cast<int>(session->state().intersecting_faces->size()));
  EXPECT_GT(faces, 0);
  EXPECT_GT(pixels, 20);
  ASSERT_TRUE(session->resolve_intersections().ok());
  ASSERT_TRUE(session->state().resolve->resolved);
  EXPECT_EQ(red(), std::pair(0, 0));
  ASSERT_TRUE(session->undo().ok());  // the unresolved pose again
  EXPECT_EQ(red(), std::pair(faces, pixels));
}

TEST_F(Render, OnlyClosedOutwardMeshesSkipTheirBackFaces) {
  TempDir tmp;
  Camera cam = look_at(Vector3d(0.5, 0.5, 0.5), Vector3d(0.6, 0.5, 1), 3.5);
  cam.width = 200;
  cam.height = 150;
  std::map<std::string, int> covered;
  for (const auto& [name, inward, hole, cull] :
       {std::tuple{"outward", false, false, true}, std::tuple{"inward", true, false, false},
        std::tuple{"open", false, true, false}}) {
    auto session = session::Session::open(
        {tmp.write(std::string(name) + ".obj", cube_obj(inward, hole)), "", 0});
    ASSERT_TRUE(session.ok()) << session.error().message;
    const auto scene = viewer::build_scene(**session);
    EXPECT_EQ(scene.cull_back_faces, cull) << name;
    const auto image = offscreen_->draw(scene, cam);
    ASSERT_TRUE(image.ok()) << image.error().message;
    covered[name] = cam.width * cam.height - count_colour(*image, viewer::colours::kBackground, 3);
  }
  EXPECT_GT(covered["outward"], 2000);
  EXPECT_NEAR(covered["open"], covered["outward"], covered["outward"] / 50);
}

// A session file on a small creature seen at 320 x 240, with these steps.
nlohmann::json small_session(int faces, nlohmann::json steps) {
  return {{"format", "sketchbone-session/1"},
          {"mesh", {{"builtin", "creature"}, {"faces", faces}}},
          {"camera",
           {{"eye", {2.0, 1.3, 4.2}},
            {"target", {0.3, 0.9, 0}},
            {"up", {0, 1, 0}},
            {"fov_y_deg", 40},
            {"width", 320},
            {"height", 240}}},
          {"steps", std::move(steps)}};
}

// `run`'s hooks drawing pictures as the program does.
session::RunHooks picture_hooks(viewer::SessionPictures& pictures) {
  session::RunHooks hooks;
  hooks.render = [&pictures](const session::Session& at, const std::string& png) {
    return pictures.render(at, png);
  };
  return hooks;
}

TEST_F(Render, TheRenderStepWritesAPngOrNothing) {
  TempDir tmp;
  Camera cam;
  auto session = demo(cam);
  nlohmann::json s = small_session(8000, {{{"render", "view.png"}}});
  const auto path = tmp.write("s.json", s.dump());
  viewer::SessionPictures pictures;
  session::RunHooks hooks = picture_hooks(pictures);
  hooks.final_render = "last.png";
  const auto out = (tmp.path() / "out").string();
  auto outcome = session::run_session_file(path, out, hooks);
  ASSERT_EQ(outcome.exit_code, 0) << outcome.report_json.substr(0, 800);
  for (const char* name : {"view.png", "last.png"}) {
    int w = 0, h = 0, c = 0;
    unsigned char* px = stbi_load((tmp.path() / "out" / name).c_str(), &w, &h, &c, 3);
    ASSERT_NE(px, nullptr) << name;
    EXPECT_EQ(w, 320);
    EXPECT_EQ(h, 240);
    stbi_image_free(px);
  }
  const auto report = nlohmann::json::parse(outcome.report_json);
  EXPECT_EQ(report["steps"][0]["file"], "view.png");
  EXPECT_EQ(report["render"]["ok"], true);
  // Not a PNG name: refused before anything runs; without a renderer: unsupported_step.
  s["steps"] = {{{"render", "view.jpg"}}};
  outcome = session::run_session_file(tmp.write("s2.json", s.dump()), out, hooks);
  EXPECT_EQ(outcome.exit_code, 1);
  s["steps"] = {{{"render", "again.png"}}};
  outcome = session::run_session_file(tmp.write("s3.json", s.dump()), out);
  EXPECT_EQ(outcome.exit_code, 2);
  EXPECT_EQ(nlohmann::json::parse(outcome.report_json)["error"]["code"], "unsupported_step");
  EXPECT_FALSE(std::filesystem::exists(tmp.path() / "out" / "again.png"));
}

// run --render when a step fails: the state before it with the failing step's strokes on
// it (here a selection whose second stroke lies off the mesh), and the report says so.
TEST_F(Render, AFailedRunDrawsTheStateBeforeTheStepWithItsStrokes) {
  TempDir tmp;
  const nlohmann::json off_mesh = {{5, 5}, {60, 8}, {120, 10}};
  const nlohmann::json across = {{150, 120}, {160, 122}, {170, 121}};
  const nlohmann::json s =
      small_session(2000, {{{"select", {{"strokes", {across, off_mesh}}}}}});
  viewer::SessionPictures pictures;
  session::RunHooks hooks = picture_hooks(pictures);
  hooks.render_failed = [&pictures](const session::Session& at, const std::string& png,
                                    const std::vector<std::vector<Vector2d>>& strokes) {
    return pictures.render(at, png, strokes);
  };
  hooks.final_render = "last.png";
  const auto outcome =
      session::run_session_file(tmp.write("s.json", s.dump()), (tmp.path() / "out").string(), hooks);
  ASSERT_EQ(outcome.exit_code, 2) << outcome.report_json.substr(0, 600);
  const auto report = nlohmann::json::parse(outcome.report_json);
  EXPECT_EQ(report["render"]["failed_step"], 0);
  EXPECT_EQ(report["render"]["ok"], true);
  int w = 0, h = 0, c = 0;
  unsigned char* px = stbi_load((tmp.path() / "out" / "last.png").c_str(), &w, &h, &c, 3);
  ASSERT_NE(px, nullptr);
  // The stroke off the mesh is drawn in the strokes' colour where it lies.
  const Rgb red = viewer::colours::kStroke;
  auto is_red = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= w || y >= h) return false;
    const unsigned char* q = px + 3 * (y * w + x);
    for (int k = 0; k < 3; ++k)
      if (std::abs(q[k] - static_cast<int>(red[k] * 255)) > 60) return false;
    return true;
  };
  int found = 0;
  for (int x = 20; x <= 100; x += 10)
    for (int dy = -3; dy <= 3; ++dy) found += is_red(x, 6 + dy + (x - 5) * 5 / 115) ? 1 : 0;
  stbi_image_free(px);
  EXPECT_GT(found, 5);
}

}  // namespace
}  // namespace sketchbone::testing
