// A whole character in one session: chains added on the mesh as posed, nested chains that
// follow their parents, one skeleton tree and one animation (SESSION_FORMAT.md, "Chains").

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>

#include "core/shapes.h"
#include "deform/cut_cylinders.h"
#include "selection/plane_cut.h"
#include "session/run.h"
#include "session/session.h"
#include "support/fixtures.h"
#include "support/gltf_check.h"
#include "support/gltf_playback.h"
#include "support/character.h"
#include "support/poses.h"

namespace sketchbone {
namespace {

using deform::Pose;
using Eigen::Vector3d;
using session::Chain;
using session::Session;
using testing::bend;
using testing::creature_plan;
using testing::LimbPlan;
using testing::look_at;
using testing::open_creature;
using testing::points_of;
using testing::pose_from;
using testing::select_across;
using testing::views_of;

// Selects and poses the plan's limbs in the given order (the strokes as drawn on the rest
// mesh: the same whatever the order), each chain's fit within 3 px in both its views.
void pose_character(Session& s, const Shape& shape, const std::vector<LimbPlan>& plan,
                    const std::vector<int>& order,
                    deform::Skinning skinning = deform::Skinning::kDualQuaternion,
                    std::vector<std::vector<Vector3d>>* after_each_deform = nullptr,
                    double root_band = skeleton::BindOptions().root_band) {
  for (int i : order) {
    const LimbPlan& p = plan[i];
    const Limb& limb = *shape.limb(p.name);
    const auto views = views_of(limb, p.side);
    const Status selected = select_across(s, views[0], limb, p.s0, p.s1, 2, true, root_band);
    ASSERT_TRUE(selected.ok()) << p.name << ": " << selected.error().message;
    EXPECT_EQ(s.state().chain()->parent.chain, -1) << p.name << " hangs from the rest";
    for (const Camera& camera : views) {
      ASSERT_TRUE(pose_from(s, p.pose, {camera}, skinning).ok()) << p.name;
      if (after_each_deform) after_each_deform->push_back(points_of(s.current_mesh()));
    }
    const auto& fit = s.state().deform->fit;
    ASSERT_EQ(fit.views.size(), 2u) << p.name;
    for (const auto& v : fit.views) EXPECT_LT(v.rms_px, 3.0) << p.name;
  }
}

TEST(Chains, TheCreaturesLegsTailAndNeckPosedInOneSession) {
  const Shape shape = make_creature({20000});
  const auto plan = creature_plan();
  auto s = open_creature();
  pose_character(*s, shape, plan, {0, 1, 2, 3, 4, 5});
  if (HasFatalFailure()) return;
  const auto& st = s->state();
  ASSERT_EQ(st.chains.size(), 6u);
  // Every chain keeps the pose it was given: its skeleton where its targets put it.
  for (std::size_t c = 0; c < st.chains.size(); ++c) {
    const auto& chain = st.chains[c];
    ASSERT_EQ(chain.targets.size(), 2u);
    for (const auto& t : chain.targets)
      EXPECT_LT(deform::measure_fit(*chain.rig, chain.pose, t).rms_px, 3.0) << plan[c].name;
  }
  // The ROIs do not overlap (what the order test below relies on), and nothing outside
  // them and the bands behind their root cuts moved.
  std::vector<int> owner(s->mesh().n_vertices(), -1);
  std::vector<char> in_a_rig(s->mesh().n_vertices(), 0);
  for (std::size_t c = 0; c < st.chains.size(); ++c) {
    for (int v : st.chains[c].selection->roi.vertices) {
      EXPECT_EQ(owner[v], -1) << "vertex " << v << " in chains " << owner[v] << " and " << c;
      owner[v] = static_cast<int>(c);
    }
    for (int v : st.chains[c].rig->vertices) in_a_rig[v] = 1;
  }
  const auto rest = points_of(s->mesh());
  const auto posed = points_of(s->current_mesh());
  const double diagonal = s->index().diagonal;
  std::vector<int> moved_by_chain(st.chains.size(), 0);
  for (std::size_t v = 0; v < rest.size(); ++v) {
    const double d = (posed[v] - rest[v]).norm();
    if (!in_a_rig[v]) {
      EXPECT_LE(d, 1e-9 * diagonal) << "vertex " << v << " outside every rig moved";
    } else if (owner[v] >= 0 && d > 1e-3 * diagonal) {
      ++moved_by_chain[owner[v]];
    }
  }
  for (std::size_t c = 0; c < st.chains.size(); ++c)
    EXPECT_GT(moved_by_chain[c], 50) << plan[c].name << " is posed";

  // The same character posed in another order. Where two chains' rigs share vertices (the
  // bands behind their root cuts reach each other's limbs), the later chain moves what the
  // earlier left, and a chain made on the posed mesh is cut where the earlier ones moved
  // it: there the order counts, a little.
  std::vector<int> rigs_holding(rest.size(), 0);
  for (const auto& chain : st.chains)
    for (int v : chain.rig->vertices) ++rigs_holding[v];
  auto again = open_creature();
  pose_character(*again, shape, plan, {5, 3, 4, 1, 0, 2});
  if (HasFatalFailure()) return;
  const auto other = points_of(again->current_mesh());
  double worst_shared = 0, worst_own = 0;
  for (std::size_t v = 0; v < rest.size(); ++v) {
    double& worst = rigs_holding[v] > 1 ? worst_shared : worst_own;
    worst = std::max(worst, (other[v] - posed[v]).norm());
  }
  std::printf("posed in another order: vertices of one rig moved %.2g apart, of several %.2g "
              "(diagonal %.3g)\n", worst_own, worst_shared, diagonal);
  EXPECT_LE(worst_own, 1e-3 * diagonal);     // measured 1.4e-4
  EXPECT_LE(worst_shared, 1e-2 * diagonal);  // measured 4.6e-3
  // Without bands nothing is shared: the same mesh.
  auto first = open_creature(), second = open_creature();
  pose_character(*first, shape, plan, {0, 1, 2, 3, 4, 5}, deform::Skinning::kDualQuaternion,
                 nullptr, 0);
  pose_character(*second, shape, plan, {5, 3, 4, 1, 0, 2}, deform::Skinning::kDualQuaternion,
                 nullptr, 0);
  if (HasFatalFailure()) return;
  const auto a = points_of(first->current_mesh()), b = points_of(second->current_mesh());
  double worst = 0;
  for (std::size_t v = 0; v < rest.size(); ++v) worst = std::max(worst, (a[v] - b[v]).norm());
  EXPECT_LE(worst, 1e-9 * diagonal);
}

TEST(Chains, OneAnimationPosesEveryChainAndPlaysBackAsTheSession) {
  const Shape shape = make_creature({20000});
  const auto plan = creature_plan();
  auto s = open_creature(20000);
  std::vector<std::vector<Vector3d>> states;
  pose_character(*s, shape, plan, {0, 1, 4}, deform::Skinning::kLinear, &states);
  if (HasFatalFailure()) return;
  testing::TempDir tmp;
  const std::string path = (tmp.path() / "character.glb").string();
  ASSERT_TRUE(s->export_gltf(path).ok());
  EXPECT_TRUE(testing::valid_gltf(path));
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, path)) << err;
  // One skin whose joints form one tree under the fixed root joint.
  ASSERT_EQ(model.skins.size(), 1u);
  const auto& skin = model.skins[0];
  EXPECT_EQ(static_cast<int>(skin.joints.size()), 1 + s->state().tree->bones());
  std::set<int> reached;
  std::function<void(int)> walk = [&](int n) {
    reached.insert(n);
    for (int c : model.nodes[n].children) walk(c);
  };
  walk(skin.joints[0]);
  for (int j : skin.joints) EXPECT_TRUE(reached.count(j)) << "joint node " << j << " off the tree";
  ASSERT_EQ(model.animations.size(), 1u);
  // Each keyframe (the rest, then one per deform) is the session's mesh at that state.
  const testing::GltfPlayback play(model);
  const auto times = play.times();
  ASSERT_EQ(times.size(), states.size() + 1);
  const double diagonal = s->index().diagonal;
  const auto rest = points_of(s->mesh());
  auto worst_at = [&](int k, const std::vector<Vector3d>& expected) {
    const auto played = play.at(k, true);
    double worst = 0;
    for (std::size_t v = 0; v < expected.size(); ++v)
      worst = std::max(worst, (played[v] - expected[v]).norm());
    return worst;
  };
  EXPECT_LE(worst_at(0, rest), 1e-6 * diagonal);
  for (std::size_t k = 0; k < states.size(); ++k)
    EXPECT_LE(worst_at(static_cast<int>(k) + 1, states[k]), 1e-6 * diagonal) << "keyframe " << k + 1;
}

