// Benchmarks of the viewer's input layer (no window): one frame of the turn at the
// silhouette — the view turned, the near clip placed, the pen followed on round the limb's
// cut — on the procedural creature's tail at 20k, 100k and 400k faces.

#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "support/fixtures.h"
#include "viewer/app.h"

namespace sketchbone::testing {
namespace {

using viewer::App;
using viewer::InputEvent;

// The app with a stroke across the creature's tail drawn to its silhouette and held there
// until the view turns.
App& turning_app(int faces) {
  static std::map<int, std::unique_ptr<App>> apps;
  auto& app = apps[faces];
  if (app) return *app;
  app = std::move(App::open({"", "creature", faces}, 1024, 768)).value();
  const auto shape = make_creature({faces});
  auto index = std::move(index_mesh(shape.mesh)).value();
  const auto& tail = *shape.limb("tail");
  app->view() = viewer::OrbitCamera::of(look_at(tail.point_at(0.4), Vector3d(0.1, 0.5, 1), 3.5));
  const ScreenStroke across = cross_stroke_to_silhouette(index, app->view().camera(), tail, 0.4);
  ScreenStroke pen{across.front()};  // at about 2 pixels a frame
  for (const auto& p : across)
    if ((p - pen.back()).norm() >= 2) pen.push_back(p);
  for (std::size_t i = 0; i < pen.size(); ++i) {
    InputEvent e;
    e.type = i == 0 ? InputEvent::Type::kMouseDown : InputEvent::Type::kMouseMove;
    e.x = pen[i].x();
    e.y = pen[i].y();
    app->handle(e);
    app->tick(1.0 / 30);
  }
  for (int k = 0; k < 10; ++k) app->tick(1.0 / 30);  // held: the turn starts
  return *app;
}

void BM_TurnFrame(benchmark::State& state) {
  App& app = turning_app(static_cast<int>(state.range(0)));
  app.turn_options.stall_deg = 1e9;  // (it turns on however long the benchmark runs)
  const Vector3d eye = app.view().eye;
  if (!app.tick(1.0 / 30) || app.view().eye == eye) {
    state.SkipWithError("the view does not turn");
    return;
  }
  int turned = 0;
  for (auto _ : state) turned += app.tick(1.0 / 30);
  if (turned != state.iterations()) state.SkipWithError("the turn stopped");
  state.counters["faces"] = static_cast<double>(app.session().mesh().n_faces());
}
BENCHMARK(BM_TurnFrame)->Arg(20000)->Arg(100000)->Arg(400000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace sketchbone::testing
