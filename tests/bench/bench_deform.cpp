// Benchmarks of the deformation: the Ceres pose fit at 8, 16 and 32 bones; skinning of 10k,
// 100k and 1M vertices, dual quaternions and linear, one and two threads; a whole deform
// (fit, skin, normals) of a cylinder whose ROI holds about 100k vertices; the exact
// self-intersection test at 10k, 100k and 1M faces.

#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <random>

#include "core/mesh_index.h"
#include "deform/cut_cylinders.h"
#include "core/predicates.h"
#include "deform/intersections.h"
#include "deform/pose_fit.h"
#include "deform/resolve.h"
#include "deform/skinning.h"
#include "selection/two_stroke.h"
#include "skeleton/rig.h"
#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

struct Scene {
  Shape shape;
  std::unique_ptr<MeshIndex> index;
  Camera camera;
  skeleton::Rig rig;
  std::vector<Vector3d> rest;
  deform::Target target;
};

// A cylinder of radius 0.25 along +y, selected from y = 0.3 to 3.7, with `bones` bones;
// the target is the projection of a gentle bend.
Scene& scene(int faces, int bones) {
  static std::map<std::pair<int, int>, std::unique_ptr<Scene>> scenes;
  auto& s = scenes[{faces, bones}];
  if (s) return *s;
  s = std::make_unique<Scene>();
  s->shape = make_cylinder(0.25, 4, {faces});
  s->index = std::make_unique<MeshIndex>(std::move(index_mesh(s->shape.mesh)).value());
  s->camera = look_at(Vector3d(0, 2, 0), Vector3d(0, 0, 1), 8);
  const auto& axis = *s->shape.limb("axis");
  auto sel = selection::select_two_strokes(*s->index, s->camera,
                                           cross_stroke(*s->index, s->camera, axis, 0.3),
                                           cross_stroke(*s->index, s->camera, axis, 3.7));
  if (!sel.ok()) return *s;
  skeleton::JointOptions jo;
  jo.bones = bones;
  jo.narrowing_window = 0;
  s->rig = std::move(skeleton::bind(s->shape.mesh, *sel, skeleton::place_joints(*sel, jo))).value();
  for (auto v : s->shape.mesh.vertices()) s->rest.push_back(position(s->shape.mesh, v));
  deform::Pose bent;
  for (int b = 0; b < s->rig.bones(); ++b)
    bent.rotations.emplace_back(
        Eigen::AngleAxisd((b + 1) * 0.5 * std::numbers::pi / bones, Vector3d::UnitZ()));
  const auto joints = deform::posed_joints(s->rig, bent);
  s->target.camera = s->camera;
  for (std::size_t j = 0; j + 1 < joints.size(); ++j)
    for (int k = 0; k < 8; ++k)
      s->target.stroke.push_back(
          *project_to_pixel(s->camera, joints[j] + (k / 8.0) * (joints[j + 1] - joints[j])));
  s->target.stroke.push_back(*project_to_pixel(s->camera, joints.back()));
  return *s;
}

void BM_PoseFit(benchmark::State& state) {
  Scene& s = scene(20000, static_cast<int>(state.range(0)));
  if (s.rig.bones() < 1) return state.SkipWithError("no rig");
  double rms = 0;
  int iterations = 0;
  for (auto _ : state) {
    deform::Pose pose = deform::Pose::rest(s.rig);
    auto fit = deform::fit_pose(s.rig, {s.target}, pose);
    rms = fit->rms_px;
    iterations = fit->iterations;
    benchmark::DoNotOptimize(pose);
  }
  state.counters["bones"] = s.rig.bones();
  state.counters["rms_px"] = rms;
  state.counters["iterations"] = iterations;
}
BENCHMARK(BM_PoseFit)->Arg(8)->Arg(16)->Arg(32)->Unit(benchmark::kMillisecond);