TEST(Chains, HumanForearmAndFingerNestInThePosedArmAndFollowIt) {
  SKETCHBONE_REQUIRE_SHARED_DATA(data);
  auto opened = Session::open(session::MeshSource{data + "/odedstein/human_man.obj", "", 0});
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  Session& s = **opened;
  const auto rest = points_of(s.mesh());
  const double diagonal = s.index().diagonal;
  // The arm as the human_arm_deform example selects it (shoulder to wrist, two bones),
  // raised from the front and from above.
  auto spec = session::read_session_file(std::string(SKETCHBONE_EXAMPLES_DIR) +
                                         "/human_arm_deform.json");
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  ASSERT_TRUE(s.set_camera(spec->camera).ok());
  for (const auto& step : spec->steps) {
    if (session::writes_file(step)) continue;
    ASSERT_TRUE(session::apply_step(s, step).ok()) << session::step_kind(step);
  }
  ASSERT_EQ(s.state().chains.size(), 1u);
  ASSERT_EQ(s.state().chain()->targets.size(), 2u);

  // The forearm, on the posed arm: strokes across it where the arm's posed cuts are, at
  // 60% and 95% of the way from shoulder to wrist.
  const Chain& arm = s.state().chains[0];
  const auto rings = deform::posed_cylinder(*arm.rig, deform::rest_cylinder(*arm.bound), arm.pose);
  auto ring_at = [&](double f) { return static_cast<std::size_t>(f * (rings.rings.size() - 1)); };
  Mesh posed = s.current_mesh();
  auto index = std::move(index_mesh(posed)).value();
  const Vector3d fore_mid = rings.rings[ring_at(0.78)].centre;
  const Vector3d fore_dir = rings.rings[ring_at(0.95)].centre - rings.rings[ring_at(0.6)].centre;
  // Seen square-on, from the side of the forearm nearest the front (+z).
  const Vector3d d = fore_dir.normalized();
  const Camera front =
      look_at(fore_mid, Vector3d(Vector3d::UnitZ() - Vector3d::UnitZ().dot(d) * d), 0.9);
  const Vector3d front_dir = (front.eye - front.target).normalized();
  std::vector<selection::ScreenStroke> strokes;
  for (double f : {0.6, 0.95}) {
    const auto& ring = rings.rings[ring_at(f)];
    const std::size_t i = ring_at(f);
    const Vector3d along = rings.rings[std::min(i + 1, rings.rings.size() - 1)].centre -
                           rings.rings[i > 0 ? i - 1 : 0].centre;
    strokes.push_back(testing::visible_stroke(
        index, front, testing::loop_across(posed, ring.centre, along, arm.rig->vertices),
        2 * index.mean_edge));
    ASSERT_GE(strokes.back().size(), 3u) << "the forearm cannot be seen at " << f;
  }
  ASSERT_TRUE(s.set_camera(front).ok());
  session::SelectRequest forearm;
  forearm.strokes = strokes;
  forearm.bones = 2;
  ASSERT_TRUE(s.select(forearm).ok());
  ASSERT_EQ(s.state().chains.size(), 2u);
  EXPECT_EQ(s.state().chain()->parent.chain, 0) << "the forearm hangs from the arm";
  // Bent at its middle, drawn from the front.
  const Pose fore_bend = bend({0, 40}, front_dir);
  ASSERT_TRUE(pose_from(s, fore_bend, {front}).ok());
  EXPECT_LT(s.state().deform->fit.rms_px, 3.0);

  // A finger on the posed hand: the middle finger (its tip is the vertex farthest along
  // the rest arm, +x), across at 2 and 6 cm from its tip, seen from the back of the hand.
  int tip = 0;
  for (std::size_t v = 0; v < rest.size(); ++v)
    if (rest[v].x() > rest[tip].x()) tip = static_cast<int>(v);
  auto slab = [&](double x) {
    std::vector<int> vs;
    for (std::size_t v = 0; v < rest.size(); ++v)
      if (std::abs(rest[v].x() - x) < 0.004 && std::abs(rest[v].y() - rest[tip].y()) < 0.015 &&
          std::abs(rest[v].z() - rest[tip].z()) < 0.011)
        vs.push_back(static_cast<int>(v));
    return vs;
  };
  posed = s.current_mesh();
  index = std::move(index_mesh(posed)).value();
  const auto now = points_of(posed);
  auto centre_of = [&](const std::vector<int>& vs) {
    Vector3d c = Vector3d::Zero();
    for (int v : vs) c += now[v];
    return Vector3d(c / std::max<std::size_t>(vs.size(), 1));
  };
  const auto near_tip = slab(rest[tip].x() - 0.02), near_base = slab(rest[tip].x() - 0.06);
  ASSERT_FALSE(near_tip.empty());
  ASSERT_FALSE(near_base.empty());
  const Vector3d base_c = centre_of(near_base), tip_c = centre_of(near_tip);
  const Vector3d finger = tip_c - base_c;
  // The back of the hand: the rest +y, turned as the hand is.
  const auto motions = deform::tree_motions(*s.state().tree, s.state().poses());
  const int hand_bone = s.state().tree->global_bone({1, s.state().chains[1].rig->bones() - 1});
  const Vector3d back = motions[hand_bone].turn(Vector3d::UnitY());
  const Camera above = look_at(0.5 * (base_c + tip_c), back, 0.3, finger.normalized());
  session::SelectRequest finger_sel;
  for (const auto& [c, vs] : {std::pair{base_c, near_base}, std::pair{tip_c, near_tip}}) {
    // Across it, past its outline at both ends, as a person draws.
    finger_sel.strokes.push_back(
        testing::stroke_across_loop(index, above, testing::loop_across(posed, c, finger, vs)));
  }
  finger_sel.bones = 2;
  ASSERT_TRUE(s.set_camera(above).ok());
  const Status finger_ok = s.select(finger_sel);
  ASSERT_TRUE(finger_ok.ok()) << finger_ok.error().message;
  ASSERT_EQ(s.state().chains.size(), 3u);
  EXPECT_EQ(s.state().chain()->parent.chain, 1) << "the finger hangs from the forearm's hand";
  const Vector3d side = back.cross(finger).normalized();
  ASSERT_TRUE(pose_from(s, bend({20, 30}, side), {above}).ok());
  EXPECT_LT(s.state().deform->fit.rms_px, 3.0);

  // The arm posed again: the finger comes with the hand, its shape in the hand's frame kept.
  const auto& before = s.state();
  const auto finger_vertices = before.chains[2].rig->vertices;
  const RigidMotion hand_before = deform::tree_motions(*before.tree, before.poses())[hand_bone];
  const auto finger_before = points_of(s.current_mesh());
  const auto joints_before = s.chain_joints(before, 2);
  ASSERT_TRUE(s.choose_chain(0).ok());
  ASSERT_TRUE(s.set_camera(spec->camera).ok());
  const Pose lower = bend({-10, -30}, Vector3d::UnitZ());
  ASSERT_TRUE(pose_from(s, lower, {spec->camera}).ok());
  const auto& after = s.state();
  const RigidMotion hand_after = deform::tree_motions(*after.tree, after.poses())[hand_bone];
  const auto finger_after = points_of(s.current_mesh());
  double worst = 0;
  for (int v : finger_vertices)
    worst = std::max(worst, (inverse(hand_after).apply(finger_after[v]) -
                             inverse(hand_before).apply(finger_before[v]))
                                .norm());
  EXPECT_LE(worst, 1e-9 * diagonal);
  const auto joints_after = s.chain_joints(after, 2);
  EXPECT_GT((joints_after.back() - joints_before.back()).norm(), 0.05 * diagonal)
      << "the finger went with the arm";

  // Undo back to the start: the rest mesh, exactly.
  while (s.undo().ok()) {
  }
  EXPECT_TRUE(s.state().chains.empty());
  EXPECT_EQ(points_of(s.current_mesh()), rest);
}

