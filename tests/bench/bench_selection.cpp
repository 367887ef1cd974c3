// Benchmarks of the selections on the creature's front leg at about 10k, 100k and 1M faces
// (loading and indexing excluded): one cut; the whole two-stroke selection; the one-stroke
// selection by dynamic programming (81 tilt candidates per anchor) at 64 and 128 anchors
// and automatic, with alpha fixed, alternating and on a grid; a further interpretation.

#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "selection/one_stroke.h"
#include "selection/two_stroke.h"
#include "support/fixtures.h"
#include "support/limb_strokes.h"

namespace sketchbone::testing {
namespace {

struct Scene {
  Shape shape;
  std::unique_ptr<MeshIndex> index;
  Camera camera;
  ScreenStroke first, last;
  Camera along_camera;  // one stroke along the leg, seen as in the method table
  ScreenStroke along;
};

// Scenes are built once per size and kept: building a 1M-face creature takes seconds.
Scene& scene(int faces) {
  static std::map<int, std::unique_ptr<Scene>> scenes;
  auto& s = scenes[faces];
  if (!s) {
    s = std::make_unique<Scene>();
    s->shape = make_creature({faces});
    s->index = std::make_unique<MeshIndex>(std::move(index_mesh(s->shape.mesh)).value());
    const auto& leg = *s->shape.limb("front_left_leg");
    s->camera = look_at(leg.point_at(0.55), Vector3d(0.3, 0.15, 1), 3);
    s->first = cross_stroke(*s->index, s->camera, leg, 0.42);
    s->last = cross_stroke(*s->index, s->camera, leg, 0.74);
    const auto tip = to_tip(leg);
    s->along_camera = look_at(tip.point_at(0.55), Vector3d(0.3, 0.15, 1), 3.5);
    AlongStroke o;
    o.from = 0.25;
    o.to = 0.82;
    o.past_end_px = 12;
    s->along = along_stroke(s->along_camera, tip, o);
  }
  return *s;
}

void BM_Cut(benchmark::State& state) {
  Scene& s = scene(static_cast<int>(state.range(0)));
  const auto& leg = *s.shape.limb("front_left_leg");
  // A cut across the leg, through a surface point on it.
  const Vector3d c = leg.point_at(0.55);
  const Ray ray{c + Vector3d(0, 0, 1), Vector3d(0, 0, -1)};
  const auto hit = s.index->caster.intersect(ray);
  const selection::Plane plane{hit->point, leg.tangent_at(0.55)};
  std::size_t points = 0;
  for (auto _ : state) {
    auto cut = selection::cut_mesh(s.shape.mesh, plane, hit->face, hit->point);
    points = cut->polygon.size();
    benchmark::DoNotOptimize(cut);
  }
  state.counters["faces"] = static_cast<double>(s.shape.mesh.n_faces());
  state.counters["cut_points"] = static_cast<double>(points);
}
BENCHMARK(BM_Cut)->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMicrosecond);

void BM_TwoStrokeSelection(benchmark::State& state) {
  Scene& s = scene(static_cast<int>(state.range(0)));
  std::map<std::string, double> stage_ms;
  for (auto _ : state) {
    auto sel = selection::select_two_strokes(*s.index, s.camera, s.first, s.last);
    if (!sel.ok()) {
      state.SkipWithError(sel.error().message.c_str());
      return;
    }
    for (const auto& [stage, ms] : sel->timings_ms) stage_ms[stage] += ms;
    benchmark::DoNotOptimize(sel);
  }
  state.counters["faces"] = static_cast<double>(s.shape.mesh.n_faces());
  for (const auto& [stage, ms] : stage_ms)
    state.counters[stage + "_ms"] = ms / static_cast<double>(state.iterations());
}
BENCHMARK(BM_TwoStrokeSelection)
    ->Arg(10'000)
    ->Arg(100'000)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond);

// Arguments: faces, anchors (0: automatic), joint alpha-beta mode (0 none, 1 alternate,
// 2 grid).
void BM_OneStrokeSelection(benchmark::State& state) {
  Scene& s = scene(static_cast<int>(state.range(0)));
  selection::OneStrokeOptions options;
  options.anchors = static_cast<int>(state.range(1));
  options.joint = static_cast<selection::JointAlphaBeta>(state.range(2));
  std::map<std::string, double> stage_ms;
  std::size_t anchors = 0;
  int interpretations = 0;
  for (auto _ : state) {
    auto sel = selection::select_one_stroke(*s.index, s.along_camera, s.along, options);
    if (!sel.ok()) {
      state.SkipWithError(sel.error().message.c_str());
      return;
    }
    for (const auto& [stage, ms] : sel->timings_ms) stage_ms[stage] += ms;
    anchors = sel->planes.size();
    interpretations = sel->interpretations;
    benchmark::DoNotOptimize(sel);
  }
  state.counters["faces"] = static_cast<double>(s.shape.mesh.n_faces());
  state.counters["anchors"] = static_cast<double>(anchors);
  state.counters["interpretations"] = interpretations;
  for (const auto& [stage, ms] : stage_ms)
    state.counters[stage + "_ms"] = ms / static_cast<double>(state.iterations());
}
BENCHMARK(BM_OneStrokeSelection)
    ->ArgsProduct({{10'000, 100'000, 1'000'000}, {0, 64, 128}, {0, 1}})
    ->ArgsProduct({{10'000, 100'000, 1'000'000}, {64}, {2}})
    ->ArgNames({"faces", "anchors", "joint"})
    ->Unit(benchmark::kMillisecond);

// Assembling a further interpretation of a one-stroke selection (its planes walked again,
// skeleton and region) after the first.
void BM_FurtherInterpretation(benchmark::State& state) {
  Scene& s = scene(static_cast<int>(state.range(0)));
  auto sel = selection::select_one_stroke(*s.index, s.along_camera, s.along);
  if (!sel.ok() || sel->interpretations < 2) {
    state.SkipWithError("the leg offers no second interpretation");
    return;
  }
  int k = 1;
  for (auto _ : state) {
    auto other = selection::interpretation_of(*s.index, *sel, k);
    benchmark::DoNotOptimize(other);
    k = k + 1 < sel->interpretations ? k + 1 : 1;
  }
  state.counters["faces"] = static_cast<double>(s.shape.mesh.n_faces());
  state.counters["interpretations"] = sel->interpretations;
}
BENCHMARK(BM_FurtherInterpretation)
    ->Arg(10'000)
    ->Arg(100'000)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sketchbone::testing