// Skinning throughput on a synthetic rig: n points along 16 bones, two influences each.
void BM_Skin(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const bool dqs = state.range(1) == 0;
  const auto threads = static_cast<unsigned>(state.range(2));
  skeleton::Rig rig;
  const int bones = 16;
  for (int j = 0; j <= bones; ++j) rig.joints.emplace_back(0, 0.25 * j, 0);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Vector3d> rest(n);
  for (std::size_t i = 0; i < n; ++i) {
    rest[i] = Vector3d(u(rng) - 0.5, 4 * u(rng), u(rng) - 0.5);
    rig.vertices.push_back(static_cast<int>(i));
    const int b = std::min(bones - 2, static_cast<int>(rest[i].y() / 0.25));
    skeleton::Influences inf;
    inf.bone = {b, b + 1, -1, -1};
    const double w = u(rng);
    inf.weight = {w, 1 - w, 0, 0};
    inf.count = 2;
    rig.influences.push_back(inf);
  }
  deform::Pose pose;
  for (int b = 0; b < bones; ++b)
    pose.rotations.emplace_back(Eigen::AngleAxisd(0.05 * (b + 1), Vector3d(1, 0, 1).normalized()));
  std::vector<Vector3d> out = rest;
  deform::SkinOptions so;
  so.method = dqs ? deform::Skinning::kDualQuaternion : deform::Skinning::kLinear;
  so.threads = threads;
  for (auto _ : state) {
    deform::skin(rig, pose, rest, out, so);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["vertices_per_ms"] = benchmark::Counter(
      static_cast<double>(n) / 1000, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Skin)
    ->ArgsProduct({{10'000, 100'000, 1'000'000}, {0, 1}, {1, 2}})
    ->ArgNames({"vertices", "linear", "threads"})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// A whole deform of the cylinder: fit, skin and normals.
void BM_DeformStep(benchmark::State& state) {
  Scene& s = scene(static_cast<int>(state.range(0)), 8);
  if (s.rig.bones() < 1) return state.SkipWithError("no rig");
  Mesh mesh = s.shape.mesh;
  std::vector<Vector3d> out;
  for (auto _ : state) {
    deform::Pose pose = deform::Pose::rest(s.rig);
    auto fit = deform::fit_pose(s.rig, {s.target}, pose);
    benchmark::DoNotOptimize(fit);
    deform::skin(s.rig, pose, s.rest, out);
    deform::apply_positions(s.rig, out, mesh);
  }
  state.counters["roi_vertices"] = static_cast<double>(s.rig.vertices.size());
}
BENCHMARK(BM_DeformStep)->Arg(250'000)->Unit(benchmark::kMillisecond);

// The exact self-intersection test (Embree BVH collision of face bounds, then exact
// triangle pairs) on the whole creature.
void BM_IntersectingFaces(benchmark::State& state) {
  static std::map<int, Shape> shapes;
  const int faces = static_cast<int>(state.range(0));
  if (!shapes.count(faces)) shapes.emplace(faces, make_creature({faces}));
  const auto& mesh = shapes.at(faces).mesh;
  const BvhDevice device = BvhDevice::create().value();
  std::size_t pairs = 0;
  const long fallbacks = exact_fallbacks();
  for (auto _ : state) pairs = deform::intersecting_face_pairs(device, mesh).size();
  // Orientations the floating-point filter left to exact arithmetic, per test.
  state.counters["exact_fallbacks"] = benchmark::Counter(
      static_cast<double>(exact_fallbacks() - fallbacks), benchmark::Counter::kAvgIterations);
  state.counters["faces"] = static_cast<double>(mesh.n_faces());
  state.counters["pairs"] = static_cast<double>(pairs);
}
BENCHMARK(BM_IntersectingFaces)
    ->Arg(10'000)
    ->Arg(100'000)
    ->Arg(1'000'000)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The new-pair test after a pose: the faces of the creature's front leg move (shifted a
// little), the BVH of the rest was built once.
void BM_NewFacePairs(benchmark::State& state) {
  const auto shape = make_creature({static_cast<int>(state.range(0))});
  const auto& leg = *shape.limb("front_left_leg");
  std::vector<Vector3d> posed;
  std::vector<char> moving(shape.mesh.n_vertices(), 0);
  for (auto v : shape.mesh.vertices()) {
    const Vector3d p = position(shape.mesh, v);
    moving[v.idx()] = leg.distance_to_axis(p) < 2 * leg.radius.front();
    posed.push_back(moving[v.idx()] ? Vector3d(p + Vector3d(0.002, 0, 0)) : p);
  }
  std::vector<int> faces;
  for (auto f : shape.mesh.faces())
    for (auto v : shape.mesh.fv_range(f))
      if (moving[v.idx()]) {
        faces.push_back(f.idx());
        break;
      }
  const deform::SelfIntersections tester(BvhDevice::create().value(), shape.mesh, faces);
  std::size_t fresh = 0;
  for (auto _ : state) fresh = tester.new_pairs(posed).size();
  state.counters["faces"] = static_cast<double>(shape.mesh.n_faces());
  state.counters["moving_faces"] = static_cast<double>(faces.size());
  state.counters["new_pairs"] = static_cast<double>(fresh);
}
BENCHMARK(BM_NewFacePairs)
    ->Arg(10'000)
    ->Arg(100'000)
    ->Arg(1'000'000)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The creature's front leg (two strokes, three bones) bent back toward the body: the scene
// of the detection and resolution benchmarks.
struct LegBentBack {
  Shape shape;
  Camera cam;
  std::optional<selection::Selection> sel;
  std::optional<skeleton::Rig> rig;
  std::vector<Vector3d> rest;
  deform::Pose pose;

  explicit LegBentBack(int faces) : shape(make_creature({faces})) {
    auto index = std::move(index_mesh(shape.mesh)).value();
    const auto& leg = *shape.limb("front_left_leg");
    cam = look_at(leg.point_at(0.55), Vector3d(0.3, 0.15, 1), 3);
    auto s = selection::select_two_strokes(index, cam, cross_stroke(index, cam, leg, 0.42),
                                           cross_stroke(index, cam, leg, 0.74));
    if (!s.ok()) return;
    sel = std::move(s).value();
    skeleton::JointOptions jo;
    jo.bones = 3;
    rig = std::move(skeleton::bind(shape.mesh, *sel, skeleton::place_joints(*sel, jo))).value();
    for (auto v : shape.mesh.vertices()) rest.push_back(position(shape.mesh, v));
    for (int b = 0; b < rig->bones(); ++b)
      pose.rotations.emplace_back(Eigen::AngleAxisd(-0.6 * (b + 1), Vector3d::UnitZ()));
  }
};

// Cylinder detection after that pose; every vertex the rig does not move is tested.
void BM_CylinderDetection(benchmark::State& state) {
  const LegBentBack s(static_cast<int>(state.range(0)));
  if (!s.rig) return state.SkipWithError("the leg's selection failed");
  std::vector<char> moves(s.rest.size(), 0);
  for (int v : s.rig->vertices) moves[v] = 1;
  std::vector<int> still;
  for (std::size_t v = 0; v < s.rest.size(); ++v)
    if (!moves[v]) still.push_back(static_cast<int>(v));
  const auto cylinder = deform::rest_cylinder(*s.sel);
  std::size_t found = 0;
  for (auto _ : state) {
    const auto posed = deform::posed_cylinder(*s.rig, cylinder, s.pose);
    found = deform::detect(posed, s.rest, still).penetrating.size();
  }
  state.counters["faces"] = static_cast<double>(s.shape.mesh.n_faces());
  state.counters["rings"] = static_cast<double>(cylinder.rings.size());
  state.counters["penetrating"] = static_cast<double>(found);
}
BENCHMARK(BM_CylinderDetection)
    ->Arg(10'000)
    ->Arg(100'000)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond);

// Resolution after that pose, its target the posed skeleton seen through the camera: both
// stages, on a fresh copy of the pose and mesh each time.
void BM_Resolve(benchmark::State& state) {
  const LegBentBack s(static_cast<int>(state.range(0)));
  if (!s.rig) return state.SkipWithError("the leg's selection failed");
  deform::Target target{s.cam, {}};
  const auto joints = deform::posed_joints(*s.rig, s.pose);
  for (int b = 0; b < s.rig->bones(); ++b)
    for (int k = 0; k < 20; ++k)
      target.stroke.push_back(
          *project_to_pixel(s.cam, joints[b] + k / 20.0 * (joints[b + 1] - joints[b])));
  std::vector<Vector3d> skinned;
  deform::skin(*s.rig, s.pose, s.rest, skinned);
  const deform::Resolver resolver(BvhDevice::create().value(), s.shape.mesh, *s.sel, *s.rig);
  deform::ResolveReport report;
  for (auto _ : state) {
    deform::Pose p = s.pose;
    std::vector<Vector3d> positions = skinned;
    report = resolver.resolve({target}, p, positions);
  }
  state.counters["faces"] = static_cast<double>(s.shape.mesh.n_faces());
  state.counters["pairs_before"] = report.before.intersecting_face_pairs;
  state.counters["pairs_after"] = report.after.intersecting_face_pairs;
  state.counters["passes"] = report.passes;
  state.counters["fit_loss_px"] = report.fit_loss_px;
}
BENCHMARK(BM_Resolve)->Arg(10'000)->Arg(100'000)->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sketchbone::testing