TEST(Chains, AChildMadeOnThePosedParentIsTheOneMadeAtRest) {
  const Shape shape = make_creature({20000});
  const Limb& leg = *shape.limb("front_left_leg");
  const Camera side = look_at(leg.point_at(0.5), Vector3d(0, 0.15, 1), 2.0);
  // The leg (one bone) from below the body to the shin; the foot (beyond its tip) is
  // carried rigidly by it.
  auto at_rest = open_creature(), posed = open_creature();
  for (Session* s : {at_rest.get(), posed.get()})
    ASSERT_TRUE(select_across(*s, side, leg, 0.36, 0.55, 1).ok());
  ASSERT_TRUE(pose_from(*posed, bend({35}, Vector3d::UnitZ()), {side}).ok());
  // The child: across the shin and the ankle, drawn at rest through `side`, and on the
  // posed leg through the same view carried by the leg's bone.
  const Mesh rest_mesh = at_rest->current_mesh();
  auto index = std::move(index_mesh(rest_mesh)).value();
  session::SelectRequest child;
  child.strokes = {testing::cross_stroke(index, side, leg, 0.62),
                   testing::cross_stroke(index, side, leg, 0.76)};
  child.bones = 2;
  ASSERT_TRUE(at_rest->set_camera(side).ok());
  ASSERT_TRUE(at_rest->select(child).ok());
  const auto& st = posed->state();
  const RigidMotion carried = deform::tree_motions(*st.tree, st.poses())[0];
  ASSERT_GT(carried.rotation.angularDistance(Eigen::Quaterniond::Identity()), 0.3);
  ASSERT_TRUE(posed->set_camera(moved_by(side, carried)).ok());
  ASSERT_TRUE(posed->select(child).ok());
  const Chain& a = at_rest->state().chains[1];
  const Chain& b = posed->state().chains[1];
  EXPECT_EQ(a.parent, (deform::BoneRef{0, 0}));
  EXPECT_EQ(b.parent, (deform::BoneRef{0, 0}));
  ASSERT_EQ(a.rig->joints.size(), b.rig->joints.size());
  for (std::size_t j = 0; j < a.rig->joints.size(); ++j)
    EXPECT_LE((a.rig->joints[j] - b.rig->joints[j]).norm(), 0.01 * a.rig->radius) << "joint " << j;
  ASSERT_EQ(a.bound->skeleton.size(), b.bound->skeleton.size());
  for (std::size_t i = 0; i < a.bound->skeleton.size(); ++i)
    EXPECT_LE((a.bound->skeleton[i] - b.bound->skeleton[i]).norm(), 0.01 * a.rig->radius);
  // ... and it is carried: posing the child through its parent's moved view.
  EXPECT_GT(b.selection->skeleton.front().y(), b.bound->skeleton.front().y() + 0.01)
      << "made where the posed leg put it";
}

