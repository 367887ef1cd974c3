// Replays every session in examples/ with the real `sketchbone` program and checks what a
// person checked by looking at the saved selections: the skeleton stays inside the limb,
// the ROI holds the limb and nothing of the body, and lies between the end planes.

#include <fstream>
#include <numbers>
#include <nlohmann/json.hpp>

#include "core/mesh_index.h"
#include "core/shapes.h"
#include "selection/two_stroke.h"
#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

Vector3d vec(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

// Inside a closed mesh: an odd number of crossings along a ray.
bool inside(const MeshIndex& index, const Vector3d& p) {
  int crossings = 0;
  const Ray ray{p, Vector3d(0.5773, 0.5774, 0.5775).normalized()};
  double t = 0;
  for (int guard = 0; guard < 1000; ++guard) {
    auto hit = index.caster.intersect(ray, t);
    if (!hit) break;
    ++crossings;
    t = hit->distance + 1e-7;
  }
  return crossings % 2 == 1;
}

struct Expected {
  std::size_t roi_min, roi_max;  // what was seen when the result was checked by eye, +-5%
};

// ROI sizes seen when the saved selections were looked at (see the README's pictures), one
// per selection of the session, in order.
// dino_tail: its first stroke is seen edge-on (a straight line on the screen), so its
// plane comes from the axis method, refined about its second axis (seed 5.3).
const std::map<std::string, std::vector<Expected>> kSeen = {
    {"creature_front_leg", {{276, 305}}},
    // Four legs, the front left foot nested in its leg, the tail and the neck.
    {"creature_character",
     {{185, 205}, {94, 104}, {200, 221}, {171, 189}, {204, 226}, {128, 142}, {176, 194}}},
    {"dino_leg", {{104, 115}}},
    {"dino_leg_deform", {{104, 115}}},
    {"dino_leg_one_stroke", {{174, 192}}},
    {"dino_tail", {{59, 65}}},
    {"dino_tail_one_stroke", {{115, 127}}},
    {"elephant_leg", {{63, 71}}},
    {"hand_finger", {{383, 424}}},
    {"hand_finger_one_stroke", {{613, 677}}},
    {"human_arm", {{319, 353}}},
    {"human_arm_deform", {{319, 353}}},
    {"human_arm_one_stroke", {{385, 425}}},
    {"scorpion_legs_one_stroke", {{261, 289}, {334, 370}}},
};

class Example : public ::testing::TestWithParam<std::string> {};

TEST_P(Example, ReplaysAndSelectsTheLimb) {
  const std::string name = GetParam();
  const fs::path session_path = fs::path(SKETCHBONE_EXAMPLES_DIR) / (name + ".json");
  std::ifstream in(session_path);
  const json session = json::parse(in);
  const bool shared = session["mesh"].is_string();
  if (shared && shared_data_dir().empty())
    GTEST_SKIP() << name << " reads ../shared/data, which is absent";
  const fs::path out =
      fs::temp_directory_path() / ("sketchbone_example_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(out);
  const std::string cmd = std::string(SKETCHBONE_BINARY) + " run '" + session_path.string() +
                          "' --out '" + out.string() + "' --quiet";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream rin(out / "report.json");
  const json report = json::parse(rin);
  ASSERT_TRUE(report["ok"].get<bool>()) << report.dump(2).substr(0, 1000);

  // The mesh, to check the result against.
  Mesh mesh;
  if (shared) {
    auto loaded =
        load_mesh((session_path.parent_path() / session["mesh"].get<std::string>()).string());
    ASSERT_TRUE(loaded.ok());
    mesh = std::move(loaded->mesh);
  } else {
    auto shape = make_builtin(session["mesh"]["builtin"], {session["mesh"].value("faces", 20000)});
    ASSERT_TRUE(shape.ok());
    mesh = std::move(shape->mesh);
  }
  auto index = std::move(index_mesh(mesh)).value();
  ASSERT_TRUE(kSeen.count(name)) << name << ": look at its selections and pin them here";
  std::size_t selections = 0;
  bool after_deform = false;  // a deform came before
  for (const auto& step : report["steps"]) {
    if (step.value("kind", "") == "deform") after_deform = true;
    if (!step.contains("selection")) continue;
    const json& sel = step["selection"];
    const auto roi = sel["roi_vertices"].get<std::vector<int>>();
    ASSERT_LT(selections, kSeen.at(name).size()) << name;
    const Expected& seen = kSeen.at(name)[selections++];
    EXPECT_GE(roi.size(), seen.roi_min) << name << ", selection " << selections;
    EXPECT_LE(roi.size(), seen.roi_max) << name << ", selection " << selections;
    // A nested chain is selected on the mesh as its parent posed it, not on this one, and
    // so is any chain made after a deform (the bands behind earlier chains' root cuts may
    // have moved its surface): their geometry is checked in session/chains_test.cpp.
    if (after_deform || (sel.contains("parent") && !sel["parent"].is_null())) continue;
    // The skeleton is inside the mesh and inside its own cut.
    std::vector<Vector3d> skeleton;
    for (const auto& p : sel["skeleton"]) skeleton.push_back(vec(p));
    double max_radius = 0;
    for (std::size_t i = 0; i < skeleton.size(); ++i) {
      EXPECT_TRUE(inside(index, skeleton[i]))
          << name << ": skeleton point " << i << " is outside the mesh";
      const json& cut = sel["cuts"][i];
      for (const auto& p : cut["polygon"])
        max_radius = std::max(max_radius, (vec(p) - skeleton[i]).norm());
    }
    // The ROI lies between the end planes and near the skeleton: nothing of the body.
    const selection::Plane first{vec(sel["planes"].front()["point"]),
                                 vec(sel["planes"].front()["normal"])};
    const selection::Plane last{vec(sel["planes"].back()["point"]),
                                vec(sel["planes"].back()["normal"])};
    const double tol = 1e-9;
    std::size_t outside_planes = 0, far = 0;
    for (int v : roi) {
      const Vector3d p = position(mesh, VertexHandle(v));
      outside_planes += first.signed_distance(p) < -tol || last.signed_distance(p) > tol;
      double d = 1e300;
      for (const auto& s : skeleton) d = std::min(d, (p - s).norm());
      far += d > 1.2 * max_radius;
    }
    EXPECT_EQ(outside_planes, 0u) << name;
    EXPECT_EQ(far, 0u) << name;
    // Saved files are complete.
    for (const auto& s : session["steps"]) {
      if (s.contains("save_selection")) {
        const fs::path obj = out / s["save_selection"].get<std::string>();
        EXPECT_TRUE(fs::exists(obj));
        EXPECT_TRUE(fs::exists(fs::path(obj).replace_extension(".ply")));
      }
    }
  }
  EXPECT_EQ(selections, kSeen.at(name).size()) << name;

  // Deformations: every example's targets are projections of one 3D pose, so each view is
  // met within a pixel; bone lengths stay; a posed mesh moves nothing behind the root cut.
  std::vector<const json*> selections_made;  // each chain's, in order
  for (const auto& step : report["steps"]) {
    if (step.contains("selection")) {
      const json& sel = step["selection"];
      const std::size_t chain = sel.value("chain", 0);
      selections_made.resize(std::max(selections_made.size(), chain + 1));
      selections_made[chain] = &sel;
    }
    if (!step.contains("fit")) continue;
    for (const auto& v : step["views"]) EXPECT_LT(v["rms_px"].get<double>(), 1.0) << name;
    EXPECT_LT(step["bone_length_change"].get<double>(), 1e-9) << name;
  }
  for (const auto& s : session["steps"]) {
    if (s.contains("export_gltf")) {
      EXPECT_TRUE(fs::exists(out / s["export_gltf"].get<std::string>()));
    }
    if (!s.contains("save_mesh") || selections_made.empty()) continue;
    auto posed = load_mesh((out / s["save_mesh"].get<std::string>()).string());
    ASSERT_TRUE(posed.ok());
    ASSERT_EQ(posed->mesh.n_vertices(), mesh.n_vertices());
    // A vertex may move when some chain's selection holds it: in its ROI, beyond its root
    // plane (the plane's normal turned to point into the ROI), or in the band behind the
    // root cut the first bone reaches into (at most four root-cut radii past the cut's
    // reach from its centre, which is at most half its circumference).
    std::vector<char> may_move(mesh.n_vertices(), 0);
    for (const json* made : selections_made) {
      if (!made) continue;
      const json& sel = *made;
      const bool root_first = sel["root"] == "first";
      const json& rp = root_first ? sel["planes"].front() : sel["planes"].back();
      selection::Plane root{vec(rp["point"]), vec(rp["normal"])};
      if (!root_first) root.normal = -root.normal;
      for (int v : sel["roi_vertices"]) may_move[v] = 1;
      const json& rc = root_first ? sel["cuts"].front() : sel["cuts"].back();
      const double c = rc["circumference"].get<double>();
      const double band = c / 2 + 4 * c / (2 * std::numbers::pi);
      for (auto v : mesh.vertices())
        if (root.signed_distance(position(mesh, v)) > -1e-9 ||
            (position(mesh, v) - vec(rc["centre"])).norm() <= band)
          may_move[v.idx()] = 1;
    }
    // Meshes are read back in single precision (OpenMesh's readers).
    const double tol = 1e-6 * index.diagonal;
    std::size_t moved_behind = 0, moved = 0;
    for (auto v : mesh.vertices()) {
      const Vector3d p = position(mesh, v);
      const double d = (position(posed->mesh, v) - p).norm();
      moved += d > tol;
      if (may_move[v.idx()]) continue;
      moved_behind += d > tol;
    }
    EXPECT_GT(moved, 0u) << name << ": the posed mesh did not move";
    EXPECT_EQ(moved_behind, 0u) << name;
  }
  fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(Examples, Example,
                         ::testing::ValuesIn(session_names(SKETCHBONE_EXAMPLES_DIR)),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           return param_info.param;
                         });

TEST(Program, ExitCodesFollowTheFormat) {
  const fs::path dir = fs::temp_directory_path() / ("sketchbone_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string bin = SKETCHBONE_BINARY;
  EXPECT_EQ(WEXITSTATUS(std::system((bin + " run >/dev/null 2>&1").c_str())), 1);  // arguments
  EXPECT_EQ(
      WEXITSTATUS(std::system(
          (bin + " run " + dir.string() + "/none.json --out " + dir.string() + "/o -q").c_str())),
      1);
  EXPECT_TRUE(fs::exists(dir / "o" / "report.json"));
  std::ofstream(dir / "bad.json") << R"({"format": "sketchbone-session/1", "mesh": "nope.obj",
    "camera": {"eye": [0,0,5], "target": [0,0,0], "up": [0,1,0], "fov_y_deg": 40, "width": 64, "height": 64},
    "steps": []})";
  EXPECT_EQ(
      WEXITSTATUS(std::system(
          (bin + " run " + dir.string() + "/bad.json --out " + dir.string() + "/o2 -q").c_str())),
      2);
  fs::remove_all(dir);
}

// `sketchbone pick`: the pixels in the middle of the demo's two strokes across the
// creature's front leg. Each gives the leg's cross-section there (its radius the leg's)
// and a stroke across it; a session of those two strokes selects the leg as the demo's
// does. A pixel off the mesh says so, with exit code 1.
TEST(Program, PickGivesTheLimbUnderAPixelAndAStrokeAcrossIt) {
  const fs::path dir =
      fs::temp_directory_path() / ("sketchbone_pick_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string bin = SKETCHBONE_BINARY;
  const std::string demo = std::string(SKETCHBONE_EXAMPLES_DIR) + "/creature_front_leg.json";
  json session = json::parse(std::ifstream(demo));
  const json strokes = session["steps"][0]["select"]["strokes"];
  auto pick = [&](const json& pixel, int* exit_code) {
    const std::string cmd = bin + " pick '" + demo + "' --pixel " +
                            std::to_string(pixel[0].get<double>()) + " " +
                            std::to_string(pixel[1].get<double>());
    std::string text;
    FILE* out = ::popen(cmd.c_str(), "r");
    char buf[4096];
    while (out && std::fgets(buf, sizeof buf, out)) text += buf;
    *exit_code = out ? WEXITSTATUS(::pclose(out)) : -1;
    return json::parse(text);
  };
  const Shape creature = make_creature({40000});
  const Limb& leg = *creature.limb("front_left_leg");
  json picked = json::array();
  for (const auto& stroke : strokes) {
    int code = -1;
    const json p = pick(stroke[stroke.size() / 2], &code);
    EXPECT_EQ(code, 0) << p.dump();
    ASSERT_TRUE(p["hit"].get<bool>());
    ASSERT_TRUE(p["section"].is_object()) << p.dump();
    const auto c = p["section"]["centre"];
    double s = 0;
    const double off = leg.distance_to_axis(Vector3d(c[0], c[1], c[2]), &s);
    EXPECT_LT(off, 0.2 * leg.radius_at(s));
    EXPECT_NEAR(p["section"]["radius"].get<double>(), leg.radius_at(s), 0.1 * leg.radius_at(s));
    ASSERT_GE(p["stroke"].size(), 3u);
    picked.push_back(p["stroke"]);
  }
  session["steps"] = json::array({{{"select", {{"strokes", picked}}}}});
  std::ofstream(dir / "picked.json") << session.dump();
  ASSERT_EQ(std::system((bin + " run " + (dir / "picked.json").string() + " --out " +
                         (dir / "o").string() + " -q")
                            .c_str()),
            0);
  const json report = json::parse(std::ifstream(dir / "o" / "report.json"));
  const auto& sel = report["steps"][0]["selection"];
  EXPECT_EQ(sel["quality"]["far_vertices"].get<int>(), 0);
  EXPECT_TRUE(sel["warnings"].empty()) << sel["warnings"].dump();
  // About the demo's region (the strokes lie where the demo's do).
  const json demo_run = [&] {
    EXPECT_EQ(
        std::system((bin + " run '" + demo + "' --out " + (dir / "d").string() + " -q").c_str()),
        0);
    return json::parse(std::ifstream(dir / "d" / "report.json"));
  }();
  const double ours = static_cast<double>(sel["roi_vertices"].size());
  const double theirs =
      static_cast<double>(demo_run["steps"][0]["selection"]["roi_vertices"].size());
  EXPECT_NEAR(ours / theirs, 1, 0.15);
  int code = -1;
  const json miss = pick(json::array({2, 2}), &code);
  EXPECT_EQ(code, 1);
  EXPECT_FALSE(miss["hit"].get<bool>());
  EXPECT_EQ(miss["error"]["code"], "pixel_misses_mesh");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sketchbone::testing
