// Benchmarks of a whole character: the bundled creature at 100k faces with six chains
// (four legs of four bones, the tail of five, the neck of four: 25 bones), each posed from
// two views. A deform of one chain (fit, skin of what moved, the new self-intersections);
// a selection made on the posed mesh (the posed copy's moved points updated and its tree
// refitted, then the selection); the skin of the whole tree, one and two threads.

#include <benchmark/benchmark.h>

#include <array>
#include <map>

#include "support/character.h"

namespace sketchbone::testing {
namespace {

struct Character {
  Shape shape;
  std::unique_ptr<session::Session> session;
  std::vector<LimbPlan> plan;
  std::vector<std::vector<Camera>> views;  // per chain
};

Character& character(int faces) {
  static std::map<int, std::unique_ptr<Character>> made;
  auto& c = made[faces];
  if (c) return *c;
  c = std::make_unique<Character>();
  c->shape = make_creature({faces});
  c->session = open_creature(faces);
  c->plan = creature_plan();
  const std::vector<int> bones{4, 4, 4, 4, 5, 4};
  for (std::size_t i = 0; i < c->plan.size(); ++i) {
    auto& p = c->plan[i];
    const Limb& limb = *c->shape.limb(p.name);
    c->views.push_back(views_of(limb, p.side));
    // The plan's pose spread over this many bones.
    std::vector<double> degrees(bones[i], 0);
    const Eigen::AngleAxisd turn(p.pose.rotations.back());
    for (auto& d : degrees) d = turn.angle() * 180 / std::numbers::pi / bones[i];
    p.pose = bend(degrees, turn.axis());
    if (!select_across(*c->session, c->views[i][0], limb, p.s0, p.s1, bones[i], true).ok() ||
        !pose_from(*c->session, p.pose, c->views[i]).ok())
      throw std::runtime_error("the character could not be made: " + p.name);
  }
  return *c;
}

// One chain (the neck) posed again from its first view, with one of two targets in turn.
void BM_CharacterDeformChain(benchmark::State& state) {
  Character& c = character(static_cast<int>(state.range(0)));
  session::Session& s = *c.session;
  const int neck = 5;
  if (!s.choose_chain(neck).ok()) return state.SkipWithError("no neck");
  const Camera camera = c.views[neck][0];
  const auto& rig = *s.state().chains[neck].rig;
  const std::array<selection::ScreenStroke, 2> targets{
      target_of(rig, bend({-6, -6, -6, -6}, Vector3d::UnitZ()), camera),
      target_of(rig, bend({-2, -4, -6, -8}, Vector3d::UnitZ()), camera)};
  if (!s.set_camera(camera).ok()) return state.SkipWithError("camera");
  std::map<std::string, std::vector<double>> stages;
  int k = 0;
  for (auto _ : state) {
    if (!s.deform(targets[k++ % 2]).ok()) return state.SkipWithError("deform failed");
    for (const auto& [stage, ms] : s.state().deform->timings_ms) stages[stage].push_back(ms);
    state.PauseTiming();
    (void)s.undo();
    state.ResumeTiming();
  }
  for (auto& [stage, ms] : stages) {  // medians of the deform's own timings
    std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
    state.counters[stage + "_ms"] = ms[ms.size() / 2];
  }
  state.counters["bones"] = s.state().tree->bones();
  state.counters["vertices"] = static_cast<double>(s.mesh().n_vertices());
}
BENCHMARK(BM_CharacterDeformChain)->Arg(100'000)->Unit(benchmark::kMillisecond);

// A selection on the posed mesh (the front left leg's foot, nested in the posed leg),
// after another chain moved: the posed copy is updated and refitted, then the selection.
void BM_CharacterSelectOnPosedMesh(benchmark::State& state) {
  Character& c = character(static_cast<int>(state.range(0)));
  session::Session& s = *c.session;
  const Limb& leg = *c.shape.limb("front_left_leg");
  const Camera camera = c.views[0][0];
  // The foot as seen on the posed leg: its axis carried by the leg's last bone.
  const auto& st = s.state();
  const RigidMotion carried =
      deform::tree_motions(*st.tree, st.poses())[st.tree->global_bone({0, 3})];
  Limb foot = leg;
  for (auto& a : foot.axis) a = carried.apply(a);
  const Mesh posed = s.current_mesh();
  auto index = std::move(index_mesh(posed)).value();
  session::SelectRequest request;
  request.strokes = {cross_stroke(index, camera, foot, 0.66), cross_stroke(index, camera, foot, 0.78)};
  request.bones = 1;
  const auto& tail_rig = *st.chains[4].rig;
  const std::array<selection::ScreenStroke, 2> tail_targets{
      target_of(tail_rig, bend({4, 4, 4, 4, 4}, Vector3d::UnitZ()), c.views[4][0]),
      target_of(tail_rig, bend({3, 3, 3, 3, 3}, Vector3d::UnitZ()), c.views[4][0])};
  int k = 0;
  for (auto _ : state) {
    state.PauseTiming();  // the tail moves: the posed mesh the selection meets is another
    (void)s.choose_chain(4);
    (void)s.set_camera(c.views[4][0]);
    if (!s.deform(tail_targets[k++ % 2]).ok()) return state.SkipWithError("deform failed");
    (void)s.set_camera(camera);
    state.ResumeTiming();
    if (!s.select(request).ok()) return state.SkipWithError("the foot's selection failed");
    state.PauseTiming();
    (void)s.undo();
    (void)s.undo();
    (void)s.undo();
    state.ResumeTiming();
  }
}
BENCHMARK(BM_CharacterSelectOnPosedMesh)->Arg(100'000)->Unit(benchmark::kMillisecond);

// What a selection on the posed mesh needs first: the index of the mesh as posed. Arg 1:
// the ray-casting tree of a posed copy built again (as a new index would); arg 2: refitted
// in place (what the session does), each after the points changed.
void BM_CharacterPosedIndex(benchmark::State& state) {
  Character& c = character(static_cast<int>(state.range(0)));
  Mesh posed = c.session->current_mesh();
  const auto rest = points_of(c.session->mesh()), now = points_of(posed);
  auto index = std::move(index_mesh(posed)).value();
  int k = 0;
  for (auto _ : state) {
    const auto& p = k++ % 2 ? rest : now;
    state.PauseTiming();
    for (auto v : posed.vertices()) posed.set_point(v, to_point(p[v.idx()]));
    state.ResumeTiming();
    if (state.range(1) == 1) {
      auto caster = RayCaster::build(posed, index.device);
      benchmark::DoNotOptimize(caster.ok());
    } else {
      benchmark::DoNotOptimize(index.caster.refit().ok());
    }
  }
}
BENCHMARK(BM_CharacterPosedIndex)->Args({100'000, 1})->Args({100'000, 2})->Unit(benchmark::kMillisecond);

// The skin of the whole tree (every vertex any chain moves), on 1 and 2 threads.
void BM_CharacterSkinTree(benchmark::State& state) {
  Character& c = character(static_cast<int>(state.range(0)));
  const auto& st = c.session->state();
  const auto motions = deform::tree_motions(*st.tree, st.poses());
  std::vector<Vector3d> rest = points_of(c.session->mesh()), positions = rest;
  deform::SkinOptions o;
  o.threads = static_cast<unsigned>(state.range(1));
  for (auto _ : state) {
    deform::skin_vertices(*st.tree, motions, rest, st.tree->moved, positions, o);
    benchmark::DoNotOptimize(positions.data());
  }
  state.counters["skinned_vertices"] = static_cast<double>(st.tree->moved.size());
  state.counters["vertices_per_ms"] = benchmark::Counter(
      static_cast<double>(st.tree->moved.size()) / 1000.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_CharacterSkinTree)->Args({100'000, 1})->Args({100'000, 2})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sketchbone::testing