TEST(Chains, ChainStepsAndReportsInARun) {
  testing::TempDir tmp;
  const Shape shape = make_creature({8000});
  const auto plan = creature_plan();
  // Select two legs, pose the first, go back to it and pose it again, via a session file.
  auto s = open_creature(8000);
  nlohmann::json steps = nlohmann::json::array();
  for (int i : {0, 1}) {
    const Limb& limb = *shape.limb(plan[i].name);
    const auto views = views_of(limb, plan[i].side);
    const Mesh posed = s->current_mesh();
    auto index = std::move(index_mesh(posed)).value();
    ASSERT_TRUE(select_across(*s, views[0], limb, plan[i].s0, plan[i].s1, 2).ok());
    nlohmann::json strokes = nlohmann::json::array();
    for (const auto& stroke : {testing::cross_stroke(index, views[0], limb, plan[i].s0),
                               testing::cross_stroke(index, views[0], limb, plan[i].s1)}) {
      nlohmann::json st = nlohmann::json::array();
      for (const auto& p : stroke) st.push_back({p.x(), p.y()});
      strokes.push_back(st);
    }
    auto cam = [](const Camera& c) {
      return nlohmann::json{{"eye", {c.eye.x(), c.eye.y(), c.eye.z()}},
                            {"target", {c.target.x(), c.target.y(), c.target.z()}},
                            {"up", {c.up.x(), c.up.y(), c.up.z()}},
                            {"fov_y_deg", c.fov_y_deg},
                            {"width", c.width},
                            {"height", c.height}};
    };
    steps.push_back({{"camera", cam(views[0])}});
    steps.push_back({{"select", {{"strokes", strokes}, {"bones", 2}}}});
    if (i == 0) {
      const auto target = testing::target_of(*s->state().chain()->rig, plan[0].pose, views[0]);
      nlohmann::json t = nlohmann::json::array();
      for (const auto& p : target) t.push_back({p.x(), p.y()});
      steps.push_back({{"deform", {{"target", t}}}});
    }
  }
  steps.push_back({{"chain", 0}});
  steps.push_back(steps[2]);  // the same target again, for chain 0
  steps.push_back({{"export_gltf", "character.glb"}});
  const nlohmann::json file = {{"format", "sketchbone-session/1"},
                               {"mesh", {{"builtin", "creature"}, {"faces", 8000}}},
                               {"camera", steps[0]["camera"]},
                               {"steps", steps}};
  const auto session_path = tmp.path() / "session.json";
  std::ofstream(session_path) << file.dump();
  const auto outcome =
      session::run_session_file(session_path.string(), (tmp.path() / "out").string());
  ASSERT_EQ(outcome.exit_code, 0) << outcome.report_json;
  EXPECT_TRUE(testing::valid_gltf((tmp.path() / "out" / "character.glb").string()));
  const auto report = nlohmann::json::parse(outcome.report_json);
  const auto& r = report["steps"];
  EXPECT_EQ(r[1]["selection"]["chain"], 0);
  EXPECT_TRUE(r[1]["selection"]["parent"].is_null());
  EXPECT_EQ(r[2]["chain"], 0);
  EXPECT_EQ(r[4]["selection"]["chain"], 1);
  EXPECT_EQ(r[5]["chain"], 0);
  EXPECT_EQ(r[6]["chain"], 0) << "the deform after {\"chain\": 0} posed chain 0";
  ASSERT_EQ(report["chains"].size(), 2u);
  for (const auto& c : report["chains"]) {
    EXPECT_EQ(c["bones"], 2);
    EXPECT_TRUE(c["parent"].is_null());
    EXPECT_GT(c["roi_vertices"].get<int>(), 30);
  }
}


