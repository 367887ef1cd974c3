// The one session codec: what it reads it writes back, option for option.

#include "session/codec.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

namespace fs = std::filesystem;
using session::read_session_file;
using session::read_session_text;
using session::SessionSpec;
using session::write_session;

// Written and read again, every example is the same session: writing it once more gives
// the same text, and its steps are the same kinds in the same order.
TEST(Codec, EveryExampleRoundTrips) {
  const auto names = session_names(SKETCHBONE_EXAMPLES_DIR);
  ASSERT_GE(names.size(), 10u);
  for (const auto& name : names) {
    const fs::path file = fs::path(SKETCHBONE_EXAMPLES_DIR) / (name + ".json");
    auto spec = read_session_file(file.string());
    ASSERT_TRUE(spec.ok()) << file << ": " << spec.error().message;
    const std::string text = write_session(*spec);
    auto again = read_session_text(text, file.string());
    ASSERT_TRUE(again.ok()) << file << ": " << again.error().message;
    EXPECT_EQ(write_session(*again), text) << file;
    ASSERT_EQ(again->steps.size(), spec->steps.size()) << file;
    for (std::size_t i = 0; i < spec->steps.size(); ++i)
      EXPECT_EQ(session::step_kind(again->steps[i]), session::step_kind(spec->steps[i])) << file;
  }
}

SessionSpec every_option() {
  SessionSpec spec;
  spec.mesh.builtin = "creature";
  spec.mesh.builtin_faces = 4321;
  spec.resolve_after_deform = deform::ResolveOptions{};
  spec.resolve_after_deform->max_passes = 7;
  spec.camera.eye = {1.5, 2.25, 3.125};
  spec.camera.ortho_height = 2.5;
  spec.camera.near_clip = 0.75;
  spec.camera.width = 640;
  spec.camera.height = 480;
  session::SelectRequest one;
  one.strokes = {{{1.5, 2.5}, {3.5, 4.5}}};
  one.method = selection::OneStrokeMethod::kCluster;
  one.anchors = 17;
  one.bones = 4;
  one.alpha = selection::JointAlphaBeta::kGrid;
  one.prune = false;
  one.weights = {{"circumference", 0.25}, {"angle", 2}};
  spec.steps.push_back(session::SelectStep{one});
  session::SelectRequest two;
  two.strokes = {{{1, 2}, {3, 4}}, {}};
  two.turning.resize(2);
  Camera turned;
  turned.eye = {4, 0, 0};
  turned.fov_y_deg = 33;
  two.turning[1] = {{turned, {{5, 6}, {7, 8}}}, {spec.camera, {{9, 10}, {11, 12}}}};
  two.end_planes = selection::EndPlaneMethod::kAxis;
  spec.steps.push_back(session::SelectStep{two});
  spec.steps.push_back(session::InterpretationStep{2});
  spec.steps.push_back(session::UndoStep{});
  spec.steps.push_back(session::RedoStep{});
  spec.steps.push_back(session::CameraStep{turned});
  session::DeformStep linear;
  linear.target = {{1, 1}, {2, 3}};
  linear.skinning = deform::Skinning::kLinear;
  linear.resolve.emplace(std::nullopt);  // not resolved, whatever the session says
  spec.steps.push_back(linear);
  session::DeformStep resolved;
  resolved.target = {{4, 4}, {5, 6}};
  resolved.resolve.emplace(deform::ResolveOptions{});
  resolved.resolve->value().surface = false;
  resolved.resolve->value().max_fit_loss_px = 1.5;
  spec.steps.push_back(resolved);
  session::ResolveStep resolve;
  resolve.options.pose = false;
  resolve.options.max_passes = 12;
  resolve.options.meet = true;
  spec.steps.push_back(resolve);
  spec.steps.push_back(session::SaveMeshStep{"out/posed.ply"});
  spec.steps.push_back(session::SaveSelectionStep{"sel.obj"});
  spec.steps.push_back(session::ExportGltfStep{"all.glb"});
  spec.steps.push_back(session::RenderStep{"view.png"});
  spec.steps.push_back(session::KeyStep{1.25});
  return spec;
}