TEST(Chains, OnePosedLegEnteringTheOtherIsFoundAndResolved) {
  const Shape shape = make_creature({20000});
  auto s = open_creature();
  const Limb& left = *shape.limb("front_left_leg");
  const Limb& right = *shape.limb("front_right_leg");
  // Seen from the front (+x), where the legs swing toward each other.
  const Camera front = look_at(left.point_at(0.5), Vector3d(1, 0.1, 0), 2.2);
  ASSERT_TRUE(select_across(*s, look_at(left.point_at(0.5), Vector3d(0, 0.15, 1), 2.2), left,
                            0.38, 0.62, 2)
                  .ok());
  ASSERT_TRUE(pose_from(*s, bend({10, 5}, Vector3d::UnitX()), {front}).ok());
  EXPECT_EQ(s->state().intersecting_faces->size(), 0u) << "the left leg alone touches nothing";
  ASSERT_TRUE(select_across(*s, look_at(right.point_at(0.5), Vector3d(0, 0.15, -1), 2.2), right,
                            0.38, 0.62, 2)
                  .ok());
  ASSERT_TRUE(pose_from(*s, bend({-18, -6}, Vector3d::UnitX()), {front}).ok());
  const auto& posed = s->state();
  ASSERT_TRUE(posed.intersecting_faces);
  const std::size_t before = posed.intersecting_faces->size();
  EXPECT_GT(before, 0u) << "the legs pass through each other";
  // The faces are the two legs' own.
  std::set<int> legs(posed.chains[0].rig->faces.begin(), posed.chains[0].rig->faces.end());
  legs.insert(posed.chains[1].rig->faces.begin(), posed.chains[1].rig->faces.end());
  for (int f : *posed.intersecting_faces) EXPECT_TRUE(legs.count(f)) << "face " << f;
  // Resolving the current chain (the right leg) against the posed left one.
  ASSERT_TRUE(s->resolve_intersections().ok());
  const auto& st = s->state();
  ASSERT_TRUE(st.resolve);
  EXPECT_GT(st.resolve->before.intersecting_face_pairs, 0);
  EXPECT_EQ(st.resolve->after.intersecting_face_pairs, 0);
  ASSERT_TRUE(st.intersecting_faces);
  EXPECT_EQ(st.intersecting_faces->size(), 0u) << "the whole posed mesh has no new pair";
  // The left leg kept its pose.
  EXPECT_EQ(st.chains[0].pose.rotations, posed.chains[0].pose.rotations);
}


// A lower leg nested in the whole leg and bent back into its thigh: the knee's vertices
// are shared by the thigh's bone too, so the nested chain's own weights do not skin them
// as the tree does. The resolve must judge the mesh the session shows: where it says
// resolved, the whole posed mesh has no new pair (a new user's try found 41 -> "0" while
// the mesh kept 38).
TEST(Chains, ANestedChainBentIntoItsParentIsResolvedOnTheMeshTheTreeSkins) {
  const Shape shape = make_creature({20000});
  auto s = open_creature();
  const Limb& leg = *shape.limb("hind_left_leg");
  const double l = leg.length();
  const auto views = testing::views_of(leg, 1);
  const Status whole = select_across(*s, views[0], leg, 0.3 * l, 0.75 * l, 2, true);
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  const Status lower = select_across(*s, views[0], leg, 0.6 * l, 0.9 * l, 1);
  ASSERT_TRUE(lower.ok()) << lower.error().message;
  ASSERT_EQ(s->state().chains.size(), 2u);
  ASSERT_EQ(s->state().chain()->parent.chain, 0) << "the lower leg hangs from the leg";
  ASSERT_TRUE(pose_from(*s, bend({100}, Vector3d::UnitZ()), {views[0]}).ok());
  ASSERT_TRUE(s->state().intersecting_faces);
  EXPECT_GT(s->state().intersecting_faces->size(), 0u) << "the lower leg went into the thigh";
  ASSERT_TRUE(s->resolve_intersections().ok());
  const auto& st = s->state();
  ASSERT_TRUE(st.resolve);
  EXPECT_GT(st.resolve->before.intersecting_face_pairs, 0);
  // (with the chain's own weights: "resolved", and 21 faces in new pairs left)
  EXPECT_TRUE(st.resolve->resolved);
  ASSERT_TRUE(st.intersecting_faces);
  EXPECT_EQ(st.intersecting_faces->size(), 0u) << "resolved, so the whole posed mesh has no new pair";
}