// Every option survives writing and reading, typed as it was.
TEST(Codec, EveryOptionRoundTrips) {
  const SessionSpec spec = every_option();
  auto read = read_session_text(write_session(spec), "");
  ASSERT_TRUE(read.ok()) << read.error().message;
  const SessionSpec& r = *read;
  EXPECT_EQ(r.mesh.builtin, "creature");
  EXPECT_EQ(r.mesh.builtin_faces, 4321);
  ASSERT_TRUE(r.resolve_after_deform);
  EXPECT_EQ(r.resolve_after_deform->max_passes, 7);
  EXPECT_EQ(r.camera.eye, spec.camera.eye);
  EXPECT_EQ(r.camera.ortho_height, 2.5);
  EXPECT_EQ(r.camera.near_clip, 0.75);
  EXPECT_EQ(r.camera.width, 640);
  ASSERT_EQ(r.steps.size(), spec.steps.size());
  const auto& one = std::get<session::SelectStep>(r.steps[0]).request;
  EXPECT_EQ(one.method, selection::OneStrokeMethod::kCluster);
  EXPECT_EQ(one.anchors, 17);
  EXPECT_EQ(one.bones, 4);
  EXPECT_EQ(one.alpha, selection::JointAlphaBeta::kGrid);
  EXPECT_EQ(one.prune, false);
  EXPECT_EQ(one.weights, (selection::Weights{{"circumference", 0.25}, {"angle", 2}}));
  EXPECT_EQ(one.strokes, (std::vector<selection::ScreenStroke>{{{1.5, 2.5}, {3.5, 4.5}}}));
  const auto& two = std::get<session::SelectStep>(r.steps[1]).request;
  EXPECT_EQ(two.end_planes, selection::EndPlaneMethod::kAxis);
  ASSERT_EQ(two.turning.size(), 2u);
  EXPECT_TRUE(two.turning[0].empty());
  ASSERT_EQ(two.turning[1].size(), 2u);
  EXPECT_EQ(two.turning[1][0].camera.eye, Eigen::Vector3d(4, 0, 0));
  EXPECT_EQ(two.turning[1][0].camera.fov_y_deg, 33);
  EXPECT_EQ(two.turning[1][1].pixels, (selection::ScreenStroke{{9, 10}, {11, 12}}));
  EXPECT_EQ(std::get<session::InterpretationStep>(r.steps[2]).k, 2);
  EXPECT_TRUE(std::holds_alternative<session::UndoStep>(r.steps[3]));
  EXPECT_TRUE(std::holds_alternative<session::RedoStep>(r.steps[4]));
  EXPECT_EQ(std::get<session::CameraStep>(r.steps[5]).camera.eye, Eigen::Vector3d(4, 0, 0));
  const auto& linear = std::get<session::DeformStep>(r.steps[6]);
  EXPECT_EQ(linear.skinning, deform::Skinning::kLinear);
  ASSERT_TRUE(linear.resolve);
  EXPECT_FALSE(*linear.resolve);
  const auto& resolved = std::get<session::DeformStep>(r.steps[7]);
  EXPECT_EQ(resolved.skinning, deform::Skinning::kDualQuaternion);
  ASSERT_TRUE(resolved.resolve && *resolved.resolve);
  EXPECT_FALSE(resolved.resolve->value().surface);
  EXPECT_EQ(resolved.resolve->value().max_fit_loss_px, 1.5);
  const auto& resolve = std::get<session::ResolveStep>(r.steps[8]).options;
  EXPECT_FALSE(resolve.pose);
  EXPECT_EQ(resolve.max_passes, 12);
  EXPECT_TRUE(resolve.meet);
  EXPECT_EQ(std::get<session::SaveMeshStep>(r.steps[9]).path, "out/posed.ply");
  EXPECT_EQ(std::get<session::SaveSelectionStep>(r.steps[10]).path, "sel.obj");
  EXPECT_EQ(std::get<session::ExportGltfStep>(r.steps[11]).path, "all.glb");
  EXPECT_EQ(std::get<session::RenderStep>(r.steps[12]).path, "view.png");
  EXPECT_EQ(std::get<session::KeyStep>(r.steps[13]).time, 1.25);
  for (std::size_t i = 0; i < r.steps.size(); ++i)
    EXPECT_EQ(session::writes_file(r.steps[i]), i >= 9 && i <= 12) << i;
}

// A name that is not among an option's choices is refused where it is, with its own code.
TEST(Codec, UnknownChoicesAreRefusedWithTheirPointer) {
  SessionSpec spec = every_option();
  std::string text = write_session(spec);
  const auto at = text.find("\"cluster\"");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 9, "\"guess\"");
  session::ReadFailure failure;
  auto read = read_session_text(text, "", &failure);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().code, "invalid_method");
  EXPECT_EQ(failure.pointer, "/steps/0/select/method");
}

}  // namespace
}  // namespace sketchbone::testing