// A helper's session on human_man: the arm lowered, its nested forearm laying the hand on
// the back (both resolved), then the other leg swung into the standing one. Keeping the
// legs' contacts clear, the pose stage moved the band behind the leg's root cut into the
// hand: 17 pairs of the back and the hand, which the pushes (the rest out of the limb)
// cannot part. The surface alone leaves 3 (carried from the rest's own crossing at the
// crotch), so that resolve is kept.
TEST(Chains, APoseThatCarriesTheBandIntoAnotherChainGivesWayToTheSurfaceAlone) {
  SKETCHBONE_REQUIRE_SHARED_DATA(data);
  auto opened = Session::open(session::MeshSource{data + "/odedstein/human_man.obj", "", 0});
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  Session& s = **opened;
  auto spec = session::read_session_file(std::string(SKETCHBONE_SESSIONS_DIR) +
                                         "/human_leg_into_leg_under_hand.json");
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  ASSERT_TRUE(s.set_camera(spec->camera).ok());
  for (const auto& step : spec->steps)
    ASSERT_TRUE(session::apply_step(s, step).ok()) << session::step_kind(step);
  const auto& st = s.state();
  ASSERT_EQ(st.chains.size(), 3u);
  ASSERT_TRUE(st.resolve);
  EXPECT_GT(st.resolve->before.intersecting_face_pairs, 100);
  EXPECT_TRUE(st.resolve->pose_dropped);
  EXPECT_EQ(st.resolve->pose_blend, 0.0);
  // (with the pose kept: 17, none carried)
  EXPECT_LE(st.resolve->after.intersecting_face_pairs, 3);
  EXPECT_EQ(st.resolve->after.carried_from_rest, st.resolve->after.intersecting_face_pairs);
}

// Both of human_man's legs, each from the rest: the first leg's band (the rest of the mesh
// its first bone reaches into, behind its root cut) spreads over the crotch onto the other
// leg's root, but the other leg hangs from the rest, not from the first thigh (a helper's
// try: it hung from the first thigh, so its skin kept the fixed mesh's share, and swung
// 70° forward it moved 0.05 where its skeleton moved 0.6).
TEST(Chains, ALegSelectedAfterTheOtherHangsFromTheRestNotFromTheOthersBand) {
  SKETCHBONE_REQUIRE_SHARED_DATA(data);
  auto opened = Session::open(session::MeshSource{data + "/odedstein/human_man.obj", "", 0});
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  Session& s = **opened;
  auto spec = session::read_session_file(std::string(SKETCHBONE_SESSIONS_DIR) + "/human_both_legs.json");
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  ASSERT_TRUE(s.set_camera(spec->camera).ok());
  const auto rest = points_of(s.mesh());
  for (const auto& step : spec->steps)
    ASSERT_TRUE(session::apply_step(s, step).ok()) << session::step_kind(step);
  const auto& st = s.state();
  ASSERT_EQ(st.chains.size(), 2u);
  EXPECT_EQ(st.chains[1].parent.chain, -1) << "the second leg hangs from the rest";
  // Its skin follows its skeleton: the ankle's joint and the vertex nearest it at rest.
  const auto joints = s.chain_joints(st, 1);
  const Vector3d ankle_rest = st.chains[1].rig->joints.back();
  int nearest = st.chains[1].rig->vertices.front();
  for (int v : st.chains[1].rig->vertices)
    if ((rest[v] - ankle_rest).norm() < (rest[nearest] - ankle_rest).norm()) nearest = v;
  const auto now = points_of(s.current_mesh());
  const double joint_moved = (joints.back() - ankle_rest).norm();
  EXPECT_GT(joint_moved, 0.3);
  EXPECT_NEAR((now[nearest] - rest[nearest]).norm(), joint_moved, 0.25 * joint_moved);
}

// The whole character is skinned one way: a deform that asks for another method skins
// every chain again with it (not only the chain it poses).
TEST(Chains, ADeformInAnotherSkinningSkinsEveryChainThatWay) {
  const Shape shape = make_creature({8000});
  const auto plan = creature_plan();
  auto s = open_creature(8000);
  for (int i : {0, 1}) {
    const Limb& limb = *shape.limb(plan[i].name);
    const auto views = views_of(limb, plan[i].side);
    ASSERT_TRUE(select_across(*s, views[0], limb, plan[i].s0, plan[i].s1, 2, true).ok());
    ASSERT_TRUE(pose_from(*s, plan[i].pose, {views[0]},
                          i == 0 ? deform::Skinning::kDualQuaternion : deform::Skinning::kLinear)
                    .ok());
  }
  const auto& st = s->state();
  EXPECT_EQ(st.skinning, deform::Skinning::kLinear);
  std::vector<Vector3d> linear;
  deform::SkinOptions o;
  o.method = deform::Skinning::kLinear;
  deform::skin_tree(*st.tree, deform::tree_motions(*st.tree, st.poses()), points_of(s->mesh()),
                    linear, o);
  EXPECT_EQ(*st.positions, linear);
}


// Every deform measures the skin where it moved: no face turned over and no edge stretched
// much in a gentle pose; a leg folded back on itself at its knee turns faces over there.
TEST(Chains, ADeformMeasuresTurnedOverFacesAndEdgeStretch) {
  const Shape shape = make_creature({8000});
  const auto plan = creature_plan();
  const Limb& limb = *shape.limb(plan[0].name);
  const auto views = views_of(limb, plan[0].side);
  auto s = open_creature(8000);
  ASSERT_TRUE(select_across(*s, views[0], limb, 0.3, 0.7, 2, true).ok());
  ASSERT_TRUE(pose_from(*s, bend({10, 10}, Vector3d::UnitZ()), {views[0]}).ok());
  const auto gentle = *s->state().deform;
  EXPECT_EQ(gentle.turned_over_faces, 0);
  EXPECT_GT(gentle.max_edge_stretch, 1.0);
  EXPECT_LT(gentle.max_edge_stretch, 1.5);
  EXPECT_LT(gentle.min_edge_ratio, 1.0);
  EXPECT_GT(gentle.min_edge_ratio, 0.5);
  EXPECT_TRUE(gentle.warnings.empty());
  ASSERT_TRUE(s->undo().ok());
  ASSERT_TRUE(pose_from(*s, bend({0, 175}, Vector3d::UnitZ()), {views[0]}).ok());
  const auto folded = *s->state().deform;
  EXPECT_GT(folded.turned_over_faces, 0) << "stretch " << folded.max_edge_stretch;
  EXPECT_LT(folded.min_edge_ratio, gentle.min_edge_ratio) << "the inside of the bend squashed";
  // Another chain posed gently: its deform measures the faces it moved, not the folded leg.
  const LimbPlan& tail = plan[4];
  const Limb& tail_limb = *shape.limb(tail.name);
  const auto tail_views = views_of(tail_limb, tail.side);
  ASSERT_TRUE(select_across(*s, tail_views[0], tail_limb, tail.s0, tail.s1, 2, true).ok());
  ASSERT_TRUE(pose_from(*s, bend({10, 10}, Vector3d::UnitZ()), {tail_views[0]}).ok());
  const auto tail_deform = *s->state().deform;
  EXPECT_EQ(tail_deform.turned_over_faces, 0);
  EXPECT_LT(tail_deform.max_edge_stretch, 1.5);
  EXPECT_TRUE(tail_deform.warnings.empty());
}

}  // namespace
}  // namespace sketchbone
